"""Point-to-point planning: subspace, statuses, shortcutting, dense validity, determinism."""

from __future__ import annotations

import dataclasses
import logging
from typing import Any

import numpy as np
import pytest

from bmmplan.errors import BmmplanError
from bmmplan.geometry import Pose
from bmmplan.motion import p2p
from bmmplan.motion.p2p import P2PSettings, plan_p2p, planner_names
from bmmplan.motion.window import MotionSettings
from bmmplan.paths.result import MotionStatus, invalid_step, path_length
from bmmplan.robot.agents import Agent
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Box, Obstacle, Scene

FAST = P2PSettings(time_per_agent=2.0)


@pytest.fixture(scope="module")
def post_scene() -> Scene:
    """A post in front of the robot, between the left gripper's start and goal."""
    return Scene((Obstacle("post", Box((0.1, 0.1, 0.6)), Pose.from_xyz_rpy(0.65, 0.0, 0.8)),))


@pytest.fixture(scope="module")
def checker(robot: Robot, post_scene: Scene) -> CollisionChecker:
    """Collision checker of the post scene."""
    return CollisionChecker(robot, post_scene)


def left_goal(robot: Robot) -> np.ndarray:
    """A left-arm goal on the other side of the post."""
    q = robot.home.copy()
    q[list(robot.indices(Agent.LEFT))[:2]] = (-0.6, 1.0)
    return q


def base_goal(robot: Robot) -> np.ndarray:
    """Right arm and base moved: the base 2.4 m ahead, past a pillar on the straight line."""
    q = robot.home.copy()
    q[list(robot.indices(Agent.BASE))] = (2.4, 0.2, 0.4)
    q[list(robot.indices(Agent.RIGHT))[:2]] = (-0.2, 1.2)
    return q


def test_left_arm_plans_around_the_post(robot: Robot, checker: CollisionChecker) -> None:
    """The 7-DOF left arm reaches the goal around the post; other joints stay locked."""
    q0, q1 = robot.home, left_goal(robot)
    assert invalid_step(checker, np.array([q0, q1]), 0.005) is not None
    res = plan_p2p(robot, checker, q0, q1, robot.agent_set_by_name("left"), FAST, np.random.default_rng(0))
    assert res.ok and res.planner == "RRTConnect"
    assert np.array_equal(res.path[0], q0) and np.array_equal(res.path[-1], q1)
    others = [i for i in range(robot.nq) if i not in robot.indices(Agent.LEFT)]
    assert np.array_equal(res.path[:, others], np.repeat(q0[None, others], res.waypoints, axis=0))
    assert res.collision_checks > 0 and res.time_s > 0


def test_right_and_base_plan_in_ten_dof(robot: Robot) -> None:
    """right+base (10 DOF) goes around a pillar; the left arm is untouched and the base stays near."""
    pillar = Obstacle("pillar", Box((0.3, 0.3, 2.0)), Pose.from_xyz_rpy(1.2, 0.1, 1.0))
    checker = CollisionChecker(robot, Scene((pillar,)))
    q0, q1 = robot.home, base_goal(robot)
    agents = robot.agent_set_by_name("right+base")
    res = plan_p2p(robot, checker, q0, q1, agents, FAST, np.random.default_rng(1))
    assert res.ok, res.message
    left = list(robot.indices(Agent.LEFT))
    assert np.all(res.path[:, left] == q0[left])
    bx = robot.indices(Agent.BASE)[0]
    assert res.path[:, bx].min() >= -FAST.base_margin - 1e-9
    assert res.path[:, bx].max() <= 2.4 + FAST.base_margin + 1e-9
    assert invalid_step(checker, np.array([q0, q1]), 0.005) is not None


def test_start_in_collision_is_invalid_start(robot: Robot, checker: CollisionChecker) -> None:
    """A start inside an obstacle gives INVALID_START, naming the colliding pair, and no path."""
    blocked = CollisionChecker(
        robot,
        Scene(
            (Obstacle("block", Box((0.2, 0.2, 0.2)), Pose.from_se3(robot.ee_pose(robot.home, Agent.LEFT))),)
        ),
    )
    res = plan_p2p(robot, blocked, robot.home, left_goal(robot), robot.agent_set_by_name("left"), FAST)
    assert res.status is MotionStatus.INVALID_START
    assert "block" in res.message and res.path.shape == (0, robot.nq)


def test_goal_outside_limits_is_invalid_goal(robot: Robot, checker: CollisionChecker) -> None:
    """A goal beyond a joint limit gives INVALID_GOAL naming the joint."""
    goal = robot.home.copy()
    goal[robot.index_of("left_joint_2")] = robot.upper[robot.index_of("left_joint_2")] + 0.1
    res = plan_p2p(robot, checker, robot.home, goal, robot.agent_set_by_name("left"), FAST)
    assert res.status is MotionStatus.INVALID_GOAL and "left_joint_2" in res.message


