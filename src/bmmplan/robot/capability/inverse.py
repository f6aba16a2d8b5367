"""Inverse capability maps: an arm's well-reachable cells seen from the base.

:func:`inverse_map` gives the :class:`InverseMap` of a capability map, built once
per map in a process. Building one takes a large share of a solve's set-up (the
reachable cells of a whole map, sorted), so the inverse of a map read from the
cache is cached beside it, as ``capinv-KEY.npz``: KEY hashes the map's key, the
query threshold, the inverse's own settings and the arm's mount on the base (two
arms that share a map have two inverses), and the file also records the map's
build time, so a rebuilt map (``bmmplan capmap build --force``) has its inverse
rebuilt too. The cached arrays are the built ones, bit for bit.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import weakref

import numpy as np
import pinocchio as pin

from bmmplan.geometry import FloatArray
from bmmplan.robot.agents import Agent
from bmmplan.robot.capability.cache import cache_dir, read_arrays, write_arrays
from bmmplan.robot.capability.map import CapabilityMap
from bmmplan.robot.robot import Robot

logger = logging.getLogger(__name__)

INVERSE_FORMAT = 1
MIN_INDEX = 0.4  # the least reachability index of a voxel whose cells are kept
MAX_CELLS = 300_000  # at most this many cells are kept (a random subset)
_ARRAYS = ("centres", "approach", "weight")


class InverseMap:
    """One arm's capability map turned around: the well-reachable cells seen from the base.

    Each kept cell (a voxel centre and a direction-bin centre, both expressed in the
    base frame) says: a target at that height with that approach elevation is well
    reached when the base stands where the cell's centre lands on the target. The
    base is planar (x, y, yaw), so a target fixes the base yaw from the azimuths and
    then x, y from the cell's position.

    Attributes:
        centres: the kept cells' voxel centres in the base frame, by height, shape (k, 3) [m].
        approach: their approach directions in the base frame, shape (k, 3) (unit vectors).
        weight: their voxels' squared reachability index, shape (k,).
    """

    def __init__(
        self, robot: Robot, cap: CapabilityMap, centres: FloatArray, approach: FloatArray, weight: FloatArray
    ) -> None:
        """Wrap kept cells of ``cap`` sorted by height (use :meth:`build` or :func:`inverse_map`)."""
        self.robot = robot
        self.map = cap
        self.centres = centres
        self.approach = approach
        self.weight = weight
        self.heights = self.centres[:, 2]
        self.height_tolerance = 0.5 * cap.settings.voxel
        self.elevation_tolerance = float(np.sin(0.5 * np.sqrt(4.0 * np.pi / cap.bins.count)))

    @staticmethod
    def build(
        robot: Robot, cap: CapabilityMap, min_index: float = MIN_INDEX, max_cells: int = MAX_CELLS
    ) -> InverseMap:
        """Reachable cells of ``cap`` in voxels whose index is at least ``min_index``, at most
        ``max_cells`` of them (a random subset, seeded from the map's settings)."""
        mount = _mount_in_base(robot, cap.arm)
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
        return InverseMap(robot, cap, centres[order], approach[order], cap.index[voxel][order] ** 2)

    def candidates(
        self, target: pin.SE3, rng: np.random.Generator, n: int, heading: float = 0.0
    ) -> FloatArray:
        """Up to ``n`` base poses (x, y, yaw), shape (k, 3), that put ``target`` in a kept cell.

        For a vertical approach (any yaw will do) the yaw is drawn relative to
        ``heading`` [rad], the base's yaw now, so that the same draws give the same
        poses relative to the robot wherever the world's axes point.
        """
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
            yaw = heading + rng.uniform(-math.pi, math.pi, len(pick))
        else:
            yaw = math.atan2(u[1], u[0]) - cell_az
        yaw = np.mod(yaw + math.pi, 2.0 * math.pi) - math.pi
        c, s = np.cos(yaw), np.sin(yaw)
        cx, cy = self.centres[pick, 0], self.centres[pick, 1]
        return np.stack([p[0] - (c * cx - s * cy), p[1] - (s * cx + c * cy), yaw], axis=1)


_INVERSE: weakref.WeakKeyDictionary[CapabilityMap, InverseMap] = weakref.WeakKeyDictionary()


def inverse_map(robot: Robot, cap: CapabilityMap) -> InverseMap:
    """The :class:`InverseMap` of ``cap``: built once per map in a process, and for a map
    read from the cache, read from (or written to) the file beside it."""
    if cap not in _INVERSE:
        _INVERSE[cap] = _load_or_build(robot, cap)
    return _INVERSE[cap]


def inverse_key(robot: Robot, cap: CapabilityMap) -> str:
    """Hash of what the inverse of ``cap`` depends on: the map's key and threshold, the
    inverse's settings, the arm's mount in the base frame and the file format."""
    fields = [INVERSE_FORMAT, CapabilityMap.cache_key(robot, cap.arm, cap.settings)]
    fields += [cap.settings.threshold, MIN_INDEX, MAX_CELLS]
    digest = hashlib.sha256(json.dumps(fields).encode())
    mount = np.asarray(_mount_in_base(robot, cap.arm).homogeneous, dtype=float)
    digest.update((np.round(mount, 9) + 0.0).tobytes())  # no -0.0
    return digest.hexdigest()[:16]


def _load_or_build(robot: Robot, cap: CapabilityMap) -> InverseMap:
    """The cached inverse of ``cap`` when its key and the map's build time match, else a new one
    (cached when ``cap`` came from the cache: a map made in memory may differ from its file)."""
    if cap.source != "cache":
        return InverseMap.build(robot, cap)
    key = inverse_key(robot, cap)
    path = cache_dir() / f"capinv-{key}.npz"
    if path.is_file():
        try:
            meta, arrays = read_arrays(path, _ARRAYS)
            if meta["key"] == key and meta["map_build_s"] == cap.build_s:
                return InverseMap(robot, cap, *(arrays[name] for name in _ARRAYS))
            logger.info("the inverse map %s is for another build of its map: rebuilt", path)
        except (OSError, ValueError, KeyError) as exc:
            logger.warning("ignoring unreadable inverse map %s: %s", path, exc)
    inverse = InverseMap.build(robot, cap)
    meta = {"format": INVERSE_FORMAT, "key": key, "arm": cap.arm.value, "map_build_s": cap.build_s}
    try:
        write_arrays(path, meta, {name: getattr(inverse, name) for name in _ARRAYS}, compress=False)
    except OSError as exc:
        logger.warning("cannot cache the inverse map at %s: %s", path, exc)
    return inverse


def _mount_in_base(robot: Robot, arm: Agent) -> pin.SE3:
    """The arm's mount in the base frame (the base at the origin, the rest at home)."""
    return robot.mount_pose(robot.put(robot.home, Agent.BASE, np.zeros(3)), arm)
