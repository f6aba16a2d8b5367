"""Time parameterisation: limits at every sample, rest at both ends, fallback, holds, joining."""

from __future__ import annotations

import numpy as np
import pytest

from bmmplan.errors import BmmplanError
from bmmplan.motion.stop_and_go import stop_and_go, stop_and_go_duration
from bmmplan.motion.timing import (
    TimingMethod,
    TimingSettings,
    TimingStatus,
    Trajectory,
    hold,
    limit_ratios,
    time_parameterize,
)
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot

TOL = 1e-6


def random_path(robot: Robot, rng: np.random.Generator, agents: str, waypoints: int) -> np.ndarray:
    """A polyline of ``waypoints`` configurations moving only ``agents``, within the limits."""
    idx = list(robot.agent_set_by_name(agents).indices)
    path = np.repeat(robot.home[None, :], waypoints, axis=0)
    lo, hi = (
        np.maximum(robot.lower[idx], robot.home[idx] - 1.0),
        np.minimum(robot.upper[idx], robot.home[idx] + 1.0),
    )
    path[1:, idx] = rng.uniform(lo, hi, (waypoints - 1, len(idx)))
    return path


@pytest.mark.parametrize(("seed", "agents"), [(0, "left"), (1, "right+base"), (2, "left+right+base")])
def test_trajectory_respects_limits_and_rests_at_both_ends(robot: Robot, seed: int, agents: str) -> None:
    """Every sample is within the velocity and acceleration limits; the motion starts and ends at rest."""
    path = random_path(robot, np.random.default_rng(seed), agents, 5)
    res = time_parameterize(robot, path)
    traj = res.trajectory
    v, a = limit_ratios(robot, traj)
    assert v <= 1 + TOL and a <= 1 + TOL
    assert np.allclose(traj.velocities[[0, -1]], 0.0)
    assert np.allclose(traj.positions[0], path[0]) and np.allclose(traj.positions[-1], path[-1])
    assert res.status is TimingStatus.SUCCESS and res.duration > 0
    assert robot.within_limits(traj.positions)


def test_joints_that_do_not_move_stay_constant(robot: Robot) -> None:
    """Joints outside the moving agents keep their value, with zero velocity and acceleration."""
    path = random_path(robot, np.random.default_rng(3), "left", 4)
    traj = time_parameterize(robot, path).trajectory
    still = [i for i in range(robot.nq) if i not in robot.indices(Agent.LEFT)]
    assert np.all(traj.positions[:, still] == robot.home[still])
    assert np.all(traj.velocities[:, still] == 0.0) and np.all(traj.accelerations[:, still] == 0.0)


def test_straight_move_of_one_joint_takes_the_trapezoid_time(robot: Robot) -> None:
    """A single joint moved 2 rad takes the trapezoidal time d / v + v / a."""
    i = robot.index_of("left_joint_4")
    path = np.repeat(robot.home[None, :], 2, axis=0)
    path[1, i] = path[0, i] + 2.0 if path[0, i] + 2.0 <= robot.upper[i] else path[0, i] - 2.0
    v, a = robot.velocity_limit[i], robot.acceleration_limit[i]
    res = time_parameterize(robot, path)
    assert res.duration == pytest.approx(2.0 / v + v / a, rel=1e-9)


@pytest.mark.parametrize(("seed", "agents"), [(0, "left"), (1, "right+base"), (2, "left+right+base")])
def test_one_straight_segment_is_timed_at_least_as_fast_as_toppra_times_it(
    robot: Robot, seed: int, agents: str
) -> None:
    """A two-point path goes stop-and-go (the trapezoid is time-optimal on a line), but for
    one that turns the base while it drives (its own-frame limits vary along the line): there
    both are tried. TOPP-RA, timing the same line with points along it, is no faster."""
    two = random_path(robot, np.random.default_rng(seed), agents, 2)
    along = two[0] + np.linspace(0.0, 1.0, 9)[:, None] * (two[1] - two[0])
    res, toppra = time_parameterize(robot, two), time_parameterize(robot, along)
    turns_while_driving = "base" in agents  # random_path moves every joint of the agents
    assert res.status is TimingStatus.SUCCESS
    assert turns_while_driving or res.method is TimingMethod.STOP_AND_GO
    assert toppra.method is TimingMethod.TOPPRA
    assert res.duration <= toppra.duration * (1.0 + 1e-3)
    v, a = limit_ratios(robot, res.trajectory)
    assert v <= 1 + TOL and a <= 1 + TOL


