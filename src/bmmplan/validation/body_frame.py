"""The base's velocity and acceleration limits in its own frame, from the sampled positions.

A holonomic base's x and y limits hold along its own axes (docs/robot-format.md):
with the base at yaw ``psi`` its own velocity is ``R(psi)^T (x', y')``. The
validator computes it from the positions alone, not from the file's velocities:
between two samples, the step in x, y over the interval, turned by the yaw
halfway through the step (the yaw's step taken the shortest way round); its
acceleration is the change of that velocity between consecutive intervals over
the time between their midpoints. Each is an average of the true value over its
interval (to second order in the sample spacing), so a trajectory within the
limits stays within them here, but for the error of turning by the mid-step yaw:
the acceleration is allowed ``(alpha / 4 + omega^2 / 12) V h + omega A h / 6``
more for it, ``h`` the longer of the two intervals, ``omega``, ``alpha`` the
yaw's velocity and acceleration limits, ``V``, ``A`` the base's top speed and
acceleration in the world (:func:`world_rate_limits`), besides the limits'
``rate_tolerance`` and ``rate_tolerance_abs``.
"""

from __future__ import annotations

import math

import numpy as np

from bmmplan.geometry import FloatArray
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.validation.report import ValidationSettings, Violation, runs
from bmmplan.validation.timeline import Timeline

_AXES = ("x", "y")


def world_rate_limits(robot: Robot) -> tuple[FloatArray, FloatArray]:
    """Velocity and acceleration limits per joint on the world axes, shape (nq,) each: the
    joints' own, but the base's x and y at most at the base's top speed ``V =
    hypot(v_x, v_y)`` and with at most ``hypot(a_x, a_y) + omega V`` (what its own-frame
    limits allow while it turns at ``omega``)."""
    x, y, yaw = robot.indices(Agent.BASE)
    vel, acc = robot.velocity_limit.copy(), robot.acceleration_limit.copy()
    speed = math.hypot(float(vel[x]), float(vel[y]))
    acc[[x, y]] = math.hypot(float(acc[x]), float(acc[y])) + float(vel[yaw]) * speed
    vel[[x, y]] = speed
    return vel, acc


def check_body_frame(timeline: Timeline, settings: ValidationSettings) -> list[Violation]:
    """The base's own-frame velocity and acceleration within its x and y limits (module docstring)."""
    plan, robot = timeline.plan, timeline.robot
    x, y, yaw = robot.indices(Agent.BASE)
    times = plan.times
    dt = np.diff(times)
    if dt.size == 0 or np.any(dt <= 0.0):  # the time-order check reports it
        return []
    step = robot.difference(plan.positions[:-1], plan.positions[1:])
    mid = plan.positions[:-1, yaw] + 0.5 * step[:, yaw]
    c, s = np.cos(mid), np.sin(mid)
    u = np.column_stack([c * step[:, x] + s * step[:, y], -s * step[:, x] + c * step[:, y]]) / dt[:, None]
    vlim, alim = robot.velocity_limit[[x, y]], robot.acceleration_limit[[x, y]]
    names = (plan.joint_names[x], plan.joint_names[y])
    tol, tol_abs = settings.rate_tolerance, settings.rate_tolerance_abs
    out = _over("velocity-limit", times[:-1], times[1:], u, vlim * (1 + tol) + tol_abs, vlim, names)
    if dt.size < 2:
        return out
    du = np.diff(u, axis=0) / (0.5 * (dt[:-1] + dt[1:]))[:, None]
    speed, top = world_rate_limits(robot)
    omega, alpha = float(robot.velocity_limit[yaw]), float(robot.acceleration_limit[yaw])
    h = np.maximum(dt[:-1], dt[1:])
    sampling = (alpha / 4 + omega**2 / 12) * speed[x] * h + omega * top[x] * h / 6
    slack = alim[None, :] * (1 + tol) + tol_abs + sampling[:, None]
    mids = 0.5 * (times[:-1] + times[1:])
    out += _over("acceleration-limit", mids[:-1], mids[1:], du, slack, alim, names)
    return out


def _over(
    check: str,
    starts: FloatArray,
    ends: FloatArray,
    values: FloatArray,
    allowed: FloatArray,
    limit: FloatArray,
    names: tuple[str, str],
) -> list[Violation]:
    """One violation per axis and run of intervals where ``|values|`` (shape (k, 2)) passes ``allowed``."""
    what = check.split("-")[0]
    bad = np.abs(values) > allowed
    out = []
    for j in np.flatnonzero(bad.any(axis=0)):
        for a, b in runs(bad[:, j]):
            w = a + int(np.argmax(np.abs(values[a : b + 1, j])))
            value = float(values[w, j])
            out.append(
                Violation(
                    check,
                    float(starts[a]),
                    f"{names[j]} {what} in the base's own frame {value:.6g} outside "
                    f"[{-limit[j]:.6g}, {limit[j]:.6g}] over {b - a + 1} interval(s), "
                    f"{starts[a]:.3f}-{ends[b]:.3f} s",
                    {
                        "joint": names[j],
                        "frame": "base",
                        "axis": _AXES[j],
                        "value": value,
                        "lower": float(-limit[j]),
                        "upper": float(limit[j]),
                        "worst_time": float(starts[w]),
                        "first_sample": a,
                        "last_sample": b + 1,
                        "end_time": float(ends[b]),
                    },
                )
            )
    return out
