"""Free two-arm carries plan a collision-free path: a 1.0 m board from a 1.30 m cabinet to a table,
and a board carried over a partition, above the shoulders.

The straight carry from above the cabinet to above the table runs the board
through the cabinet (and the base into it), so these plans exist only if the
carry is planned; with ``base_post`` the robot must also end where it is told.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from bmmplan.api import solve
from bmmplan.assignment import carry
from bmmplan.assignment.carry import shoulder_height
from bmmplan.problem.loading import load_problem
from bmmplan.problem.model import Problem
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.search_setup import SearchSettings
from bmmplan.solution import solution_dict
from bmmplan.validation import validate

# t_max far above what the search needs: it ends when it finds its plan, and a
# busy machine (which stretches wall time, the search's clock) cannot make it fail
NO_LIMIT = 1800.0

PROBLEM = Path(__file__).parent / "data" / "board_cabinet_to_table.yaml"
BASE_POST = (-0.55, 0.62, 1.5707963)


def solved(problem: Problem, robot: Robot) -> dict[str, Any]:
    """The plan's solution file content (seed 0), after checking that the validator finds nothing."""
    result = solve(problem, SearchSettings(seed=0, time_limit=NO_LIMIT), robot=robot)
    assert result.plan is not None, result.report.lines() if result.report else result.status
    data = solution_dict(result, problem, robot, "full", 0)
    report = validate(data, problem, robot=robot)
    assert report.valid, [str(v) for v in report.violations]
    return data


@pytest.fixture(scope="module")
def problem() -> Problem:
    """The board on the cabinet, to be carried to the table."""
    return load_problem(PROBLEM)


def carry_rows(data: dict[str, Any]) -> np.ndarray:
    """The trajectory's samples within the carry segment, shape (m, nq)."""
    seg = next(s for s in data["segments"] if s["kind"] == "carry")
    times = np.asarray(data["trajectory"]["times"], dtype=float)
    inside = (times >= seg["start"]) & (times <= seg["end"])
    return np.asarray(data["trajectory"]["positions"], dtype=float)[inside]


def test_the_straight_carry_is_blocked_but_the_planned_one_is_valid(problem: Problem, robot: Robot) -> None:
    """The board reaches the table with both arms, in a plan the validator accepts, and both
    hands keep their hold on it (their relative pose fixed) all along the carry."""
    data = solved(problem, robot)
    assert [r["agents"] for r in data["schedule"]] == ["left+right+base"]
    rows = carry_rows(data)
    assert len(rows) > 10

    def hands(q: np.ndarray) -> np.ndarray:
        return np.asarray(
            (robot.ee_pose(q, Agent.LEFT).inverse() * robot.ee_pose(q, Agent.RIGHT)).translation
        )

    first = hands(rows[0])
    assert max(float(np.linalg.norm(hands(q) - first)) for q in rows) < 2e-3


def test_base_post_of_a_two_arm_carry_is_honoured(problem: Problem, robot: Robot) -> None:
    """With base_post the robot ends the carry standing at that base pose, and the plan is valid."""
    task = dataclasses.replace(problem.network.tasks[0], base_post=(BASE_POST,))
    network = dataclasses.replace(problem.network, tasks=(task,))
    data = solved(dataclasses.replace(problem, network=network), robot)
    names = data["joint_names"]
    end = np.asarray(data["trajectory"]["positions"][-1], dtype=float)
    base = end[[names.index(n) for n in ("base_x", "base_y", "base_yaw")]]
    assert np.allclose(base, BASE_POST, atol=1e-6)


def test_a_carry_that_only_clears_above_the_shoulders_is_lifted_there(
    robot: Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A partition 1.08 m tall across the table, between the board and its post pose: the board
    is carried over it, both hands above the shoulders at the top, in a valid plan; without the
    overhead route (the straight and the planned carries alone) the problem has no plan."""
    problem = load_problem(Path(__file__).parent / "data" / "board_over_partition.yaml")
    rows = carry_rows(solved(problem, robot))
    top = max(min(robot.ee_pose(q, arm).translation[2] for arm in (Agent.LEFT, Agent.RIGHT)) for q in rows)
    assert top > shoulder_height(robot) > 1.0
    monkeypatch.setattr(carry, "OVERHEAD", ())
    assert solve(problem, SearchSettings(seed=0, time_limit=120), robot=robot).plan is None
