"""The problem: robot reference, start, scene, objects, tasks and relations.

Everything here is a frozen dataclass, built once by :mod:`bmmplan.problem.loading`
after validation; inside the planner these types are trusted.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from bmmplan.geometry import Pose
from bmmplan.robot.agents import Agent
from bmmplan.robot.scene import Obstacle, Scene, Shape


class MotionKind(enum.Enum):
    """How a task's object travels from its ``pre`` pose to its ``post`` pose."""

    FREE = "free"  # any collision-free path while held
    LINEAR = "linear"  # a straight line (drilling, pulling out of a box)
    STILL = "still"  # the object must not move (held while the base moves)
    KEYFRAMES = "keyframes"  # through the task's explicit key frames, in order
    HANDOVER = "handover"  # passed from the arm that holds it to the other arm


class RelationKind(enum.Enum):
    """The interdependencies of the paper's task networks."""

    PRECEDENCE = "precedence"  # first ends before second starts
    IMMEDIACY = "immediacy"  # second starts as first ends; the object is handed over
    CONCURRENCE = "concurrence"  # first (container) spans second (embedded)


DEFAULT_APPROACH_DISTANCE = 0.08  # [m] a grasp's straight approach, unless the file says otherwise
DEFAULT_LIFT = 0.05  # [m] the straight lift off a support after a grasp, and descent onto one


@dataclass(frozen=True)
class Approach:
    """How a gripper closes on a grasp: a straight move along ``direction`` (a unit
    vector in the end-effector frame) over its last ``distance`` [m]; it lets go by
    the same line backwards (the retreat).

    The pre-grasp is the grasp pose moved ``distance`` against ``direction``.
    """

    direction: tuple[float, float, float] = (0.0, 0.0, 1.0)
    distance: float = DEFAULT_APPROACH_DISTANCE

    def pregrasp(self) -> Pose:
        """The pre-grasp in the grasp's end-effector frame: ``distance`` back along the approach."""
        d = self.distance
        return Pose((-d * self.direction[0], -d * self.direction[1], -d * self.direction[2]))


@dataclass(frozen=True)
class Grasp:
    """One way to hold an object.

    Attributes:
        name: label, unique per object.
        object_to_ee: the end-effector pose in the object frame.
        arm: the only arm that may use this grasp, or ``None`` for either.
        approach: the straight approach to it (and retreat from it).
    """

    name: str
    object_to_ee: Pose
    arm: Agent | None = None
    approach: Approach = Approach()

    @property
    def object_to_pregrasp(self) -> Pose:
        """The pre-grasp end-effector pose in the object frame."""
        return self.object_to_ee * self.approach.pregrasp()


@dataclass(frozen=True)
class ObjectSpec:
    """A rigid object: shape, initial world pose and grasps.

    ``rests_on`` names another object this one rests on or in (a lid on its box, a
    part in it): it moves with that object until it is grasped itself.
    """

    name: str
    shape: Shape
    pose: Pose
    grasps: tuple[Grasp, ...]
    rests_on: str | None = None

    def grasps_for(self, arm: Agent) -> tuple[Grasp, ...]:
        """The grasps an arm may use."""
        return tuple(g for g in self.grasps if g.arm in (None, arm))


@dataclass(frozen=True)
class TaskSpec:
    """A state transition of one object.

    Attributes:
        name: unique task name.
        object: the object's name.
        agent_type: the kind of agent needed (``manipulator``).
        agent_count: how many arms hold the object (1 or 2; a hand-over takes 2).
        pre: poses the object may be in at the start; empty means "wherever it is
            when the task starts".
        post: poses the object may end in (at least one), except for a
            ``HANDOVER``: the poses the hand-over may happen at, empty when the
            planner finds one in front of the robot.
        motion: how the object travels between them.
        keyframes: intermediate object poses for ``KEYFRAMES`` motion.
        base_post: base poses (x [m], y [m], yaw [rad]) the robot ends the task
            in, for ``STILL`` tasks (the base moves there while the object stays
            put) and ``FREE`` tasks; empty means the base may stay (still) or end
            anywhere (free).
        hold: keep holding the object at ``post`` until the tasks it contains end.
    """

    name: str
    object: str
    post: tuple[Pose, ...]
    pre: tuple[Pose, ...] = ()
    agent_type: str = "manipulator"
    agent_count: int = 1
    motion: MotionKind = MotionKind.FREE
    keyframes: tuple[Pose, ...] = ()
    base_post: tuple[tuple[float, float, float], ...] = ()
    hold: bool = False


