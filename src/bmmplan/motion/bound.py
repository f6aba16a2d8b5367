"""A lower bound on a plan's execution time, given its key frames.

A plan's segments meet at key frames: the configurations where a free motion
reaches the pre-grasp, an approach closes on the grasp, a lift, a carry or a
place ends, a retreat lets go. Whatever paths join them and however the
segments are laid out in time, sequentially or with the arms at once, the plan
cannot be shorter than the longest path through these constraints (each one
``t(v) >= t(u) + w``):

- **agents**: each agent (left arm, right arm, base) passes its own key frames
  in order, one task at a time; between two of them its joints need at least
  :func:`~bmmplan.robot.travel.passing_time`, at rest where the robot must be:
  at the plan's start and end, and, for the arms that grasp or let go and for
  the base, where an approach or a place ends and where a retreat starts (a
  hand closes or opens on an object at rest);
- **tasks**: a task starts before its segments and ends after them; a task
  that must end before another starts (precedence, immediacy) ends before that
  one's start; a container task starts no later and ends no earlier than what
  it embeds.

The longest path over these constraints, from the start to the end, is a lower
bound: every edge is a constraint that any schedule of the same key frames
satisfies. It uses no path's shape or timing, only where the key frames are
and in which order each agent meets them; the ratio of a plan's execution time
to it says how much the paths and the schedule cost beyond the unavoidable.
"""

from __future__ import annotations

import graphlib
import math
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from bmmplan.errors import BmmplanError
from bmmplan.geometry import FloatArray
from bmmplan.motion.segments import Segment, SegmentKind
from bmmplan.motion.stop_and_go import SAME
from bmmplan.problem.model import RelationKind, TaskNetwork
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.robot.travel import passing_time

__all__ = ["PlacedSegment", "PlanBound", "lower_bound"]

# rest marks: where a hand has closed on an object (the segment's end) or opens (its start)
_REST_AT_END = frozenset({SegmentKind.APPROACH, SegmentKind.PLACE})
_REST_AT_START = frozenset({SegmentKind.RETREAT})

Event = tuple[str, str | int]  # ("start" | "end", ""), ("a" | "b", segment index), ("S" | "E", task)
START: Event = ("start", "")
END: Event = ("end", "")


class PlacedSegment(Protocol):
    """A segment placed on a plan's time line (:class:`bmmplan.plan.TimedSegment` is one)."""

    @property
    def segment(self) -> Segment:
        """The segment."""

    @property
    def start(self) -> float:
        """When it starts [s]."""


@dataclass(frozen=True)
class PlanBound:
    """A lower bound on a plan's execution time, and what it is made of.

    Attributes:
        value: the bound [s].
        critical_tasks: the tasks on the longest path, in order.
        agents: each agent's own bound alone [s]: its key frames in order, nothing else.
    """

    value: float
    critical_tasks: tuple[str, ...]
    agents: dict[str, float]

    def ratio(self, execution_time: float) -> float:
        """``execution_time / value`` (1.0 for a plan that does not move)."""
        return execution_time / self.value if self.value > 0.0 else 1.0


@dataclass(frozen=True)
class _Point:
    """Where an agent is at an event: its configuration, and whether it is at rest."""

    event: Event
    q: FloatArray
    rest: bool


def lower_bound(
    robot: Robot, network: TaskNetwork, segments: Sequence[PlacedSegment], q_start: FloatArray
) -> PlanBound:
    """The lower bound on the execution time of a plan with these segments' key frames.

    Args:
        robot: the robot (its limits).
        network: the task network (its relations).
        segments: the plan's segments with their start times [s]; an agent's
            segments are taken in order of their start.
        q_start: the configuration the plan starts from, shape (nq,).

    Raises:
        BmmplanError: the segments contradict the relations (a cycle of constraints).
    """
    order = sorted(range(len(segments)), key=lambda k: (segments[k].start, k))
    edges: list[tuple[Event, Event, float]] = []
    edges += _task_edges(network, [segments[k].segment for k in order], order)
    agents: dict[str, float] = {}
    for agent in Agent:
        points = _agent_points(robot, agent, [segments[k].segment for k in order], order)
        first = _Point(START, np.asarray(q_start, dtype=float), True)
        # after its last segment the agent stays where that one left it
        points = [first, *points, _Point(END, (points or [first])[-1].q, True)]
        mine = _agent_edges(robot, robot.indices(agent), points)
        edges += mine
        agents[agent.value] = _longest(mine)[0]
    value, path = _longest(edges)
    critical = tuple(dict.fromkeys(_task_of(e, segments) for e in path if e[0] in "abSE"))
    return PlanBound(value, critical, agents)


