"""The base's x, y, yaw taken relative to its start pose, and the box the planner samples it in.

OMPL samples a box of the base's x, y. In the frame of the base's start pose the box,
and so every sample and the path found, are the same relative to the robot wherever
the world's axes point: a rotated and shifted problem gets the rotated and shifted
path (``tests/test_invariance.py``).
"""

from __future__ import annotations

import numpy as np

from bmmplan.geometry import FloatArray
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.robot import Robot


class BaseFrame:
    """The moving joints' values with the base's (x, y, yaw) taken relative to its start pose.

    OMPL samples a box of the base's x, y: in this frame the box, and so every
    sample and the path found, are the same relative to the robot wherever the
    world's axes point (a rotated and shifted problem gets the rotated and shifted
    path). Without the base the values are the joints' own.
    """

    def __init__(self, robot: Robot, start: FloatArray, agents: AgentSet) -> None:
        """The frame of ``start``'s base pose, for the joints of ``agents``."""
        idx = list(agents.indices)
        self.base = [idx.index(i) for i in robot.indices(Agent.BASE)] if agents.has_base else []
        x, y, yaw = (float(start[i]) for i in robot.indices(Agent.BASE))
        self.origin, self.yaw = np.array([x, y]), yaw
        c, s = np.cos(yaw), np.sin(yaw)
        self.rot = np.array([[c, -s], [s, c]])

    def local(self, values: FloatArray) -> FloatArray:
        """World values of the moving joints, shape (..., n), in this frame."""
        out = np.array(values, dtype=float)
        if self.base:
            bx, by, byaw = self.base
            out[..., [bx, by]] = (out[..., [bx, by]] - self.origin) @ self.rot
            out[..., byaw] -= self.yaw
        return out

    def world(self, values: FloatArray) -> FloatArray:
        """Values in this frame, shape (..., n), back in the world."""
        out = np.array(values, dtype=float)
        if self.base:
            bx, by, byaw = self.base
            out[..., [bx, by]] = out[..., [bx, by]] @ self.rot.T + self.origin
            out[..., byaw] += self.yaw
        return out


def local_box(start: FloatArray, goal: FloatArray, margin: float, frame: BaseFrame) -> FloatArray:
    """The base's x, y box in ``frame`` [m]: the start and goal within ``margin``, shape (2, 2)."""
    bx, by, _ = frame.base
    ends = frame.local(np.array([start, goal]))[:, [bx, by]]
    return np.array([ends.min(axis=0) - margin, ends.max(axis=0) + margin])


def base_box(
    robot: Robot, start: FloatArray, goal: FloatArray, agents: AgentSet, margin: float
) -> tuple[FloatArray, FloatArray]:
    """The world box [m] of x, y that holds every base position the planner may try while
    it moves ``agents``: the box, in the start's base frame, within ``margin`` of the start
    and goal, and within the joint limits (the start's x, y when the base does not move)."""
    xy = list(robot.indices(Agent.BASE)[:2])
    if not agents.has_base:
        return start[xy].copy(), start[xy].copy()
    frame = BaseFrame(robot, start, agents)
    idx = list(agents.indices)
    box = local_box(start[idx], goal[idx], margin, frame)
    corners = np.array([[box[i, 0], box[j, 1]] for i in (0, 1) for j in (0, 1)]) @ frame.rot.T + frame.origin
    lo = np.maximum(robot.lower[xy], corners.min(axis=0))
    hi = np.minimum(robot.upper[xy], corners.max(axis=0))
    return lo, hi
