"""Result types shared by the motion planners (point-to-point and constrained)."""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from bmmplan.geometry import FloatArray, Pose


class MotionStatus(enum.Enum):
    """How a motion query ended."""

    SUCCESS = "success"
    TIMEOUT = "timeout"  # the planner ran out of time without a path
    INVALID_START = "invalid_start"  # the start is in collision or outside the joint limits
    INVALID_GOAL = "invalid_goal"  # the goal is in collision or outside the joint limits
    CONSTRAINT_FAILED = "constraint_failed"  # the object's path cannot be followed (IK fails or jumps)
    COLLISION = "collision"  # a path was found but a piece of it collides
    PLANNER_FAILED = "planner_failed"  # the planner stopped for another reason (approximate only, crash)


@dataclass(frozen=True)
class MotionResult:
    """What a motion planner returns, success or not.

    Attributes:
        status: how the query ended.
        path: full configurations, shape (m, nq); the joints outside the moving
            agent set are constant. On success it starts at the start and ends at
            the goal; on a constrained failure it holds the part that could be
            followed (possibly only the start); otherwise it is empty, shape (0, nq).
        time_s: wall time of the query [s].
        collision_checks: configurations checked for collision.
        planner: the planner's name (an OMPL planner name, or ``constrained:<kind>``).
        agents: the moving agent set's name, e.g. ``right+base``.
        message: a human-readable reason (empty on success).
        failed_fraction: for a constrained failure, the path parameter s in [0, 1]
            of the object pose that could not be reached.
        failed_pose: for a constrained failure, the object's world pose at
            ``failed_fraction``.
        ik_calls: numerical IK solves made (constrained motion only).
    """

    status: MotionStatus
    path: FloatArray
    time_s: float
    collision_checks: int
    planner: str
    agents: str = ""
    message: str = ""
    failed_fraction: float | None = None
    failed_pose: Pose | None = None
    ik_calls: int = 0

    @property
    def ok(self) -> bool:
        """True on success."""
        return self.status is MotionStatus.SUCCESS

    @property
    def waypoints(self) -> int:
        """Number of configurations in the path."""
        return int(self.path.shape[0])

    def length(self) -> float:
        """Length of the path in joint space (sum of Euclidean segment lengths) [rad and m mixed]."""
        return path_length(self.path)


def path_length(path: FloatArray) -> float:
    """Sum of the Euclidean lengths of a path's segments, shape (m, n) -> scalar."""
    p = np.asarray(path, dtype=float)
    if p.shape[0] < 2:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))
