"""The records the assignment layer hands the motion layer: key frames and straight moves.

A node of an assignment tree (:mod:`bmmplan.assignment`) finds, for its task and
agent set, the configurations the robot passes through (:class:`KeyFrames`) and
the straight moves around its grasps (:class:`StraightMove`), or, without a
spatial check, only who grips what (:class:`GripChoice`); the motion layer
(:mod:`bmmplan.motion`) plans and times the motion between them from these
records alone.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from bmmplan.geometry import FloatArray, Pose
from bmmplan.problem.model import Grasp
from bmmplan.robot.agents import Agent, AgentSet

Pair = tuple[str, str]


class MoveKind(enum.Enum):
    """What a straight move does (also the kind of its plan segment)."""

    APPROACH = "approach"  # a gripper moves straight onto its grasp; ends in contact
    LIFT = "lift"  # the held object moves straight up off its support
    PLACE = "place"  # the held object moves straight down onto its support
    RETREAT = "retreat"  # a gripper moves straight back from an object it let go of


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


@dataclass(frozen=True, eq=False)
class GripChoice:
    """Who grips what for a node, without any configuration: what a node knows
    when no spatial check ran (the motion layer then finds the configurations).

    Attributes:
        grips: (arm, grasp) of every arm holding the object during the task,
            carrying arm first.
        approach: arms that must move to the object and close on it first.
        pre_pose: the object's world pose at the start.
        post_pose: the object's world pose at the end.
    """

    grips: tuple[tuple[Agent, Grasp], ...]
    approach: tuple[Agent, ...]
    pre_pose: Pose
    post_pose: Pose


@dataclass(frozen=True, eq=False)
class KeyFrames:
    """The configurations the spatial check found for a node.

    Attributes:
        q_start: the configuration when the task starts, shape (nq,).
        q_pre: grasp configuration at the object's pre pose (``q_start`` when the
            object is already held by the right arms).
        q_post: configuration at the object's post pose.
        grips: (arm, grasp) of every arm holding the object during the task,
            carrying arm first.
        approach: arms that must move to the object and close on it first.
        pre_pose: the object's world pose where the task takes hold of it: at the
            start, except in a hand-over (where the receiving arm closes on it).
        post_pose: the object's world pose at the end.
        path: for constrained tasks, the joint path to ``q_post``, shape (m, nq),
            found by following the object's prescribed path; it starts at
            ``q_via`` when there is one, else at ``q_pre``.
        q_via: for key-frame tasks, the configuration at the first key frame,
            reached point to point from ``q_pre`` before the straight lines.
        approach_agents: the agents moving during the approach, when fewer than
            the node's set (arms reaching for an object others already hold).
        q_pregrasp: where the free motion to the object ends: every approaching
            arm at its pre-grasp (``None`` when nothing approaches).
        approaches: the straight moves onto the grasps, in order, ending at ``q_pre``.
        lift: the straight lift of the object off its support, from ``q_pre``.
        place: the straight descent onto the support, ending at ``q_post``.
        retreats: the straight moves back from what the task let go of, from
            ``q_post`` (set once the world after the task is known).
    """

    q_start: FloatArray
    q_pre: FloatArray
    q_post: FloatArray
    grips: tuple[tuple[Agent, Grasp], ...]
    approach: tuple[Agent, ...]
    pre_pose: Pose
    post_pose: Pose
    path: FloatArray | None = None
    q_via: FloatArray | None = None
    approach_agents: AgentSet | None = None
    q_pregrasp: FloatArray | None = None
    approaches: tuple[StraightMove, ...] = ()
    lift: StraightMove | None = None
    place: StraightMove | None = None
    retreats: tuple[StraightMove, ...] = ()

    @property
    def q_carry_start(self) -> FloatArray:
        """Where the object's carry starts: after the lift, else at the grasp, shape (nq,)."""
        return self.lift.end if self.lift is not None else self.q_pre

    @property
    def q_carry_end(self) -> FloatArray:
        """Where the carry ends: above the place, else at the post key frame, shape (nq,)."""
        return self.place.start if self.place is not None else self.q_post

    @property
    def q_end(self) -> FloatArray:
        """The configuration when the task is over: after the retreats, shape (nq,)."""
        return self.retreats[-1].end if self.retreats else self.q_post

    def configurations(self) -> tuple[FloatArray, ...]:
        """The key frames in the order the robot passes them: start, pre-grasp, grasp, lift,
        via, above the place, post, after the retreats (those the task has)."""
        lift = self.lift.end if self.lift is not None else None
        place = self.place.start if self.place is not None else None
        retreat = self.retreats[-1].end if self.retreats else None
        seq = (self.q_start, self.q_pregrasp, self.q_pre, lift, self.q_via, place, self.q_post, retreat)
        return tuple(q for q in seq if q is not None)
