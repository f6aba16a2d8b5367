"""Continuity of the time line: sample order, jumps, how segments and windows join.

- ``time-order``: sample times strictly increase.
- ``jump``: no joint moves between two samples farther than its velocity limit
  allows over that interval (with the velocity tolerance, plus
  ``position_tolerance``; the base's x and y at its top speed in the world,
  which its own-frame limits imply). A joint that turns without stop (a continuous joint,
  the base's yaw) moves the shortest way round: from pi to -pi is no move.
- ``consistency``: positions and velocities agree: between two samples the
  change of position is the mean of the two velocities times the interval, to
  within what the acceleration limit allows (``a_max dt^2 / 4``, the bang-bang
  extreme, with the rate tolerance, plus ``position_tolerance``; for the base's
  x and y, the world acceleration that its own-frame limits allow while it turns).
- ``segment-join``: the segments cover the trajectory: the first starts at the
  first sample, they are listed in start order, each starts no later than an
  earlier one ends (no gap), the latest end is the last sample, windows never
  go back, no agent moves in two segments at once (segments overlap only
  where they move different agents: parallel execution), and ``cost_s`` is
  the trajectory's duration.
- ``rest``: where a segment starts or ends, every joint is at rest (slower than
  ``rest_velocity``) but those of segments that run on across that instant; the
  whole robot at the start and at the end.
- ``locked-joint``: a joint moves only while a segment whose agent set has it runs.
"""

from __future__ import annotations

import itertools
import time

import numpy as np

from bmmplan.robot.agents import agent_set_name
from bmmplan.validation.body_frame import world_rate_limits
from bmmplan.validation.report import FamilyResult, ValidationSettings, Violation, runs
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
    allowed = np.outer(np.maximum(dt, 0.0), world_rate_limits(robot)[0] * (1.0 + settings.rate_tolerance))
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
        0.25 * world_rate_limits(robot)[1] * dt**2 * (1.0 + settings.rate_tolerance)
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
    reach = segs[0].end
    for prev, seg in itertools.pairwise(segs):
        if seg.start < prev.start - tol:
            bad(
                seg.start,
                f"segment {seg.index} ({seg.task} {seg.kind}) starts at {seg.start:.6f} s, before segment "
                f"{prev.index} at {prev.start:.6f} s; segments are listed in start order",
                segment=seg.index,
            )
        if seg.start > reach + tol:
            bad(
                reach,
                f"segment {seg.index} ({seg.task} {seg.kind}) starts at {seg.start:.6f} s but the segments "
                f"before it end at {reach:.6f} s",
                segment=seg.index,
                gap=seg.start - reach,
            )
        if seg.window < prev.window:
            bad(
                seg.start,
                f"segment {seg.index} is in window {seg.window}, after window {prev.window}",
                segment=seg.index,
            )
        reach = max(reach, seg.end)
    out += _shared_agents(timeline, tol)
    for seg in segs:
        if seg.end < seg.start - tol:
            bad(
                seg.start,
                f"segment {seg.index} ends ({seg.end:.6f} s) before it starts ({seg.start:.6f} s)",
                segment=seg.index,
            )
    end = max(s.end for s in segs)
    if abs(end - last) > tol:
        bad(
            end,
            f"the last segment ends at {end:.6f} s, the trajectory at {last:.6f} s",
            segment=segs[-1].index,
        )
    if abs(plan.cost - (last - first)) > tol:
        bad(
            last,
            f"cost_s {plan.cost:.6f} s is not the trajectory's duration {last - first:.6f} s",
            cost=plan.cost,
        )
    return out


def _shared_agents(timeline: Timeline, tol: float) -> list[Violation]:
    """Segments that overlap in time and move an agent in common."""
    out = []
    segs = timeline.plan.segments
    for i, a in enumerate(segs):
        for b in segs[i + 1 :]:
            if b.start >= a.end - tol or a.start >= b.end - tol or not a.agents & b.agents:
                continue
            shared = agent_set_name(a.agents & b.agents)
            out.append(
                Violation(
                    "segment-join",
                    max(a.start, b.start),
                    f"segments {a.index} ({a.task} {a.kind}) and {b.index} ({b.task} {b.kind}) both move "
                    f"{shared} during {max(a.start, b.start):.3f}-{min(a.end, b.end):.3f} s",
                    {"segments": [a.index, b.index], "agents": shared},
                )
            )
    return out


def _across(timeline: Timeline, t: float, tol: float) -> set[int]:
    """The joints of the segments that run on across instant ``t``."""
    robot = timeline.robot
    return {
        i
        for s in timeline.plan.segments
        if s.start < t - tol and s.end > t + tol
        for a in s.agents
        for i in robot.indices(a)
    }


def _rest(timeline: Timeline, settings: ValidationSettings) -> list[Violation]:
    plan = timeline.plan
    instants = sorted({s.start for s in plan.segments} | {s.end for s in plan.segments})
    out = []
    for t in instants:
        v = np.abs(row_at(plan.times, plan.velocities, t))
        v[sorted(_across(timeline, t, settings.time_tolerance))] = 0.0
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
    plan, robot, tol = timeline.plan, timeline.robot, settings.time_tolerance
    out = []
    bounds = sorted({s.start for s in plan.segments} | {s.end for s in plan.segments})
    for a, b in itertools.pairwise(bounds):
        if b - a <= tol:
            continue
        running = [s for s in plan.segments if s.start <= a + tol and s.end >= b - tol]
        moving = {i for s in running for ag in s.agents for i in robot.indices(ag)}
        locked = [j for j in range(robot.nq) if j not in moving]
        inside = (plan.times >= a - tol) & (plan.times <= b + tol)
        if not locked or not inside.any():
            continue
        q0 = timeline.q_at(a)
        drift = np.abs(robot.difference(q0, plan.positions[inside])[:, locked]).max(axis=0)
        moved = [locked[k] for k in np.flatnonzero(drift > settings.position_tolerance)]
        if moved:
            seg = running[0] if running else plan.segments[timeline.segment_at(b)]
            names = [plan.joint_names[j] for j in moved]
            out.append(
                Violation(
                    "locked-joint",
                    a,
                    f"segment {seg.index} ({seg.task} {seg.kind}, agents {agent_set_name(seg.agents)}) moves "
                    f"{', '.join(names)} by up to {drift.max():.6g}"
                    + ("" if len(running) < 2 else f" (with {len(running) - 1} other segment(s) running)"),
                    {
                        "segment": seg.index,
                        "task": seg.task,
                        "joints": names,
                        "drift": [float(drift[locked.index(j)]) for j in moved],
                    },
                )
            )
    return out
