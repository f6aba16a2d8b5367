"""The Table II benchmark and its ablation: every mode on the same scenarios and seeds, in one run.

For every scenario and seed the runner searches in full mode, then plans full
mode's final assignment in oracle mode, then searches in each ablation mode
(no-spatial, no-caching, no-rules, baseline; see
:class:`~bmmplan.search_setup.Techniques`), and checks every plan with the
independent validator. A plan the validator rejects counts as not solved. Runs
are interleaved by seed, so a change of machine load during the benchmark
touches every mode alike.
"""

from __future__ import annotations

import enum
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from bmmplan.assignment.spatial import SpatialSettings
from bmmplan.errors import BmmplanError
from bmmplan.problem.loading import load_problem
from bmmplan.problem.model import Problem
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_names, scenario_path
from bmmplan.search import TwoLayerSearch
from bmmplan.search_result import SearchResult
from bmmplan.search_setup import Mode, SearchSettings
from bmmplan.solution import solution_dict
from bmmplan.validation import validate

logger = logging.getLogger(__name__)

# the order of the runs of one seed
MODES = (Mode.FULL, Mode.ORACLE, Mode.NO_SPATIAL, Mode.NO_CACHING, Mode.NO_RULES, Mode.BASELINE)
ABLATIONS = frozenset(MODES) - {Mode.FULL, Mode.ORACLE}  # modes that run under the ablation limit
MAX_VIOLATIONS = 5  # violation messages kept per run


class Outcome(enum.Enum):
    """How one benchmark run ended."""

    SOLVED = "solved"  # a plan that passed the validator
    INVALID = "invalid"  # a plan the validator rejected: not solved
    UNSOLVED = "unsolved"  # no plan (infeasible, or the time limit came first)


@dataclass(frozen=True)
class BenchSettings:
    """Settings of a Table II benchmark.

    Attributes:
        scenarios: built-in scenario names (empty: every built-in scenario).
        seeds: number of seeds, ``first_seed`` .. ``first_seed + seeds - 1``, the same for every mode.
        first_seed: the first seed (a benchmark's later seeds can run apart and be merged).
        time_limit: t_max of full and oracle runs [s].
        baseline_time_limit: t_max of the ablation runs (baseline, no-spatial,
            no-caching, no-rules) [s], large so that they finish where they can.
        use_capability_map: full and oracle query the capability maps.
        modes: the modes to run; oracle needs full (it plans full's assignment).
        improve_time: full mode's improvement after its first plan [s] (``None``: the
            default of ``bmmplan solve``, :func:`~bmmplan.search_setup.auto_improve_time`;
            0: none). The other modes stop at their first plan: the table compares the
            time to it.
        improve_assignments: instead, a count of assignments (see :class:`SearchSettings`).

    Raises:
        BmmplanError: no seeds, a non-positive limit, or oracle without full.
    """

    scenarios: tuple[str, ...] = ()
    seeds: int = 3
    first_seed: int = 0
    time_limit: float = 60.0
    baseline_time_limit: float = 300.0
    use_capability_map: bool = True
    modes: tuple[Mode, ...] = MODES
    improve_time: float | None = None
    improve_assignments: int = 0

    def __post_init__(self) -> None:
        if self.seeds < 1 or self.first_seed < 0:
            raise BmmplanError(
                f"seeds: expected at least 1 from seed 0 on, got {self.seeds} from {self.first_seed}"
            )
        if (self.improve_time is not None and not self.improve_time >= 0) or self.improve_assignments < 0:
            raise BmmplanError(
                f"improvement: expected seconds and a count >= 0, got {self.improve_time} "
                f"and {self.improve_assignments}"
            )
        if min(self.time_limit, self.baseline_time_limit) <= 0:
            raise BmmplanError(
                f"time limits: expected positive seconds, got {self.time_limit} and {self.baseline_time_limit}"
            )
        if Mode.ORACLE in self.modes and Mode.FULL not in self.modes:
            raise BmmplanError("modes: oracle plans full mode's assignment, so it needs full too")

    def limit(self, mode: Mode) -> float:
        """The time limit of a mode [s]."""
        return self.baseline_time_limit if mode in ABLATIONS else self.time_limit

    def names(self) -> tuple[str, ...]:
        """The scenarios to run.

        Raises:
            ProblemError: an unknown scenario name (the message lists the built-ins).
        """
        names = self.scenarios or scenario_names()
        for name in names:
            scenario_path(name)
        return names


