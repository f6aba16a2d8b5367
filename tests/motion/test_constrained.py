"""Constrained motion: straight lines, hold-still while the base moves, two-arm carry, failures."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from bmmplan.errors import BmmplanError
from bmmplan.geometry import Pose
from bmmplan.motion.timing import time_parameterize
from bmmplan.paths.constrained import ConstrainedRequest, ConstrainedSettings, plan_constrained
from bmmplan.paths.result import MotionStatus
from bmmplan.robot.agents import Agent
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import NumericalIK
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Box, Obstacle, Scene

# The follower's time limit is a backstop against a stuck search, not part of what
# these tests check: a busy machine must not turn a CONSTRAINT_FAILED into a TIMEOUT.
UNHURRIED = ConstrainedSettings(time_per_agent=600.0)

MM = 1e-3
HELD = {Agent.LEFT: Pose.identity()}  # the object frame is the left end-effector frame


@pytest.fixture(scope="module")
def ik(robot: Robot) -> NumericalIK:
    """The numerical IK solver."""
    return NumericalIK(robot)


@pytest.fixture(scope="module")
def free(robot: Robot) -> CollisionChecker:
    """A checker with no obstacles."""
    return CollisionChecker(robot)


def left_ee(robot: Robot) -> Pose:
    """The left end effector at home."""
    return Pose.from_se3(robot.ee_pose(robot.home, Agent.LEFT))


def distance_to_line(points: np.ndarray, origin: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Distance of each point (n, 3) to the line through ``origin`` along unit ``direction``."""
    v = points - origin
    return np.asarray(np.linalg.norm(v - np.outer(v @ direction, direction), axis=1))


def test_line_keeps_the_end_effector_on_the_line(
    robot: Robot, ik: NumericalIK, free: CollisionChecker
) -> None:
    """Along a 15 cm line the end effector is within 1 mm of it at every waypoint and every timed sample."""
    a = left_ee(robot)
    d = a.rotation()[:, 2]
    req = ConstrainedRequest.line(a, a.translated(*(0.15 * d)), HELD)
    res = plan_constrained(robot, free, ik, robot.home, robot.agent_set_by_name("left"), req, UNHURRIED)
    assert res.ok and res.planner == "constrained:line" and res.ik_calls > 0
    assert np.array_equal(res.path[0], robot.home)
    traj = time_parameterize(robot, res.path).trajectory
    for configs in (res.path, traj.positions):
        points = np.array([robot.ee_pose(q, Agent.LEFT).translation for q in configs])
        assert distance_to_line(points, np.array(a.position), d).max() < MM
        assert np.linalg.norm(points[-1] - np.array(a.position) - 0.15 * d) < MM
    others = [i for i in range(robot.nq) if i not in robot.indices(Agent.LEFT)]
    assert np.all(res.path[:, others] == robot.home[others])


def test_line_out_of_the_workspace_fails_with_where(
    robot: Robot, ik: NumericalIK, free: CollisionChecker
) -> None:
    """A 1.5 m line cannot be followed: the result names the fraction and the pose, and keeps what was followed."""
    a = left_ee(robot)
    d = a.rotation()[:, 2]
    req = ConstrainedRequest.line(a, a.translated(*(1.5 * d)), HELD)
    res = plan_constrained(robot, free, ik, robot.home, robot.agent_set_by_name("left"), req, UNHURRIED)
    assert res.status is MotionStatus.CONSTRAINT_FAILED and res.message
    assert res.failed_fraction is not None and 0.0 < res.failed_fraction < 1.0
    assert res.failed_pose == req.object_pose(res.failed_fraction)
    assert res.waypoints >= 2
    reached = robot.ee_pose(res.path[-1], Agent.LEFT).translation
    assert 0.0 < float((reached - np.array(a.position)) @ d) < 1.5 * res.failed_fraction + MM


def test_line_into_an_obstacle_reports_a_collision(robot: Robot, ik: NumericalIK) -> None:
    """A wall across the line stops the motion with COLLISION, naming the wall."""
    a = left_ee(robot)
    d = a.rotation()[:, 2]
    wall = Obstacle(
        "wall", Box((0.4, 0.4, 0.02)), Pose.from_rotation(np.array(a.position) + 0.12 * d, a.rotation())
    )
    checker = CollisionChecker(robot, Scene((wall,)))
    req = ConstrainedRequest.line(a, a.translated(*(0.2 * d)), HELD)
    res = plan_constrained(robot, checker, ik, robot.home, robot.agent_set_by_name("left"), req, UNHURRIED)
    assert res.status is MotionStatus.COLLISION and "wall" in res.message
    assert res.failed_fraction is not None and 0.2 < res.failed_fraction < 0.8


