"""The plan does not depend on where the world's origin is or which way its axes point:
a whole problem moved by a random rigid transform of the floor solves as the original does."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bmmplan.api import solve
from bmmplan.geometry import pose_distance
from bmmplan.motion.timing import time_parameterize
from bmmplan.problem.loading import load_problem
from bmmplan.problem.transform import FloorTransform, moved_problem
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_path
from bmmplan.search_setup import SearchSettings
from bmmplan.solution import solution_dict
from bmmplan.validation import validate


def _count_budgets() -> SearchSettings:
    """Planners that stop on their budgets in checks and iterations only (the time backstops
    far above them), so that a busy machine cannot change the plan; t_max far above need."""
    base = SearchSettings(seed=0, time_limit=900)
    motion = dataclasses.replace(base.motion, p2p=dataclasses.replace(base.motion.p2p, time_per_agent=120.0))
    spatial = dataclasses.replace(
        base.spatial, constrained=dataclasses.replace(base.spatial.constrained, time_per_agent=120.0)
    )
    return dataclasses.replace(base, motion=motion, spatial=spatial)


def _random_move(seed: int) -> FloorTransform:
    rng = np.random.default_rng(seed)
    dx, dy = rng.uniform(-4.0, 4.0, 2)
    return FloorTransform(float(rng.uniform(-math.pi, math.pi)), float(dx), float(dy))


def test_moving_a_problem_moves_every_pose_and_base_pose_together() -> None:
    """The transform moves obstacles, objects, task poses, base_post and the start alike:
    distances between any two of them are the same before and after."""
    problem = load_problem(scenario_path("long_part"))
    move = _random_move(7)
    moved = moved_problem(problem, move)
    wall, part = problem.scene.obstacles[1].pose, problem.objects[0].pose
    wall2, part2 = moved.scene.obstacles[1].pose, moved.objects[0].pose
    assert pose_distance(wall, part)[0] == pytest.approx(pose_distance(wall2, part2)[0])
    assert pose_distance(wall.inverse() * part, wall2.inverse() * part2)[1] == pytest.approx(0.0, abs=1e-9)
    before = [problem.start.base, *problem.network.task("shift_1").base_post]
    after = [moved.start.base, *moved.network.task("shift_1").base_post]
    for (x, y, yaw), (x2, y2, yaw2) in zip(before, after, strict=True):
        assert math.remainder(yaw2 - yaw - move.yaw, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
        assert math.dist((x2, y2), (move.dx, move.dy)) == pytest.approx(math.hypot(x, y))


QUARTER_TURN = FloorTransform(math.pi / 2, 3.0, -2.0)  # issue 18's case: the robot then works facing yaw ~ pi


def _turned(robot: Robot, path: np.ndarray, move: FloorTransform) -> np.ndarray:
    """A base path (m, nq) with its x, y and yaw moved by ``move`` (the rest of the robot the same)."""
    x, y, yaw = robot.indices(Agent.BASE)
    c, s = math.cos(move.yaw), math.sin(move.yaw)
    out = path.copy()
    out[:, x] = c * path[:, x] - s * path[:, y] + move.dx
    out[:, y] = s * path[:, x] + c * path[:, y] + move.dy
    out[:, yaw] = path[:, yaw] + move.yaw
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_drive_takes_as_long_in_any_direction_of_the_world(robot: Robot, seed: int) -> None:
    """The base's limits hold in its own frame: a straight drive along x and the same drive
    along a diagonal of the world (the base facing it) take the same time, and so does a
    base path that drives and turns at once (TOPP-RA), turned by any angle and shifted. The
    base's limits on the world axes would make the diagonal up to sqrt(2) faster."""
    rng = np.random.default_rng(seed)
    x, y, yaw = robot.indices(Agent.BASE)
    along_x = np.repeat(robot.home[None, :], 2, axis=0)
    along_x[1, x] += 3.0
    diagonal = _turned(robot, along_x, FloorTransform(math.pi / 4, 0.0, 0.0))
    assert np.allclose(np.abs(diagonal[1, [x, y]] - diagonal[0, [x, y]]), 3.0 / math.sqrt(2.0))
    assert time_parameterize(robot, diagonal).duration == pytest.approx(
        time_parameterize(robot, along_x).duration, rel=1e-9
    )
    path = np.repeat(robot.home[None, :], 5, axis=0)
    path[1:, [x, y]] = rng.uniform(-2.0, 2.0, (4, 2))
    path[1:, yaw] = rng.uniform(-2.0, 2.0, 4)
    path[1:, list(robot.indices(Agent.LEFT))] += rng.uniform(-0.3, 0.3, (4, 7))
    timed = time_parameterize(robot, path)
    for move in (_random_move(seed), FloorTransform(math.pi / 4, 0.0, 0.0)):
        assert time_parameterize(robot, _turned(robot, path, move)).duration == pytest.approx(
            timed.duration, rel=1e-6
        )


@pytest.mark.parametrize(
    ("name", "move"),
    [
        ("attach_board", QUARTER_TURN),
        ("attach_board", _random_move(3)),
        ("rod_from_box", _random_move(12)),
    ],
)
def test_a_moved_problem_solves_with_the_same_execution_time(
    name: str, move: FloorTransform, robot: Robot
) -> None:
    """The scenario turned about z by any angle and shifted a few metres (everything
    together) solves, with a valid plan whose execution time is within 2% of the
    original's (same seed), and the base turns no more than in the original (the shortest
    way round): the planner samples in the base's frame and the base's limits hold in it."""
    problem = load_problem(scenario_path(name))
    moved = moved_problem(problem, move)
    costs, turns = [], []
    for prob in (problem, moved):
        result = solve(prob, _count_budgets(), robot=robot)
        assert result.plan is not None, result.report.lines() if result.report else result.status
        report = validate(solution_dict(result, prob, robot, "full", 0), prob, robot=robot)
        assert report.valid, [str(v) for v in report.violations]
        costs.append(result.plan.cost)
        yaw = result.plan.trajectory.positions[:, robot.indices(Agent.BASE)[2]]
        turns.append(float(np.abs(np.diff(yaw)).sum()))
    assert costs[1] == pytest.approx(costs[0], rel=0.02)
    assert turns[1] <= turns[0] * 1.10 + 0.05


def test_the_base_turns_the_short_way_across_pi(robot: Robot) -> None:
    """attach_board turned so that the robot starts facing yaw ~ +pi and works near -pi:
    the base never turns more than half a turn between two rests."""
    problem = moved_problem(
        load_problem(scenario_path("attach_board")), FloorTransform(math.pi - 0.05, 1.0, 2.0)
    )
    result = solve(problem, _count_budgets(), robot=robot)
    assert result.plan is not None
    yaw = result.plan.trajectory.positions[:, robot.indices(Agent.BASE)[2]]
    for seg in result.plan.segments:
        t = result.plan.trajectory.times
        inside = (t >= seg.start - 1e-9) & (t <= seg.end + 1e-9)
        assert np.ptp(yaw[inside]) <= math.pi + 1e-6
