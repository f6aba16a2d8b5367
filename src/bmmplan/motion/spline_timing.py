"""TOPP-RA along a spline through a path, sampled: the time-optimal part of the timing.

:func:`toppra_samples` fits a cubic spline through the path's waypoints
(subdivided so that knots are at most ``knot_spacing`` apart), runs TOPP-RA under
the joints' velocity and acceleration limits and, where the base drives, its
limits in its own frame (:mod:`bmmplan.motion.body_constraints`), and samples the
result; :func:`within_limits` stretches a sampled trajectory uniformly where a
sample passes a limit (TOPP-RA meets its constraints only at its grid points).
The caller, :func:`bmmplan.motion.timing.time_parameterize`, keeps the spline
within the joint limits and falls back to stop-and-go.
"""

from __future__ import annotations

import functools
import logging
import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from bmmplan.geometry import FloatArray
from bmmplan.motion.stop_and_go import Samples
from bmmplan.paths.result import subdivided
from bmmplan.robot.body_limits import BodyLimits, body_rates

logger = logging.getLogger(__name__)

__all__ = ["RateLimits", "toppra_samples", "within_limits"]


class RateLimits(NamedTuple):
    """The moving joints' limits: per joint on the world axes, and the base's in its own frame."""

    velocity: FloatArray
    acceleration: FloatArray
    body: BodyLimits | None  # where the base drives, on the moving joints' columns


def _densify(path: FloatArray, spacing: float) -> FloatArray:
    """Subdivide each segment evenly so that no two consecutive points are more than ``spacing`` apart."""
    return np.vstack([path[:1], subdivided(path, spacing)[1]])


def toppra_samples(
    path: FloatArray, limits: RateLimits, knot_spacing: float, max_gridpoints: int, sample_dt: float
) -> Samples | None:
    """TOPP-RA on the moving joints (``path`` shape (m, n)), sampled every ``sample_dt``
    [s]; ``None`` when it finds no parameterisation."""
    import toppra
    import toppra.algorithm as ta

    knots = _densify(path, knot_spacing)
    ss = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(knots, axis=0), axis=1))])
    geometric = toppra.SplineInterpolator(ss, knots)
    # the knots and the midpoints between them: the spline's curvature lives at the knots
    gridpoints = np.sort(np.concatenate([ss, 0.5 * (ss[:-1] + ss[1:])]))
    if gridpoints.shape[0] > max_gridpoints:
        gridpoints = np.linspace(0.0, ss[-1], max_gridpoints)
    constraints = list(_constraints(tuple(limits.velocity.tolist()), tuple(limits.acceleration.tolist())))
    if limits.body is not None:
        from bmmplan.motion.body_constraints import BodyAccelerationConstraint, BodyVelocityConstraint

        n = path.shape[1]
        constraints += [BodyVelocityConstraint(limits.body, n), BodyAccelerationConstraint(limits.body, n)]
    solver = ta.TOPPRA(constraints, geometric, gridpoints=gridpoints, solver_wrapper="seidel")
    with np.errstate(divide="ignore", invalid="ignore"):
        solver.compute_parameterization(0.0, 0.0)
    data = solver.problem_data
    if data.return_code != ta.ParameterizationReturnCode.Ok:
        return None
    grid, sd = np.asarray(data.gridpoints, dtype=float), np.asarray(data.sd_vec, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        # the time at each grid point: the parameter's rate changes linearly in time between them
        ts = np.concatenate([[0.0], np.cumsum(2.0 * np.diff(grid) / (sd[:-1] + sd[1:]))])
    duration = float(ts[-1])
    if not math.isfinite(duration) or duration <= 0.0:
        return None
    times = np.linspace(0.0, duration, max(2, math.ceil(duration / sample_dt) + 1))
    pos, vel, acc = _constant_acceleration(geometric, grid, sd, ts, times)
    if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(vel)) and np.all(np.isfinite(acc))):
        return None
    return times, pos, vel, acc


def _constant_acceleration(
    path: Callable[..., FloatArray], grid: FloatArray, sd: FloatArray, ts: FloatArray, times: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Positions, velocities and accelerations at ``times`` along ``path`` (a geometric
    path, ``path(s, order)``) whose parameter ``s`` accelerates constantly between the
    grid points (rate ``sd`` there, reached at times ``ts``): TOPP-RA's constant-acceleration
    parametrisation, evaluated at every sample at once (TOPP-RA's own evaluates
    sample by sample, once per derivative order: a third of the timing's time)."""
    us = 0.5 * np.diff(sd**2) / np.diff(grid)
    k = np.clip(np.searchsorted(ts, times, side="right") - 1, 0, us.size - 1)
    dt = times - ts[k]
    s = grid[k] + dt * sd[k] + 0.5 * dt**2 * us[k]
    v, u = sd[k] + dt * us[k], us[k]
    pos = np.atleast_2d(np.asarray(path(s), dtype=float))
    first = np.atleast_2d(np.asarray(path(s, 1), dtype=float))
    second = np.atleast_2d(np.asarray(path(s, 2), dtype=float))
    return pos, first * v[:, None], second * v[:, None] ** 2 + first * u[:, None]


@functools.lru_cache(maxsize=64)
def _constraints(vlim: tuple[float, ...], alim: tuple[float, ...]) -> tuple[object, object]:
    """TOPP-RA's velocity and acceleration constraints for these limits, built once:
    they hold no path, and building one formats its limits as text (about 2 ms)."""
    import toppra.constraint as tc

    return (
        tc.JointVelocityConstraint(np.column_stack([np.negative(vlim), vlim])),
        tc.JointAccelerationConstraint(
            np.column_stack([np.negative(alim), alim]),
            discretization_scheme=tc.DiscretizationType.Interpolation,
        ),
    )


def within_limits(
    times: FloatArray, pos: FloatArray, vel: FloatArray, acc: FloatArray, limits: RateLimits
) -> Samples:
    """Slow the whole trajectory down uniformly where a sample exceeds a limit (TOPP-RA grid effects)."""
    v_ratio, a_ratio = (
        float(np.max(np.abs(vel) / limits.velocity)),
        float(np.max(np.abs(acc) / limits.acceleration)),
    )
    if limits.body is not None:
        u, du = body_rates(limits.body, pos, vel, acc)
        v_ratio = max(v_ratio, float(np.max(np.abs(u) / limits.body.velocity)))
        a_ratio = max(a_ratio, float(np.max(np.abs(du) / limits.body.acceleration)))
    ratio = max(1.0, v_ratio, math.sqrt(a_ratio))
    if ratio <= 1.0:
        return times, pos, vel, acc
    logger.debug("timing: stretching the trajectory by %.4f to respect the limits at every sample", ratio)
    return times * ratio, pos, vel / ratio, acc / ratio**2
