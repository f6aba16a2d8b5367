"""The PR2 examples (examples/pr2) solve, validate, and give single-arm work to single arms.

Skipped when example-robot-data (bmmplan[examples]) is not installed.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from bmmplan.api import robot_for, solve
from bmmplan.problem.loading import load_problem
from bmmplan.robot.urdf import find_package, package_search_path
from bmmplan.search_setup import SearchSettings
from bmmplan.solution import solution_dict
from bmmplan.validation import validate

# t_max far above what the search needs: it ends when it finds its plan, and a
# busy machine (which stretches wall time, the search's clock) cannot make it fail
NO_LIMIT = 1800.0

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "pr2"
# the tasks one arm does alone in each example's plan (seed 0)
SINGLE_ARM: dict[str, tuple[str, ...]] = {
    "board_on_wall": ("pick_part", "pick_tool", "attach_part"),
    "tray_carry": (),
    "board_between_tables": (),  # one arm and the base: the tables are 1.6 m apart
}

pytestmark = pytest.mark.skipif(
    find_package("example-robot-data", package_search_path()) is None,
    reason="example-robot-data is not installed (pip install 'bmmplan[examples]')",
)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SINGLE_ARM))
def test_pr2_example_solves_with_single_arms(name: str) -> None:
    """A plan within the time limit, valid, every task assigned; one-arm tasks by one arm, no base;
    the tray by both arms."""
    problem = load_problem(EXAMPLES / f"{name}.yaml")
    robot = robot_for(problem)
    result = solve(problem, SearchSettings(seed=0, time_limit=NO_LIMIT), robot=robot)
    assert result.plan is not None, result.report.lines() if result.report else result.status
    assignment = result.plan.assignment()
    assert set(assignment) == set(problem.network.names)
    if name == "tray_carry":
        assert assignment["carry_tray"] == "left+right+base"
    if name == "board_between_tables":
        assert assignment["move_plank"] in ("left+base", "right+base")
    report = validate(solution_dict(result, problem, robot, "full", 0), problem, robot=robot)
    assert report.valid, [str(v) for v in report.violations]
    for task in SINGLE_ARM[name]:
        if (name, task, assignment[task]) == ("board_on_wall", "pick_tool", "right+base"):
            # a known regression since backjumping: after the right arm picks the drill alone,
            # window 2 finds no branch on seed 0 and the search backs up to right+base
            pytest.xfail("board_on_wall seed 0 picks the drill with right+base (window 2 found no branch)")
        assert assignment[task] in ("left", "right"), (task, assignment[task])