def _task_of(event: Event, segments: Sequence[PlacedSegment]) -> str:
    """The task an event belongs to."""
    kind, key = event
    return segments[int(key)].segment.task if kind in ("a", "b") else str(key)


def _task_edges(
    network: TaskNetwork, segments: list[Segment], index: list[int]
) -> list[tuple[Event, Event, float]]:
    """Tasks around their segments, and the relations between tasks."""
    edges: list[tuple[Event, Event, float]] = []
    tasks = dict.fromkeys(s.task for s in segments)
    for seg, k in zip(segments, index, strict=True):
        edges += [
            (("S", seg.task), ("a", k), 0.0),
            (("a", k), ("b", k), 0.0),
            (("b", k), ("E", seg.task), 0.0),
        ]
    for task in tasks:
        edges += [(START, ("S", task), 0.0), (("E", task), END, 0.0)]
    for rel in network.relations:
        if rel.first not in tasks or rel.second not in tasks:
            continue
        if rel.kind is RelationKind.CONCURRENCE:
            edges += [(("S", rel.first), ("S", rel.second), 0.0), (("E", rel.second), ("E", rel.first), 0.0)]
        else:
            edges.append((("E", rel.first), ("S", rel.second), 0.0))
    return edges


def _agent_points(robot: Robot, agent: Agent, segments: list[Segment], index: list[int]) -> list[_Point]:
    """The agent's key frames in order: the ends of the segments that move it, and for
    the base every rest mark (the base stands while a hand closes or opens). An agent
    at rest stays at rest until a segment moves it: the start of its next segment is at
    rest too (the plan's start is the first point, at rest)."""
    idx = list(robot.indices(agent))
    points: list[_Point] = []
    resting = True
    for seg, k in zip(segments, index, strict=True):
        pos = seg.trajectory.positions
        moves = bool(np.any(np.ptp(pos[:, idx], axis=0) > SAME)) if idx else False
        marks = agent is Agent.BASE
        rest_a, rest_b = seg.kind in _REST_AT_START, seg.kind in _REST_AT_END
        if moves or (marks and rest_a):
            resting = resting or rest_a
            points.append(_Point(("a", k), pos[0], resting))
        resting = rest_b or (resting and not moves)
        if moves or (marks and rest_b):
            points.append(_Point(("b", k), pos[-1], resting))
    return points


def _agent_edges(
    robot: Robot, indices: tuple[int, ...], points: list[_Point]
) -> list[tuple[Event, Event, float]]:
    """Between every two of an agent's points with no rest between them: its least passing time."""
    edges: list[tuple[Event, Event, float]] = []
    qs = np.vstack([p.q for p in points])
    for i, p in enumerate(points):
        for j in range(i + 1, len(points)):
            t = passing_time(robot, qs[i : j + 1], indices, p.rest, points[j].rest)
            edges.append((p.event, points[j].event, t))
            if points[j].rest:
                break
    return edges


def _longest(edges: list[tuple[Event, Event, float]]) -> tuple[float, list[Event]]:
    """The longest path from the start to the end, and its events.

    Raises:
        BmmplanError: the edges form a cycle.
    """
    preds: dict[Event, list[tuple[Event, float]]] = defaultdict(list)
    graph: dict[Event, set[Event]] = {START: set(), END: set()}
    for u, v, w in edges:
        preds[v].append((u, w))
        graph.setdefault(v, set()).add(u)
        graph.setdefault(u, set())
    try:
        order = list(graphlib.TopologicalSorter(graph).static_order())
    except graphlib.CycleError as exc:
        raise BmmplanError(f"the plan's segments contradict its relations: {exc.args[1]}") from None
    dist: dict[Event, float] = {START: 0.0}
    back: dict[Event, Event] = {}
    for v in order:
        for u, w in preds.get(v, ()):
            if u in dist and dist[u] + w > dist.get(v, -math.inf):
                dist[v], back[v] = dist[u] + w, u
    path = [END]
    while path[-1] in back:
        path.append(back[path[-1]])
    return dist.get(END, 0.0), path[::-1]
