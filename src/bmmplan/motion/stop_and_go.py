"""The stop-and-go profile: rest at every waypoint, a trapezoid along each straight segment.

It follows the path's own segments exactly, so it stays wherever the path does
(within the joint limits, clear of what the path was checked against); it is the
fallback of :func:`bmmplan.motion.timing.time_parameterize` and its choice on a
few long straight segments. Where the base drives, its limits hold in its own
frame (:mod:`bmmplan.robot.body_limits`): along a segment that also turns the
base, the trapezoid keeps them at every yaw the segment passes.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from bmmplan.geometry import FloatArray
from bmmplan.robot.body_limits import BodyLimits, straight_rates

__all__ = ["SAME", "Samples", "stop_and_go", "stop_and_go_duration"]

SAME = 1e-9  # configurations closer than this [rad, m] are the same

Samples = tuple[FloatArray, FloatArray, FloatArray, FloatArray]
"""Sample times (k,) [s], positions, velocities and accelerations (k, n) of the moving joints."""


def stop_and_go_duration(
    path: FloatArray, vlim: FloatArray, alim: FloatArray, body: BodyLimits | None = None
) -> float:
    """The duration [s] of :func:`stop_and_go` along ``path``, without sampling it."""
    return float(sum(_profiles(path, vlim, alim, body)[3].tolist()))  # in order, as the samples add up


def stop_and_go(
    path: FloatArray, vlim: FloatArray, alim: FloatArray, dt: float, body: BodyLimits | None = None
) -> Samples:
    """Rest at every waypoint; along each straight segment a trapezoid (or triangle) in the path parameter.

    Args:
        path: waypoints, shape (m, n).
        vlim: velocity limits, shape (n,).
        alim: acceleration limits, shape (n,).
        dt: sampling period [s].
        body: the base's limits in its own frame, on ``path``'s columns, where it drives.
    """
    times, pos, vel, acc = (
        [np.zeros(1)],
        [path[:1]],
        [np.zeros((1, path.shape[1]))],
        [np.zeros((1, path.shape[1]))],
    )
    t_end = 0.0
    profiles = zip(*(x.tolist() for x in _profiles(path, vlim, alim, body)), strict=True)
    for (a, b), (t_acc, t_cruise, a_max, total) in zip(itertools.pairwise(path), profiles, strict=True):
        d = b - a
        t = np.linspace(0.0, total, max(2, math.ceil(total / dt) + 1))[1:]
        s, sd, sdd = _trapezoid(t, t_acc, t_cruise, a_max)
        times.append(t_end + t)
        pos.append(a + np.outer(s, d))
        vel.append(np.outer(sd, d))
        acc.append(np.outer(sdd, d))
        t_end += total
    return np.concatenate(times), np.vstack(pos), np.vstack(vel), np.vstack(acc)


def _profiles(
    path: FloatArray, vlim: FloatArray, alim: FloatArray, body: BodyLimits | None
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Each segment's trapezoid: ramp time, cruise time [s], acceleration of the path
    parameter [1/s^2] and duration [s], the fastest the limits of its moving joints
    (and the base's in its own frame) allow, shape (m - 1,) each (every segment moves
    some joint by more than :data:`SAME`)."""
    d = np.abs(np.diff(path, axis=0))
    moved = d > SAME
    with np.errstate(divide="ignore"):
        v_max = np.min(np.where(moved, vlim / d, np.inf), axis=1)
        a_max = np.min(np.where(moved, alim / d, np.inf), axis=1)
    if body is not None:
        v_max, a_max = straight_rates(body, path[:-1], path[1:], v_max, a_max)
    t_acc = np.minimum(v_max / a_max, np.sqrt(1.0 / a_max))
    t_cruise = np.maximum(0.0, (1.0 - a_max * t_acc**2) / (a_max * t_acc))
    return t_acc, t_cruise, a_max, 2.0 * t_acc + t_cruise


def _trapezoid(t: FloatArray, t_acc: float, t_cruise: float, a_max: float) -> tuple[FloatArray, ...]:
    """Path parameter s(t) in [0, 1], its rate and its acceleration for a trapezoidal profile."""
    total = 2.0 * t_acc + t_cruise
    peak = a_max * t_acc
    up, down = t < t_acc, t > t_acc + t_cruise
    tau = total - t
    s = np.where(up, 0.5 * a_max * t**2, 0.5 * a_max * t_acc**2 + peak * (t - t_acc))
    s = np.where(down, 1.0 - 0.5 * a_max * tau**2, s)
    sd = np.where(up, a_max * t, np.where(down, a_max * tau, peak))
    sdd = np.where(up, a_max, np.where(down, -a_max, 0.0))
    return np.clip(s, 0.0, 1.0), sd, sdd
