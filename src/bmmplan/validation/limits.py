"""Joint limits at every sample: position, velocity and acceleration.

Tolerances (:class:`~bmmplan.validation.report.ValidationSettings`): positions may
pass their limits by ``position_tolerance`` (1e-6 rad or m); velocities and
accelerations by ``rate_tolerance`` of the limit plus ``rate_tolerance_abs``
(1 % + 1e-6), since the time parameterisation meets its limits only to its own
grid's accuracy. A joint that stays out of bounds over consecutive samples is
one violation, with its worst value.
"""

from __future__ import annotations

import time

import numpy as np
import numpy.typing as npt

from bmmplan.geometry import FloatArray
from bmmplan.validation.report import FamilyResult, ValidationSettings, Violation
from bmmplan.validation.timeline import Timeline

CHECKS = ("position-limit", "velocity-limit", "acceleration-limit")


def runs(mask: npt.NDArray[np.bool_]) -> list[tuple[int, int]]:
    """Index ranges ``(first, last)`` (inclusive) where ``mask`` is True, in order."""
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = np.concatenate(([idx[0]], idx[breaks + 1]))
    ends = np.concatenate((idx[breaks], [idx[-1]]))
    return [(int(a), int(b)) for a, b in zip(starts, ends, strict=True)]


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
    for check, values, limit in (
        ("velocity-limit", plan.velocities, robot.velocity_limit),
        ("acceleration-limit", plan.accelerations, robot.acceleration_limit),
    ):
        slack = limit * (1.0 + settings.rate_tolerance) + settings.rate_tolerance_abs
        out += _bounds(check, plan.times, values, -slack, slack, -limit, limit, plan.joint_names)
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
