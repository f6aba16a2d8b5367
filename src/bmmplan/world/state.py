"""The world as the search imagines it after each assignment: robot, objects, grips.

A :class:`WorldState` is what a node of an assignment tree leaves behind: the
robot configuration at the task's end key frame, where every object is, which
arm holds what, and which agent set each task so far was given. The motion
layer replays the same transitions, so the two layers agree on every state.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from bmmplan.geometry import FloatArray, Pose
from bmmplan.problem.model import Grasp, Problem
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Attachment, Scene


@dataclass(frozen=True)
class Holding:
    """An object in the robot's hands.

    Attributes:
        object: the object's name.
        grips: (arm, grasp) for every arm holding it; the first is the carrying arm.
        task: the task that last moved it.
        still: it must not move (a container task holds it in place).
    """

    object: str
    grips: tuple[tuple[Agent, Grasp], ...]
    task: str
    still: bool = False

    @property
    def arms(self) -> frozenset[Agent]:
        """The arms holding the object."""
        return frozenset(a for a, _ in self.grips)


@dataclass(frozen=True)
class Assignment:
    """The agent set a task was given and the arms that grip its object."""

    task: str
    agent_set: AgentSet
    grip_arms: tuple[Agent, ...]


@dataclass(frozen=True, eq=False)
class WorldState:
    """Robot, objects and grips at one instant of the plan.

    Attributes:
        q: full configuration, shape (nq,); ``None`` when not yet known (the
            baseline assigns symbolically and finds configurations while planning).
        poses: every object's world pose.
        holdings: what the arms hold.
        assignments: every task assigned so far, in order.
        supports: (object, the object it rests on): it moves with its support
            until it is grasped itself.
    """

    q: FloatArray | None
    poses: tuple[tuple[str, Pose], ...]
    holdings: tuple[Holding, ...] = ()
    assignments: tuple[Assignment, ...] = ()
    supports: tuple[tuple[str, str], ...] = ()

    @staticmethod
    def initial(problem: Problem, q: FloatArray | None) -> WorldState:
        """The state before any task: objects at their initial poses, nothing held."""
        supports = tuple((o.name, o.rests_on) for o in problem.objects if o.rests_on is not None)
        return WorldState(q, tuple((o.name, o.pose) for o in problem.objects), supports=supports)

    def riders(self, name: str) -> list[str]:
        """Objects resting on ``name``, directly or through others, nearest first."""
        out: list[str] = []
        frontier = [name]
        while frontier:
            below = frontier.pop(0)
            above = [d for d, s in self.supports if s == below and d not in out]
            out += above
            frontier += above
        return out

    def lifted(self, name: str) -> WorldState:
        """A copy in which ``name`` no longer rests on anything (it has been grasped)."""
        return self.evolve(supports=tuple((d, s) for d, s in self.supports if d != name))

    def carried(self) -> set[str]:
        """Objects that move with the hands: the held ones and what rests on them."""
        out = {h.object for h in self.holdings}
        for h in self.holdings:
            out.update(self.riders(h.object))
        return out

    def pose(self, name: str) -> Pose:
        """An object's current world pose."""
        return dict(self.poses)[name]

    def holding(self, name: str) -> Holding | None:
        """How an object is held, if it is."""
        for h in self.holdings:
            if h.object == name:
                return h
        return None

    def held_by(self, arm: Agent) -> Holding | None:
        """What an arm holds, if anything."""
        for h in self.holdings:
            if arm in h.arms:
                return h
        return None

    def assignment(self, task: str) -> Assignment | None:
        """The assignment of a task done earlier, if any."""
        for a in self.assignments:
            if a.task == task:
                return a
        return None

    @property
    def done(self) -> frozenset[str]:
        """Names of the tasks assigned so far."""
        return frozenset(a.task for a in self.assignments)

    def evolve(self, **changes: object) -> WorldState:
        """A copy with some fields replaced."""
        return replace(self, **changes)  # type: ignore[arg-type]

    def with_pose(self, name: str, pose: Pose) -> WorldState:
        """A copy with one object moved."""
        return self.evolve(poses=tuple((n, pose if n == name else p) for n, p in self.poses))

    def scene(
        self, problem: Problem, robot: Robot, *, grasping: tuple[str, frozenset[Agent]] | None = None
    ) -> Scene:
        """Static obstacles plus every object not held, at its current pose.

        The grippers of arms closing on an object (``grasping``: object and arms)
        may touch that object.
        """
        held = self.carried()
        free = tuple(ob for ob in problem.object_obstacles(dict(self.poses)) if ob.name not in held)
        scene = problem.scene.with_obstacles(*free)
        if grasping is not None:
            for arm in grasping[1]:
                for link in robot.gripper_links[arm]:
                    scene = scene.allowing(grasping[0], link)
        return scene

    def attachments(self, problem: Problem) -> tuple[Attachment, ...]:
        """Every held object, and what rests on it, as an attachment to the carrying arm."""
        out = []
        for h in self.holdings:
            obj = problem.object(h.object)
            arm, grasp = h.grips[0]
            ee_to_obj = grasp.object_to_ee.inverse()
            out.append(Attachment(obj.name, obj.shape, arm, ee_to_obj, h.arms))
            to_obj = self.pose(obj.name).inverse()
            for name in self.riders(obj.name):
                rider = problem.object(name)
                out.append(Attachment(name, rider.shape, arm, ee_to_obj * (to_obj * self.pose(name))))
        return tuple(out)

    def signature(self) -> bytes:
        """A byte string that identifies this state for caching (q to 1e-9)."""
        parts = [b"" if self.q is None else np.round(self.q, 9).tobytes()]
        parts += [f"{n}:{p.as_list()}".encode() for n, p in self.poses]
        parts += [
            f"{h.object}:{[(a.value, g.name) for a, g in h.grips]}:{h.still}".encode() for h in self.holdings
        ]
        parts += [f"{d}@{s}".encode() for d, s in self.supports]
        return b"|".join(parts)


def grip_targets(pose: Pose, grips: tuple[tuple[Agent, Grasp], ...]) -> dict[Agent, Pose]:
    """End-effector world poses for holding an object at ``pose``."""
    return {arm: pose * grasp.object_to_ee for arm, grasp in grips}
