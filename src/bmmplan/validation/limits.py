"""Joint limits at every sample: position, velocity and acceleration.

Tolerances (:class:`~bmmplan.validation.report.ValidationSettings`): positions may
pass their limits by ``position_tolerance`` (1e-6 rad or m); velocities and
accelerations by ``rate_tolerance`` of the limit plus ``rate_tolerance_abs``
(1 % + 1e-6), since the time parameterisation meets its limits only to its own
grid's accuracy. A joint that stays out of bounds over consecutive samples is
one violation, with its worst value.

The base's x and y velocity and acceleration limits hold in the base's own
frame, and are checked there from the sampled positions
(:mod:`~bmmplan.validation.body_frame`), not from the file's world-axis values.
"""

from __future__ import annotations

import time

import numpy as np

from bmmplan.geometry import FloatArray
from bmmplan.robot.agents import Agent
from bmmplan.validation.body_frame import check_body_frame
from bmmplan.validation.report import FamilyResult, ValidationSettings, Violation, runs
from bmmplan.validation.timeline import Timeline

CHECKS = ("position-limit", "velocity-limit", "acceleration-limit")


def check_limits(timeline: Timeline, settings: ValidationSettings) -> FamilyResult:
    """Position, velocity and acceleration limits at every sample."""
    t0 = time.perf_counter()
    plan, robot = timeline.plan, timeline.robot
    out: list[Violation] = []
    out += _bounds(
        "position-limit",
        plan.times,
        plan.positions,
        np.where(robot.wrapping, -np.inf, robot.lower - settings.position_tolerance),  # turns: any angle
        np.where(robot.wrapping, np.inf, robot.upper + settings.position_tolerance),
        robot.lower,
        robot.upper,
        plan.joint_names,
    )
    base_xy = list(robot.indices(Agent.BASE)[:2])  # limited in the base's own frame, below
    for check, values, limit in (
        ("velocity-limit", plan.velocities, robot.velocity_limit),
        ("acceleration-limit", plan.accelerations, robot.acceleration_limit),
    ):
        slack = limit * (1.0 + settings.rate_tolerance) + settings.rate_tolerance_abs
        slack[base_xy] = np.inf
        out += _bounds(check, plan.times, values, -slack, slack, -limit, limit, plan.joint_names)
    out += check_body_frame(timeline, settings)
    return FamilyResult("limits", CHECKS, tuple(out), elapsed_s=time.perf_counter() - t0)


def _bounds(
    check: str,
    times: FloatArray,
    values: FloatArray,
    low: FloatArray,
    high: FloatArray,
    limit_low: FloatArray,
    limit_high: FloatArray,
    joints: tuple[str, ...],
) -> list[Violation]:
    """One violation per joint and run of samples outside ``[low, high]``, shape (k, nq) values."""
    what = check.split("-")[0]
    out = []
    outside = (values < low) | (values > high)
    for j in np.flatnonzero(outside.any(axis=0)):
        for a, b in runs(outside[:, j]):
            excess = np.maximum(limit_low[j] - values[a : b + 1, j], values[a : b + 1, j] - limit_high[j])
            w = a + int(np.argmax(excess))
            value = float(values[w, j])
            out.append(
                Violation(
                    check,
                    float(times[a]),
                    f"{joints[j]} {what} {value:.6g} outside [{limit_low[j]:.6g}, {limit_high[j]:.6g}] "
                    f"over {b - a + 1} sample(s), {times[a]:.3f}-{times[b]:.3f} s",
                    {
                        "joint": joints[j],
                        "value": value,
                        "lower": float(limit_low[j]),
                        "upper": float(limit_high[j]),
                        "worst_time": float(times[w]),
                        "first_sample": a,
                        "last_sample": b,
                        "end_time": float(times[b]),
                    },
                )
            )
    return out
