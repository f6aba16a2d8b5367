"""Time parameterisation of joint-space paths: TOPP-RA under velocity and acceleration limits.

A path (m, nq) becomes a :class:`Trajectory` that starts and ends at rest. Only
the joints that move are parameterised; the others stay constant. Every moving
joint shares one time line, so agents that move together stay synchronised.

TOPP-RA needs a smooth path: the waypoints are subdivided so that no two knots
are more than ``knot_spacing`` apart, and a cubic spline is fitted through them
(on a straight segment the spline is that segment; near a corner it departs from
the polyline by a small fraction of the knot spacing). Along a polyline with
sharp corners, a trajectory that follows the segments must stop at each corner,
so the path is also timed "stop and go" (rest at every waypoint, a trapezoid per
segment) and the faster of the two is kept: TOPP-RA wins on dense, smooth paths
(constrained motions, OMPL paths after B-spline smoothing), stop-and-go on a few
straight segments. A single straight segment is timed stop-and-go without asking
TOPP-RA: along a line from rest to rest the trapezoid is time-optimal (over the
built-in scenarios TOPP-RA never beat it on one, in 52 of 52). When TOPP-RA fails
(a degenerate path, a solver error) the stop-and-go profile is used: timing never
raises on a well-formed path.

The spline must also stay within the joint limits, which TOPP-RA does not know
of: next to a path that runs along a limit (IK solutions clamped to it) it can
pass the limit by a fraction of a milliradian. Clipping the positions there
would leave the velocities saying the joint still moves, a trajectory no
controller can follow. Instead the path is split at the waypoint nearest the
worst excursion and the pieces are timed on their own, meeting at rest there.

The base's x and y limits hold in the base's own frame
(:mod:`bmmplan.robot.body_limits`): where the base drives, TOPP-RA bounds its own
velocity and acceleration along the path (:mod:`bmmplan.motion.body_constraints`),
and stop-and-go keeps them at every yaw a segment passes; the world axes only
carry the limits these imply. A drive takes as long whichever way the world's
axes point, and a plan in a rotated world as long as in the original. One
straight segment that turns the base while it drives is timed both ways: there
the trapezoid, bounded by the segment's worst yaw, is no longer time-optimal.
"""

from __future__ import annotations

import enum
import logging
import time
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from bmmplan.errors import BmmplanError
from bmmplan.geometry import FloatArray
from bmmplan.motion.spline_timing import RateLimits, toppra_samples, within_limits
from bmmplan.motion.stop_and_go import SAME, Samples, stop_and_go, stop_and_go_duration
from bmmplan.motion.toppra_loader import load_toppra
from bmmplan.paths.result import Trajectory, hold, limit_ratios
from bmmplan.robot.agents import Agent
from bmmplan.robot.body_limits import BodyLimits, world_limits
from bmmplan.robot.robot import Robot

logger = logging.getLogger(__name__)

__all__ = [
    "TimingMethod",
    "TimingResult",
    "TimingSettings",
    "TimingStatus",
    "Trajectory",
    "hold",
    "limit_ratios",
    "time_parameterize",
]

_MAX_SPLITS = 6  # levels of splitting a spline that leaves the joint limits, before stop-and-go


class TimingStatus(enum.Enum):
    """How the timing went."""

    SUCCESS = "success"  # TOPP-RA ran, the faster of its trajectory and stop-and-go kept (or one segment)
    FALLBACK = "fallback"  # TOPP-RA failed: stop-and-go only


class TimingMethod(enum.Enum):
    """Which velocity profile the trajectory follows."""

    TOPPRA = "toppra"  # time-optimal along the spline through the waypoints
    STOP_AND_GO = "stop_and_go"  # rest at every waypoint, trapezoid along each straight segment
    NONE = "none"  # the path does not move: a zero-length hold


@dataclass(frozen=True)
class TimingSettings:
    """Settings of the time parameterisation.

    Attributes:
        velocity_scale: fraction of each joint's velocity limit to use, in (0, 1].
        acceleration_scale: fraction of each joint's acceleration limit to use, in (0, 1].
        spline: try TOPP-RA along a spline through the waypoints (it cuts the path's
            corners); when False, only stop-and-go along the straight segments.
        knot_spacing: longest joint-space distance between spline knots [rad, m].
        sample_dt: sampling period of the output trajectory [s].
        max_gridpoints: cap on TOPP-RA's grid size (its cost grows linearly with it).
    """

    velocity_scale: float = 1.0
    acceleration_scale: float = 1.0
    spline: bool = True
    knot_spacing: float = 0.1
    sample_dt: float = 0.01
    max_gridpoints: int = 2000