def test_goal_in_collision_is_invalid_goal(robot: Robot, checker: CollisionChecker) -> None:
    """A goal that puts the gripper into the post gives INVALID_GOAL."""
    post = Scene(
        (Obstacle("post", Box((0.3, 0.3, 0.3)), Pose.from_se3(robot.ee_pose(left_goal(robot), Agent.LEFT))),)
    )
    res = plan_p2p(
        robot, CollisionChecker(robot, post), robot.home, left_goal(robot), robot.agent_set_by_name("left")
    )
    assert res.status is MotionStatus.INVALID_GOAL and not res.ok


def test_goal_moving_a_locked_joint_raises(robot: Robot, checker: CollisionChecker) -> None:
    """A goal that moves the right arm cannot be planned with the left arm alone."""
    goal = left_goal(robot)
    goal[robot.index_of("right_joint_1")] += 0.2
    with pytest.raises(BmmplanError, match="right_joint_1"):
        plan_p2p(robot, checker, robot.home, goal, robot.agent_set_by_name("left"), FAST)


def test_unknown_planner_raises_with_the_valid_names(robot: Robot, checker: CollisionChecker) -> None:
    """An unknown planner name raises and lists the planners available."""
    settings = P2PSettings(planner="RRTFast", try_direct=False)
    with pytest.raises(BmmplanError, match="RRTConnect"):
        plan_p2p(robot, checker, robot.home, left_goal(robot), robot.agent_set_by_name("left"), settings)
    assert {"RRTConnect", "PRM", "BKPIECE1"} <= set(planner_names())


@pytest.mark.parametrize("planner", ["BKPIECE1", "PRM"])
def test_other_planners_are_selectable(robot: Robot, checker: CollisionChecker, planner: str) -> None:
    """Any OMPL geometric planner can be chosen by name."""
    settings = P2PSettings(planner=planner, time_per_agent=3.0)
    res = plan_p2p(robot, checker, robot.home, left_goal(robot), robot.agent_set_by_name("left"), settings)
    assert res.ok and res.planner == planner


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_shortcutting_never_lengthens_the_path(robot: Robot, checker: CollisionChecker, seed: int) -> None:
    """With the same seed, the simplified path is no longer than the raw one."""
    agents = robot.agent_set_by_name("left")
    lengths = []
    for simplify in (False, True):
        cfg = P2PSettings(simplify=simplify, time_per_agent=2.0)
        res = plan_p2p(robot, checker, robot.home, left_goal(robot), agents, cfg, np.random.default_rng(seed))
        assert res.ok
        lengths.append(path_length(res.path))
    assert lengths[1] <= lengths[0] + 1e-9


def test_path_is_free_when_densely_rechecked(robot: Robot, checker: CollisionChecker) -> None:
    """Every straight segment of the path is free at a resolution four times finer than the planner's."""
    agents = robot.agent_set_by_name("left")
    for seed in range(3):
        res = plan_p2p(
            robot, checker, robot.home, left_goal(robot), agents, FAST, np.random.default_rng(seed)
        )
        assert res.ok
        assert invalid_step(checker, res.path, FAST.verify_resolution / 4) is None


def test_a_path_that_grazes_between_checks_is_planned_again_finer(
    robot: Robot, checker: CollisionChecker, monkeypatch: pytest.MonkeyPatch
) -> None:
    """When the path found collides on the dense re-check, the search runs once more,
    checking its segments four times finer, and that path is returned."""
    real = p2p._solve
    resolutions: list[float] = []

    def first_grazes(*args: Any) -> tuple[MotionStatus, str, np.ndarray]:
        cfg = args[5]
        resolutions.append(cfg.resolution)
        if len(resolutions) == 1:
            return MotionStatus.COLLISION, "grazes", np.empty((0, robot.nq))
        return real(*args)

    monkeypatch.setattr(p2p, "_solve", first_grazes)
    agents = robot.agent_set_by_name("left")
    res = plan_p2p(robot, checker, robot.home, left_goal(robot), agents, FAST, np.random.default_rng(0))
    assert res.ok and resolutions == [FAST.resolution, FAST.resolution * FAST.refine_factor]
    assert invalid_step(checker, res.path, FAST.verify_resolution) is None
    resolutions.clear()
    once = dataclasses.replace(FAST, refine_factor=1.0)  # no finer search: the failure stands
    res = plan_p2p(robot, checker, robot.home, left_goal(robot), agents, once, np.random.default_rng(0))
    assert res.status is MotionStatus.COLLISION and len(resolutions) == 1


