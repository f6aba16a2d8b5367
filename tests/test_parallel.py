"""Parallel execution: independent tasks overlap, the motion stays what was planned, and it is valid."""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import pytest

from bmmplan.api import solve
from bmmplan.parallel import compact
from bmmplan.parallel.clearance import Clearance
from bmmplan.problem.loading import load_problem
from bmmplan.problem.model import Problem
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_description, scenario_path
from bmmplan.search_result import SearchResult
from bmmplan.search_setup import SearchSettings
from bmmplan.solution import solution_dict
from bmmplan.validation import validate

# t_max far above what the search needs: it ends when it finds its plan, and a
# busy machine (which stretches wall time, the search's clock) cannot make it fail
NO_LIMIT = 1800.0


@pytest.fixture(scope="module")
def sort_parts() -> Problem:
    """The built-in sort_parts problem."""
    return load_problem(scenario_path("sort_parts"))


@pytest.fixture(scope="module")
def parallel(sort_parts: Problem, robot: Robot) -> SearchResult:
    """sort_parts solved with the default (parallel) layout, seed 0."""
    return solve(sort_parts, SearchSettings(seed=0, time_limit=NO_LIMIT), robot=robot)


@pytest.fixture(scope="module")
def sequential(sort_parts: Problem, robot: Robot) -> SearchResult:
    """sort_parts solved with every segment end to end, seed 0."""
    return solve(sort_parts, SearchSettings(seed=0, time_limit=NO_LIMIT, parallel=False), robot=robot)


def test_sort_parts_is_built_in_and_described() -> None:
    """sort_parts is a built-in scenario with a description that says why the arms run in parallel."""
    assert "parallel" in scenario_description("sort_parts")


def test_sort_parts_runs_the_arms_in_parallel_and_is_valid(
    parallel: SearchResult, sort_parts: Problem, robot: Robot
) -> None:
    """The parallel plan of sort_parts is valid and shorter than the same plan run sequentially."""
    plan = parallel.plan
    assert plan is not None, parallel.report.lines() if parallel.report else parallel.status
    assert plan.parallel and plan.cost < plan.sequential_time
    data = solution_dict(parallel, sort_parts, robot, "full", 0)
    assert data["execution"]["layout"] == "parallel"
    assert data["execution"]["sequential_time_s"] == pytest.approx(plan.sequential_time)
    report = validate(data, sort_parts, robot=robot)
    assert report.valid, [str(v) for v in report.violations]
    left, right = data["timeline"]["left"], data["timeline"]["right"]
    assert any(a["start"] < b["end"] and b["start"] < a["end"] for a in left for b in right)


def test_sequential_option_gives_the_same_plan_end_to_end(
    parallel: SearchResult, sequential: SearchResult
) -> None:
    """parallel=False lays out the same plan end to end: its time is the parallel plan's sequential time."""
    assert sequential.plan is not None and parallel.plan is not None
    assert not sequential.plan.parallel
    assert sequential.plan.cost == pytest.approx(parallel.plan.sequential_time, abs=1e-9)
    assert sequential.plan.assignment() == parallel.plan.assignment()


def test_each_agent_follows_its_segments_and_holds_still_between(
    parallel: SearchResult, robot: Robot
) -> None:
    """In the composed trajectory every segment's moving agents follow that segment's own timed motion."""
    plan = parallel.plan
    assert plan is not None
    for ts in plan.segments:
        traj = ts.segment.trajectory
        idx = [i for a in ts.segment.agents.split("+") for i in robot.indices(Agent(a))]
        taus = traj.times[:: max(1, traj.times.size // 20)]
        got = plan.trajectory.sample(ts.start + taus)[:, idx]
        assert np.allclose(got, traj.sample(taus)[:, idx], atol=1e-6)
    times, positions = plan.trajectory.times, plan.trajectory.positions
    for agent in Agent:
        idx = list(robot.indices(agent))
        mine = [s for s in plan.segments if agent.value in s.segment.agents.split("+")]
        for a, b in itertools.pairwise(mine):
            between = (times > a.end + 1e-9) & (times < b.start - 1e-9)
            assert np.allclose(positions[between][:, idx], a.segment.trajectory.end[idx], atol=1e-9)


def test_no_agent_is_in_two_tasks_at_once(parallel: SearchResult, sort_parts: Problem, robot: Robot) -> None:
    """In the per-agent timeline of solution.json, an agent's tasks never overlap."""
    data: dict[str, Any] = solution_dict(parallel, sort_parts, robot, "full", 0)
    for rows in data["timeline"].values():
        for a, b in itertools.pairwise(rows):
            assert b["start"] >= a["end"] - 1e-9


def test_compacting_the_sequential_plan_gives_the_parallel_one(
    parallel: SearchResult, sequential: SearchResult, sort_parts: Problem, robot: Robot
) -> None:
    """Compaction is a function of the sequential plan: applied to it, it gives the parallel plan's times."""
    assert sequential.plan is not None and parallel.plan is not None
    plan = compact(sequential.plan, sort_parts, robot, sequential.plan.trajectory.start)
    assert plan.cost == pytest.approx(parallel.plan.cost, abs=1e-9)
    assert [r.task for r in plan.schedule] == [r.task for r in parallel.plan.schedule]
    assert [r.start for r in plan.schedule] == pytest.approx([r.start for r in parallel.plan.schedule])


def test_a_task_whose_overlap_collides_keeps_its_sequential_place(
    sequential: SearchResult, sort_parts: Problem, robot: Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    """When every shifted start collides, no task moves: the plan stays sequential."""
    assert sequential.plan is not None
    monkeypatch.setattr(Clearance, "clears", lambda *args, **kwargs: False)
    plan = compact(sequential.plan, sort_parts, robot, sequential.plan.trajectory.start)
    assert plan is sequential.plan and not plan.parallel