@dataclass(frozen=True)
class TimingResult:
    """The timed trajectory and how it was made.

    Attributes:
        status: whether TOPP-RA ran or only the fallback did.
        method: the profile kept.
        trajectory: the trajectory over every joint, at rest at both ends.
        time_s: wall time of the parameterisation [s].
        message: why the fallback was used (empty otherwise).
    """

    status: TimingStatus
    method: TimingMethod
    trajectory: Trajectory
    time_s: float
    message: str = ""

    @property
    def duration(self) -> float:
        """Execution time of the trajectory [s]: the cost of a plan."""
        return self.trajectory.duration


def time_parameterize(robot: Robot, path: FloatArray, settings: TimingSettings | None = None) -> TimingResult:
    """Time a path under the robot's joint velocity and acceleration limits.

    Args:
        robot: the robot (its limits).
        path: configurations, shape (m, nq), m >= 1.
        settings: timing settings (default: :class:`TimingSettings`).

    Returns:
        A trajectory through the path, at rest at both ends; joints that do not
        move along the path stay constant.

    Raises:
        BmmplanError: the path is not of shape (m, nq) or holds a non-finite number.
    """
    cfg = settings or TimingSettings()
    t0 = time.perf_counter()
    p = np.asarray(path, dtype=float)
    if p.ndim != 2 or p.shape[0] == 0 or p.shape[1] != robot.nq or not np.all(np.isfinite(p)):
        raise BmmplanError(f"a path is a finite array of shape (m >= 1, {robot.nq}), got shape {p.shape}")
    keep = np.concatenate([[True], np.linalg.norm(np.diff(p, axis=0), axis=1) > SAME])
    p = p[keep]
    moving = np.flatnonzero(np.ptp(p, axis=0) > SAME)
    if p.shape[0] < 2 or moving.size == 0:
        trivial = hold(p[0], 0.0)
        return TimingResult(TimingStatus.SUCCESS, TimingMethod.NONE, trivial, time.perf_counter() - t0)
    limits, moving = _limits(robot, moving, cfg)
    sub = p[:, moving]
    body = limits.body
    turns_while_driving = body is not None and bool(np.ptp(sub[:, body.columns[2]]) > SAME)
    if p.shape[0] == 2 and not turns_while_driving:  # one straight segment: the trapezoid is time-optimal
        samples = stop_and_go(sub, *limits[:2], cfg.sample_dt, body)
        trajectory = _full(robot, p, moving, samples)
        return TimingResult(
            TimingStatus.SUCCESS, TimingMethod.STOP_AND_GO, trajectory, time.perf_counter() - t0
        )
    status, message = TimingStatus.SUCCESS, ""
    toppra = load_toppra()  # lazily, and without the matplotlib that toppra imports

    turns = robot.wrapping[moving]  # any angle: the path is unwrapped, no bound to keep
    bounds = (np.where(turns, -np.inf, robot.lower[moving]), np.where(turns, np.inf, robot.upper[moving]))
    try:
        optimal = _spline_inside(sub, bounds, limits, cfg, _MAX_SPLITS) if cfg.spline else None
    except (ValueError, RuntimeError, ArithmeticError, toppra.exceptions.ToppraError) as exc:
        optimal, message = None, f"TOPP-RA raised {type(exc).__name__}: {exc}"
    if optimal is None and not cfg.spline:
        message = "the spline is turned off: the path's own straight segments"
    if optimal is None:
        status, message = TimingStatus.FALLBACK, message or "TOPP-RA found no parameterisation"
        logger.debug("timing fallback: %s", message)
    if optimal is not None and optimal[0][-1] <= stop_and_go_duration(sub, *limits):
        method, samples = TimingMethod.TOPPRA, optimal
    else:
        method, samples = TimingMethod.STOP_AND_GO, stop_and_go(sub, *limits[:2], cfg.sample_dt, body)
    trajectory = _full(robot, p, moving, samples)
    return TimingResult(status, method, trajectory, time.perf_counter() - t0, message)