def test_same_seed_gives_the_same_path(robot: Robot, checker: CollisionChecker) -> None:
    """Two calls with generators of the same seed return identical paths, even with another call between."""
    agents = robot.agent_set_by_name("left")
    first = plan_p2p(robot, checker, robot.home, left_goal(robot), agents, FAST, np.random.default_rng(5))
    plan_p2p(robot, checker, robot.home, left_goal(robot), agents, FAST, np.random.default_rng(6))
    again = plan_p2p(robot, checker, robot.home, left_goal(robot), agents, FAST, np.random.default_rng(5))
    assert first.ok and np.array_equal(first.path, again.path)


def test_free_straight_line_is_returned_directly(robot: Robot) -> None:
    """Without obstacles in the way the straight segment is the path."""
    res = plan_p2p(
        robot, CollisionChecker(robot), robot.home, left_goal(robot), robot.agent_set_by_name("left")
    )
    assert res.ok and res.planner == "direct" and res.waypoints == 2


def _walled_in() -> Scene:
    """Four walls around the floor at x = 3 m, the robot outside them."""
    walls = [
        ((1.5, 0.0), (0.1, 3.2)),
        ((4.5, 0.0), (0.1, 3.2)),
        ((3.0, 1.55), (3.1, 0.1)),
        ((3.0, -1.55), (3.1, 0.1)),
    ]
    return Scene(
        tuple(
            Obstacle(f"wall{k}", Box((sx, sy, 2.0)), Pose.from_xyz_rpy(x, y, 1.0))
            for k, ((x, y), (sx, sy)) in enumerate(walls)
        )
    )


def test_enclosed_goal_times_out(robot: Robot) -> None:
    """A base goal walled in on every side gives TIMEOUT after the scaled time limit."""
    scene = _walled_in()
    goal = robot.home.copy()
    goal[robot.index_of("base_x")] = 3.0
    cfg = P2PSettings(time_per_agent=0.15)
    res = plan_p2p(
        robot, CollisionChecker(robot, scene), robot.home, goal, robot.agent_set_by_name("right+base"), cfg
    )
    assert res.status is MotionStatus.TIMEOUT and res.path.shape[0] == 0
    assert res.time_s >= 2 * 0.15


def test_ompl_output_goes_to_the_logger_not_the_console(
    robot: Robot,
    checker: CollisionChecker,
    capfd: pytest.CaptureFixture[str],
    caplog: pytest.LogCaptureFixture,
) -> None:
    """OMPL's messages reach our logger at DEBUG and nothing is printed to stdout or stderr."""
    with caplog.at_level(logging.DEBUG, logger="bmmplan.motion.p2p"):
        plan_p2p(robot, checker, robot.home, left_goal(robot), robot.agent_set_by_name("left"), FAST)
        plan_p2p(robot, checker, robot.home, left_goal(robot), robot.agent_set_by_name("left"), FAST)
    out, err = capfd.readouterr()
    assert "RRTConnect" not in out + err and "Random number" not in out + err
    assert any("ompl:" in r.getMessage() for r in caplog.records)
    assert not any("Random number generation" in r.getMessage() for r in caplog.records)


class _SlowClock:
    """A clock that runs ``step`` seconds ahead on every reading: a machine so loaded
    that each of the planner's iterations takes that long."""

    def __init__(self, step: float) -> None:
        self.step, self.readings = step, 0

    def perf_counter(self) -> float:
        self.readings += 1
        return self.readings * self.step


def test_the_motion_layers_planner_stops_on_its_check_budget_however_loaded(
    robot: Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With the motion layer's settings (its budget cut to 1,000 checks per agent, to be quick)
    the planner stops on its budget of collision checks, a count: a clock that runs 0.1 s ahead
    on every reading, far past the 3 s per agent that once stopped it first, gives the same
    outcome after the same checks."""
    goal = robot.home.copy()
    goal[robot.index_of("base_x")] = 3.0
    cfg = dataclasses.replace(MotionSettings().p2p, checks_per_agent=1000)
    agents = robot.agent_set_by_name("right+base")
    runs = []
    for clock in (None, _SlowClock(0.1)):
        if clock is not None:
            monkeypatch.setattr(p2p, "time", clock)
        checker = CollisionChecker(robot, _walled_in())
        runs.append(plan_p2p(robot, checker, robot.home, goal, agents, cfg, np.random.default_rng(0)))
        monkeypatch.undo()
    idle, busy = runs
    assert idle.status is MotionStatus.TIMEOUT and busy.status is MotionStatus.TIMEOUT
    assert busy.collision_checks == idle.collision_checks > 2 * 1000
    assert clock is not None and clock.readings * clock.step > 2 * 3.0  # past the old limit