@dataclass(frozen=True)
class Relation:
    """A relation between two tasks; for concurrence ``first`` is the container."""

    kind: RelationKind
    first: str
    second: str


@dataclass(frozen=True)
class TaskNetwork:
    """Tasks and their relations, with the look-ups the planner needs."""

    tasks: tuple[TaskSpec, ...]
    relations: tuple[Relation, ...] = ()

    def task(self, name: str) -> TaskSpec:
        """The task called ``name``.

        Raises:
            KeyError: no such task.
        """
        for t in self.tasks:
            if t.name == name:
                return t
        raise KeyError(name)

    @property
    def names(self) -> tuple[str, ...]:
        """Task names in file order."""
        return tuple(t.name for t in self.tasks)

    def of_kind(self, kind: RelationKind) -> tuple[Relation, ...]:
        """Relations of one kind."""
        return tuple(r for r in self.relations if r.kind is kind)

    def immediate_predecessor(self, name: str) -> str | None:
        """The task that hands its object over to ``name`` (immediacy into it)."""
        for r in self.of_kind(RelationKind.IMMEDIACY):
            if r.second == name:
                return r.first
        return None

    def immediate_successor(self, name: str) -> str | None:
        """The task ``name`` hands its object over to."""
        for r in self.of_kind(RelationKind.IMMEDIACY):
            if r.first == name:
                return r.second
        return None

    def containers_of(self, name: str) -> tuple[str, ...]:
        """Container tasks that span ``name``."""
        return tuple(r.first for r in self.of_kind(RelationKind.CONCURRENCE) if r.second == name)

    def embedded_in(self, name: str) -> tuple[str, ...]:
        """Tasks that ``name`` contains."""
        return tuple(r.second for r in self.of_kind(RelationKind.CONCURRENCE) if r.first == name)

    def must_end_before(self, name: str) -> tuple[str, ...]:
        """Tasks that must end before ``name`` starts (precedence and immediacy)."""
        kinds = (RelationKind.PRECEDENCE, RelationKind.IMMEDIACY)
        return tuple(r.first for r in self.relations if r.kind in kinds and r.second == name)


@dataclass(frozen=True)
class Start:
    """The robot's start: base pose and arm joints (``None`` means home)."""

    base: tuple[float, float, float] = (0.0, 0.0, 0.0)
    left: tuple[float, ...] | None = None
    right: tuple[float, ...] | None = None


@dataclass(frozen=True)
class Problem:
    """A whole planning problem, as read from one file.

    Attributes:
        name: the problem's name.
        robot: a built-in robot name or a path to an agents description
            (already resolved to an absolute path when it is one).
        start: the robot's start.
        scene: static obstacles (objects are not in it).
        objects: the movable objects.
        network: the task network.
        description: free text.
        source: the file it came from ("" when built in code).
        lift: how far [m] an object picked off a support is first lifted straight
            up, and an object put down on one lowered straight onto it.
    """

    name: str
    robot: str
    start: Start
    scene: Scene
    objects: tuple[ObjectSpec, ...]
    network: TaskNetwork
    description: str = ""
    source: str = ""
    lift: float = DEFAULT_LIFT

    def object(self, name: str) -> ObjectSpec:
        """The object called ``name``.

        Raises:
            KeyError: no such object.
        """
        for o in self.objects:
            if o.name == name:
                return o
        raise KeyError(name)

    def object_obstacles(self, poses: dict[str, Pose] | None = None) -> tuple[Obstacle, ...]:
        """Every object as an obstacle, at ``poses[name]`` or its initial pose."""
        poses = poses or {}
        return tuple(Obstacle(o.name, o.shape, poses.get(o.name, o.pose)) for o in self.objects)
