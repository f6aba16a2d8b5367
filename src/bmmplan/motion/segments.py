"""What the motion layer returns: timed segments, a window's plan, why a window failed."""

from __future__ import annotations

import enum
from dataclasses import dataclass

from bmmplan.paths.result import Trajectory
from bmmplan.world.state import WorldState


class SegmentKind(enum.Enum):
    """What a segment of a task's motion does."""

    TRANSIT = "transit"  # move freely to the pre-grasp, holding nothing new
    APPROACH = "approach"  # move straight onto the grasp and close on the object
    LIFT = "lift"  # lift the object straight off its support
    CARRY = "carry"  # take the object from its pre pose to its post pose
    PLACE = "place"  # lower the object straight onto its support
    RETREAT = "retreat"  # move straight back from the object let go of


@dataclass(frozen=True, eq=False)
class Segment:
    """One timed piece of a task's motion.

    Attributes:
        task: the task it belongs to.
        kind: transit, approach, lift, carry, place or retreat.
        agents: the agent set moving (its name).
        planner: which planner made the path (OMPL name, ``constrained`` or ``straight``).
        trajectory: the timed trajectory, times from 0 [s].
        state: the world during the segment (what is held, where objects rest).
    """

    task: str
    kind: SegmentKind
    agents: str
    planner: str
    trajectory: Trajectory
    state: WorldState


class FailureKind(enum.Enum):
    """Why a window's motion failed."""

    GOAL = "goal"  # the planner's own goal sampling found no key frames (the baseline)
    RETREAT = "retreat"  # the retreats after a release cannot be made (the baseline)
    PATH = "path"  # a point-to-point query found no path
    DEADLINE = "deadline"  # the search's time limit cut a query short
    RULE = "rule"  # the motion breaks a task rule, found once it was planned (no task rules)


@dataclass(frozen=True)
class MotionFailure:
    """Where and why a window's motion failed.

    Attributes:
        kind: the kind of failure.
        task: the task whose motion failed.
        message: one line for a person.
    """

    kind: FailureKind
    task: str
    message: str

    def __str__(self) -> str:
        return self.message


@dataclass(frozen=True, eq=False)
class WindowPlan:
    """The motion of one window's branch, or where it failed.

    Attributes:
        segments: the segments planned, in order (up to the failure).
        end_state: the world after the last node planned.
        failure: why the motion failed, or ``None`` when it did not.
    """

    segments: tuple[Segment, ...]
    end_state: WorldState
    failure: MotionFailure | None = None

    @property
    def ok(self) -> bool:
        """True when every node's motion was planned."""
        return self.failure is None

    @property
    def failed_task(self) -> str | None:
        """The task whose motion failed, if one did."""
        return self.failure.task if self.failure is not None else None

    @property
    def message(self) -> str:
        """Why the motion failed ("" when it did not)."""
        return self.failure.message if self.failure is not None else ""