def test_toppra_is_never_slower_than_stopping_at_each_waypoint(robot: Robot) -> None:
    """The trajectory kept is at most as long as the stop-and-go one."""
    path = random_path(robot, np.random.default_rng(4), "left+right", 6)
    best = time_parameterize(robot, path)
    slow = time_parameterize(robot, path, TimingSettings(max_gridpoints=2))
    assert slow.status is TimingStatus.FALLBACK and slow.method is TimingMethod.STOP_AND_GO
    assert best.duration <= slow.duration + 1e-9


def test_fallback_respects_limits_and_stops_at_every_waypoint(robot: Robot) -> None:
    """The stop-and-go fallback is within the limits and at rest on every waypoint of the path."""
    path = random_path(robot, np.random.default_rng(5), "right+base", 4)
    res = time_parameterize(robot, path, TimingSettings(max_gridpoints=2))
    traj = res.trajectory
    v, a = limit_ratios(robot, traj)
    assert v <= 1 + TOL and a <= 1 + TOL and res.message
    for q in path:
        k = int(np.argmin(np.linalg.norm(traj.positions - q, axis=1)))
        assert np.allclose(traj.positions[k], q, atol=1e-9) and np.allclose(
            traj.velocities[k], 0.0, atol=1e-9
        )


def test_scaled_limits_slow_the_trajectory(robot: Robot) -> None:
    """Half the velocity and a quarter of the acceleration at least double the duration."""
    path = random_path(robot, np.random.default_rng(6), "left", 3)
    full = time_parameterize(robot, path)
    slow = time_parameterize(robot, path, TimingSettings(velocity_scale=0.5, acceleration_scale=0.25))
    assert slow.duration >= 2 * full.duration * 0.98


def test_degenerate_paths_give_a_zero_length_hold(robot: Robot) -> None:
    """A single configuration or repeated copies of it time to zero seconds, without error."""
    for path in (robot.home[None, :], np.repeat(robot.home[None, :], 4, axis=0)):
        res = time_parameterize(robot, path)
        assert res.method is TimingMethod.NONE and res.duration == 0.0
        assert np.array_equal(res.trajectory.positions[0], robot.home)


def test_repeated_waypoints_are_harmless(robot: Robot) -> None:
    """Consecutive duplicate waypoints do not break the parameterisation."""
    path = random_path(robot, np.random.default_rng(7), "left", 3)
    doubled = np.repeat(path, 2, axis=0)
    res = time_parameterize(robot, doubled)
    v, a = limit_ratios(robot, res.trajectory)
    assert v <= 1 + TOL and a <= 1 + TOL and res.duration > 0


def test_bad_path_shape_raises(robot: Robot) -> None:
    """A path with the wrong number of joints raises a BmmplanError naming the shape."""
    with pytest.raises(BmmplanError, match="shape"):
        time_parameterize(robot, np.zeros((3, robot.nq - 1)))


def test_hold_waits_at_rest(robot: Robot) -> None:
    """A hold lasts its duration with zero velocity; a negative duration raises."""
    h = hold(robot.home, 2.5)
    assert h.duration == 2.5 and np.all(h.velocities == 0.0)
    assert np.allclose(h.sample(1.0), robot.home)
    with pytest.raises(BmmplanError):
        hold(robot.home, -1.0)


def test_concatenation_adds_durations_and_rejects_jumps(robot: Robot) -> None:
    """Joined trajectories play back to back; a part starting elsewhere raises."""
    path = random_path(robot, np.random.default_rng(8), "left", 3)
    move = time_parameterize(robot, path).trajectory
    back = time_parameterize(robot, path[::-1]).trajectory
    joined = Trajectory.concatenate([move, hold(move.end, 1.0), back])
    assert joined.duration == pytest.approx(move.duration + 1.0 + back.duration)
    assert np.all(np.diff(joined.times) > 0)
    assert np.allclose(joined.sample(joined.duration), path[0])
    with pytest.raises(BmmplanError, match="jump"):
        Trajectory.concatenate([move, move])


