"""Joints that turn without stop (the base's yaw, URDF continuous joints): any angle is
within limits, motions take the shortest way round, timing keeps the unwrapped angle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bmmplan.geometry import Pose
from bmmplan.motion.p2p import P2PSettings, plan_p2p
from bmmplan.motion.timing import time_parameterize
from bmmplan.paths.constrained import ConstrainedRequest
from bmmplan.robot.agents import Agent
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Box, Obstacle, Scene

FAST = P2PSettings(time_per_agent=60.0, checks_per_agent=40_000)  # a budget in checks: load-proof


def _yaw(robot: Robot) -> int:
    return robot.indices(Agent.BASE)[2]


def test_the_base_yaw_turns_without_stop_and_the_arms_do_not(robot: Robot) -> None:
    """bmm17's base_yaw (a full-turn range) wraps; no arm joint does; any yaw is within limits."""
    assert robot.wrapping[_yaw(robot)] and robot.wrapping.sum() == 1
    assert robot.limits()["base_yaw"].wraps and not robot.limits()["left_joint_1"].wraps
    q = robot.home.copy()
    q[_yaw(robot)] = 7.5
    assert robot.within_limits(q)
    q[robot.index_of("left_joint_2")] = 3.0
    assert not robot.within_limits(q) and robot.outside_limits(q).sum() == 1


def test_nearest_turn_and_difference_take_the_short_way(robot: Robot) -> None:
    """From yaw 3.0, yaw -3.0 is 0.28 rad ahead (at 3.28), whole turns from the goal; other joints as given."""
    a, b = robot.home.copy(), robot.home.copy()
    a[_yaw(robot)], b[_yaw(robot)] = 3.0, -3.0
    b[0] = 0.5
    near = robot.nearest_turn(a, b)
    assert near[_yaw(robot)] == pytest.approx(2 * math.pi - 3.0)
    assert near[0] == 0.5
    assert robot.difference(a, b)[_yaw(robot)] == pytest.approx(2 * math.pi - 6.0)
    for k in (-2, 1, 3):
        c = b.copy()
        c[_yaw(robot)] += 2 * math.pi * k
        assert robot.nearest_turn(a, c)[_yaw(robot)] == pytest.approx(near[_yaw(robot)])


def test_the_base_turns_the_short_way_around_a_pillar(robot: Robot) -> None:
    """left+base from yaw 3.0 to yaw -3.0, 2.4 m away past a pillar: the path plans around
    the pillar and turns 0.28 rad forward across pi (not 6 rad back the other way)."""
    pillar = Obstacle("pillar", Box((0.3, 0.3, 2.0)), Pose.from_xyz_rpy(-1.2, 0.1, 1.0))
    checker = CollisionChecker(robot, Scene((pillar,)))
    q0, q1 = robot.home.copy(), robot.home.copy()
    q0[_yaw(robot)] = 3.0
    q1[list(robot.indices(Agent.BASE))] = (-2.4, 0.2, -3.0)
    res = plan_p2p(
        robot, checker, q0, q1, robot.agent_set_by_name("left+base"), FAST, np.random.default_rng(2)
    )
    assert res.ok, res.message
    assert res.planner != "direct"
    yaw = res.path[:, _yaw(robot)]
    assert yaw[-1] - yaw[0] == pytest.approx(2 * math.pi - 6.0)  # net: forward across pi
    assert math.remainder(yaw[-1] - (-3.0), 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    assert float(np.abs(np.diff(yaw)).sum()) < 6.0 - 0.3


def test_the_path_found_moves_with_the_world(robot: Robot) -> None:
    """The same query turned and shifted (start, goal and pillar together) gives the same
    path turned and shifted: the planner's sampling box is the start's, not the world's."""
    pillar = Pose.from_xyz_rpy(1.2, 0.1, 1.0)
    goal = (2.4, 0.2, 0.4)
    paths = []
    for yaw0, shift in ((0.0, (0.0, 0.0)), (2.0, (3.0, -1.0))):
        move = Pose.from_xyz_rpy(*shift, 0.0, 0.0, 0.0, yaw0)
        checker = CollisionChecker(robot, Scene((Obstacle("pillar", Box((0.3, 0.3, 2.0)), move * pillar),)))
        q0, q1 = robot.home.copy(), robot.home.copy()
        q0[list(robot.indices(Agent.BASE))] = (*shift, yaw0)
        g = move * Pose.from_xyz_rpy(goal[0], goal[1], 0.0, 0.0, 0.0, goal[2])
        q1[list(robot.indices(Agent.BASE))] = (g.position[0], g.position[1], goal[2] + yaw0)
        res = plan_p2p(
            robot, checker, q0, q1, robot.agent_set_by_name("left+base"), FAST, np.random.default_rng(3)
        )
        assert res.ok and res.planner != "direct"
        local = [move.inverse() * Pose.from_xyz_rpy(x, y, 0.0, 0.0, 0.0, t) for x, y, t in res.path[:, :3]]
        paths.append(np.array([[*p.position[:2], p.rpy()[2]] for p in local]))
    assert paths[0].shape == paths[1].shape
    assert np.allclose(paths[0], paths[1], atol=1e-6)


def test_timing_keeps_an_angle_past_pi(robot: Robot) -> None:
    """A base path from yaw 2.9 past pi to 3.6 is timed as it is: no clip at pi, within the
    velocity limit at every sample, ending at 3.6."""
    path = np.repeat(robot.home[None, :], 3, axis=0)
    path[:, _yaw(robot)] = (2.9, 3.2, 3.6)
    path[:, 0] = (0.0, 0.1, 0.3)
    traj = time_parameterize(robot, path).trajectory
    yaw = traj.positions[:, _yaw(robot)]
    assert yaw[-1] == pytest.approx(3.6) and yaw.max() <= 3.6 + 1e-6 and yaw.max() > math.pi + 0.3
    assert np.all(np.abs(traj.velocities[:, _yaw(robot)]) <= robot.velocity_limit[_yaw(robot)] * (1 + 1e-6))


def test_a_held_still_base_move_turns_the_short_way() -> None:
    """Holding still while the base goes from yaw 3.0 to yaw -3.0 turns 0.28 rad, through pi."""
    req = ConstrainedRequest.hold_still(
        Pose.identity(), {Agent.LEFT: Pose.identity()}, (0.0, 0.0, 3.0), (0.1, 0.0, -3.0)
    )
    assert req.base_at(1.0)[2] == pytest.approx(2 * math.pi - 3.0)
    assert req.base_at(0.5)[2] == pytest.approx(math.pi)
