"""The Table II runner on tiny settings: every plan validated, the oracle plans full's assignment."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import pytest

from bmmplan.bench import runner
from bmmplan.bench.runner import BenchSettings, Outcome, RunRecord, run_bench, run_one
from bmmplan.errors import BmmplanError, ProblemError
from bmmplan.problem.loading import load_problem
from bmmplan.problem.model import Problem, TaskNetwork
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_path
from bmmplan.search_setup import Mode
from bmmplan.validation.report import ValidationReport, ValidationStatus, Violation

# t_max far above what the searches need (seconds): they end when they have their plans, and
# a busy machine, which stretches wall time (the search's clock), cannot turn one into a timeout
NO_LIMIT = 1800.0
TINY = BenchSettings(
    scenarios=("attach_board",), seeds=1, time_limit=NO_LIMIT, modes=(Mode.FULL, Mode.ORACLE)
)


@pytest.fixture(scope="module")
def records(robot: Robot) -> tuple[RunRecord, ...]:
    """Full and oracle on attach_board, seed 0."""
    seen: list[RunRecord] = []
    result = run_bench(TINY, robot, progress=seen.append)
    assert list(result.records) == seen
    return result.records


@pytest.fixture(scope="module")
def one_pick() -> Problem:
    """attach_board cut down to its first task, so that the baseline finishes in seconds."""
    board = load_problem(scenario_path("attach_board"))
    return replace(board, network=TaskNetwork((board.network.task("pick_part"),), ()))


def test_full_and_oracle_solve_with_valid_plans(records: tuple[RunRecord, ...]) -> None:
    """Both runs solve, their plans pass the validator, and the oracle planned full's final assignment."""
    full, oracle = records
    assert (full.mode, oracle.mode) == ("full", "oracle")
    assert full.outcome is Outcome.SOLVED and oracle.outcome is Outcome.SOLVED
    assert oracle.assignment == full.assignment and len(full.assignment) == 4
    for r in records:
        assert 0 < r.time_s <= r.elapsed_s <= r.time_limit_s
        assert r.counts["planner_calls"] >= 1 and r.counts["ik_calls"] >= 1
        assert r.cost_s is not None and r.cost_s > 0 and r.validation_s > 0
        assert r.lower_bound_s is not None and 0 < r.lower_bound_s <= r.cost_s
    # full mode improves its first plan (by default), the oracle plans only the final assignment
    assert full.first_cost_s is not None and full.cost_s is not None and full.cost_s <= full.first_cost_s
    assert oracle.first_cost_s == oracle.cost_s


def test_baseline_runs_without_capability_map(one_pick: Problem, robot: Robot) -> None:
    """The baseline on the same code path solves, validated, with no capability-map queries."""
    record = run_one(one_pick, robot, Mode.BASELINE, 0, BenchSettings(baseline_time_limit=NO_LIMIT))
    assert record.outcome is Outcome.SOLVED and record.time_limit_s == NO_LIMIT
    assert record.counts["capmap_queries"] == 0 and record.counts["planner_calls"] >= 1


def test_a_plan_the_validator_rejects_is_not_solved(
    one_pick: Problem, robot: Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    """An invalid plan counts as not solved: time = the limit, its violations kept in the record."""

    def reject(*args: Any, **kwargs: Any) -> ValidationReport:
        bad = Violation("collision", 1.0, "left_link_5 hits table")
        return ValidationReport(ValidationStatus.INVALID, (bad,), ("collision",), (), 1, 1, 0.0)

    monkeypatch.setattr(runner, "validate", reject)
    record = run_one(one_pick, robot, Mode.FULL, 0, BenchSettings(time_limit=NO_LIMIT))
    assert record.outcome is Outcome.INVALID and not record.solved
    assert record.time_s == NO_LIMIT and record.search_status == "solved"
    assert record.violations == ("collision at 1.000 s: left_link_5 hits table",)


def test_unsolved_runs_count_with_their_limit(one_pick: Problem, robot: Robot) -> None:
    """A search that ends without a plan is unsolved and its time is the limit, whatever it took."""
    unreachable = replace(
        one_pick.network.tasks[0],
        post=tuple(replace(p, position=(9.0, 9.0, 5.0)) for p in one_pick.network.tasks[0].post),
    )
    problem = replace(one_pick, network=TaskNetwork((unreachable,), ()))
    # a limit no busy machine reaches: the spatial checks prune every branch and the search ends
    record = run_one(problem, robot, Mode.FULL, 0, BenchSettings(time_limit=600))
    assert record.outcome is Outcome.UNSOLVED and record.time_s == 600 and record.cost_s is None
    assert record.search_status == "infeasible" and record.elapsed_s < 600


def test_bad_settings_are_rejected() -> None:
    """No seeds, a non-positive limit, oracle without full, an unknown scenario: errors naming them."""
    with pytest.raises(BmmplanError, match="seeds"):
        BenchSettings(seeds=0)
    with pytest.raises(BmmplanError, match="seeds"):
        BenchSettings(first_seed=-1)
    with pytest.raises(BmmplanError, match="time limits"):
        BenchSettings(baseline_time_limit=0)
    with pytest.raises(BmmplanError, match="oracle"):
        BenchSettings(modes=(Mode.ORACLE,))
    with pytest.raises(ProblemError, match="attach_board"):
        BenchSettings(scenarios=("attach_bored",)).names()


def test_the_seeds_start_at_first_seed(monkeypatch: pytest.MonkeyPatch, robot: Robot) -> None:
    """``first_seed`` K runs seeds K..K+N-1 (later seeds of a benchmark run apart, then merged)."""
    seen: list[int] = []

    def fake(
        problem: Problem, rob: Robot, mode: Mode, seed: int, settings: BenchSettings, pairs: Any = ()
    ) -> RunRecord:
        seen.append(seed)
        return RunRecord(
            problem.name, mode.value, seed, Outcome.UNSOLVED, 1.0, 1.0, 0.0, 0.0, 0.0, "timeout", None, (), ()
        )

    monkeypatch.setattr(runner, "run_one", fake)
    settings = BenchSettings(scenarios=("attach_board",), seeds=2, first_seed=5, modes=(Mode.FULL,))
    result = run_bench(settings, robot)
    assert seen == [5, 6] and [r.seed for r in result.records] == [5, 6]
