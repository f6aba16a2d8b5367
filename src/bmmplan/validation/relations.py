"""The task network in the schedule: every task once, and every relation kept.

Times are compared within ``time_tolerance``.

- ``schedule``: every task of the problem is scheduled exactly once, and no
  other; each entry starts before it ends; a task's segments lie inside its
  scheduled span and move only agents of its agent set.
- ``precedence``: ``before.end <= after.start``.
- ``immediacy``: ``to.start >= from.end``; the object stays held from
  ``from``'s end to ``to``'s start (no segment in between has it resting, no
  release event lets go of it); the arms that hold it when ``from`` ends are in
  ``to``'s agent set.
- ``concurrence``: ``container.start <= embedded.start`` and
  ``embedded.end <= container.end``.
- ``agents``: in each ``carry`` segment, the task's object is held by as many
  arms as the task needs, all from the task's agent set.
- ``exclusive``: no agent is in two tasks at once: tasks whose agent sets share
  an agent do not overlap in time (tasks may overlap only with disjoint agent
  sets: parallel execution).
"""

from __future__ import annotations

import time
from collections import Counter

from bmmplan.problem.model import Relation, RelationKind
from bmmplan.robot.agents import agent_set_name
from bmmplan.validation.plan_file import ScheduleRecord
from bmmplan.validation.report import FamilyResult, ValidationSettings, Violation
from bmmplan.validation.timeline import Timeline

CHECKS = ("schedule", "precedence", "immediacy", "concurrence", "agents", "exclusive")


def check_relations(timeline: Timeline, settings: ValidationSettings) -> FamilyResult:
    """Every relation check of the module docstring."""
    t0 = time.perf_counter()
    out = _schedule(timeline, settings) + _agents(timeline) + _exclusive(timeline, settings.time_tolerance)
    records: dict[str, ScheduleRecord] = {}
    for r in timeline.plan.schedule:
        records.setdefault(r.task, r)
    for rel in timeline.problem.network.relations:
        if rel.first in records and rel.second in records:
            out += _relation(timeline, rel, records[rel.first], records[rel.second], settings.time_tolerance)
    return FamilyResult("relations", CHECKS, tuple(out), elapsed_s=time.perf_counter() - t0)


def _schedule(timeline: Timeline, settings: ValidationSettings) -> list[Violation]:
    tol, out = settings.time_tolerance, []
    names = timeline.problem.network.names
    counts = Counter(r.task for r in timeline.plan.schedule)
    for name in names:
        if counts[name] != 1:
            what = "is not scheduled" if counts[name] == 0 else f"is scheduled {counts[name]} times"
            out.append(
                Violation("schedule", 0.0, f"task {name} {what}", {"task": name, "count": counts[name]})
            )
    for r in timeline.plan.schedule:
        details = {"task": r.task}
        if r.task not in names:
            text = f"schedule[{r.index}] names unknown task {r.task!r}; tasks: {', '.join(names)}"
            out.append(Violation("schedule", r.start, text, details))
        if r.end < r.start - tol:
            text = f"{r.task} ends ({r.end:.6f} s) before it starts ({r.start:.6f} s)"
            out.append(Violation("schedule", r.start, text, details))
        out += _segments_of(timeline, r, tol)
    return out


def _segments_of(timeline: Timeline, r: ScheduleRecord, tol: float) -> list[Violation]:
    """A task's segments lie in its scheduled span and move only its agents."""
    out = []
    for seg in (s for s in timeline.segments if s.task == r.task):
        details = {"task": r.task, "segment": seg.index}
        if seg.start < r.start - tol or seg.end > r.end + tol:
            text = (
                f"segment {seg.index} of {r.task} ({seg.start:.3f}-{seg.end:.3f} s) lies outside the task's "
                f"scheduled span {r.start:.3f}-{r.end:.3f} s"
            )
            out.append(Violation("schedule", seg.start, text, details))
        if not seg.agents <= r.agents:
            text = (
                f"segment {seg.index} of {r.task} moves {agent_set_name(seg.agents)}, outside the task's "
                f"agent set {agent_set_name(r.agents)}"
            )
            out.append(Violation("schedule", seg.start, text, details))
    return out


