"""Poses and SE(3) helpers.

A :class:`Pose` is an immutable rigid transform stored as a position [m] and a
unit quaternion (x, y, z, w). Conversions go through ``pinocchio.SE3``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from bmmplan.errors import BmmplanError

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Pose:
    """A rigid transform: position [m] and unit quaternion (qx, qy, qz, qw)."""

    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quaternion: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)

    @staticmethod
    def identity() -> Pose:
        """The identity transform."""
        return Pose()

    @staticmethod
    def from_xyz_rpy(
        x: float, y: float, z: float, roll: float = 0.0, pitch: float = 0.0, yaw: float = 0.0
    ) -> Pose:
        """Build from a position [m] and roll-pitch-yaw angles [rad] (R = Rz(yaw) Ry(pitch) Rx(roll))."""
        rot = pin.rpy.rpyToMatrix(roll, pitch, yaw)
        return Pose.from_rotation((x, y, z), rot)

    @staticmethod
    def from_rotation(position: Sequence[float] | FloatArray, rotation: FloatArray) -> Pose:
        """Build from a position [m] and a 3x3 rotation matrix."""
        q = pin.Quaternion(np.asarray(rotation, dtype=float))
        q.normalize()
        c = q.coeffs()
        p = np.asarray(position, dtype=float)
        return Pose(
            (float(p[0]), float(p[1]), float(p[2])),
            (float(c[0]), float(c[1]), float(c[2]), float(c[3])),
        )

    @staticmethod
    def from_se3(transform: pin.SE3) -> Pose:
        """Build from a ``pinocchio.SE3``."""
        return Pose.from_rotation(transform.translation, transform.rotation)

    @staticmethod
    def from_matrix(matrix: FloatArray) -> Pose:
        """Build from a 4x4 homogeneous matrix."""
        m = np.asarray(matrix, dtype=float)
        return Pose.from_rotation(m[:3, 3], m[:3, :3])

    def to_se3(self) -> pin.SE3:
        """This pose as a ``pinocchio.SE3``."""
        qx, qy, qz, qw = self.quaternion
        rot = pin.Quaternion(qw, qx, qy, qz).toRotationMatrix()
        return pin.SE3(rot, np.array(self.position))

    def matrix(self) -> FloatArray:
        """This pose as a 4x4 homogeneous matrix."""
        return np.asarray(self.to_se3().homogeneous, dtype=float)

    def rotation(self) -> FloatArray:
        """The 3x3 rotation matrix."""
        return np.asarray(self.to_se3().rotation, dtype=float)

    def rpy(self) -> tuple[float, float, float]:
        """Roll, pitch, yaw [rad]."""
        r = pin.rpy.matrixToRpy(self.rotation())
        return (float(r[0]), float(r[1]), float(r[2]))

    def __mul__(self, other: Pose) -> Pose:
        """Composition: ``a * b`` is ``b`` expressed in the frame of ``a``'s parent."""
        return Pose.from_se3(self.to_se3() * other.to_se3())

    def inverse(self) -> Pose:
        """The inverse transform."""
        return Pose.from_se3(self.to_se3().inverse())

    def translated(self, dx: float, dy: float, dz: float) -> Pose:
        """The same orientation, moved by (dx, dy, dz) in the parent frame [m]."""
        x, y, z = self.position
        return Pose((x + dx, y + dy, z + dz), self.quaternion)

    def as_list(self) -> list[float]:
        """Seven numbers: x y z qx qy qz qw."""
        return [*self.position, *self.quaternion]


def pose_distance(a: Pose, b: Pose) -> tuple[float, float]:
    """Position error [m] and rotation angle [rad] between two poses."""
    dp = float(np.linalg.norm(np.subtract(a.position, b.position)))
    dr = float(np.linalg.norm(pin.log3(a.rotation().T @ b.rotation())))
    return dp, dr


def parse_pose(values: Sequence[float], *, normalize: bool = True) -> Pose:
    """Parse 6 numbers (x y z roll pitch yaw) or 7 (x y z qx qy qz qw).

    Args:
        values: the numbers, lengths in [m], angles in [rad].
        normalize: scale a non-unit quaternion to unit length (a zero one is an error).

    Raises:
        BmmplanError: on a wrong count, a non-finite number or a zero quaternion.
    """
    vals = [float(v) for v in values]
    if not all(math.isfinite(v) for v in vals):
        raise BmmplanError(f"pose has a non-finite number: {vals}")
    if len(vals) == 6:
        return Pose.from_xyz_rpy(*vals)
    if len(vals) == 7:
        q = np.array(vals[3:])
        n = float(np.linalg.norm(q))
        if n < 1e-9:
            raise BmmplanError("pose quaternion has zero length")
        if normalize:
            q = q / n
        return Pose((vals[0], vals[1], vals[2]), (float(q[0]), float(q[1]), float(q[2]), float(q[3])))
    raise BmmplanError(
        f"a pose has 6 numbers (x y z roll pitch yaw) or 7 (x y z qx qy qz qw), got {len(vals)}"
    )


def interpolate(a: Pose, b: Pose, s: float) -> Pose:
    """The pose a fraction ``s`` in [0, 1] of the way from ``a`` to ``b``.

    Position is interpolated linearly and orientation by slerp, so a straight-line
    task keeps its object on the line between the two positions.
    """
    pa, pb = np.array(a.position), np.array(b.position)
    qa = pin.Quaternion(a.quaternion[3], *a.quaternion[:3])
    qb = pin.Quaternion(b.quaternion[3], *b.quaternion[:3])
    q = qa.slerp(s, qb)
    return Pose.from_rotation(pa + s * (pb - pa), q.toRotationMatrix())
