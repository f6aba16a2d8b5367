"""Goal sampling of the baseline: a budget of draws, not a clock; the same seed gives the same plan."""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any

import numpy as np
import pytest

from bmmplan.assignment.spatial import SpatialChecker
from bmmplan.motion.goals import GoalStatus, sample_goal
from bmmplan.motion.window import MotionSettings
from bmmplan.problem.loading import load_problem
from bmmplan.problem.model import Problem, TaskNetwork
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_path
from bmmplan.search import TwoLayerSearch
from bmmplan.search_setup import Mode, SearchSettings

# t_max far above what the search needs: it ends when it finds its plan, and a
# busy machine (which stretches wall time, the search's clock) cannot make it fail
NO_LIMIT = 1800.0


class _Never:
    """A spatial check whose every draw fails."""

    def __init__(self) -> None:
        self.calls = 0

    def check(self, *_: Any) -> Any:
        self.calls += 1
        return type("Outcome", (), {"keyframes": None, "reason": "unreachable"})()


def _never() -> tuple[_Never, SpatialChecker]:
    fake = _Never()
    return fake, fake  # type: ignore[return-value]


def test_sampling_stops_after_its_budget_of_draws(robot: Robot) -> None:
    """Without a goal, the sampling makes exactly draws_per_agent draws per moving agent, however much time is left."""
    fake, spatial = _never()
    agents = robot.agent_set_by_name("left+base")
    out = sample_goal(spatial, None, agents, None, 4, time.perf_counter() + 1e6)  # type: ignore[arg-type]
    assert out.status is GoalStatus.BUDGET and out.keyframes is None
    assert out.draws == out.budget == 8 == fake.calls
    assert "budget" in out.message and "unreachable" in out.message


def test_the_clock_is_only_a_safety_net(robot: Robot) -> None:
    """A time limit already passed stops the sampling after one draw and says so."""
    fake, spatial = _never()
    out = sample_goal(spatial, None, robot.agent_set_by_name("left"), None, 5, 0.0)  # type: ignore[arg-type]
    assert out.status is GoalStatus.TIME and out.draws == 1 == fake.calls
    assert "time limit" in out.message


@pytest.fixture(scope="module")
def pick_board() -> Problem:
    """attach_board's first task alone: the arms alone cannot reach the board, left+base can."""
    board = load_problem(scenario_path("attach_board"))
    return replace(board, network=TaskNetwork((board.network.task("pick_part"),), ()))


def test_baseline_gives_the_same_plan_twice_and_its_budget_ends_the_sampling(
    pick_board: Problem, robot: Robot
) -> None:
    """Two baseline runs with one seed in one process give the same plan; every failed goal sampling
    ended on its budget of draws, none on the clock."""
    settings = SearchSettings(
        mode=Mode.BASELINE, seed=3, time_limit=NO_LIMIT, motion=MotionSettings(goal_draws_per_agent=3)
    )
    runs = [TwoLayerSearch(pick_board, robot, settings) for _ in range(2)]
    results = [search.run() for search in runs]
    first, again = (r.plan for r in results)
    assert first is not None and again is not None
    assert again.assignment() == first.assignment()
    assert np.array_equal(again.trajectory.times, first.trajectory.times)
    assert np.array_equal(again.trajectory.positions, first.trajectory.positions)
    for search in runs:
        stats = search.parts.motion.stats
        assert stats.keyframe_time_stops == 0
        assert stats.keyframe_budget_stops == stats.keyframe_failed > 0
    assert runs[0].parts.motion.stats.keyframe_checks == runs[1].parts.motion.stats.keyframe_checks
