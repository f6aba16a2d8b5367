"""The validator limits the base's x and y in its own frame, from the sampled positions alone."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from bmmplan.motion.timing import time_parameterize
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.validation import ValidationSettings
from bmmplan.validation.body_frame import check_body_frame


def _timeline(robot: Robot, times: np.ndarray, positions: np.ndarray) -> SimpleNamespace:
    """What the check reads of a timeline: the plan's times, positions and joints, and the robot."""
    plan = SimpleNamespace(times=times, positions=positions, joint_names=robot.joint_names)
    return SimpleNamespace(plan=plan, robot=robot)


def _drive(robot: Robot, velocity: tuple[float, float], yaw: float, turn: float = 0.0) -> SimpleNamespace:
    """The base at constant world velocity [m/s] for 2 s, from yaw ``yaw``, turning at ``turn`` [rad/s]."""
    x, y, z = robot.indices(Agent.BASE)
    times = np.linspace(0.0, 2.0, 201)
    q = np.repeat(robot.home[None, :], times.size, axis=0)
    q[:, x], q[:, y] = velocity[0] * times, velocity[1] * times
    q[:, z] = yaw + turn * times
    return _timeline(robot, times, q)


def test_a_diagonal_drive_within_the_world_axes_limits_is_too_fast_facing_the_diagonal(robot: Robot) -> None:
    """0.9 m/s on both world axes is within the limits facing along x (0.9 on each own axis),
    but facing the diagonal the base's own x velocity is 1.27 m/s: a velocity-limit violation."""
    assert check_body_frame(_drive(robot, (0.9, 0.9), 0.0), ValidationSettings()) == []
    found = check_body_frame(_drive(robot, (0.9, 0.9), math.pi / 4), ValidationSettings())
    assert [(v.check, v.details["axis"]) for v in found] == [("velocity-limit", "x")]
    assert found[0].details["value"] == pytest.approx(0.9 * math.sqrt(2.0), rel=1e-6)


def test_turning_while_driving_straight_is_an_acceleration_in_the_base_frame(robot: Robot) -> None:
    """A straight drive at 0.9 m/s while the base turns at 0.9 rad/s has no world acceleration,
    but its own velocity turns: 0.81 m/s^2 in its frame, over the 0.5 m/s^2 limit."""
    found = check_body_frame(_drive(robot, (0.9, 0.0), 0.3, turn=0.9), ValidationSettings())
    assert {v.check for v in found} == {"acceleration-limit"}
    assert max(abs(v.details["value"]) for v in found) == pytest.approx(0.81, rel=0.01)
    assert check_body_frame(_drive(robot, (0.9, 0.0), 0.3, turn=0.5), ValidationSettings()) == []


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_planners_timing_passes_the_own_frame_check(robot: Robot, seed: int) -> None:
    """A base path that drives and turns at once, timed by the planner, passes the check from its
    positions (the finite differences' sampling error is within the check's slack)."""
    rng = np.random.default_rng(seed)
    x, y, z = robot.indices(Agent.BASE)
    path = np.repeat(robot.home[None, :], 6, axis=0)
    path[1:, [x, y]] = rng.uniform(-2.0, 2.0, (5, 2))
    path[1:, z] = rng.uniform(-3.0, 3.0, 5)
    traj = time_parameterize(robot, path).trajectory
    assert check_body_frame(_timeline(robot, traj.times, traj.positions), ValidationSettings()) == []
