"""Retreat points: a configuration with the grippers lifted straight up.

A point-to-point goal where an object is set down among obstacles (a hammer put
back beside a crate, a part placed in a fixture), or a grasp reached between
walls, lies in a narrow region: the planner's random motions from it mostly hit
something, and it can spend its whole budget there. Lifting the grippers 10 cm
first leaves an easy problem between the two lifted points, and the straight
joint-space segment between each end and its lifted point is checked as finely
as any planned path.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from bmmplan.geometry import FloatArray
from bmmplan.motion.result import invalid_step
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
