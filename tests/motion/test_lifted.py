"""Retreat points: grippers lifted straight up, other joints untouched, None when blocked."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from bmmplan.api import resolve_problem
from bmmplan.assignment.spatial import SpatialSettings
from bmmplan.geometry import Pose
from bmmplan.motion import lifted as lifted_module
from bmmplan.motion.lifted import lifted
from bmmplan.motion.transit import plan_transit
from bmmplan.paths.result import MotionResult, MotionStatus, invalid_step
from bmmplan.robot.agents import Agent
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import NumericalIK
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Box, Obstacle, Scene
from bmmplan.search_setup import SearchSettings, build_components


def test_the_gripper_rises_and_nothing_else_moves(robot: Robot) -> None:
    """The left end effector ends 10 cm higher with its orientation kept; the other agents stay."""
    agents = robot.agent_set_by_name("left")
    q = robot.home
    up = lifted(robot, NumericalIK(robot), CollisionChecker(robot), q, agents, 0.1, 0.005)
    assert up is not None
    before, after = robot.ee_pose(q, Agent.LEFT), robot.ee_pose(up, Agent.LEFT)
    assert np.allclose(after.translation - before.translation, [0.0, 0.0, 0.1], atol=1e-4)
    assert np.allclose(after.rotation, before.rotation, atol=1e-4)
    others = [i for i in range(robot.nq) if i not in agents.indices]
    assert np.array_equal(up[others], q[others])


def test_a_ceiling_over_the_gripper_gives_none(robot: Robot) -> None:
    """A plate 5 cm above the gripper blocks the way up: no retreat point."""
    q = robot.home
    tip = robot.ee_pose(q, Agent.LEFT).translation
    plate = Obstacle("plate", Box((0.3, 0.3, 0.01)), Pose.from_xyz_rpy(tip[0], tip[1], tip[2] + 0.05 + 0.06))
    checker = CollisionChecker(robot, Scene((plate,)))
    assert checker.is_valid(q)
    agents = robot.agent_set_by_name("left")
    assert lifted(robot, NumericalIK(robot), checker, q, agents, 0.1, 0.005) is None


def test_a_spent_budget_gets_a_second_try_between_lifted_ends(
    robot: Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    """When the direct problem times out, the window planner plans between the lifted
    ends and returns start, lifted start, ..., lifted goal, goal."""
    problem = resolve_problem("attach_board")
    parts = build_components(
        problem, robot, SearchSettings(spatial=SpatialSettings(use_capability_map=False))
    )
    planner = parts.motion
    real = lifted_module.plan_p2p
    calls: list[np.ndarray] = []

    def first_times_out(*args: Any) -> MotionResult:
        calls.append(np.asarray(args[2]))
        if len(calls) == 1:
            return MotionResult(MotionStatus.TIMEOUT, np.empty((0, robot.nq)), 1.0, 10, "RRTConnect", "left")
        return real(*args)

    monkeypatch.setattr(lifted_module, "plan_p2p", first_times_out)
    agents = robot.agent_set_by_name("left")
    q0 = robot.home
    q1 = q0.copy()
    q1[list(robot.indices(Agent.LEFT))[:2]] += (0.3, -0.3)
    checker = planner.checkers.get(Scene(()), ())
    transit = plan_transit(
        robot,
        planner.spatial.numeric,
        planner.checkers,
        checker,
        q0,
        q1,
        agents,
        planner.settings.transit,
        7,
        math.inf,
    )
    res = transit.result
    assert res.ok and transit.lifted and len(calls) == 2
    assert np.array_equal(res.path[0], q0) and np.array_equal(res.path[-1], q1)
    lift = robot.ee_pose(calls[1], Agent.LEFT).translation - robot.ee_pose(q0, Agent.LEFT).translation
    assert np.allclose(lift, [0.0, 0.0, planner.settings.retreat_lift], atol=1e-4)
    assert invalid_step(checker, res.path, 0.005) is None
