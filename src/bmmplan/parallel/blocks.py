"""A sequential plan cut into blocks, one per task, and which blocks may not overlap."""

from __future__ import annotations

from dataclasses import dataclass

from bmmplan.plan import Plan, TimedSegment
from bmmplan.problem.model import Problem, RelationKind
from bmmplan.robot.agents import Agent
from bmmplan.world.state import WorldState


@dataclass(frozen=True, eq=False)
class Block:
    """One task's segments, contiguous in the sequential plan.

    Attributes:
        task: the task.
        agents: its agent set's agents (those whose joints its segments drive).
        occupies: ``agents`` plus, for an embedded task, its containers' agents.
        objects: its object and every object that rests on it or it on, at any time.
        segments: its segments, as laid out sequentially.
    """

    task: str
    agents: frozenset[Agent]
    occupies: frozenset[Agent]
    objects: frozenset[str]
    segments: tuple[TimedSegment, ...]

    @property
    def start(self) -> float:
        """Its sequential start [s]."""
        return self.segments[0].start

    @property
    def duration(self) -> float:
        """Its length [s]."""
        return self.segments[-1].end - self.segments[0].start

    def segment_at(self, local: float) -> TimedSegment:
        """The segment running ``local`` seconds after the block starts."""
        t = self.start + local
        for seg in self.segments:
            if t <= seg.end:
                return seg
        return self.segments[-1]


def blocks_of(plan: Plan, problem: Problem) -> list[Block] | None:
    """The plan's tasks as blocks, in sequential order; ``None`` when a task's
    segments are not contiguous (then the plan stays sequential)."""
    runs: list[list[TimedSegment]] = []
    for seg in plan.segments:
        if runs and runs[-1][0].segment.task == seg.segment.task:
            runs[-1].append(seg)
        else:
            runs.append([seg])
    if len({r[0].segment.task for r in runs}) != len(runs):
        return None
    agents = {r.task: frozenset(Agent(a) for a in r.agents.split("+")) for r in plan.schedule}
    groups = _object_groups(plan, problem)
    out = []
    for run in runs:
        task = run[0].segment.task
        occupies = agents[task].union(*(agents[c] for c in _containers(problem, task) if c in agents))
        objects = groups[problem.network.task(task).object]
        out.append(Block(task, agents[task], occupies, objects, tuple(run)))
    return out


def _containers(problem: Problem, task: str) -> tuple[str, ...]:
    return tuple(r.first for r in problem.network.of_kind(RelationKind.CONCURRENCE) if r.second == task)


def _object_groups(plan: Plan, problem: Problem) -> dict[str, frozenset[str]]:
    """Each object's group: the objects linked to it by resting on one another, at any time."""
    pairs = {(o.name, o.rests_on) for o in problem.objects if o.rests_on is not None}
    for seg in plan.segments:
        pairs.update(seg.segment.state.supports)
    group = {o.name: {o.name} for o in problem.objects}
    for a, b in pairs:
        merged = group[a] | group[b]
        for name in merged:
            group[name] = merged
    return {name: frozenset(g) for name, g in group.items()}


def _related(problem: Problem, a: str, b: str) -> bool:
    return any({r.first, r.second} == {a, b} for r in problem.network.relations)


def conflicts(problem: Problem, a: Block, b: Block) -> bool:
    """True when ``b`` may not overlap ``a`` (see the module docstring)."""
    return bool(
        a.occupies & b.occupies
        or Agent.BASE in a.agents | b.agents
        or a.objects & b.objects
        or _related(problem, a.task, b.task)
    )


@dataclass(frozen=True, eq=False)
class Placed:
    """A block at its new start [s]."""

    block: Block
    start: float

    @property
    def end(self) -> float:
        """Its new end [s]."""
        return self.start + self.block.duration


def state_at(placed: Placed, t: float) -> WorldState:
    """The block's world during its segment running at ``t`` [s]."""
    return placed.block.segment_at(t - placed.start).segment.state


def state_after(placed: Placed, t: float) -> WorldState:
    """The block's world from instant ``t`` on: its last segment that has started by ``t``."""
    state = placed.block.segments[0].segment.state
    for seg in placed.block.segments:
        if placed.start + seg.start - placed.block.start <= t + 1e-9:
            state = seg.segment.state
    return state
