"""What a search returns: the plan, its statistics, and why it failed when it did."""

from __future__ import annotations

import enum
from collections import Counter, defaultdict
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from bmmplan.assignment.node import NodeStatus
from bmmplan.assignment.tree import AssignmentTree
from bmmplan.motion.bound import PlanBound
from bmmplan.plan import Plan
from bmmplan.problem.windows import Window

if TYPE_CHECKING:
    from bmmplan.search_setup import Components


class SearchStatus(enum.Enum):
    """How a search ended."""

    SOLVED = "solved"
    INFEASIBLE = "infeasible"  # every branch was pruned or failed in motion
    TIMEOUT = "timeout"  # the time limit came first


@dataclass(frozen=True)
class ProgressEvent:
    """A progress report for a live display.

    Attributes:
        kind: ``branch`` (a window's branch found), ``motion`` (a window's motion
            planned) or ``plan`` (a complete plan found).
        window: the window concerned (0-based).
        branches: complete window branches found so far.
        planner_calls: motion-planner calls so far.
        cost: the plan's execution time [s] (``plan`` events).
        best: the least execution time of the plans found so far [s] (``plan`` events).
        bound: the lower bound on the best plan's execution time [s] (``plan`` events).
    """

    kind: str
    window: int
    branches: int
    planner_calls: int
    cost: float = 0.0
    best: float = 0.0
    bound: float = 0.0


@dataclass(frozen=True)
class InfeasibilityReport:
    """Why no plan was found: per task, the agent sets tried and what stopped them."""

    tasks: dict[str, dict[str, str]]
    last_motion_failure: str
    restarts: int = 0
    causes: tuple[str, ...] = ()  # the pre-check's findings (bmmplan.problem.precheck), fatal first

    def lines(self) -> list[str]:
        """One line per cause found before the search, then per task and agent set."""
        out = [f"cause: {c}" for c in self.causes]
        if self.restarts:
            out.append(f"searched {self.restarts + 1} times, with fresh IK samples each time")
        for task, sets in self.tasks.items():
            for agents, why in sets.items():
                out.append(f"{task} with {agents}: {why}")
        if self.last_motion_failure:
            out.append(f"last motion failure: {self.last_motion_failure}")
        return out


@dataclass(frozen=True, eq=False)
class SearchResult:
    """The outcome of a search.

    Attributes:
        status: solved, infeasible or timeout.
        plan: the plan of least execution time found (``None`` when none).
        plans_found: complete plans found.
        first_plan_s: when the first plan was found, from the start [s].
        elapsed_s: the search's wall time [s].
        stats: counts and times by phase (see :func:`collect_stats`).
        trees: each window's assignment tree as the search left it (with a plan: the trees its
            branches came from, which a search again with fresh samples replaces).
        windows: the temporal windows.
        report: for a failed search, why.
        first_plan_cpu_s: the process's CPU time spent by then [s] (a measure
            that other processes on a busy machine do not inflate).
        cpu_s: the search's CPU time [s].
        bound: the lower bound on ``plan``'s execution time (``None`` without a plan).
        first_plan: the first plan found (``plan`` when the search stopped there).
        first_bound: the lower bound on the first plan's execution time.
        improve_assignments: complete assignments whose motion was planned after
            the first plan, while improving it.
    """

    status: SearchStatus
    plan: Plan | None
    plans_found: int
    first_plan_s: float | None
    elapsed_s: float
    stats: dict[str, Any]
    trees: tuple[AssignmentTree, ...]
    windows: tuple[Window, ...]
    report: InfeasibilityReport | None = None
    first_plan_cpu_s: float | None = None
    cpu_s: float = 0.0
    bound: PlanBound | None = None
    first_plan: Plan | None = None
    first_bound: PlanBound | None = None
    improve_assignments: int = 0

    @property
    def solved(self) -> bool:
        """True when a plan was found."""
        return self.plan is not None


def infeasibility_report(
    trees: list[AssignmentTree], last_motion_failure: str, restarts: int = 0, causes: tuple[str, ...] = ()
) -> InfeasibilityReport:
    """Collect every pruned or failed node's reason, first seen per task and agent set."""
    tasks: dict[str, dict[str, str]] = defaultdict(dict)
    for tree in trees:
        for node in tree.nodes:
            failed = node.status in (NodeStatus.PRUNED, NodeStatus.FAILED)
            if failed and node.task and node.agent_set and node.reason is not None:
                tasks[node.task].setdefault(node.agent_set.name, str(node.reason))
    return InfeasibilityReport(dict(tasks), last_motion_failure, restarts, causes)


def collect_stats(parts: Components, elapsed: float) -> dict[str, Any]:
    """The run's statistics: wall time by phase, calls, nodes, prunes, cache hits."""
    m = parts.motion.stats
    sp = parts.spatial.stats
    pruned: Counter[str] = Counter()
    generated = expanded = 0
    for t in parts.trees_built:
        pruned.update(t.stats.pruned)
        generated += t.stats.generated
        expanded += t.stats.expanded
    return {
        "wall_time_s": elapsed,
        "time_by_phase_s": {
            "spatial": sp.time_s,
            "motion_p2p": m.p2p_time_s,
            "timing": m.timing_time_s,
            "keyframes_in_motion": m.keyframe_time_s,
        },
        "planner_calls": m.p2p_calls + sp.follow_calls,
        "p2p_calls": m.p2p_calls,
        "p2p_failed": m.p2p_failed,
        "p2p_lifted": m.p2p_retreats,
        "p2p_widened": m.p2p_widened,
        "constrained_calls": sp.follow_calls,
        "constrained_failed": sp.outcomes.get("constrained", 0),
        "ik_calls": sp.closed_form_calls + sp.numeric_calls,
        "ik_closed_form_calls": sp.closed_form_calls,
        "ik_numeric_calls": sp.numeric_calls,
        "capmap_queries": sp.capmap_queries,
        "spatial_checks": sp.checks,
        "trees_built": len(parts.trees_built),
        "nodes_generated": generated,
        "nodes_expanded": expanded,
        "nodes_pruned": dict(pruned),
        "branches": parts.branches(),
        "windows_planned": m.windows_planned,
        "windows_failed": m.windows_failed,
        "cache_hits": m.cache_hits,
        "timing_calls": m.timing_calls,
        "timing_fallbacks": m.timing_fallbacks,
    }