def _limits(
    robot: Robot, moving: npt.NDArray[np.intp], cfg: TimingSettings
) -> tuple[RateLimits, npt.NDArray[np.intp]]:
    """The limits of the ``moving`` joints, scaled; where the base drives, its three
    joints join them (its own frame turns with the yaw, moving or not)."""
    base = np.asarray(robot.indices(Agent.BASE))
    body = None
    if np.isin(base[:2], moving).any():
        moving = np.union1d(moving, base)
        body = BodyLimits.of(robot, cfg.velocity_scale, cfg.acceleration_scale).within(moving)
    vel, acc = world_limits(robot)
    return RateLimits(vel[moving] * cfg.velocity_scale, acc[moving] * cfg.acceleration_scale, body), moving


def _full(robot: Robot, path: FloatArray, moving: npt.NDArray[np.intp], samples: Samples) -> Trajectory:
    """The trajectory over every joint: ``samples`` on the moving ones, the others constant."""
    times, pos, vel, acc = samples
    full = np.repeat(path[:1], times.shape[0], axis=0)
    # the profiles stay within the limits (and the path's own waypoints): the clip
    # only removes rounding, it must never flatten a motion the velocities still show
    turns = robot.wrapping[moving]
    low = np.where(turns, -np.inf, robot.lower[moving])
    full[:, moving] = np.clip(pos, low, np.where(turns, np.inf, robot.upper[moving]))
    full[-1, moving] = path[-1, moving]
    dvel, dacc = np.zeros_like(full), np.zeros_like(full)
    dvel[:, moving], dacc[:, moving] = vel, acc
    dvel[[0, -1]] = 0.0
    return Trajectory(times, full, dvel, dacc)


def _spline_inside(
    path: FloatArray,
    bounds: tuple[FloatArray, FloatArray],
    limits: RateLimits,
    cfg: TimingSettings,
    splits: int,
) -> Samples | None:
    """TOPP-RA along a spline through ``path`` (shape (m, n)) that stays within ``bounds``.

    Where the spline passes a limit (by more than the path's own waypoints do),
    the path is split at the waypoint nearest the worst excursion and each piece
    is timed on its own, at rest where they meet; a piece that TOPP-RA cannot
    time, or one ``splits`` levels down, goes stop-and-go. A straight segment
    cannot leave the box of the limits, so the splitting ends.

    Returns:
        The samples, or ``None`` when TOPP-RA finds no parameterisation of
        ``path`` or its spline leaves the limits and cannot be split.
    """
    timed = toppra_samples(path, limits, cfg.knot_spacing, cfg.max_gridpoints, cfg.sample_dt)
    if timed is None:
        return None
    timed = within_limits(*timed, limits)
    lower, upper = np.minimum(bounds[0], path.min(axis=0)), np.maximum(bounds[1], path.max(axis=0))
    excess = np.maximum(lower - timed[1], timed[1] - upper)
    if float(np.max(excess)) <= SAME:
        return timed
    if splits == 0 or path.shape[0] < 3:
        return None
    worst = timed[1][int(np.argmax(np.max(excess, axis=1)))]
    k = 1 + int(np.argmin(np.linalg.norm(path[1:-1] - worst, axis=1)))
    logger.debug("timing: the spline passes a joint limit by %.3g; split at waypoint %d", np.max(excess), k)
    pieces = [
        _spline_inside(piece, bounds, limits, cfg, splits - 1)
        or stop_and_go(piece, *limits[:2], cfg.sample_dt, limits.body)
        for piece in (path[: k + 1], path[k:])
    ]
    return _chain(pieces)


def _chain(pieces: list[Samples]) -> Samples:
    """Play sampled pieces one after the other; each starts at rest where the previous one ends."""
    times, pos, vel, acc = [pieces[0][0]], [pieces[0][1]], [pieces[0][2]], [pieces[0][3]]
    for piece in pieces[1:]:
        times.append(piece[0][1:] + times[-1][-1])
        pos.append(piece[1][1:])
        vel.append(piece[2][1:])
        acc.append(piece[3][1:])
    return np.concatenate(times), np.vstack(pos), np.vstack(vel), np.vstack(acc)
