"""Objects: they move only while held, and each task leaves its object where it should.

Poses are compared within ``object_position_tolerance`` (1 mm) and
``object_rotation_tolerance`` (0.01 rad).

- ``teleport``: the file's initial poses are the problem's; at every instant
  where segments meet, each object is where it was an instant before (a grasp
  picks it up where it rests, a release leaves it where the hand was, an object
  held across the boundary does not jump in the hand); every event's pose is
  the object's actual pose then; the file's final poses are where the objects end.
- ``events``: the grasp and release events are exactly the changes of the
  segments' ``held`` lists, in time order (releases at the plan's end of what
  the last segment holds are accepted).
- ``post-pose``: each task's object is at one of its post poses when the task
  ends (and a still task with ``base_post`` ends with the base at one of them).
- ``pre-pose``: a task with ``pre`` poses starts with its object at one of them.
- ``still``: a still task's object does not move while the task runs.
- ``handover``: a hand-over task's object is held by one arm alone in its first
  segment, by both arms in one of its segments, and by the other arm alone in its
  last (a hand-over without ``post`` poses may end anywhere).
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Mapping, Sequence

import numpy as np

from bmmplan.geometry import Pose, pose_distance
from bmmplan.problem.model import MotionKind, TaskSpec
from bmmplan.robot.agents import Agent
from bmmplan.validation.plan_file import ScheduleRecord
from bmmplan.validation.report import FamilyResult, ValidationSettings, Violation
from bmmplan.validation.timeline import Timeline

CHECKS = ("teleport", "events", "post-pose", "pre-pose", "still", "handover")


def check_objects(timeline: Timeline, settings: ValidationSettings) -> FamilyResult:
    """Every object check of the module docstring."""
    t0 = time.perf_counter()
    out = _teleports(timeline, settings) + _events(timeline, settings)
    known = set(timeline.problem.network.names)
    for record in _first_records(timeline.plan.schedule):
        if record.task not in known:
            continue  # the relations family reports it
        task = timeline.problem.network.task(record.task)
        out += _task_poses(timeline, task, record, settings)
    return FamilyResult("objects", CHECKS, tuple(out), elapsed_s=time.perf_counter() - t0)


def _first_records(schedule: Sequence[ScheduleRecord]) -> list[ScheduleRecord]:
    """The first schedule entry of each known task (duplicates are the relations family's)."""
    seen: dict[str, ScheduleRecord] = {}
    for r in schedule:
        seen.setdefault(r.task, r)
    return list(seen.values())


def _close(a: Pose, b: Pose, settings: ValidationSettings) -> bool:
    dp, dr = pose_distance(a, b)
    return dp <= settings.object_position_tolerance and dr <= settings.object_rotation_tolerance


def _mismatch(check: str, t: float, what: str, actual: Pose, expected: Pose, **details: object) -> Violation:
    dp, dr = pose_distance(actual, expected)
    return Violation(
        check,
        t,
        f"{what}: {dp * 1000:.2f} mm, {dr:.4f} rad away",
        {
            "actual": actual.as_list(),
            "expected": expected.as_list(),
            "position_error": dp,
            "rotation_error": dr,
            **details,
        },
    )


def _teleports(timeline: Timeline, settings: ValidationSettings) -> list[Violation]:
    return (
        _file_poses(timeline, settings) + _boundaries(timeline, settings) + _event_poses(timeline, settings)
    )


def _file_poses(timeline: Timeline, settings: ValidationSettings) -> list[Violation]:
    """The file's ``objects`` entries: initial poses are the problem's, final poses where objects end."""
    plan, out = timeline.plan, []
    for name in timeline.initial:
        for key, t, claimed, actual, what in (
            ("initial", 0.0, plan.initial[name], timeline.initial[name], "the problem's initial pose"),
            ("final", timeline.end_time, plan.final[name], timeline.final[name], f"where {name} ends"),
        ):
            if not _close(claimed, actual, settings):
                text = f"objects.{name}.{key} is not {what}"
                out.append(_mismatch("teleport", t, text, claimed, actual, object=name))
    return out


def _boundaries(timeline: Timeline, settings: ValidationSettings) -> list[Violation]:
    """Where segments meet, every object is where it was an instant before."""
    out = []
    for seg in timeline.segments:
        q = timeline.q_at(seg.start)
        for name in timeline.initial:
            before = _pose_in(timeline, name, seg.index - 1, q) if seg.index else timeline.initial[name]
            after = _pose_in(timeline, name, seg.index, q)
            if _close(after, before, settings):
                continue
            rested = seg.index == 0 or not timeline.holders_at(name, seg.index - 1)
            how = "is picked up away from where it rests" if rested else "jumps in the hand"
            text = f"{name} {how} when segment {seg.index} ({seg.task} {seg.kind}) starts"
            out.append(_mismatch("teleport", seg.start, text, after, before, object=name, segment=seg.index))
    return out


def _event_poses(timeline: Timeline, settings: ValidationSettings) -> list[Violation]:
    """Every event's pose is the object's actual pose at that instant."""
    out = []
    for e in timeline.plan.events:
        actual = timeline.object_pose(e.object, e.time)
        if not _close(e.pose, actual, settings):
            text = f"events[{e.index}] ({e.kind}) puts {e.object} elsewhere than it is"
            out.append(_mismatch("teleport", e.time, text, e.pose, actual, object=e.object, event=e.index))
    return out


def _pose_in(timeline: Timeline, name: str, segment: int, q: np.ndarray) -> Pose:
    """An object's pose in an epoch's world (:mod:`~bmmplan.validation.timeline`) at configuration ``q``."""
    held = timeline.held_in(segment, name)
    return timeline.held_pose(held, q) if held is not None else timeline.rest[segment][name]


def _events(timeline: Timeline, settings: ValidationSettings) -> list[Violation]:
    plan, tol, out = timeline.plan, settings.time_tolerance, []
    times = [e.time for e in plan.events]
    if any(b < a - tol for a, b in itertools.pairwise(times)):
        out.append(Violation("events", 0.0, "events are not in time order", {"times": times}))
    unmatched = list(plan.events)
    for tr in timeline.transitions:
        match = next(
            (
                e
                for e in unmatched
                if e.kind == tr.kind
                and e.object == tr.object
                and e.arms == tr.arms
                and abs(e.time - tr.time) <= tol
            ),
            None,
        )
        if match is None:
            arms = "+".join(sorted(a.value for a in tr.arms))
            out.append(
                Violation(
                    "events",
                    tr.time,
                    f"no {tr.kind} event for {tr.object} ({arms}) where segment {tr.segment} starts",
                    {"object": tr.object, "segment": tr.segment},
                )
            )
        else:
            unmatched.remove(match)
    last = len(timeline.segments) - 1
    for e in unmatched:
        final_release = (
            e.kind == "release"
            and abs(e.time - timeline.last_end) <= tol
            and e.arms == timeline.holders_at(e.object, last)
        )
        if not final_release:
            out.append(
                Violation(
                    "events",
                    e.time,
                    f"events[{e.index}] ({e.kind} of {e.object}) does not match "
                    "any change of the segments' held lists",
                    {"event": e.index, "object": e.object},
                )
            )
    return out


def _task_poses(
    timeline: Timeline, task: TaskSpec, record: ScheduleRecord, settings: ValidationSettings
) -> list[Violation]:
    out = []
    details = {"task": task.name, "object": task.object}
    if task.motion is MotionKind.STILL:
        out += _still(timeline, task, record, settings)
    if task.motion is MotionKind.HANDOVER:
        out += _handover(timeline, task, record, settings)
    if task.motion is not MotionKind.STILL and task.post:
        end_pose = timeline.object_pose(task.object, record.end)
        out += _among(
            "post-pose",
            record.end,
            f"{task.name} ends with {task.object} at none of its post poses",
            end_pose,
            task.post,
            settings,
            details,
        )
    if task.pre:
        start_pose = timeline.object_pose(task.object, record.start)
        out += _among(
            "pre-pose",
            record.start,
            f"{task.name} starts with {task.object} at none of its pre poses",
            start_pose,
            task.pre,
            settings,
            details,
        )
    if task.base_post:
        out += _base_post(timeline, task, record, settings)
    return out


def _among(
    check: str,
    t: float,
    what: str,
    actual: Pose,
    options: Sequence[Pose],
    settings: ValidationSettings,
    details: Mapping[str, object],
) -> list[Violation]:
    if any(_close(actual, p, settings) for p in options):
        return []
    nearest = min(options, key=lambda p: pose_distance(actual, p)[0])
    return [_mismatch(check, t, what + " (nearest)", actual, nearest, **details)]


def _still(
    timeline: Timeline, task: TaskSpec, record: ScheduleRecord, settings: ValidationSettings
) -> list[Violation]:
    start = timeline.object_pose(task.object, record.start)
    times = timeline.plan.times
    inside = times[(times > record.start) & (times <= record.end + settings.time_tolerance)]
    worst, worst_t, worst_pose = 0.0, record.start, start
    for t in inside:
        pose = timeline.object_pose(task.object, float(t))
        dp, dr = pose_distance(pose, start)
        score = max(dp / settings.object_position_tolerance, dr / settings.object_rotation_tolerance)
        if score > worst:
            worst, worst_t, worst_pose = score, float(t), pose
    if worst <= 1.0:
        return []
    return [
        _mismatch(
            "still",
            worst_t,
            f"{task.object} moves during the still task {task.name}",
            worst_pose,
            start,
            task=task.name,
            object=task.object,
        )
    ]


def _base_post(
    timeline: Timeline, task: TaskSpec, record: ScheduleRecord, settings: ValidationSettings
) -> list[Violation]:
    base = timeline.robot.take(timeline.q_at(record.end), Agent.BASE)
    for x, y, yaw in task.base_post:
        dyaw = abs((base[2] - yaw + np.pi) % (2 * np.pi) - np.pi)
        if (
            np.hypot(base[0] - x, base[1] - y) <= settings.object_position_tolerance
            and dyaw <= settings.object_rotation_tolerance
        ):
            return []
    return [
        Violation(
            "post-pose",
            record.end,
            f"{task.name} ends with the base at {base.round(4).tolist()}, at none of its base_post poses",
            {"task": task.name, "base": base.tolist(), "base_post": [list(b) for b in task.base_post]},
        )
    ]


def _handover(
    timeline: Timeline, task: TaskSpec, record: ScheduleRecord, settings: ValidationSettings
) -> list[Violation]:
    """One arm alone at the start, both at once, the other alone at the end (see the module)."""
    tol = settings.time_tolerance
    inside = [
        s.index for s in timeline.segments if s.start >= record.start - tol and s.end <= record.end + tol
    ]
    holders = [timeline.holders_at(task.object, i) for i in inside]
    first, last = (holders[0], holders[-1]) if holders else (frozenset(), frozenset())
    passed = len(first) == 1 and len(last) == 1 and first != last
    if passed and any(len(h) == 2 for h in holders):
        return []
    names = ["+".join(sorted(a.value for a in h)) or "none" for h in holders]
    return [
        Violation(
            "handover",
            record.start,
            f"{task.name} does not pass {task.object} from one arm to the other: "
            f"its segments' holders are {', '.join(names) or 'no segment'}",
            {"task": task.name, "object": task.object, "holders": names},
        )
    ]
