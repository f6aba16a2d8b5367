"""The paper-grade scenarios: realistic scenes, no hints, and a motion failure that caching recovers from."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from bmmplan.api import solve
from bmmplan.assignment.node import NodeStatus, Rule
from bmmplan.motion.window import MotionSettings, WindowPlan
from bmmplan.problem.loading import load_problem
from bmmplan.problem.model import Problem, RelationKind
from bmmplan.problem.windows import temporal_windows, window_of
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_description, scenario_names, scenario_path
from bmmplan.search import TwoLayerSearch
from bmmplan.search_setup import Mode, SearchSettings
from bmmplan.solution import solution_dict
from bmmplan.validation import validate
from bmmplan.world.state import WorldState

# name: (subtasks, a seed outside the benchmark's 0-2 that solves)
PAPER_GRADE = {
    "fig1_attach_board": (4, 6),
    "task1_long_part": (8, 5),
    "task2_rod_from_box": (5, 5),
    "task3_box_assembly": (12, 5),
}
# a scenario and seed (outside the benchmark's 0-2) whose full-mode search meets a real motion failure
MOTION_FAILURE_CASE = ("fig1_attach_board", 5)
# a transit that fails for real needs a tight budget: with the default 40,000 collision checks
# per agent every window of seeds 0-28 plans at once (the base's limits in its own frame)
REAL_FAILURE = ("fig1_attach_board", 4, 1500)  # scenario, seed, p2p checks per agent
# a scenario and seed whose full-mode search meets a real motion failure in a window that has
# another branch (task3's part picked beside the tool cabinet, window 4)
CACHED_FAILURE_CASE = ("task3_box_assembly", 3)
REACH = 1.6  # [m] an obstacle within this of an object's pose (in the floor plane) is near the work


def _work_points(problem: Problem) -> list[np.ndarray]:
    points = [np.asarray(o.pose.position[:2]) for o in problem.objects]
    for task in problem.network.tasks:
        points += [np.asarray(p.position[:2]) for p in (*task.post, *task.keyframes)]
    return points


@pytest.mark.parametrize("name", sorted(PAPER_GRADE))
def test_a_paper_grade_scenario_has_a_workshop_and_no_hints(name: str) -> None:
    """The paper's subtasks; ten or more obstacles near the work; every grasp for either arm;
    a description; base goals only where the base must move while an object is held still."""
    problem = load_problem(scenario_path(name))
    assert name in scenario_names() and scenario_description(name)
    assert len(problem.network.tasks) == PAPER_GRADE[name][0]
    work = _work_points(problem)
    near = [
        ob.name
        for ob in problem.scene.obstacles
        if min(float(np.linalg.norm(np.asarray(ob.pose.position[:2]) - p)) for p in work) <= REACH
    ]
    assert len(near) >= 10, near
    assert all(g.arm is None for ob in problem.objects for g in ob.grasps)
    for task in problem.network.tasks:
        if task.base_post:
            assert task.hold, f"{task.name} tells the robot where to stand"


def test_task3_keeps_twelve_subtasks_with_a_strike_while_holding() -> None:
    """Task 3 hammers while the other arm holds the part down: a concurrence of two one-arm tasks."""
    net = load_problem(scenario_path("task3_box_assembly")).network
    pairs = [(r.first, r.second) for r in net.relations if r.kind is RelationKind.CONCURRENCE]
    assert pairs == [("hold_part", "strike")]
    assert net.task("hold_part").hold and net.task("strike").object == "hammer"


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(PAPER_GRADE))
def test_a_paper_grade_scenario_solves_with_a_valid_plan(name: str, robot: Robot) -> None:
    """Full mode plans every task, and the independent validator finds nothing wrong."""
    problem = load_problem(scenario_path(name))
    seed = PAPER_GRADE[name][1]
    result = solve(problem, SearchSettings(seed=seed, time_limit=300), robot=robot)
    assert result.plan is not None, result.report.lines() if result.report else result.status
    assert set(result.plan.assignment()) == set(problem.network.names)
    report = validate(solution_dict(result, problem, robot, "full", seed), problem, robot=robot)
    assert report.valid, [str(v) for v in report.violations]


def _deterministic(
    seed: int, mode: Mode = Mode.FULL, checks: int | None = None, wider: tuple[float, ...] | None = None
) -> SearchSettings:
    """A search whose point-to-point budget is its collision checks (``checks`` per agent, or
    the default), not a busy machine's clock (``wider``: the base margins of a transit's
    further tries, else the default's)."""
    motion = MotionSettings()
    if wider is not None:
        motion = replace(motion, wider_base_margins=wider)
    p2p = replace(motion.p2p, time_per_agent=60.0, checks_per_agent=checks or motion.p2p.checks_per_agent)
    return SearchSettings(mode=mode, seed=seed, time_limit=600, motion=replace(motion, p2p=p2p))


