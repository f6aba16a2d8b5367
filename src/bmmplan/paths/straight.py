"""Straight lines followed with IK, contact allowed only near one end.

:func:`follow_from_contact` follows a frame's straight line (an end effector
moving onto or back from a grasp, a held object lifted or lowered) in two
parts: within a contact zone of the line's contact end with a checker that
allows that contact, the rest with one that allows nothing, so no contact
happens farther out. The pick and place moves built on it are in
:mod:`bmmplan.assignment.pick_place`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from bmmplan.geometry import FloatArray, Pose, interpolate, pose_distance
from bmmplan.paths.constrained import ConstrainedRequest, ConstrainedSettings, plan_constrained
from bmmplan.paths.result import MotionResult
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import NumericalIK
from bmmplan.robot.robot import Robot

Pair = tuple[str, str]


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


def lift_line(pose: Pose, lift: float, grips: Mapping[Agent, Pose]) -> Line:
    """The object's straight line from ``pose`` up by ``lift`` [m] (world z)."""
    return Line(pose, pose.translated(0.0, 0.0, lift), grips)


def ee_line(ee: Pose, back: Pose, arm: Agent) -> Line:
    """The end effector's straight line from ``ee`` to ``ee * back`` (its pre-grasp offset)."""
    return Line(ee, ee * back, {arm: Pose()})
