"""Inverse capability maps: an arm's well-reachable cells seen from the base.

:func:`inverse_map` gives the :class:`InverseMap` of a capability map, built once
per map in a process.
"""

from __future__ import annotations

import math
import weakref

import numpy as np
import pinocchio as pin

from bmmplan.geometry import FloatArray
from bmmplan.robot.agents import Agent
from bmmplan.robot.capability.map import CapabilityMap
from bmmplan.robot.robot import Robot


class InverseMap:
    """One arm's capability map turned around: the well-reachable cells seen from the base.

    Each kept cell (a voxel centre and a direction-bin centre, both expressed in the
    base frame) says: a target at that height with that approach elevation is well
    reached when the base stands where the cell's centre lands on the target. The
    base is planar (x, y, yaw), so a target fixes the base yaw from the azimuths and
    then x, y from the cell's position.
    """

    def __init__(
        self, robot: Robot, cap: CapabilityMap, min_index: float = 0.4, max_cells: int = 300_000
    ) -> None:
        """Reachable cells of ``cap`` in voxels whose index is at least ``min_index``, at most
        ``max_cells`` of them (a random subset, seeded from the map's settings)."""
        self.robot = robot
        self.map = cap
        q = robot.put(robot.home, Agent.BASE, np.zeros(3))
        mount = robot.mount_pose(q, cap.arm)  # the base at the origin: mount in the base frame
        good = np.flatnonzero(cap.index >= min_index)
        voxel, cell = np.nonzero(cap.reachable[good])
        voxel = good[voxel]
        if len(voxel) > max_cells:
            keep = np.random.default_rng(cap.settings.seed).choice(len(voxel), max_cells, replace=False)
            voxel, cell = voxel[keep], cell[keep]
        direction = cell // cap.settings.roll_bins
        centres = cap.grid.centres()[voxel] @ mount.rotation.T + mount.translation
        approach = cap.bins.centres()[direction] @ mount.rotation.T
        order = np.argsort(centres[:, 2], kind="stable")
        self.centres = centres[order]
        self.approach = approach[order]
        self.weight = cap.index[voxel][order] ** 2
        self.heights = self.centres[:, 2]
        self.height_tolerance = 0.5 * cap.settings.voxel
        self.elevation_tolerance = float(np.sin(0.5 * np.sqrt(4.0 * np.pi / cap.bins.count)))

    def candidates(self, target: pin.SE3, rng: np.random.Generator, n: int) -> FloatArray:
        """Up to ``n`` base poses (x, y, yaw), shape (k, 3), that put ``target`` in a kept cell."""
        p, u = np.asarray(target.translation), np.asarray(target.rotation[:, 2])
        lo, hi = np.searchsorted(self.heights, [p[2] - self.height_tolerance, p[2] + self.height_tolerance])
        approach = self.approach[lo:hi]
        ok = np.abs(approach[:, 2] - u[2]) <= self.elevation_tolerance
        if not ok.any():
            return np.zeros((0, 3))
        rows = np.flatnonzero(ok) + lo
        weight = self.weight[rows]
        pick = rng.choice(rows, size=min(n, len(rows)), replace=False, p=weight / weight.sum())
        cell_az = np.arctan2(self.approach[pick, 1], self.approach[pick, 0])
        if np.hypot(u[0], u[1]) < 1e-6:  # a vertical approach: any yaw
            yaw = rng.uniform(-math.pi, math.pi, len(pick))
        else:
            yaw = math.atan2(u[1], u[0]) - cell_az
        yaw = np.mod(yaw + math.pi, 2.0 * math.pi) - math.pi
        c, s = np.cos(yaw), np.sin(yaw)
        cx, cy = self.centres[pick, 0], self.centres[pick, 1]
        return np.stack([p[0] - (c * cx - s * cy), p[1] - (s * cx + c * cy), yaw], axis=1)


_INVERSE: weakref.WeakKeyDictionary[CapabilityMap, InverseMap] = weakref.WeakKeyDictionary()


def inverse_map(robot: Robot, cap: CapabilityMap) -> InverseMap:
    """The :class:`InverseMap` of ``cap`` (built once per map)."""
    if cap not in _INVERSE:
        _INVERSE[cap] = InverseMap(robot, cap)
    return _INVERSE[cap]