def _windows_planned(search: TwoLayerSearch, problem: Problem) -> list[tuple[int, bool]]:
    """Every window the motion layer plans, in order, with whether its motion succeeded."""
    windows = temporal_windows(problem.network)
    real = search.parts.motion.plan
    outcomes: list[tuple[int, bool]] = []

    def plan(nodes: tuple, start: WorldState, deadline: float = math.inf) -> WindowPlan:  # type: ignore[type-arg]
        wp = real(nodes, start, deadline)
        outcomes.append((window_of(windows, str(nodes[0].task)), wp.ok))
        return wp

    search.parts.motion.plan = plan  # type: ignore[method-assign]
    return outcomes


@pytest.mark.slow
def test_a_real_motion_failure_is_recovered_from(robot: Robot) -> None:
    """No failure is injected: the board's carry to the wall fails in motion (window 2), the
    search marks that node failed and goes on to a valid plan. The arm that picked the board
    must hold it, so window 2 has no other branch: the search backs up to window 1, whose new
    branch is planned again (no cached window applies; caching after a real failure is the
    task3 test below). The transits get 1,500 collision checks per agent and the base's box
    stays 1 m round their ends (the 3 m box of a further try finds that carry)."""
    name, seed, checks = REAL_FAILURE
    problem = load_problem(scenario_path(name))
    search = TwoLayerSearch(problem, robot, _deterministic(seed, checks=checks, wider=()))
    outcomes = _windows_planned(search, problem)
    result = search.run()
    assert result.plan is not None
    k = next((i for i, (_, ok) in enumerate(outcomes) if not ok), None)
    assert k is not None and outcomes[k][0] == 1, outcomes
    assert [w for w, _ in outcomes[:k]] == [0] and outcomes[k + 1][0] == 0, outcomes
    assert result.stats["windows_failed"] >= 1 and result.stats["p2p_failed"] >= 1
    failed = [n for t in search.parts.trees_built for n in t.nodes if n.status is NodeStatus.FAILED]
    assert any(n.task == "hold_part" for n in failed)
    report = validate(solution_dict(result, problem, robot, "full", seed), problem, robot=robot)
    assert report.valid, [str(v) for v in report.violations]


@pytest.mark.slow
def test_caching_replans_only_the_window_whose_real_motion_failed(robot: Robot) -> None:
    """Without spatial checks (task rules and caching kept), assignments reach the motion layer
    unchecked and fail there for real (a goal out of reach, a blocked path); after a failure in a
    later window that has another branch, the search plans only that window again: the windows
    before it come from the cache."""
    name, seed = MOTION_FAILURE_CASE
    problem = load_problem(scenario_path(name))
    search = TwoLayerSearch(problem, robot, _deterministic(seed, Mode.NO_SPATIAL))
    outcomes = _windows_planned(search, problem)
    result = search.run()
    assert result.plan is not None
    # a later window's motion failed and that same window was planned next: the ones before it
    # were not planned again (their motion came from the cache)
    again = [i for i, (w, ok) in enumerate(outcomes[:-1]) if not ok and w > 0 and outcomes[i + 1][0] == w]
    assert again, outcomes
    assert result.stats["cache_hits"] >= sum(outcomes[i][0] for i in again)


@pytest.mark.slow
def test_full_mode_replans_only_the_window_whose_real_motion_failed(robot: Robot) -> None:
    """Full mode, nothing injected: an assignment passes the spatial checks and its motion fails
    (task3_box_assembly seed 3: picking the part, window 4, beside the tool cabinet); the search plans that same window again with its next branch, and every
    window before it comes from the cache, planned once only."""
    name, seed = CACHED_FAILURE_CASE
    problem = load_problem(scenario_path(name))
    search = TwoLayerSearch(problem, robot, _deterministic(seed))
    outcomes = _windows_planned(search, problem)
    result = search.run()
    assert result.plan is not None
    k = next((i for i, (_, ok) in enumerate(outcomes) if not ok), None)
    assert k is not None, outcomes
    window = outcomes[k][0]
    assert window > 0 and [w for w, _ in outcomes[:k]] == list(range(window)), outcomes
    assert outcomes[k + 1] == (window, True), outcomes  # the failed window again, not the earlier ones
    planned = [w for w, _ in outcomes]
    assert all(planned.count(w) == 1 for w in range(window)), outcomes  # each earlier window planned once
    assert result.stats["p2p_failed"] >= 1 and result.stats["windows_failed"] >= 1
    assert result.stats["cache_hits"] >= window  # the earlier windows' motion, from the cache
    failed = [n for t in search.parts.trees_built for n in t.nodes if n.status is NodeStatus.FAILED]
    # the node whose own motion failed (not one backed up from a later window)
    assert any(
        n.reason is not None and n.reason.rule is Rule.MOTION and "no feasible branch" not in n.reason.detail
        for n in failed
    )
    report = validate(solution_dict(result, problem, robot, "full", seed), problem, robot=robot)
    assert report.valid, [str(v) for v in report.violations]
