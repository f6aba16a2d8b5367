"""A transit whose way round a wall lies outside the base's first box is found in a wider one."""

from __future__ import annotations

import math

import numpy as np

from bmmplan.geometry import Pose
from bmmplan.motion.lifted import LiftedEnds
from bmmplan.motion.p2p import P2PSettings
from bmmplan.motion.transit import TransitSettings, plan_transit
from bmmplan.paths.result import MotionStatus, invalid_step
from bmmplan.robot.agents import Agent
from bmmplan.robot.checker_cache import CheckerCache
from bmmplan.robot.ik import NumericalIK
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Box, Obstacle, Scene


def _settings(wider: tuple[float, ...]) -> TransitSettings:
    p2p = P2PSettings(resolution=0.05, time_per_agent=60.0, checks_per_agent=10_000, base_margin=1.0)
    return TransitSettings(p2p, LiftedEnds(lift=0.0), wider)


def test_a_wall_between_the_ends_is_passed_round_in_a_wider_box(robot: Robot) -> None:
    """A 4 m wall between start and goal, 1 m either side: no box 1 m round the ends holds
    a way round its end; the 3 m one does, and the path found goes beyond the first box."""
    wall = Obstacle("wall", Box((4.0, 0.1, 2.0)), Pose.from_xyz_rpy(0.0, 0.0, 1.0, 0.0, 0.0, 0.0))
    cache = CheckerCache(robot)
    checker = cache.get(Scene((wall,)), ())
    agents = robot.agent_set_by_name("left+base")
    q0 = robot.home.copy()
    base = list(robot.indices(Agent.BASE))
    q0[base] = (0.0, -1.0, 0.0)
    q1 = q0.copy()
    q1[base] = (0.0, 1.0, 0.0)
    assert checker.is_valid(q0) and checker.is_valid(q1)

    def transit(wider: tuple[float, ...]):  # type: ignore[no-untyped-def]
        return plan_transit(
            robot, NumericalIK(robot), cache, checker, q0, q1, agents, _settings(wider), 3, math.inf
        )

    narrow = transit(())
    assert narrow.result.status is MotionStatus.TIMEOUT
    wide = transit((3.0,))
    assert wide.result.ok and wide.margin == 3.0
    assert wide.result.collision_checks > narrow.result.collision_checks  # both tries counted
    xs = wide.result.path[:, base[0]]
    assert np.max(np.abs(xs)) > 1.5  # round the wall's end, 2 m out: beyond the first box
    assert invalid_step(checker, wide.result.path, 0.005) is None