def _agents(timeline: Timeline) -> list[Violation]:
    out = []
    scheduled = {r.task: r.agents for r in reversed(timeline.plan.schedule)}
    for seg in timeline.segments:
        if seg.kind != "carry":
            continue
        task = timeline.problem.network.task(seg.task)
        agents = scheduled.get(seg.task, seg.agents)
        holders = timeline.holders_at(task.object, seg.index)
        names = "+".join(sorted(a.value for a in holders)) or "no arm"
        if len(holders) != task.agent_count or not holders <= agents:
            out.append(
                Violation(
                    "agents",
                    seg.start,
                    f"{seg.task} carries {task.object} with {names}; it needs {task.agent_count} arm(s) of its "
                    f"agent set {agent_set_name(agents)}",
                    {"task": seg.task, "segment": seg.index, "holders": sorted(a.value for a in holders)},
                )
            )
    return out


def _exclusive(timeline: Timeline, tol: float) -> list[Violation]:
    """Tasks that share an agent and overlap in time."""
    out = []
    records = timeline.plan.schedule
    for i, a in enumerate(records):
        for b in records[i + 1 :]:
            shared = a.agents & b.agents
            if not shared or b.start >= a.end - tol or a.start >= b.end - tol:
                continue
            names = agent_set_name(shared)
            out.append(
                Violation(
                    "exclusive",
                    max(a.start, b.start),
                    f"{names} is in {a.task} ({a.start:.3f}-{a.end:.3f} s) and in {b.task} "
                    f"({b.start:.3f}-{b.end:.3f} s) at once",
                    {"tasks": [a.task, b.task], "agents": names},
                )
            )
    return out


def _relation(
    timeline: Timeline, rel: Relation, a: ScheduleRecord, b: ScheduleRecord, tol: float
) -> list[Violation]:
    details = {"first": a.task, "second": b.task}
    if rel.kind is RelationKind.IMMEDIACY:
        return _immediacy(timeline, a, b, tol)
    out = []
    if rel.kind is RelationKind.PRECEDENCE and a.end > b.start + tol:
        out.append(
            Violation(
                "precedence",
                b.start,
                f"{b.task} starts at {b.start:.3f} s before {a.task} ends at {a.end:.3f} s",
                details,
            )
        )
    if rel.kind is RelationKind.CONCURRENCE:
        if b.start < a.start - tol:
            out.append(
                Violation(
                    "concurrence",
                    b.start,
                    f"embedded {b.task} starts at {b.start:.3f} s, before its "
                    f"container {a.task} at {a.start:.3f} s",
                    details,
                )
            )
        if b.end > a.end + tol:
            out.append(
                Violation(
                    "concurrence",
                    a.end,
                    f"embedded {b.task} ends at {b.end:.3f} s, after its container {a.task} at {a.end:.3f} s",
                    details,
                )
            )
    return out


def _immediacy(timeline: Timeline, a: ScheduleRecord, b: ScheduleRecord, tol: float) -> list[Violation]:
    details = {"from": a.task, "to": b.task}
    if a.end > b.start + tol:
        return [
            Violation(
                "immediacy",
                b.start,
                f"{b.task} starts at {b.start:.3f} s before {a.task} ends at {a.end:.3f} s",
                details,
            )
        ]
    out = []
    obj = timeline.problem.network.task(a.task).object
    epochs = {timeline.segment_at(a.end)} | {
        s.index for s in timeline.segments if a.end - tol <= s.start <= b.start + tol
    }
    resting = [i for i in sorted(epochs) if timeline.held_in(i, obj) is None]
    events = [e for e in timeline.plan.events if e.object == obj]
    grasps = [e.time for e in events if e.kind == "grasp"]
    releases = [
        e
        for e in events
        if e.kind == "release"
        and a.end - tol <= e.time <= b.start + tol
        and not any(abs(g - e.time) <= tol for g in grasps)
    ]
    if resting or releases:
        out.append(
            Violation(
                "immediacy",
                a.end,
                f"{obj} is let go between {a.task} and {b.task}",
                {**details, "segments_resting": resting, "release_events": [e.index for e in releases]},
            )
        )
    held = timeline.held_in(timeline.segment_at(a.end), obj)
    arms = held.holders if held is not None else frozenset()
    if not arms <= b.agents:
        names = "+".join(sorted(x.value for x in arms))
        out.append(
            Violation(
                "immediacy",
                b.start,
                f"{a.task} hands {obj} over with {names}, which "
                f"{b.task}'s agent set {agent_set_name(b.agents)} does not contain",
                {**details, "arms": sorted(x.value for x in arms)},
            )
        )
    return out
