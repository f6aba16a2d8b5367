"""Hand-overs: one arm passes a held object to the other, end to end, and the validator's view of it."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest

from bmmplan.api import solve
from bmmplan.problem.loading import dump, load_problem, load_problem_text, problem_from_dict
from bmmplan.problem.model import MotionKind, Problem
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_path
from bmmplan.search_result import SearchResult
from bmmplan.search_setup import SearchSettings
from bmmplan.solution import solution_dict
from bmmplan.validation import validate

# t_max far above what the search needs: it ends when it finds its plan, and a
# busy machine (which stretches wall time, the search's clock) cannot make it fail
NO_LIMIT = 1800.0


@pytest.fixture(scope="module")
def problem() -> Problem:
    """The built-in hand-over scenario."""
    return load_problem(scenario_path("handover_tool"))


@pytest.fixture(scope="module")
def solved(problem: Problem, robot: Robot) -> tuple[SearchResult, dict[str, Any]]:
    """Its plan (seed 0) and solution file content."""
    result = solve(problem, SearchSettings(seed=0, time_limit=NO_LIMIT), robot=robot)
    assert result.plan is not None, result.report.lines() if result.report else result.status
    return result, solution_dict(result, problem, robot, "full", 0)


def test_a_handover_task_takes_both_arms_and_may_leave_its_pose_to_the_planner(problem: Problem) -> None:
    """motion: handover loads with two arms and no post poses, and dumps back to the same problem."""
    task = problem.network.task("pass_tool")
    assert task.motion is MotionKind.HANDOVER
    assert task.agent_count == 2 and task.post == ()
    assert problem_from_dict(dump(problem), problem.source) == problem


def test_the_handover_scenario_solves_with_a_valid_plan(
    solved: tuple[SearchResult, dict[str, Any]], problem: Problem, robot: Robot
) -> None:
    """The tool goes from the left arm to the right one and the independent validator finds nothing."""
    result, data = solved
    report = validate(data, problem, robot=robot)
    assert report.valid, [str(v) for v in report.violations]
    agents = {r.task: r.agents for r in result.plan.schedule}  # type: ignore[union-attr]
    assert agents == {"pick_tool": "left", "pass_tool": "left+right", "place_tool": "right"}


def test_the_handover_is_a_grasp_by_one_arm_and_a_release_by_the_other_at_one_pose(
    solved: tuple[SearchResult, dict[str, Any]], robot: Robot
) -> None:
    """Both arms move in, the right approaches and closes, both hold it for an instant, the left
    opens and retreats; the base stands still and the hands do not cross."""
    _, data = solved
    segments = [s for s in data["segments"] if s["task"] == "pass_tool"]
    kinds = [(s["kind"], s["agents"]) for s in segments]
    assert kinds == [
        ("transit", "left+right"),
        ("approach", "right"),
        ("carry", "left+right"),
        ("retreat", "left"),
    ]
    holders = [sorted(h["holders"]) for s in segments for h in s["held"] if h["object"] == "tool"]
    assert holders == [["left"], ["left"], ["left", "right"], ["right"]]
    names = data["joint_names"]
    traj = np.asarray(data["trajectory"]["positions"], dtype=float)
    times = np.asarray(data["trajectory"]["times"], dtype=float)
    base = [names.index(n) for n in ("base_x", "base_y", "base_yaw")]
    assert np.ptp(traj[:, base], axis=0).max() < 1e-9
    grasp = next(e for e in data["events"] if e["type"] == "grasp" and e["arms"] == ["right"])
    q = traj[int(np.argmin(np.abs(times - grasp["time"])))]
    left = robot.ee_pose(q, Agent.LEFT).translation
    right = robot.ee_pose(q, Agent.RIGHT).translation
    assert left[1] > right[1]  # the base faces +x: the left hand is the one at larger y


def test_the_validator_rejects_a_handover_in_which_no_instant_has_both_hands_on(
    solved: tuple[SearchResult, dict[str, Any]], problem: Problem, robot: Robot
) -> None:
    """With the instant both arms hold the tool edited out, the 'handover' check names the task."""
    _, data = solved
    bad = copy.deepcopy(data)
    for seg in bad["segments"]:
        for held in seg["held"]:
            if seg["task"] == "pass_tool" and len(held["holders"]) == 2:
                held["holders"] = ["left"]
    report = validate(bad, problem, robot=robot)
    found = [v for v in report.violations if v.check == "handover"]
    assert found and "pass_tool" in found[0].message


BOTTLE = """
name: pass_bottle
scene:
  obstacles:
    - {name: left_shelf, shape: {type: box, size: [0.5, 0.4, 0.8]}, pose: [0.45, 0.85, 0.4, 0, 0, 0]}
    - {name: right_rack, shape: {type: box, size: [0.5, 0.4, 0.7]}, pose: [0.45, -0.85, 0.35, 0, 0, 0]}
objects:
  - name: bottle
    shape: {type: cylinder, radius: 0.035, length: 0.25}
    pose: [0.4, 0.8, 0.928, 0, 0, 0]
    grasps:
      - {name: top, pose: [0.0, 0.0, 0.14, 0, 3.1415927, 0], arm: left}
      - {name: body, pose: [0.0, 0.0, 0.02, 0, 1.5707963, 0], arm: right}
tasks:
  - {name: take, object: bottle, post: [[0.4, 0.8, 1.0, 0, 0, 0]]}
  - {name: pass, object: bottle, motion: handover}
  - {name: put, object: bottle, post: [[0.4, -0.8, 0.828, 0, 0, 0]]}
relations:
  - {type: immediacy, from: take, to: pass}
  - {type: immediacy, from: pass, to: put}
"""


def test_an_upright_bottle_taken_at_its_top_is_handed_over_tipped_on_its_side(robot: Robot) -> None:
    """Both grasps lie on the bottle's axis: upright, the hands would be one above the other
    (crossed, by the hand-gap rule), so the hand-over tips it on its side; the plan is valid."""
    problem = load_problem_text(BOTTLE, "pass_bottle.yaml")
    result = solve(problem, SearchSettings(seed=0, time_limit=120), robot=robot)
    assert result.plan is not None, result.report.lines() if result.report else result.status
    data = solution_dict(result, problem, robot, "full", 0)
    report = validate(data, problem, robot=robot)
    assert report.valid, [str(v) for v in report.violations]
    grasp = next(e for e in data["events"] if e["type"] == "grasp" and e["arms"] == ["right"])
    traj = np.asarray(data["trajectory"]["positions"], dtype=float)
    q = traj[int(np.argmin(np.abs(np.asarray(data["trajectory"]["times"]) - grasp["time"])))]
    top = robot.ee_pose(q, Agent.LEFT).translation
    body = robot.ee_pose(q, Agent.RIGHT).translation
    assert abs(top[2] - body[2]) < 0.05 and top[1] - body[1] > 0.1  # side by side, not one above the other
