"""Continuity of the time line: sample order, jumps, how segments and windows join.

- ``time-order``: sample times strictly increase.
- ``jump``: no joint moves between two samples farther than its velocity limit
  allows over that interval (with the velocity tolerance, plus
  ``position_tolerance``). A joint that turns without stop (a continuous joint,
  the base's yaw) moves the shortest way round: from pi to -pi is no move.
- ``consistency``: positions and velocities agree: between two samples the
  change of position is the mean of the two velocities times the interval, to
  within what the acceleration limit allows (``a_max dt^2 / 4``, the bang-bang
  extreme, with the rate tolerance, plus ``position_tolerance``).
- ``segment-join``: the segments tile the trajectory: the first starts at the
  first sample, each starts where the previous one ends, the last ends at the
  last sample, windows never go back, and ``cost_s`` is the trajectory's duration.
- ``rest``: the robot is at rest (every joint slower than ``rest_velocity``)
  where segments meet, at the start and at the end.
- ``locked-joint``: joints outside a segment's agent set do not move during it.
"""

from __future__ import annotations

import itertools
import time

import numpy as np

from bmmplan.robot.agents import agent_set_name
from bmmplan.validation.limits import runs
from bmmplan.validation.report import FamilyResult, ValidationSettings, Violation
from bmmplan.validation.timeline import Timeline, row_at

CHECKS = ("time-order", "jump", "consistency", "segment-join", "rest", "locked-joint")


def check_continuity(timeline: Timeline, settings: ValidationSettings) -> FamilyResult:
    """Every continuity check of the module docstring."""
    t0 = time.perf_counter()
    out = _time_order(timeline) + _jumps(timeline, settings) + _consistency(timeline, settings)
    out += _joins(timeline, settings)
    out += _rest(timeline, settings) + _locked(timeline, settings)
    return FamilyResult("continuity", CHECKS, tuple(out), elapsed_s=time.perf_counter() - t0)


def _time_order(timeline: Timeline) -> list[Violation]:
    times = timeline.plan.times
    bad = np.diff(times) <= 0.0
    return [
        Violation(
            "time-order",
            float(times[a]),
            f"sample times do not increase after sample {a} ({times[a]:.6f} s -> {times[a + 1]:.6f} s)",
            {"first_sample": a, "last_sample": b + 1, "times": [float(times[a]), float(times[a + 1])]},
        )
        for a, b in runs(bad)
    ]


def _jumps(timeline: Timeline, settings: ValidationSettings) -> list[Violation]:
    plan, robot = timeline.plan, timeline.robot
    dt = np.diff(plan.times)
    step = np.abs(_steps(timeline))
    allowed = np.outer(np.maximum(dt, 0.0), robot.velocity_limit * (1.0 + settings.rate_tolerance))
    bad = step > allowed + settings.position_tolerance
    out = []
    for j in np.flatnonzero(bad.any(axis=0)):
        for a, b in runs(bad[:, j]):
            w = a + int(np.argmax(step[a : b + 1, j] - allowed[a : b + 1, j]))
            name = plan.joint_names[j]
            out.append(
                Violation(
                    "jump",
                    float(plan.times[w]),
                    f"{name} jumps {step[w, j]:.6g} in {dt[w]:.6g} s between samples {w} and {w + 1} "
                    f"(its velocity limit allows {allowed[w, j]:.6g})",
                    {
                        "joint": name,
                        "first_sample": a,
                        "last_sample": b + 1,
                        "step": float(step[w, j]),
                        "allowed": float(allowed[w, j]),
                        "dt": float(dt[w]),
                    },
                )
            )
    return out


def _steps(timeline: Timeline) -> np.ndarray:
    """Each joint's change between consecutive samples, shape (k - 1, nq), the
    shortest way round on joints that turn without stop."""
    positions = timeline.plan.positions
    return timeline.robot.difference(positions[:-1], positions[1:])


