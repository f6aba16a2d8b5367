"""The checks before the search name the cause of an infeasible problem: a grasp inside a
support, a pose out of every arm's reach, a concurrence without enough arms."""

from __future__ import annotations

import copy
import math
from typing import Any

import pytest
import yaml

from bmmplan.api import solve
from bmmplan.problem.loading import load_problem, problem_from_dict
from bmmplan.problem.precheck import precheck
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_names, scenario_path
from bmmplan.search_result import SearchStatus
from bmmplan.search_setup import SearchSettings


@pytest.fixture(scope="module")
def board_data() -> dict[str, Any]:
    """attach_board as plain data (copy before changing it)."""
    return yaml.safe_load(scenario_path("attach_board").read_text())


def _changed(data: dict[str, Any]) -> dict[str, Any]:
    return copy.deepcopy(data)


def _item(items: list[dict[str, Any]], name: str) -> dict[str, Any]:
    return next(i for i in items if i["name"] == name)


@pytest.mark.parametrize("name", sorted(scenario_names()))
def test_the_built_in_scenarios_have_no_fatal_finding(name: str, robot: Robot) -> None:
    """Every built-in scenario passes the pre-check (nothing is wrongly called infeasible)."""
    assert not [f for f in precheck(load_problem(scenario_path(name)), robot) if f.fatal]


def test_a_grasp_7_mm_inside_the_table_is_named_with_its_task_grasp_and_pair(
    board_data: dict[str, Any], robot: Robot
) -> None:
    """The drill's only grasp moved 15 mm down puts the gripper 7 mm into the table: the
    finding names pick_tool, the grasp, the gripper link and the table, and the search
    ends at once, infeasible, with that cause first in its report."""
    data = _changed(board_data)
    drill = _item(data["objects"], "drill")
    drill["grasps"] = [{"name": "low", "pose": [-0.015, 0.0, -0.03, 0.0, -math.pi / 2, 0.0]}]
    problem = problem_from_dict(data, "<low grasp>")
    fatal = [f for f in precheck(problem, robot) if f.fatal]
    assert len(fatal) == 1 and fatal[0].check == "grasp-collision" and fatal[0].task == "pick_tool"
    assert "grasp low" in fatal[0].message and "inside table" in fatal[0].message
    assert "7 mm" in fatal[0].message
    result = solve(problem, SearchSettings(seed=0, time_limit=60), robot=robot)
    # "at once" by what the search did, not by a wall clock a busy machine stretches
    assert result.status is SearchStatus.INFEASIBLE and result.stats["trees_built"] == 0
    assert result.stats["planner_calls"] == 0 and result.stats["spatial_checks"] == 0
    assert result.report is not None and result.report.lines()[0].startswith("cause: pick_tool: ")
    assert "grasp low" in result.report.lines()[0]


def test_one_grasp_inside_a_support_is_a_warning_when_another_is_free(
    board_data: dict[str, Any], robot: Robot
) -> None:
    """A bad grasp next to a good one is reported (task, grasp, pair) but is not fatal."""
    data = _changed(board_data)
    drill = _item(data["objects"], "drill")
    drill["grasps"].append({"name": "low", "pose": [-0.03, 0.0, -0.03, 0.0, -math.pi / 2, 0.0]})
    found = precheck(problem_from_dict(data, "<one low grasp>"), robot)
    assert found and not any(f.fatal for f in found)
    assert {(f.task, f.details["grasp"], tuple(f.details["pair"])) for f in found} >= {
        ("pick_tool", "low", ("left_gripper", "table")),
        ("pick_tool", "low", ("right_gripper", "table")),
    }


def test_a_pose_above_every_reach_says_where_and_how_far(board_data: dict[str, Any], robot: Robot) -> None:
    """A hold pose 2.6 m up is out of reach: the finding gives its place, the gripper's
    height and how far above the highest reach it is (about 0.35 m for bmm17)."""
    data = _changed(board_data)
    hold = _item(data["tasks"], "hold_part")
    hold["post"] = [[1.5, 1.987, 2.6, 1.570796, 0.0, 0.0]]
    fatal = [f for f in precheck(problem_from_dict(data, "<high>"), robot) if f.fatal]
    assert len(fatal) == 1 and fatal[0].check == "out-of-reach" and fatal[0].task == "hold_part"
    assert "(1.50, 1.99, 2.60)" in fatal[0].message and "above" in fatal[0].message
    assert fatal[0].details["distance"] == pytest.approx(fatal[0].details["z"] - fatal[0].details["limit"])
    assert 0.2 < fatal[0].details["distance"] < 0.5


def test_a_concurrence_that_needs_the_only_arm_twice_is_named(
    board_data: dict[str, Any], robot: Robot
) -> None:
    """Board and drill grasped by the left arm only: holding the board while drilling
    (the concurrence) cannot be done, and the finding names that relation."""
    data = _changed(board_data)
    for obj in data["objects"]:
        for grasp in obj["grasps"]:
            grasp["arm"] = "left"
    fatal = [f for f in precheck(problem_from_dict(data, "<left only>"), robot) if f.fatal]
    assert [f.check for f in fatal] == ["concurrence"]
    assert "hold_part contains attach_part" in fatal[0].message and "relations[2]" in fatal[0].message
    assert "only by left" in fatal[0].message


def test_a_post_pose_7_mm_inside_the_wall_is_named(board_data: dict[str, Any], robot: Robot) -> None:
    """The board held 1 cm closer to the wall goes 7 mm into it: a fatal finding names
    hold_part, the pose, the board and the wall."""
    data = _changed(board_data)
    _item(data["tasks"], "hold_part")["post"] = [[1.5, 1.997, 1.05, 1.570796, 0.0, 0.0]]
    fatal = [f for f in precheck(problem_from_dict(data, "<in the wall>"), robot) if f.fatal]
    inside = [f for f in fatal if f.check == "object-collision"]
    assert len(inside) == 1 and inside[0].task == "hold_part"
    assert inside[0].details["pair"] == ["board", "wall"]
    assert "7 mm inside wall" in inside[0].message and "post pose 0 (1.50, 2.00, 1.05)" in inside[0].message
