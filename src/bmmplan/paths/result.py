"""Result types of the motion layer (planner results, timed trajectories) and path helpers."""

from __future__ import annotations

import enum
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bmmplan.errors import BmmplanError
from bmmplan.geometry import FloatArray, Pose
from bmmplan.robot.body_limits import BodyLimits, body_rates
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.robot import Robot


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


def thinned(path: FloatArray, spacing: float) -> FloatArray:
    """A densely sampled path's samples, thinned to about one every ``spacing`` [rad, m]
    along it: the first sample past each multiple of ``spacing``, and both ends."""
    p = np.atleast_2d(np.asarray(path, dtype=float))
    if p.shape[0] <= 2:
        return p
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    bins = np.floor(arc / spacing)
    keep = np.concatenate([[True], bins[1:] != bins[:-1]])
    keep[-1] = True
    return p[keep]


def subdivided(path: FloatArray, spacing: float) -> tuple[np.ndarray, FloatArray]:
    """Each straight segment of ``path`` (m, n) cut evenly into pieces no longer than
    ``spacing`` [rad, m]: the segment index of every cut point and the points, the
    end of each segment included and the path's first point left out, shape (k, n)."""
    p = np.atleast_2d(np.asarray(path, dtype=float))
    steps = np.diff(p, axis=0)
    counts = np.maximum(1, np.ceil(np.linalg.norm(steps, axis=1) / spacing).astype(int))
    segment = np.repeat(np.arange(counts.size), counts)
    # the fraction of its segment at which each point lies, in (0, 1]
    fraction = (np.arange(segment.size) - np.repeat(np.cumsum(counts) - counts, counts) + 1) / counts[segment]
    return segment, p[segment] + fraction[:, None] * steps[segment]


