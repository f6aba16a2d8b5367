"""Least motion times under velocity and acceleration limits: the formulas, and that they are bounds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bmmplan.motion.stop_and_go import stop_and_go_duration
from bmmplan.motion.timing import time_parameterize
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.robot.travel import (
    displacement,
    keyframe_time,
    passing_time,
    rest_to_moving,
    rest_to_rest,
    travel_time,
)


def test_rest_to_rest_is_the_trapezoid_or_the_triangle() -> None:
    """2 m at 1 m/s and 0.5 m/s^2 just reaches full speed: 4 s; 0.5 m is a triangle of 2 s; from rest
    to full speed the same 2 m take 3 s."""
    assert float(rest_to_rest(2.0, 1.0, 0.5)) == pytest.approx(4.0)
    assert float(rest_to_rest(0.5, 1.0, 0.5)) == pytest.approx(2.0)
    assert float(rest_to_rest(10.0, 1.0, 0.5)) == pytest.approx(12.0)
    assert float(rest_to_moving(2.0, 1.0, 0.5)) == pytest.approx(3.0)
    assert float(rest_to_moving(0.25, 1.0, 0.5)) == pytest.approx(1.0)


def test_rest_to_rest_matches_the_timed_straight_segment() -> None:
    """The formula is the duration of the stop-and-go profile of one straight segment of one joint."""
    rng = np.random.default_rng(0)
    for d, v, a in rng.uniform(0.01, 5.0, (50, 3)):
        path = np.array([[0.0], [d]])
        assert float(rest_to_rest(d, v, a)) == pytest.approx(
            stop_and_go_duration(path, np.array([v]), np.array([a])), rel=1e-9
        )


def test_travel_time_takes_the_shorter_way_round_a_turning_joint(robot: Robot) -> None:
    """A yaw that turns without stop goes from 3 rad to -3 rad the short way (0.28 rad), not 6 rad."""
    turning = [i for i, n in enumerate(robot.joint_names) if n == "base_yaw"]
    q0, q1 = robot.home.copy(), robot.home.copy()
    q0[turning], q1[turning] = 3.0, -3.0
    d = displacement(robot, q0, q1)[turning][0]
    wraps = robot.upper[turning][0] - robot.lower[turning][0] >= 2 * math.pi - 1e-9
    assert abs(d) == pytest.approx(2 * math.pi - 6.0 if wraps else 6.0)
    assert travel_time(robot, q0, q1) == pytest.approx(
        float(rest_to_rest(abs(d), robot.velocity_limit[turning][0], robot.acceleration_limit[turning][0]))
    )


def test_passing_time_stops_where_a_joint_turns_back(robot: Robot) -> None:
    """One arm joint out 1 rad and back: two rest-to-rest runs; out in two steps: one run."""
    j = robot.joint_names.index("left_joint_1")
    v, a = robot.velocity_limit[j], robot.acceleration_limit[j]
    out_and_back = np.repeat(robot.home[None, :], 3, axis=0)
    out_and_back[1, j] += 1.0
    assert passing_time(robot, out_and_back, (j,), True, True) == pytest.approx(
        2 * float(rest_to_rest(1.0, v, a))
    )
    onward = out_and_back.copy()
    onward[1, j], onward[2, j] = robot.home[j] + 0.5, robot.home[j] + 1.0
    assert passing_time(robot, onward, (j,), True, True) == pytest.approx(float(rest_to_rest(1.0, v, a)))
    assert passing_time(robot, onward, (j,), False, False) == pytest.approx(1.0 / v)


@pytest.mark.parametrize(("seed", "agents"), [(0, "left"), (1, "right+base"), (2, "left+right+base")])
def test_no_timed_path_is_faster_than_its_passing_time(robot: Robot, seed: int, agents: str) -> None:
    """Whatever profile the timing picks through random waypoints, it takes at least the passing
    time (at rest at both ends); the key-frame estimate, at rest at every waypoint, is no less."""
    rng = np.random.default_rng(seed)
    idx = robot.agent_set_by_name(agents).indices
    for _ in range(5):
        path = np.repeat(robot.home[None, :], 5, axis=0)
        lo = np.maximum(robot.lower[list(idx)], robot.home[list(idx)] - 1.0)
        hi = np.minimum(robot.upper[list(idx)], robot.home[list(idx)] + 1.0)
        path[1:, list(idx)] = rng.uniform(lo, hi, (4, len(idx)))
        bound = passing_time(robot, path, idx, True, True)
        assert 0.0 < bound <= time_parameterize(robot, path).duration + 1e-9
        assert keyframe_time(robot, path) >= bound - 1e-9


def test_the_base_bound_is_its_world_speed_and_tight_on_its_own_diagonal(robot: Robot) -> None:
    """The base's passing time depends on how far it drives, not which way the world's axes
    point; it is met exactly by a straight drive along the base's own diagonal (both own axes
    at their limits: the fastest such a base drives) and no drive is faster."""
    x, y, yaw = robot.indices(Agent.BASE)
    idx = robot.indices(Agent.BASE)
    times = []
    for heading in np.linspace(0.0, 2.0 * math.pi, 9):
        path = np.repeat(robot.home[None, :], 2, axis=0)
        path[1, x] += 3.0 * math.cos(heading)
        path[1, y] += 3.0 * math.sin(heading)
        bound = passing_time(robot, path, idx, True, True)
        times.append(bound)
        assert bound <= time_parameterize(robot, path).duration + 1e-9
        assert bound <= travel_time(robot, path[0], path[1]) + 1e-9
    assert np.ptp(times) == pytest.approx(0.0, abs=1e-12)
    diagonal = np.repeat(robot.home[None, :], 2, axis=0)
    diagonal[:, yaw] = 0.3
    diagonal[1, [x, y]] += 3.0 * np.array([math.cos(0.3 + math.pi / 4), math.sin(0.3 + math.pi / 4)])
    assert time_parameterize(robot, diagonal).duration == pytest.approx(times[0], rel=1e-9)
