"""Every built-in scenario solves in full mode, and its plan passes the independent validator."""

from __future__ import annotations

import runpy
import sys
from pathlib import Path

import pytest

from bmmplan.api import solve
from bmmplan.problem.loading import load_problem
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_description, scenario_names, scenario_path
from bmmplan.search_setup import SearchSettings
from bmmplan.solution import solution_dict
from bmmplan.validation import validate

# t_max far above what the search needs: it ends when it finds its plan, and a
# busy machine (which stretches wall time, the search's clock) cannot make it fail
NO_LIMIT = 1800.0

PAPER = {"attach_board": 4, "long_part": 8, "rod_from_box": 5, "box_assembly": 12}


def test_the_papers_scenarios_are_built_in() -> None:
    """The four scenarios are there, with the paper's numbers of subtasks and a description."""
    assert set(PAPER) <= set(scenario_names())
    for name, count in PAPER.items():
        assert len(load_problem(scenario_path(name)).network.tasks) == count
        assert scenario_description(name)


@pytest.mark.parametrize("name", sorted(PAPER))
def test_scenario_solves_with_a_valid_plan(name: str, robot: Robot) -> None:
    """Full mode finds a plan for the scenario, every task is assigned, and validate finds nothing."""
    problem = load_problem(scenario_path(name))
    result = solve(problem, SearchSettings(seed=0, time_limit=NO_LIMIT), robot=robot)
    assert result.plan is not None, result.report.lines() if result.report else result.status
    assert set(result.plan.assignment()) == set(problem.network.names)
    data = solution_dict(result, problem, robot, "full", 0)
    report = validate(data, problem, robot=robot)
    assert report.valid, [str(v) for v in report.violations]
    # the lower bound on the execution time is one: no plan is shorter than it
    assert result.bound is not None and 0.0 < result.bound.value <= result.plan.cost
    assert data["lower_bound_s"] == result.bound.value and data["bound_ratio"] >= 1.0
    pruned = result.stats["nodes_pruned"]
    assert any(pruned.get(rule, 0) for rule in ("capability-map", "ik", "collision", "constrained")), (
        "the scenario should make the spatial check prune something"
    )


def test_example_script_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """examples/solve_scenario.py solves attach_board headless and writes the solution files."""
    script = Path(__file__).resolve().parents[1] / "examples" / "solve_scenario.py"
    monkeypatch.setattr(sys, "argv", [str(script), "--out", str(tmp_path), "--headless"])
    with pytest.raises(SystemExit) as exit_info:
        runpy.run_path(str(script), run_name="__main__")
    assert exit_info.value.code == 0
    assert (tmp_path / "solution.json").is_file() and (tmp_path / "trajectory.csv").is_file()
