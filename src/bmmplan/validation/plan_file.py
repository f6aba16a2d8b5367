"""Reading ``solution.json`` into trusted, typed records.

Everything that makes a file unusable (missing, not JSON, a wrong field, names
that are not in the problem) is a :class:`SolutionFileError` naming the file and
the field; what is merely wrong about the plan is left to the checks.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from bmmplan.errors import BmmplanError
from bmmplan.geometry import FloatArray, Pose, parse_pose
from bmmplan.problem.loading import explain
from bmmplan.reading import SOLUTION_LIMIT, parse_json, read_text, size_limit
from bmmplan.robot.agents import Agent, parse_agent_set
from bmmplan.validation.schema import FORMAT, EventModel, HeldModel, SegmentModel, SolutionModel


class SolutionFileError(BmmplanError):
    """A solution file cannot be validated: missing, unreadable or malformed.

    Attributes:
        source: the file.
        field: dotted path of the offending field, e.g. ``segments[2].start``.
        expected: what the field should have held.
    """

    def __init__(self, message: str, *, source: str = "", field: str = "", expected: str = "") -> None:
        self.source = source
        self.field = field
        self.expected = expected
        where = ": ".join(p for p in (source, field) if p)
        super().__init__(f"{where}: {message}" if where else message)


@dataclass(frozen=True)
class Held:
    """An object held during a segment: it moves with ``arm``'s end effector."""

    object: str
    arm: Agent
    holders: frozenset[Agent]
    ee_to_object: Pose


@dataclass(frozen=True)
class SegmentRecord:
    """One motion of the plan, ``start`` to ``end`` [s]."""

    index: int
    task: str
    kind: str
    agents: frozenset[Agent]
    window: int
    start: float
    end: float
    held: tuple[Held, ...]

    def holding(self, name: str) -> Held | None:
        """How the segment holds an object, if it does."""
        return next((h for h in self.held if h.object == name), None)


@dataclass(frozen=True)
class EventRecord:
    """A grasp or release at ``time`` [s], with the object's world pose."""

    index: int
    time: float
    kind: str
    object: str
    arms: frozenset[Agent]
    pose: Pose


@dataclass(frozen=True)
class ScheduleRecord:
    """When a task runs [s] and with which agents."""

    index: int
    task: str
    agents: frozenset[Agent]
    start: float
    end: float


@dataclass(frozen=True, eq=False)
class PlanFile:
    """A solved plan as read from its file.

    Attributes:
        source: the file ("" for data given in memory).
        problem_name, problem_source, robot: the ``problem`` entry.
        cost: ``cost_s`` [s].
        joint_names: the order of every configuration vector.
        times: sample times, shape (k,) [s].
        positions, velocities, accelerations: shape (k, nq).
        schedule, segments, events: in file order.
        initial, final: each object's world poses from ``objects``.
    """

    source: str
    problem_name: str
    problem_source: str
    robot: str
    cost: float
    joint_names: tuple[str, ...]
    times: FloatArray
    positions: FloatArray
    velocities: FloatArray
    accelerations: FloatArray
    schedule: tuple[ScheduleRecord, ...]
    segments: tuple[SegmentRecord, ...]
    events: tuple[EventRecord, ...]
    initial: dict[str, Pose]
    final: dict[str, Pose]


def read_solution(path: str | Path) -> PlanFile:
    """Read and check the shape of a ``solution.json``.

    Raises:
        SolutionFileError: the file is missing, not a regular file, larger than
            :data:`~bmmplan.reading.SOLUTION_LIMIT` (see
            :func:`~bmmplan.reading.size_limit`), unreadable, not JSON or malformed.
    """
    source = str(path)
    expected = "a solution.json file"
    text = read_text(path, expected=expected, limit=size_limit(SOLUTION_LIMIT), error=SolutionFileError)
    raw = parse_json(text, source, SolutionFileError)
    return parse_solution(raw, source)


def parse_solution(raw: Any, source: str = "") -> PlanFile:
    """Check the shape of solution data (what a ``solution.json`` holds).

    Raises:
        SolutionFileError: naming the first bad field.
    """
    if not isinstance(raw, dict):
        raise SolutionFileError(
            f"expected a JSON object at the top level, got {type(raw).__name__}", source=source
        )
    if raw.get("format") == FORMAT and "status" in raw and raw["status"] != "solved":
        raise SolutionFileError(
            f"the run found no plan (status {raw['status']!r}): there is nothing to validate",
            source=source,
            field="status",
            expected="solved",
        )
    try:
        model = SolutionModel.model_validate(raw)
    except ValidationError as exc:
        errors = exc.errors()
        field, message, expected = _explain(errors[0])
        more = f" (and {len(errors) - 1} more errors)" if len(errors) > 1 else ""
        raise SolutionFileError(message + more, source=source, field=field, expected=expected) from None
    return _plan(model, source)