def test_sample_interpolates_and_clamps(robot: Robot) -> None:
    """sample() returns the stored samples at their times and clamps times outside the trajectory."""
    traj = time_parameterize(robot, random_path(robot, np.random.default_rng(9), "left", 3)).trajectory
    assert np.allclose(traj.sample(traj.times[:5]), traj.positions[:5])
    assert np.allclose(traj.sample(traj.times[:5], order=1), traj.velocities[:5])
    assert np.allclose(traj.sample(-1.0), traj.start) and np.allclose(traj.sample(1e6), traj.end)
    assert traj.sample(np.linspace(0, traj.duration, 7)).shape == (7, robot.nq)


def test_trajectory_arrays_are_read_only(robot: Robot) -> None:
    """A trajectory's arrays cannot be changed in place."""
    traj = hold(robot.home, 1.0)
    with pytest.raises(ValueError):
        traj.positions[0, 0] = 1.0


def test_smooth_dense_path_is_timed_by_toppra_within_limits(robot: Robot) -> None:
    """On a dense smooth curve TOPP-RA beats stop-and-go and still respects every limit."""
    idx = list(robot.agent_set_by_name("left+base").indices)
    s = np.linspace(0.0, 1.0, 60)[:, None]
    path = np.repeat(robot.home[None, :], s.shape[0], axis=0)
    path[:, idx] += 0.4 * np.sin(np.pi * s * np.linspace(1.0, 2.0, len(idx))[None, :])
    res = time_parameterize(robot, path)
    assert res.method is TimingMethod.TOPPRA
    v, a = limit_ratios(robot, res.trajectory)
    assert v <= 1 + TOL and a <= 1 + TOL
    assert np.allclose(res.trajectory.velocities[[0, -1]], 0.0)


def consistency_ratio(robot: Robot, traj: Trajectory) -> float:
    """Worst |dq - mean(v) dt| over its bound a_max dt^2 / 4 (the validator's consistency rule), any joint."""
    dt = np.diff(traj.times)[:, None]
    residual = np.abs(
        np.diff(traj.positions, axis=0) - 0.5 * (traj.velocities[1:] + traj.velocities[:-1]) * dt
    )
    return float(np.max(residual / (0.25 * robot.acceleration_limit * dt**2 + TOL)))


@pytest.mark.parametrize("waypoints", [21, 41, 81])
def test_path_along_a_joint_limit_stays_inside_and_consistent(robot: Robot, waypoints: int) -> None:
    """Where a path runs along a joint limit the spline may not overshoot it: positions stay within the
    limits and agree with the velocities (regression: clipped positions broke the validator's consistency)."""
    j, i = robot.index_of("left_joint_5"), robot.index_of("left_joint_4")
    s = np.linspace(0.0, 1.0, waypoints)
    path = np.repeat(robot.home[None, :], waypoints, axis=0)
    path[:, i] += 0.9 * s
    path[:, j] = np.maximum(robot.lower[j], robot.lower[j] + 0.3 - 0.6 * np.sin(np.pi * s))
    res = time_parameterize(robot, path)
    traj = res.trajectory
    assert res.method is TimingMethod.TOPPRA
    assert robot.within_limits(traj.positions)
    assert consistency_ratio(robot, traj) <= 1.0
    v, a = limit_ratios(robot, traj)
    assert v <= 1 + TOL and a <= 1 + TOL
    assert np.allclose(traj.positions[[0, -1]], path[[0, -1]]) and np.allclose(traj.velocities[[0, -1]], 0.0)


@pytest.mark.parametrize(("seed", "agents"), [(10, "left"), (11, "right+base"), (12, "left+right")])
def test_positions_agree_with_velocities(robot: Robot, seed: int, agents: str) -> None:
    """Between two samples a joint moves the mean of its velocities times the interval, within a_max dt^2 / 4."""
    for waypoints in (3, 12):
        traj = time_parameterize(
            robot, random_path(robot, np.random.default_rng(seed), agents, waypoints)
        ).trajectory
        assert consistency_ratio(robot, traj) <= 1.0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_stop_and_go_duration_is_that_of_the_sampled_profile(robot: Robot, seed: int) -> None:
    rng = np.random.default_rng(seed)
    path = np.clip(robot.home + rng.normal(0.0, 0.4, (5, robot.nq)), robot.lower, robot.upper)
    vlim, alim = robot.velocity_limit, robot.acceleration_limit
    times = stop_and_go(path, vlim, alim, 0.01)[0]
    assert stop_and_go_duration(path, vlim, alim) == times[-1]
