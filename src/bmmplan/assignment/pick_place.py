"""The straight moves of a node: approach, lift, place and retreat.

A pick is a free motion to the **pre-grasp** (the grasp pose backed off along
the grasp's approach direction), a straight Cartesian **approach** onto the
grasp, the grasp, and a straight **lift** of the object off its support. A place
is a straight **place** (the object lowered onto its support), the release, and a
straight **retreat** of the gripper back along the approach. This is the shape of
MoveIt's pick and place stages.

Contact is allowed only where a hand closes on or lets go of an object: during an
approach and a retreat, the moving gripper's links may touch that one object
within :attr:`HandlingSettings.contact_zone` of the grasp; during a lift and a
place, the held object may touch the bodies it rests on within the same distance
of where it rests. Each move is followed in two parts, the part near the contact
with a checker that allows the contact and the rest with one that allows nothing,
so no contact happens farther out.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from bmmplan.assignment.node import PruneReason, Rule
from bmmplan.geometry import FloatArray, Pose
from bmmplan.paths.constrained import ConstrainedSettings
from bmmplan.paths.result import MotionResult, MotionStatus
from bmmplan.paths.straight import Line, ee_line, follow_from_contact, lift_line, reversed_path
from bmmplan.problem.model import Approach, Grasp, MotionKind, Problem, TaskSpec
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.checker_cache import CheckerCache
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import NumericalIK
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Obstacle, Scene
from bmmplan.world.keyframes import MoveKind, Pair, StraightMove
from bmmplan.world.state import WorldState

Grips = tuple[tuple[Agent, Grasp], ...]


@dataclass(frozen=True)
class HandlingSettings:
    """Settings of the straight moves.

    Attributes:
        contact_zone: how close [m] to the grasp (or to the resting pose) the planner
            lets contact happen; below the validator's 2 cm, so that the contact the
            planner allows is always within what the validator accepts.
        support_tolerance: an object closer than this [m] to a body at rest rests on it.
    """

    contact_zone: float = 0.015
    support_tolerance: float = 1e-3


@dataclass(frozen=True)
class Approaches:
    """The approaches of a node's arms, in execution order, and where they start."""

    moves: tuple[StraightMove, ...]
    q_pregrasp: FloatArray


def releases_at_end(problem: Problem, task: TaskSpec) -> bool:
    """True when the task lets go of its object at its end: it hands it to no next task
    and holds it for no embedded task."""
    net = problem.network
    return net.immediate_successor(task.name) is None and not (task.hold and net.embedded_in(task.name))


def lifts(problem: Problem, task: TaskSpec, state: WorldState) -> bool:
    """True when the task picks its object up and carries it freely: then it first lifts it."""
    free = task.motion in (MotionKind.FREE, MotionKind.KEYFRAMES)
    return free and problem.lift > 0.0 and state.holding(task.object) is None


def places(problem: Problem, task: TaskSpec) -> bool:
    """True when the task carries its object freely and puts it down at its end."""
    return task.motion is MotionKind.FREE and problem.lift > 0.0 and releases_at_end(problem, task)


def _never() -> None:
    """A tick that never stops the work (no deadline)."""


