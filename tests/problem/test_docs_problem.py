"""The full example of docs/problem-format.md loads, has the windows the page states, and fits bmm17."""

from __future__ import annotations

import re
from pathlib import Path

from bmmplan.problem import check_against_robot, load_problem, load_problem_text, temporal_windows
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_path

DOC = Path(__file__).resolve().parents[2] / "docs" / "problem-format.md"


def full_example() -> str:
    """The first YAML block of the page that holds a whole problem."""
    blocks = re.findall(r"```yaml\n(.*?)```", DOC.read_text(), flags=re.S)
    return next(b for b in blocks if b.startswith("name: format_tour"))


def test_full_example_loads_with_the_stated_windows(robot: Robot) -> None:
    """The documented example is a valid problem whose windows are those the page lists."""
    problem = load_problem_text(full_example(), str(DOC))
    check_against_robot(problem, robot)
    windows = [set(w.tasks) for w in temporal_windows(problem.network)]
    assert windows == [
        {"carry_tray", "pick_peg"},
        {"pick_board"},
        {"hold_board", "insert_peg"},
        {"keep_board"},
    ]
    kinds = {t.motion.value for t in problem.network.tasks}
    assert kinds == {"free", "linear", "still", "keyframes"}


def test_handover_example_is_the_built_in_scenario(robot: Robot) -> None:
    """The page's hand-over example loads, fits bmm17, and has the scenario's tasks and relations."""
    blocks = re.findall(r"```yaml\n(.*?)```", DOC.read_text(), flags=re.S)
    text = next(b for b in blocks if b.startswith("name: handover_tour"))
    problem = load_problem_text(text, str(DOC))
    check_against_robot(problem, robot)
    scenario = load_problem(scenario_path("handover_tool"))
    assert problem.network == scenario.network
    assert problem.objects == scenario.objects