def _consistency(timeline: Timeline, settings: ValidationSettings) -> list[Violation]:
    plan, robot = timeline.plan, timeline.robot
    dt = np.maximum(np.diff(plan.times), 0.0)[:, None]
    residual = np.abs(_steps(timeline) - 0.5 * (plan.velocities[1:] + plan.velocities[:-1]) * dt)
    allowed = (
        0.25 * robot.acceleration_limit * dt**2 * (1.0 + settings.rate_tolerance)
        + settings.position_tolerance
    )
    bad = residual > allowed
    out = []
    for j in np.flatnonzero(bad.any(axis=0)):
        for a, b in runs(bad[:, j]):
            w = a + int(np.argmax(residual[a : b + 1, j] - allowed[a : b + 1, j]))
            name = plan.joint_names[j]
            out.append(
                Violation(
                    "consistency",
                    float(plan.times[w]),
                    f"{name} moves {residual[w, j]:.3g} more or less between samples {w} and {w + 1} than its "
                    f"velocities say (at most {allowed[w, j]:.3g} under its acceleration limit)",
                    {
                        "joint": name,
                        "first_sample": a,
                        "last_sample": b + 1,
                        "residual": float(residual[w, j]),
                        "allowed": float(allowed[w, j]),
                    },
                )
            )
    return out


def _joins(timeline: Timeline, settings: ValidationSettings) -> list[Violation]:
    plan, tol = timeline.plan, settings.time_tolerance
    segs = plan.segments
    out = []

    def bad(t: float, message: str, **details: object) -> None:
        out.append(Violation("segment-join", t, message, details))

    first, last = float(plan.times[0]), float(plan.times[-1])
    if abs(segs[0].start - first) > tol:
        bad(
            segs[0].start,
            f"segment 0 starts at {segs[0].start:.6f} s, the trajectory at {first:.6f} s",
            segment=0,
        )
    for prev, seg in itertools.pairwise(segs):
        if abs(seg.start - prev.end) > tol:
            bad(
                prev.end,
                f"segment {seg.index} ({seg.task} {seg.kind}) starts at {seg.start:.6f} s but segment "
                f"{prev.index} ends at {prev.end:.6f} s",
                segment=seg.index,
                gap=seg.start - prev.end,
            )
        if seg.window < prev.window:
            bad(
                seg.start,
                f"segment {seg.index} is in window {seg.window}, after window {prev.window}",
                segment=seg.index,
            )
    for seg in segs:
        if seg.end < seg.start - tol:
            bad(
                seg.start,
                f"segment {seg.index} ends ({seg.end:.6f} s) before it starts ({seg.start:.6f} s)",
                segment=seg.index,
            )
    if abs(segs[-1].end - last) > tol:
        bad(
            segs[-1].end,
            f"the last segment ends at {segs[-1].end:.6f} s, the trajectory at {last:.6f} s",
            segment=segs[-1].index,
        )
    if abs(plan.cost - (last - first)) > tol:
        bad(
            last,
            f"cost_s {plan.cost:.6f} s is not the trajectory's duration {last - first:.6f} s",
            cost=plan.cost,
        )
    return out


def _rest(timeline: Timeline, settings: ValidationSettings) -> list[Violation]:
    plan = timeline.plan
    instants = sorted({s.start for s in plan.segments} | {plan.segments[-1].end})
    out = []
    for t in instants:
        v = np.abs(row_at(plan.times, plan.velocities, t))
        moving = np.flatnonzero(v > settings.rest_velocity)
        if moving.size:
            names = [plan.joint_names[j] for j in moving]
            out.append(
                Violation(
                    "rest",
                    t,
                    f"not at rest where segments meet: {', '.join(names)} at up to {v.max():.6g} /s",
                    {"joints": names, "speeds": [float(v[j]) for j in moving]},
                )
            )
    return out


def _locked(timeline: Timeline, settings: ValidationSettings) -> list[Violation]:
    plan, robot = timeline.plan, timeline.robot
    out = []
    for seg in plan.segments:
        moving = {i for a in seg.agents for i in robot.indices(a)}
        locked = [j for j in range(robot.nq) if j not in moving]
        inside = (plan.times >= seg.start - settings.time_tolerance) & (
            plan.times <= seg.end + settings.time_tolerance
        )
        if not locked or not inside.any():
            continue
        q0 = timeline.q_at(seg.start)
        drift = np.abs(robot.difference(q0, plan.positions[inside])[:, locked]).max(axis=0)
        moved = [locked[k] for k in np.flatnonzero(drift > settings.position_tolerance)]
        if moved:
            names = [plan.joint_names[j] for j in moved]
            out.append(
                Violation(
                    "locked-joint",
                    seg.start,
                    f"segment {seg.index} ({seg.task} {seg.kind}, agents {agent_set_name(seg.agents)}) moves "
                    f"{', '.join(names)} by up to {drift.max():.6g}",
                    {
                        "segment": seg.index,
                        "task": seg.task,
                        "joints": names,
                        "drift": [float(drift[locked.index(j)]) for j in moved],
                    },
                )
            )
    return out