class PickPlace:
    """Follows the straight moves around a node's grasps."""

    def __init__(
        self,
        robot: Robot,
        problem: Problem,
        ik: NumericalIK,
        checkers: CheckerCache,
        follow: ConstrainedSettings,
        settings: HandlingSettings | None = None,
    ) -> None:
        self.robot = robot
        self.problem = problem
        self.ik = ik
        self.checkers = checkers
        self.follow = follow
        self.settings = settings or HandlingSettings()

    def approaches(
        self,
        task: TaskSpec,
        agents: AgentSet,
        grips: Grips,
        approach: tuple[Agent, ...],
        pose: Pose,
        q_grasp: FloatArray,
        state: WorldState,
    ) -> Approaches | PruneReason:
        """The approaching arms' moves onto their grasps of the object at ``pose``,
        one arm after the other, from ``q_grasp`` (every arm at its grasp)."""
        grasp_of = dict(grips)
        q = q_grasp
        moves: list[StraightMove] = []
        for k in range(len(approach) - 1, -1, -1):  # backwards from the grasp: the last arm first
            arm = approach[k]
            still = approach[:k]  # the arms that got there first keep touching
            checkers = self._pair(state, [(task.object, a) for a in still], [(task.object, arm)])
            line = ee_line(pose * grasp_of[arm].object_to_ee, grasp_of[arm].approach.pregrasp(), arm)
            move = self._follow(MoveKind.APPROACH, task.name, q, line, checkers, (arm,), agents, reverse=True)
            if isinstance(move, PruneReason):
                return move
            moves.insert(0, move)
            q = move.start
        return Approaches(tuple(moves), q)

    def lift(
        self, task: TaskSpec, agents: AgentSet, grips: Grips, pose: Pose, q: FloatArray, carrying: WorldState
    ) -> StraightMove | PruneReason:
        """The object lifted straight off its support from ``pose`` (``q`` holds it there)."""
        line = lift_line(pose, self.problem.lift, {a: g.object_to_ee for a, g in grips})
        checkers = self._supported(carrying, task.object, pose)
        arms = tuple(a for a, _ in grips)
        return self._follow(MoveKind.LIFT, task.name, q, line, checkers, arms, agents)

    def place(
        self,
        task: TaskSpec,
        agents: AgentSet,
        grips: Grips,
        pose: Pose,
        q_post: FloatArray,
        carrying: WorldState,
    ) -> StraightMove | PruneReason:
        """The object lowered straight onto its support at ``pose`` (``q_post`` holds it there)."""
        line = lift_line(pose, self.problem.lift, {a: g.object_to_ee for a, g in grips})
        checkers = self._supported(carrying, task.object, pose)
        arms = tuple(a for a, _ in grips)
        return self._follow(MoveKind.PLACE, task.name, q_post, line, checkers, arms, agents, reverse=True)

    def lower(
        self,
        task: TaskSpec,
        agents: AgentSet,
        grips: Grips,
        pose: Pose,
        q_above: FloatArray,
        carrying: WorldState,
    ) -> StraightMove | PruneReason:
        """The object lowered straight onto its support at ``pose`` from ``q_above``, which
        holds it ``lift`` above (a carry that ended there)."""
        line = lift_line(pose, self.problem.lift, {a: g.object_to_ee for a, g in grips})
        down = Line(line.end, line.start, line.grips)
        checkers = self._supported(carrying, task.object, pose)
        arms = tuple(a for a, _ in grips)
        return self._follow(
            MoveKind.PLACE, task.name, q_above, down, checkers, arms, agents, contact_first=False
        )

    def retreats(
        self, carrying: WorldState, after: WorldState, q: FloatArray, tick: Callable[[], None] = _never
    ) -> tuple[StraightMove, ...] | PruneReason:
        """Every arm that let go between ``carrying`` and ``after`` backs off along its grasp's
        approach, one after the other, from ``q`` (the configuration at the release);
        ``tick`` is called before each try (it raises once the search's time is up)."""
        released: list[tuple[str, str, Agent, Grasp]] = []
        for h in carrying.holdings:
            kept = after.holding(h.object)
            for arm, grasp in h.grips:
                if kept is None or arm not in kept.arms:
                    released.append((h.task, h.object, arm, grasp))
        moves: list[StraightMove] = []
        holding_still = any(h.still for h in after.holdings)  # then the base must not move
        for k, (task, name, arm, grasp) in enumerate(released):
            still = [(o, a) for _, o, a, _ in released[k + 1 :]]  # yet to retreat: still touching
            checkers = self._pair(after, still, [(name, arm)])
            assigned = after.assignment(task)
            # the base may help, unless something is held still or the task ends at a given base pose
            fixed = holding_still or bool(self.problem.network.task(task).base_post)
            allowed = assigned.agent_set if assigned is not None and not fixed else None
            move = self._retreat(task, q, arm, grasp, checkers, allowed, tick)
            if isinstance(move, PruneReason):
                return move
            moves.append(move)
            q = move.end
        return tuple(moves)

    def _retreat(
        self,
        task: str,
        q: FloatArray,
        arm: Agent,
        grasp: Grasp,
        checkers: tuple[CollisionChecker, CollisionChecker, tuple[Pair, ...]],
        allowed: AgentSet | None,
        tick: Callable[[], None],
    ) -> StraightMove | PruneReason:
        """One arm's retreat: the grasp's approach distance straight back, else half of it,
        else straight up by as much (an arm stretched to the edge of its reach cannot
        always go back the way it came); each leaves the contact zone by 1 cm or more."""
        pose = self.robot.ee_pose(q, arm)
        ee = Pose.from_se3(pose)
        d = grasp.approach.distance
        down = tuple(float(v) for v in -(pose.rotation.T @ np.array([0.0, 0.0, 1.0])))  # the ee frame
        ways = [Approach(grasp.approach.direction, d), Approach(grasp.approach.direction, d / 2)]
        ways.append(Approach((down[0], down[1], down[2]), d))
        first: PruneReason | None = None
        for way in ways:
            if way.distance < self.settings.contact_zone + 0.01:
                continue
            tick()
            line = ee_line(ee, way.pregrasp(), arm)
            move = self._follow(MoveKind.RETREAT, task, q, line, checkers, (arm,), allowed)
            if not isinstance(move, PruneReason):
                return move
            first = first or move
        assert first is not None
        return first

    def _follow(
        self,
        kind: MoveKind,
        task: str,
        q: FloatArray,
        line: Line,
        checkers: tuple[CollisionChecker, CollisionChecker, tuple[Pair, ...]],
        arms: tuple[Agent, ...],
        allowed: AgentSet | None,
        *,
        reverse: bool = False,
        contact_first: bool = True,
    ) -> StraightMove | PruneReason:
        """One move of ``arms`` followed from ``q`` along ``line`` (with the base too when
        the arms alone cannot and ``allowed`` has it; ``reverse``: then executed the other
        way; ``contact_first``: the contact is at the line's start)."""
        strict, touching, pairs = checkers
        first: PruneReason | None = None
        for agents in self._movers(arms, allowed):
            result = follow_from_contact(
                self.robot,
                self.ik,
                self.follow,
                q,
                agents,
                line,
                (strict, touching),
                self.settings.contact_zone,
                contact_first=contact_first,
            )
            if result.ok:
                path = reversed_path(result.path) if reverse else np.asarray(result.path)
                return StraightMove(kind, task, agents, path, pairs)
            who = f"{task} with {agents.name}"
            first = first or PruneReason(Rule.HANDLING, failure(kind, who, result), result.failed_pose)
        assert first is not None
        return first

    def _movers(self, arms: tuple[Agent, ...], allowed: AgentSet | None) -> list[AgentSet]:
        """Who may make a move: the arms alone, then with the base when the ``allowed``
        set has it (an arm at the edge of its reach; ``None``: never)."""
        alone = self.robot.agent_set(frozenset(arms))
        if allowed is None or not allowed.has_base:
            return [alone]
        return [alone, self.robot.agent_set(alone.agents | {Agent.BASE})]

    def _pair(
        self, state: WorldState, static: list[tuple[str, Agent]], moving: list[tuple[str, Agent]]
    ) -> tuple[CollisionChecker, CollisionChecker, tuple[Pair, ...]]:
        """Checkers in ``state``'s world: grippers of ``static`` touch their objects in both,
        those of ``moving`` only in the second (near the contact)."""
        scene = state.scene(self.problem, self.robot)
        attachments = state.attachments(self.problem)
        strict = _allowing(scene, self._gripper_pairs(static))
        pairs = self._gripper_pairs(moving)
        touching = _allowing(strict, pairs)
        return self.checkers.get(strict, attachments), self.checkers.get(touching, attachments), pairs

    def _supported(
        self, carrying: WorldState, name: str, pose: Pose
    ) -> tuple[CollisionChecker, CollisionChecker, tuple[Pair, ...]]:
        """Checkers while carrying: the second lets the object touch what it rests on at ``pose``."""
        scene = carrying.scene(self.problem, self.robot)
        attachments = carrying.attachments(self.problem)
        body = Obstacle(name, self.problem.object(name).shape, pose)
        pairs = tuple((name, s) for s in scene.touching(body, self.settings.support_tolerance))
        return (
            self.checkers.get(scene, attachments),
            self.checkers.get(_allowing(scene, pairs), attachments),
            pairs,
        )

    def _gripper_pairs(self, grips: list[tuple[str, Agent]]) -> tuple[Pair, ...]:
        return tuple((name, link) for name, arm in grips for link in self.robot.gripper_links[arm])


def _allowing(scene: Scene, pairs: tuple[Pair, ...]) -> Scene:
    for a, b in pairs:
        scene = scene.allowing(a, b)
    return scene


def failure(kind: MoveKind, who: str, result: MotionResult) -> str:
    """Why a straight move failed, for a prune reason."""
    where = f" at s = {result.failed_fraction:.2f}" if result.failed_fraction is not None else ""
    status = "collision" if result.status is MotionStatus.COLLISION else result.status.value
    return f"{kind.value} of {who}{where}: {status}: {result.message}".strip()
