"""An arm as a product of exponentials in its mount frame: batched forward kinematics.

Closed-form IK (EAIK wants joint axes and offsets) and capability maps (millions of
forward-kinematics samples) both use this model of an arm; it is read from the
pinocchio model at zero joint angles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from bmmplan.geometry import FloatArray
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot


def pose_errors(actual: pin.SE3, target: pin.SE3) -> tuple[float, float]:
    """Position [m] and rotation [rad] distance between two poses."""
    diff = actual.actInv(target)
    return float(np.linalg.norm(diff.translation)), float(np.linalg.norm(pin.log3(diff.rotation)))


@dataclass(frozen=True)
class ArmChain:
    """An arm as a product of exponentials, in its mount frame at zero joint angles.

    Attributes:
        axes: joint axis directions, shape (dof, 3).
        offsets: from the mount to joint 1, between joints, and from the last joint
            to the end effector, shape (dof + 1, 3) [m].
        ee_rotation: the end effector's orientation at zero angles, shape (3, 3).
    """

    axes: FloatArray
    offsets: FloatArray
    ee_rotation: FloatArray

    def forward(self, qs: FloatArray) -> tuple[FloatArray, FloatArray]:
        """End-effector rotations (n, 3, 3) and positions (n, 3) in the mount frame for joints (n, dof)."""
        qs = np.atleast_2d(np.asarray(qs, dtype=float))
        n = len(qs)
        sines, versines = np.sin(qs), 1.0 - np.cos(qs)
        rot = np.empty((n, 3, 3))
        rot[:] = np.eye(3)
        pos = np.zeros((n, 3))
        for k, axis in enumerate(self.axes):
            flat = rot.reshape(-1, 3)
            pos += (flat @ self.offsets[k]).reshape(n, 3)
            skew = np.array(pin.skew(axis))
            # Rodrigues: R exp(K q) = R + sin(q) R K + (1 - cos(q)) R K^2
            r_k, r_k2 = (flat @ skew).reshape(n, 3, 3), (flat @ (skew @ skew)).reshape(n, 3, 3)
            r_k *= sines[:, k, None, None]
            r_k2 *= versines[:, k, None, None]
            rot += r_k
            rot += r_k2
        pos += (rot.reshape(-1, 3) @ self.offsets[-1]).reshape(n, 3)
        return (rot.reshape(-1, 3) @ self.ee_rotation).reshape(n, 3, 3), pos

    def matrices(self, qs: FloatArray) -> FloatArray:
        """End-effector poses in the mount frame as 4x4 matrices, (n, dof) -> (n, 4, 4)."""
        rot, pos = self.forward(qs)
        out = np.zeros((len(rot), 4, 4))
        out[:, :3, :3] = rot
        out[:, :3, 3] = pos
        out[:, 3, 3] = 1.0
        return out


_AXIS_COLUMN = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}


def arm_chain(robot: Robot, arm: Agent, data: pin.Data) -> ArmChain | None:
    """The arm's axes and offsets, or None when it is not a serial chain of X/Y/Z revolute joints."""
    model = robot.model
    by_q = {model.joints[j].idx_q: j for j in range(1, model.njoints)}
    joints = [by_q[i] for i in robot.indices(arm)]
    mount = model.frames[model.getFrameId(robot.mount_frames[arm])]
    ee = model.frames[model.getFrameId(robot.ee_frames[arm])]
    parents = [mount.parentJoint, *joints[:-1]]
    if (
        any(model.parents[j] != p for j, p in zip(joints, parents, strict=True))
        or ee.parentJoint != joints[-1]
    ):
        return None
    if any(model.joints[j].shortname() not in _AXIS_COLUMN for j in joints):
        return None
    q = robot.put(robot.home, arm, np.zeros(len(joints)))
    pin.framesForwardKinematics(model, data, q)
    m_inv = data.oMf[model.getFrameId(robot.mount_frames[arm])].inverse()
    axes, origins = [], []
    for j in joints:
        frame = m_inv * data.oMi[j]
        axes.append(frame.rotation[:, _AXIS_COLUMN[model.joints[j].shortname()]])
        origins.append(frame.translation)
    end = m_inv * data.oMf[model.getFrameId(robot.ee_frames[arm])]
    points = np.vstack([np.zeros(3), *origins, end.translation])
    return ArmChain(np.array(axes), np.diff(points, axis=0), np.array(end.rotation))