def test_hold_still_keeps_the_object_fixed_while_the_base_moves(
    robot: Robot, ik: NumericalIK, free: CollisionChecker
) -> None:
    """The base backs off 0.3 m and the left arm keeps the object within 1 mm of where it was."""
    a = left_ee(robot)
    base0 = robot.take(robot.home, Agent.BASE)
    goal = base0 + np.array([-0.3, 0.0, 0.0])
    req = ConstrainedRequest.hold_still(a, HELD, base0, goal)
    res = plan_constrained(robot, free, ik, robot.home, robot.agent_set_by_name("left+base"), req, UNHURRIED)
    assert res.ok and res.planner == "constrained:hold_still"
    assert np.allclose(robot.take(res.path[-1], Agent.BASE), goal)
    points = np.array([robot.ee_pose(q, Agent.LEFT).translation for q in res.path])
    assert np.linalg.norm(points - np.array(a.position), axis=1).max() < MM
    right = list(robot.indices(Agent.RIGHT))
    assert np.all(res.path[:, right] == robot.home[right])


def test_two_arm_carry_keeps_the_relative_pose(robot: Robot, ik: NumericalIK, free: CollisionChecker) -> None:
    """Both arms carry a box up 10 cm and turn it 0.3 rad; the grippers keep their relative pose."""
    left, right = (Pose.from_se3(robot.ee_pose(robot.home, arm)) for arm in (Agent.LEFT, Agent.RIGHT))
    box = Pose(tuple(0.5 * (np.array(left.position) + np.array(right.position))))
    grips = {Agent.LEFT: box.inverse() * left, Agent.RIGHT: box.inverse() * right}
    goal = Pose.from_xyz_rpy(*box.translated(0.0, 0.0, 0.1).position, 0.0, 0.0, 0.3)
    req = ConstrainedRequest.carry([box, goal], grips)
    res = plan_constrained(
        robot, free, ik, robot.home, robot.agent_set_by_name("left+right+base"), req, UNHURRIED
    )
    assert res.ok and res.planner == "constrained:carry"
    rel0 = robot.ee_pose(robot.home, Agent.LEFT).inverse() * robot.ee_pose(robot.home, Agent.RIGHT)
    for q in res.path:
        rel = robot.ee_pose(q, Agent.LEFT).inverse() * robot.ee_pose(q, Agent.RIGHT)
        err = pin.log6(rel0.inverse() * rel).vector
        assert np.linalg.norm(err[:3]) < MM and np.linalg.norm(err[3:]) < 1e-3
    end = robot.ee_pose(res.path[-1], Agent.LEFT)
    assert np.linalg.norm(end.translation - (goal * grips[Agent.LEFT]).to_se3().translation) < MM


def test_start_that_does_not_grip_fails_at_zero(
    robot: Robot, ik: NumericalIK, free: CollisionChecker
) -> None:
    """When the start's gripper is not at the first key frame the motion fails at s = 0."""
    a = left_ee(robot).translated(0.05, 0.0, 0.0)
    req = ConstrainedRequest.line(a, a.translated(0.0, 0.0, 0.1), HELD)
    res = plan_constrained(robot, free, ik, robot.home, robot.agent_set_by_name("left"), req, UNHURRIED)
    assert res.status is MotionStatus.CONSTRAINT_FAILED and res.failed_fraction == 0.0


def test_mismatched_agents_raise(robot: Robot, ik: NumericalIK, free: CollisionChecker) -> None:
    """A grip by an arm outside the agent set, or a base path without the base, raises."""
    a = left_ee(robot)
    line = ConstrainedRequest.line(a, a.translated(0.0, 0.0, 0.1), HELD)
    with pytest.raises(BmmplanError, match="left"):
        plan_constrained(robot, free, ik, robot.home, robot.agent_set_by_name("right"), line, UNHURRIED)
    base0 = robot.take(robot.home, Agent.BASE)
    still = ConstrainedRequest.hold_still(a, HELD, base0, base0 + 0.1)
    with pytest.raises(BmmplanError, match="base"):
        plan_constrained(robot, free, ik, robot.home, robot.agent_set_by_name("left"), still, UNHURRIED)
    with pytest.raises(BmmplanError, match="two-arm carry"):
        ConstrainedRequest.carry([a, a], HELD)


def test_key_frames_are_interpolated_in_order(robot: Robot) -> None:
    """object_pose runs through every key frame, at its share of the path length."""
    a = left_ee(robot)
    frames = [a, a.translated(0.1, 0.0, 0.0), a.translated(0.1, 0.3, 0.0)]
    req = ConstrainedRequest(
        ConstrainedRequest.line(a, a, HELD).kind, tuple(frames), req_grips := ((Agent.LEFT, Pose()),)
    )
    assert req.grips == req_grips
    assert np.allclose(req.object_pose(0.0).position, frames[0].position)
    assert np.allclose(req.object_pose(0.25).position, frames[1].position)
    assert np.allclose(req.object_pose(1.0).position, frames[2].position)