@dataclass(frozen=True)
class RunRecord:
    """One search of one scenario, mode and seed.

    Attributes:
        scenario: the scenario's name.
        mode: the mode's name (``full``, ``oracle``, ``baseline``, ``no-spatial``, ...).
        seed: the search's seed.
        outcome: solved (a valid plan), invalid or unsolved.
        time_s: time to the first valid plan on the search's clock [s]; the
            time limit when the run did not solve.
        time_limit_s: the run's t_max [s].
        setup_s: building the search (capability maps read, IK solvers) [s].
        elapsed_s: the search's wall time [s].
        validation_s: the validator's wall time [s] (0 without a plan).
        search_status: the search's own status (solved, infeasible, timeout).
        cost_s: the plan's execution time [s] (``None`` without a plan): the final
            plan, after the improvement (full mode).
        lower_bound_s: the lower bound on its execution time [s] (docs/solution-format.md).
        first_cost_s: the first plan's execution time [s].
        first_lower_bound_s: the lower bound on the first plan's [s].
        assignment: (task, agent set) pairs of the plan, sorted by task.
        violations: the first violation messages of an invalid plan.
        counts: planner calls, IK calls and the other counts of the search.
        cpu_s: the search's CPU time to the first valid plan [s] (other processes
            on a busy machine inflate ``time_s``, not this); its whole CPU time
            when the run did not solve.
    """

    scenario: str
    mode: str
    seed: int
    outcome: Outcome
    time_s: float
    time_limit_s: float
    setup_s: float
    elapsed_s: float
    validation_s: float
    search_status: str
    cost_s: float | None
    assignment: tuple[tuple[str, str], ...]
    violations: tuple[str, ...]
    counts: dict[str, int] = field(default_factory=dict)
    cpu_s: float = 0.0
    lower_bound_s: float | None = None
    first_cost_s: float | None = None
    first_lower_bound_s: float | None = None

    @property
    def bound_ratio(self) -> float | None:
        """The final plan's execution time over its lower bound."""
        return _over(self.cost_s, self.lower_bound_s)

    @property
    def first_bound_ratio(self) -> float | None:
        """The first plan's execution time over its lower bound."""
        return _over(self.first_cost_s, self.first_lower_bound_s)

    @property
    def solved(self) -> bool:
        """True when the run found a valid plan."""
        return self.outcome is Outcome.SOLVED

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON data."""
        out = {k: getattr(self, k) for k in self.__dataclass_fields__}
        out["outcome"] = self.outcome.value
        out["assignment"] = dict(self.assignment)
        out["violations"] = list(self.violations)
        out["bound_ratio"] = self.bound_ratio
        out["first_bound_ratio"] = self.first_bound_ratio
        return out


def _over(a: float | None, b: float | None) -> float | None:
    return a / b if a is not None and b else None


@dataclass(frozen=True)
class BenchResult:
    """Every run of one benchmark.

    Attributes:
        settings: what was run.
        records: one per scenario, seed and mode, in run order.
        wall_s: the whole benchmark's wall time [s].
    """

    settings: BenchSettings
    records: tuple[RunRecord, ...]
    wall_s: float

    def runs(self, scenario: str, mode: str) -> tuple[RunRecord, ...]:
        """The runs of one scenario in one mode, by seed."""
        return tuple(r for r in self.records if r.scenario == scenario and r.mode == mode)


COUNT_KEYS = (
    "planner_calls",
    "p2p_calls",
    "p2p_failed",
    "constrained_calls",
    "ik_calls",
    "capmap_queries",
    "spatial_checks",
    "nodes_generated",
    "branches",
    "cache_hits",
    "windows_planned",
    "windows_failed",
    "restarts",
)


def run_one(
    problem: Problem,
    robot: Robot,
    mode: Mode,
    seed: int,
    settings: BenchSettings,
    assignment: tuple[tuple[str, str], ...] = (),
) -> RunRecord:
    """Search once and validate the plan.

    Args:
        problem: the problem.
        robot: its robot.
        mode: the search mode.
        seed: the search's seed.
        settings: limits and spatial settings.
        assignment: for the oracle, the (task, agent set) pairs to plan.
    """
    full = mode is Mode.FULL
    search_settings = SearchSettings(
        mode=mode,
        time_limit=settings.limit(mode),
        improve_time=settings.improve_time if full else 0.0,
        improve_assignments=settings.improve_assignments if full else 0,
        seed=seed,
        assignment=assignment,
        spatial=SpatialSettings(use_capability_map=settings.use_capability_map),
    )
    t0 = time.perf_counter()
    search = TwoLayerSearch(problem, robot, search_settings)
    setup = time.perf_counter() - t0
    result = search.run()
    return _record(problem, robot, mode, seed, search_settings.time_limit, setup, result)


def _record(
    problem: Problem, robot: Robot, mode: Mode, seed: int, limit: float, setup: float, result: SearchResult
) -> RunRecord:
    outcome, check_s, cost = Outcome.UNSOLVED, 0.0, None
    violations: tuple[str, ...] = ()
    pairs: tuple[tuple[str, str], ...] = ()
    if result.plan is not None:
        t0 = time.perf_counter()
        report = validate(solution_dict(result, problem, robot, mode.value, seed), problem, robot=robot)
        check_s = time.perf_counter() - t0
        outcome = Outcome.SOLVED if report.valid else Outcome.INVALID
        violations = tuple(f"{v.check} at {v.time:.3f} s: {v.message}" for v in report.violations)
        pairs = tuple(sorted(result.plan.assignment().items()))
        cost = result.plan.cost
    solved = outcome is Outcome.SOLVED and result.first_plan_s is not None
    return RunRecord(
        scenario=problem.name,
        mode=mode.value,
        seed=seed,
        outcome=outcome,
        time_s=float(result.first_plan_s) if solved and result.first_plan_s is not None else limit,
        time_limit_s=limit,
        setup_s=setup,
        elapsed_s=result.elapsed_s,
        validation_s=check_s,
        search_status=result.status.value,
        cost_s=cost,
        assignment=pairs,
        violations=violations[:MAX_VIOLATIONS],
        counts={k: int(result.stats.get(k, 0)) for k in COUNT_KEYS},
        cpu_s=float(result.first_plan_cpu_s)
        if solved and result.first_plan_cpu_s is not None
        else result.cpu_s,
        lower_bound_s=result.bound.value if result.bound is not None and cost is not None else None,
        first_cost_s=result.first_plan.cost if result.first_plan is not None and cost is not None else None,
        first_lower_bound_s=result.first_bound.value
        if result.first_bound is not None and cost is not None
        else None,
    )


def run_bench(
    settings: BenchSettings,
    robot: Robot | None = None,
    progress: Callable[[RunRecord], None] | None = None,
) -> BenchResult:
    """Run every scenario, seed and mode of the benchmark.

    Args:
        settings: scenarios, seeds, limits, modes.
        robot: the robot (default: the built-in bmm17).
        progress: called after each run with its record.

    Raises:
        ProblemError: an unknown scenario or an invalid scenario file.
    """
    report = progress or (lambda record: None)
    rob = robot or Robot.builtin("bmm17")
    t0 = time.perf_counter()
    records: list[RunRecord] = []
    for name in settings.names():
        problem = load_problem(scenario_path(name))
        for seed in range(settings.first_seed, settings.first_seed + settings.seeds):
            full: RunRecord | None = None
            for mode in (m for m in MODES if m in settings.modes):
                pairs = () if full is None else full.assignment
                if mode is Mode.ORACLE and not pairs:
                    record = _no_assignment(name, seed, settings)
                else:
                    record = run_one(problem, rob, mode, seed, settings, pairs)
                if mode is Mode.FULL:
                    full = record
                logger.info(
                    "%s %s seed %d: %s in %.2f s", name, mode.value, seed, record.outcome.value, record.time_s
                )
                records.append(record)
                report(record)
    return BenchResult(settings, tuple(records), time.perf_counter() - t0)


def _no_assignment(name: str, seed: int, settings: BenchSettings) -> RunRecord:
    """The oracle's record when full mode found no plan to give it."""
    return RunRecord(
        scenario=name,
        mode=Mode.ORACLE.value,
        seed=seed,
        outcome=Outcome.UNSOLVED,
        time_s=settings.time_limit,
        time_limit_s=settings.time_limit,
        setup_s=0.0,
        elapsed_s=0.0,
        validation_s=0.0,
        search_status="no assignment (full mode found no plan)",
        cost_s=None,
        assignment=(),
        violations=(),
    )
