"""Lifted ends: a configuration with the grippers lifted straight up, and the
point-to-point query that tries again between such ends.

A point-to-point goal where an object is set down among obstacles (a hammer put
back beside a crate, a part placed in a fixture), or a grasp reached between
walls, lies in a narrow region: the planner's random motions from it mostly hit
something, and it can spend its whole budget there. Lifting the grippers 10 cm
first leaves an easy problem between the two lifted points, and the straight
joint-space segment between each end and its lifted point is checked as finely
as any planned path.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from bmmplan.geometry import FloatArray
from bmmplan.motion.p2p import P2PSettings, plan_p2p
from bmmplan.paths.result import MotionResult, MotionStatus, invalid_step
from bmmplan.robot.agents import AgentSet
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import NumericalIK
from bmmplan.robot.robot import Robot


def lifted(
    robot: Robot,
    ik: NumericalIK,
    checker: CollisionChecker,
    q: FloatArray,
    agents: AgentSet,
    lift: float,
    resolution: float,
) -> FloatArray | None:
    """``q`` with the end effectors of ``agents``' arms ``lift`` [m] higher, same orientation.

    Only the joints of ``agents`` move (a local IK solve from ``q``). ``None`` when
    the set has no arm, the solve does not converge, the result leaves the limits,
    or the straight segment from ``q`` to it is not free at ``resolution``.
    """
    targets = {}
    for arm in agents.arms:
        pose = robot.ee_pose(q, arm)
        targets[arm] = pin.SE3(pose.rotation, pose.translation + np.array([0.0, 0.0, lift]))
    if not targets:
        return None
    result = ik.refine(q, agents, targets)
    if not result.ok or result.q is None:
        return None
    up = np.asarray(result.q, dtype=float)
    if not robot.within_limits(up):
        return None
    if invalid_step(checker, np.array([q, up]), resolution) is not None:
        return None
    return up


@dataclass(frozen=True)
class LiftedEnds:
    """The second try of a point-to-point query whose budget ran out.

    Attributes:
        lift: how high the grippers are lifted [m] (0: never).
        share: the share of the first try's budget the second one gets.
        planner: the OMPL planner of the second try ("" for the first's).
    """

    lift: float = 0.1
    share: float = 0.5
    planner: str = "KPIECE1"


def plan_p2p_or_lifted(
    robot: Robot,
    ik: NumericalIK,
    checker: CollisionChecker,
    q_start: FloatArray,
    q_goal: FloatArray,
    agents: AgentSet,
    p2p: P2PSettings,
    seed: int,
    again: LiftedEnds,
    deadline: float,
) -> tuple[MotionResult, bool]:
    """Point to point; when the budget is spent without a path, a second try between
    the ends with the grippers lifted, with ``again.share`` of the budget, within
    ``deadline`` (``time.perf_counter()``).

    Returns:
        The result, and whether it is the second try's (between lifted ends).
    """
    result = plan_p2p(robot, checker, q_start, q_goal, agents, p2p, np.random.default_rng(seed))
    if result.status is not MotionStatus.TIMEOUT or again.lift <= 0.0 or not agents.arms:
        return result, False
    n = len(agents.agents)
    limit = min(p2p.time_per_agent * again.share, (deadline - time.perf_counter()) / n)
    if limit <= 0.0:
        return result, False
    ends = [
        lifted(robot, ik, checker, q, agents, again.lift, p2p.verify_resolution) for q in (q_start, q_goal)
    ]
    if ends[0] is None and ends[1] is None:
        return result, False
    up_start = q_start if ends[0] is None else ends[0]
    up_goal = q_goal if ends[1] is None else ends[1]
    second = dataclasses.replace(
        p2p,
        planner=again.planner or p2p.planner,
        checks_per_agent=int(p2p.checks_per_agent * again.share),
        time_per_agent=limit,
    )
    middle = plan_p2p(robot, checker, up_start, up_goal, agents, second, np.random.default_rng(seed + 1))
    if not middle.ok:
        return dataclasses.replace(middle, time_s=result.time_s + middle.time_s), False
    path = np.vstack([q_start, middle.path, robot.nearest_turn(middle.path[-1], q_goal)])
    path = path[np.r_[True, np.any(np.abs(np.diff(path, axis=0)) > 0.0, axis=1)]]  # no repeated points
    joined = dataclasses.replace(
        middle,
        path=path,
        time_s=result.time_s + middle.time_s,
        collision_checks=result.collision_checks + middle.collision_checks,
        planner=f"{middle.planner} via lifted ends",
    )
    return joined, True