def invalid_step(
    checker: CollisionChecker, path: FloatArray, resolution: float
) -> tuple[int, FloatArray] | None:
    """A colliding configuration on a path's straight segments, densely re-checked.

    The first waypoint is checked first, then the configurations every
    ``resolution`` along the segments coarse to fine (every 16th, then the ones
    halfway between, and so on), so that a path that collides is found out after
    a few checks; a free path costs the same checks in any order.

    Args:
        checker: the collision checker.
        path: configurations, shape (m, nq); the segments between them are straight.
        resolution: longest Euclidean step between checked configurations [rad, m].

    Returns:
        ``(segment index, colliding configuration)``, or ``None`` when the whole
        path is free (the first waypoint included).
    """
    p = np.atleast_2d(np.asarray(path, dtype=float))
    if not checker.is_valid(p[0]):
        return 0, p[0]
    if p.shape[0] < 2:
        return None
    segment, qs = subdivided(p, resolution)
    n = segment.size
    order = np.concatenate([np.arange(15, n, 16)] + [np.arange(s // 2 - 1, n, s) for s in (16, 8, 4, 2)])
    for k in order:
        if not checker.is_valid(qs[k]):
            return int(segment[k]), qs[k]
    return None


@dataclass(frozen=True)
class Trajectory:
    """A timed joint trajectory, sampled.

    Attributes:
        times: sample times, strictly increasing, shape (k,) [s] (from 0 unless shifted).
        positions: configurations, shape (k, nq) [rad, m].
        velocities: joint velocities, shape (k, nq) [rad/s, m/s].
        accelerations: joint accelerations, shape (k, nq) [rad/s^2, m/s^2].
    """

    times: FloatArray
    positions: FloatArray
    velocities: FloatArray
    accelerations: FloatArray

    def __post_init__(self) -> None:
        for name in ("times", "positions", "velocities", "accelerations"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        k = self.times.shape[0]
        if k == 0 or any(a.shape != self.positions.shape for a in (self.velocities, self.accelerations)):
            raise BmmplanError("a trajectory needs at least one sample and arrays of equal shape (k, nq)")
        if self.positions.shape[0] != k or np.any(np.diff(self.times) <= 0.0):
            raise BmmplanError("trajectory times must be strictly increasing, one per sample")

    @property
    def duration(self) -> float:
        """Execution time [s]."""
        return float(self.times[-1] - self.times[0])

    @property
    def start(self) -> FloatArray:
        """The first configuration, shape (nq,)."""
        return self.positions[0]

    @property
    def end(self) -> FloatArray:
        """The last configuration, shape (nq,)."""
        return self.positions[-1]

    def sample(self, t: float | FloatArray, order: int = 0) -> FloatArray:
        """Positions (``order`` 0) or velocities (1) at time(s) ``t`` [s], clamped to the trajectory.

        Between samples the trajectory is a cubic Hermite curve through the
        sampled positions and velocities.

        Returns:
            shape (nq,) for a scalar ``t``, else (n, nq).
        """
        ts = np.clip(np.asarray(t, dtype=float), self.times[0], self.times[-1])
        if self.times.shape[0] == 1:
            row = self.positions[0] if order == 0 else np.zeros_like(self.positions[0])
            return np.array(np.broadcast_to(row, (*ts.shape, row.shape[0])))
        k = np.clip(np.searchsorted(self.times, ts, side="right") - 1, 0, self.times.shape[0] - 2)
        h = (self.times[k + 1] - self.times[k])[..., None]
        u = ((ts - self.times[k])[..., None]) / h
        p0, p1 = self.positions[k], self.positions[k + 1]
        m0, m1 = self.velocities[k] * h, self.velocities[k + 1] * h
        if order == 0:
            basis = (2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2)
            return np.asarray(basis[0] * p0 + basis[1] * m0 + basis[2] * p1 + basis[3] * m1)
        basis = (6 * u**2 - 6 * u, 3 * u**2 - 4 * u + 1, -6 * u**2 + 6 * u, 3 * u**2 - 2 * u)
        return np.asarray((basis[0] * p0 + basis[1] * m0 + basis[2] * p1 + basis[3] * m1) / h)

    def shifted(self, dt: float) -> Trajectory:
        """The same motion, ``dt`` seconds later."""
        return Trajectory(self.times + dt, self.positions, self.velocities, self.accelerations)

    @staticmethod
    def concatenate(parts: Sequence[Trajectory], tol: float = 1e-6) -> Trajectory:
        """Play ``parts`` one after the other.

        Raises:
            BmmplanError: no parts, or a part does not start where the previous one
                ends (position or velocity differs by more than ``tol``).
        """
        if not parts:
            raise BmmplanError("cannot concatenate zero trajectories")
        out = [parts[0]]
        for k, part in enumerate(parts[1:], start=1):
            prev = out[-1]
            jump = float(np.max(np.abs(part.positions[0] - prev.positions[-1])))
            vjump = float(np.max(np.abs(part.velocities[0] - prev.velocities[-1])))
            if jump > tol or vjump > tol:
                raise BmmplanError(
                    f"trajectory {k} starts {jump:.3g} (position) / {vjump:.3g} (velocity) away from "
                    f"where trajectory {k - 1} ends; they must join without a jump"
                )
            if part.times.shape[0] > 1:
                rest = part.shifted(prev.times[-1] - part.times[0])
                out.append(
                    Trajectory(
                        np.concatenate([prev.times, rest.times[1:]]),
                        np.vstack([prev.positions, rest.positions[1:]]),
                        np.vstack([prev.velocities, rest.velocities[1:]]),
                        np.vstack([prev.accelerations, rest.accelerations[1:]]),
                    )
                )
        return out[-1]


def hold(q: FloatArray, duration: float) -> Trajectory:
    """Stay at ``q`` (shape (nq,)) for ``duration`` [s] (>= 0).

    Raises:
        BmmplanError: a negative duration.
    """
    if duration < 0:
        raise BmmplanError(f"a hold lasts zero seconds or more, got {duration}")
    qa = np.asarray(q, dtype=float)
    times = np.array([0.0, duration]) if duration > 0 else np.array([0.0])
    zeros = np.zeros((times.shape[0], qa.shape[0]))
    return Trajectory(times, np.repeat(qa[None, :], times.shape[0], axis=0), zeros, zeros)


def limit_ratios(robot: Robot, trajectory: Trajectory) -> tuple[float, float]:
    """The largest |velocity| / limit and |acceleration| / limit over every sample and joint,
    the base's x and y taken in its own frame (:mod:`bmmplan.robot.body_limits`)."""
    body = BodyLimits.of(robot)
    x, y, _ = body.columns
    others = [j for j in range(robot.nq) if j not in (x, y)]
    v = np.abs(trajectory.velocities[:, others]) / robot.velocity_limit[others]
    a = np.abs(trajectory.accelerations[:, others]) / robot.acceleration_limit[others]
    u, du = body_rates(body, trajectory.positions, trajectory.velocities, trajectory.accelerations)
    v_body, a_body = np.abs(u) / body.velocity, np.abs(du) / body.acceleration
    return max(float(np.max(v)), float(np.max(v_body))), max(float(np.max(a)), float(np.max(a_body)))
