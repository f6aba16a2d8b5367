"""Straight moves around a grasp: approach, lift, place and retreat.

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

import enum
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from bmmplan.geometry import FloatArray, Pose, interpolate, pose_distance
from bmmplan.motion.constrained import ConstrainedRequest, ConstrainedSettings, plan_constrained
from bmmplan.motion.result import MotionResult, MotionStatus
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import NumericalIK
from bmmplan.robot.robot import Robot

Pair = tuple[str, str]


class MoveKind(enum.Enum):
    """What a straight move does (also the kind of its plan segment)."""

    APPROACH = "approach"  # a gripper moves straight onto its grasp; ends in contact
    LIFT = "lift"  # the held object moves straight up off its support
    PLACE = "place"  # the held object moves straight down onto its support
    RETREAT = "retreat"  # a gripper moves straight back from an object it let go of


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


@dataclass(frozen=True, eq=False)
class StraightMove:
    """One straight move, followed.

    Attributes:
        kind: approach, lift, place or retreat.
        task: the task the move belongs to (a retreat: the task that let go).
        agents: the agents that move (the arms, without the base).
        path: configurations along the move, shape (m, nq), in execution order.
        touching: the pairs of bodies that may touch near its contact end.
    """

    kind: MoveKind
    task: str
    agents: AgentSet
    path: FloatArray
    touching: tuple[Pair, ...]

    @property
    def start(self) -> FloatArray:
        """The first configuration, shape (nq,)."""
        return self.path[0]

    @property
    def end(self) -> FloatArray:
        """The last configuration, shape (nq,)."""
        return self.path[-1]


@dataclass(frozen=True)
class Line:
    """A straight path of a frame (an end effector, or a held object) and how the arms hold it.

    Attributes:
        start: the frame's world pose where the move starts following (the contact end).
        end: its world pose at the far end.
        grips: each moving arm's end-effector pose in that frame.
    """

    start: Pose
    end: Pose
    grips: Mapping[Agent, Pose]


def follow_from_contact(
    robot: Robot,
    ik: NumericalIK,
    settings: ConstrainedSettings,
    q: FloatArray,
    agents: AgentSet,
    line: Line,
    checkers: tuple[CollisionChecker, CollisionChecker],
    zone: float,
    *,
    contact_first: bool = True,
) -> MotionResult:
    """Follow ``line`` with the touching checker within ``zone`` [m] of its contact end
    and the strict one elsewhere.

    Args:
        robot: the robot.
        ik: numerical IK for the follower's steps.
        settings: the follower's settings.
        q: the start, at the line's start, shape (nq,).
        agents: the moving agents.
        line: the frame's path and grips.
        checkers: (strict, touching): the first allows no contact, the second the
            contact of this move.
        zone: the distance from the contact end within which contact is allowed [m].
        contact_first: the contact end is the line's start (else its end).

    Returns:
        The follower's result; on success ``path`` runs from ``q`` to the line's end.
    """
    strict, touching = checkers
    length, _ = pose_distance(line.start, line.end)
    if length <= zone:  # all of it near the contact
        request = ConstrainedRequest.line(line.start, line.end, line.grips)
        return plan_constrained(robot, touching, ik, q, agents, request, settings)
    cut = zone / length if contact_first else 1.0 - zone / length
    middle = interpolate(line.start, line.end, cut)
    first, second = (touching, strict) if contact_first else (strict, touching)
    head = plan_constrained(
        robot, first, ik, q, agents, ConstrainedRequest.line(line.start, middle, line.grips), settings
    )
    if not head.ok:
        return head
    tail = plan_constrained(
        robot,
        second,
        ik,
        head.path[-1],
        agents,
        ConstrainedRequest.line(middle, line.end, line.grips),
        settings,
    )
    path = np.vstack([head.path, tail.path[1:]]) if tail.ok else head.path
    return MotionResult(
        tail.status,
        path,
        head.time_s + tail.time_s,
        head.collision_checks + tail.collision_checks,
        tail.planner,
        tail.agents,
        tail.message,
        tail.failed_fraction,
        tail.failed_pose,
        head.ik_calls + tail.ik_calls,
    )


def reversed_path(path: FloatArray) -> FloatArray:
    """The path backwards (a move followed from its contact end, executed towards it)."""
    return np.ascontiguousarray(np.asarray(path)[::-1])


def failure(kind: MoveKind, who: str, result: MotionResult) -> str:
    """Why a straight move failed, for a prune reason."""
    where = f" at s = {result.failed_fraction:.2f}" if result.failed_fraction is not None else ""
    status = "collision" if result.status is MotionStatus.COLLISION else result.status.value
    return f"{kind.value} of {who}{where}: {status}: {result.message}".strip()


def lift_line(pose: Pose, lift: float, grips: Mapping[Agent, Pose]) -> Line:
    """The object's straight line from ``pose`` up by ``lift`` [m] (world z)."""
    return Line(pose, pose.translated(0.0, 0.0, lift), grips)


def ee_line(ee: Pose, back: Pose, arm: Agent) -> Line:
    """The end effector's straight line from ``ee`` to ``ee * back`` (its pre-grasp offset)."""
    return Line(ee, ee * back, {arm: Pose()})