_PARSING = {"float_parsing": "a number", "int_parsing": "an integer", "int_from_float": "an integer"}


def _explain(error: Any) -> tuple[str, str, str]:
    """Field path, message and expectation of a pydantic error, numbers given as text included."""
    if error["type"] in _PARSING:
        field, expected = explain({**error, "type": "missing"})[0], _PARSING[error["type"]]
        return field, f"expected {expected}, got {error.get('input')!r}", expected
    return explain(error)


def _plan(m: SolutionModel, source: str) -> PlanFile:
    nq = len(m.joint_names)
    arrays = [
        _matrix(getattr(m.trajectory, key), key, nq, len(m.trajectory.times), source)
        for key in ("positions", "velocities", "accelerations")
    ]
    return PlanFile(
        source=source,
        problem_name=m.problem.name,
        problem_source=m.problem.source,
        robot=m.problem.robot,
        cost=m.cost_s,
        joint_names=tuple(m.joint_names),
        times=np.asarray(m.trajectory.times, dtype=float),
        positions=arrays[0],
        velocities=arrays[1],
        accelerations=arrays[2],
        schedule=tuple(
            ScheduleRecord(i, s.task, _agents(s.agents, f"schedule[{i}].agents", source), s.start, s.end)
            for i, s in enumerate(m.schedule)
        ),
        segments=tuple(_segment(i, s, source) for i, s in enumerate(m.segments)),
        events=tuple(_event(i, e, source) for i, e in enumerate(m.events)),
        initial={n: _pose(o.initial, f"objects.{n}.initial", source) for n, o in m.objects.items()},
        final={n: _pose(o.final, f"objects.{n}.final", source) for n, o in m.objects.items()},
    )


def _matrix(rows: list[list[float]], key: str, nq: int, k: int, source: str) -> FloatArray:
    field = f"trajectory.{key}"
    if len(rows) != k:
        raise SolutionFileError(
            f"{len(rows)} rows for {k} times", source=source, field=field, expected="one row per time"
        )
    for i, row in enumerate(rows):
        if len(row) != nq:
            raise SolutionFileError(
                f"{len(row)} values for {nq} joints",
                source=source,
                field=f"{field}[{i}]",
                expected="one value per joint of joint_names",
            )
    return np.asarray(rows, dtype=float).reshape(k, nq)


def _segment(i: int, s: SegmentModel, source: str) -> SegmentRecord:
    held = tuple(_held(h, f"segments[{i}].held[{j}]", source) for j, h in enumerate(s.held))
    agents = _agents(s.agents, f"segments[{i}].agents", source)
    return SegmentRecord(i, s.task, s.kind, agents, s.window, s.start, s.end, held)


def _held(h: HeldModel, field: str, source: str) -> Held:
    holders = frozenset(Agent(a) for a in h.holders)
    if Agent(h.arm) not in holders:
        raise SolutionFileError(
            f"the carrying arm {h.arm!r} is not among the holders {h.holders}",
            source=source,
            field=f"{field}.holders",
            expected="the holding arms, the carrying arm included",
        )
    return Held(h.object, Agent(h.arm), holders, _pose(h.ee_to_object, f"{field}.ee_to_object", source))


def _event(i: int, e: EventModel, source: str) -> EventRecord:
    pose = _pose(e.pose, f"events[{i}].pose", source)
    return EventRecord(i, e.time, e.type, e.object, frozenset(Agent(a) for a in e.arms), pose)


def _agents(name: str, field: str, source: str) -> frozenset[Agent]:
    try:
        return parse_agent_set(name)
    except ValueError as exc:
        raise SolutionFileError(str(exc), source=source, field=field, expected="an agent set name") from None


def _pose(values: list[float], field: str, source: str) -> Pose:
    try:
        return parse_pose(values)
    except BmmplanError as exc:
        raise SolutionFileError(str(exc), source=source, field=field, expected="x y z qx qy qz qw") from None
