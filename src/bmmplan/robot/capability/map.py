"""Capability maps: which end-effector poses an arm reaches, relative to its mount.

A map is a voxel grid in the arm's mount frame; each voxel holds a score per
approach direction (the end effector's z axis, binned on the sphere) and roll
bin (rotation about that axis). Scores are keyed by the arm's wrist point (where
its last three axes meet; the tip for an arm without a spherical wrist), whose
reach does not depend on the approach direction (see
:mod:`bmmplan.robot.capability.lookup`). The map is built from forward kinematics
of random joint vectors, vectorised, with one trick: turning the whole arm about
its first joint axis moves the wrist point on a circle and turns the approach
direction with it, so each forward-kinematics sample yields ``turns`` samples for
the cost of a 2D rotation.

A cell that any sample hit is only partly reachable near the workspace's
boundary, and marking it reachable errs there. So the hit flags are smoothed
over neighbouring directions and voxels into a score in [0, 1] (the weighted
fraction of the neighbourhood reached; this also fills cells that sampling
missed). A query interpolates the scores of its direction cell trilinearly
between the voxel centres around its wrist point, and the pose is reachable
when that score reaches ``threshold``. Per tip voxel and cell,
:attr:`CapabilityMap.score` is the highest score a pose of that cell can read
(an upper estimate); the reachability index of a tip voxel is the fraction of its
(direction, roll) cells whose upper score reaches ``threshold``, so a reachable
pose's voxel has a positive index and pruning by a low index errs towards keeping.
The map ignores collisions: the IK that follows checks them.

Maps are cached as ``.npz`` files (:mod:`bmmplan.robot.capability.cache` names and
writes them, :mod:`bmmplan.robot.capability.store` loads or builds them) keyed by a
hash of what they depend on in the robot model (the arm's kinematic chain in its
mount frame and its joint limits) and of the settings, in ``$BMMPLAN_CACHE_DIR``
(else ``$XDG_CACHE_HOME/bmmplan``, else ``~/.cache/bmmplan``); a changed arm or
setting has another key, so the map is rebuilt on first use. Two arms of the same
make share one file.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from bmmplan.errors import RobotError
from bmmplan.geometry import FloatArray
from bmmplan.robot.agents import Agent
from bmmplan.robot.capability.cache import cache_dir, map_key
from bmmplan.robot.capability.grid import (
    CapabilitySettings,
    DirectionBins,
    Grid,
    grid_for,
    roll_angle,
    roll_bin,
    sample_cells,
    smooth_hits,
)
from bmmplan.robot.capability.lookup import (
    corner_offsets,
    interpolate,
    interpolate_one,
    padded_table,
    tip_scores,
    wrist_offset,
    wrist_points,
)
from bmmplan.robot.chain import ArmChain, arm_chain
from bmmplan.robot.robot import Robot

logger = logging.getLogger(__name__)

__all__ = ["CapabilityMap", "Tables"]


class Tables(NamedTuple):
    """What a map derives from its wrist-keyed scores, uint8 both: ``score`` (see
    :attr:`CapabilityMap.score`) and ``padded``, the flat table its queries interpolate."""

    score: np.ndarray
    padded: np.ndarray


class CapabilityMap:
    """Reachability of one arm's end-effector poses, in the arm's mount frame.

    Attributes:
        robot: the robot it was built for.
        arm: the arm.
        settings: how the map was built.
        model_hash: the robot model's hash.
        grid: the voxel grid.
        bins: the approach-direction bins.
        offset: the tip's offset from the wrist point in the end-effector frame, shape (3,) [m].
        wrist_score: smoothed reach per cell keyed by the wrist point's voxel, shape
            (voxels, directions * roll_bins), uint8 (255 = 1); queries interpolate it.
        score: per tip voxel and cell, the highest ``wrist_score`` a pose of the cell reads,
            same shape and dtype.
        reachable: ``score >= threshold``, same shape (bools), by tip voxel.
        index: reachability index per tip voxel, shape (voxels,), in [0, 1].
        build_s: build time [s] (0 when unknown).
        source: ``"built"`` or ``"cache"``.
        tables: ``score`` and the padded table of ``wrist_score`` that queries read.
    """

    def __init__(
        self,
        robot: Robot,
        arm: Agent,
        settings: CapabilitySettings,
        grid: Grid,
        bins: DirectionBins,
        wrist_score: np.ndarray,
        *,
        build_s: float = 0.0,
        source: str = "built",
        like: CapabilityMap | None = None,
        tables: Tables | None = None,
    ) -> None:
        """Wrap built or loaded arrays (use :meth:`build` or :func:`~bmmplan.robot.capability.load_or_build`).

        ``like``: a map of the other arm with the same arrays, whose derived
        tables are shared rather than computed again. ``tables``: the tables
        derived from ``wrist_score`` for this arm (read from the cache), else
        computed.
        """
        self.robot = robot
        self.arm = arm
        self.settings = settings
        self.model_hash = robot.model_hash
        self.grid = grid
        self.bins = bins
        self.offset = wrist_offset(_chain(robot, arm))
        self.wrist_score = wrist_score
        twin = like.tables if like is not None and like.wrist_score is wrist_score else tables
        self.score: np.ndarray = (
            twin.score if twin else tip_scores(wrist_score, grid, bins, settings.roll_bins, self.offset)
        )
        self._least = min(255.0, max(1.0, 255.0 * settings.threshold))  # least reachable score
        self.reachable: np.ndarray = self.score >= self._least
        self.index: FloatArray = self.reachable.mean(axis=1)
        self._index = self.index.tolist()  # the fastest element access from Python
        self.build_s = build_s
        self.source = source
        self._table: np.ndarray = twin.padded if twin else padded_table(wrist_score, grid)
        self.tables: Tables = Tables(self.score, self._table)
        self._corners = corner_offsets(grid)
        self._view = self._table.data  # a memoryview: the fastest element access from Python
        self._offset = tuple(float(v) for v in self.offset)
        self._polar_frame = tuple(tuple(float(v) for v in vec) for vec in (bins.axis, bins.e1, bins.e2))
        self._per_ring = [int(v) for v in bins.per_ring]
        self._ring_start = [int(v) for v in bins.start]
        self._base_idx: tuple[int, ...] = ()
        self._mount_in_base: pin.SE3 | None = None
        self._mount_in_base = self._mount_from_base()
        self._grid_origin = tuple(float(v) for v in grid.origin)
        fixed = self._mount_in_base or pin.SE3.Identity()
        self._mount_rot_t = fixed.rotation.T.tolist()  # rows of M.R^T
        self._mount_trans = fixed.translation.tolist()

    # ------------------------------------------------------------------ building
    @staticmethod
    def build(
        robot: Robot,
        arm: Agent,
        settings: CapabilitySettings | None = None,
        progress: Callable[[float], None] | None = None,
    ) -> CapabilityMap:
        """Build a map by sampling (no cache).

        Args:
            robot: the robot.
            arm: which arm.
            settings: discretisation and sample counts.
            progress: called with the fraction done, in [0, 1].

        Raises:
            RobotError: the arm is not a serial chain of revolute joints.
        """
        s = settings or CapabilitySettings()
        t0 = time.perf_counter()
        chain = _chain(robot, arm)
        bins = DirectionBins(s.directions, chain.axes[0])
        grid = grid_for(chain, s.voxel)
        offset = wrist_offset(chain)
        width = bins.count * s.roll_bins
        reached = np.zeros(grid.size * width, dtype=bool)
        idx = list(robot.indices(arm))
        lower, upper = robot.lower[idx], robot.upper[idx]
        rng = np.random.default_rng(s.seed)
        total = max(1, s.samples // max(1, s.turns))
        chunk = max(1, 1_000_000 // max(1, s.turns))
        for start in range(0, total, chunk):
            m = min(chunk, total - start)
            qs = rng.uniform(lower, upper, (m, len(idx)))
            reached[sample_cells(chain, bins, grid, s, qs, (lower[0], upper[0]), rng, offset)] = True
            if progress is not None:
                progress(min(1.0, (start + m) / total))
        cap = CapabilityMap(
            robot, arm, s, grid, bins, smooth_hits(reached.reshape(grid.size, width), grid, bins, s)
        )
        cap.build_s = time.perf_counter() - t0  # the tip voxels' resampling included
        logger.info("capability map of the %s arm built in %.1f s", arm.value, cap.build_s)
        return cap

    # ------------------------------------------------------------------ queries
    def query(self, poses_in_mount: FloatArray) -> tuple[np.ndarray, np.ndarray]:
        """Reachability of end-effector poses given in the mount frame.

        Args:
            poses_in_mount: homogeneous matrices, shape (n, 4, 4) (or (4, 4)).

        Returns:
            ``reachable`` (n,) bools and the tip voxel's reachability ``index`` (n,) in [0, 1]
            (0 outside the grid).
        """
        poses = np.asarray(poses_in_mount, dtype=float).reshape(-1, 4, 4)
        voxel, inside = self.grid.index(poses[:, :3, 3])
        cell = self.bins.index(poses[:, :3, 2])
        if self.settings.roll_bins > 1:
            roll = roll_angle(poses[:, :3, 2], poses[:, :3, 0], self.bins)
            cell = cell * self.settings.roll_bins + roll_bin(roll, self.settings.roll_bins)
        score = interpolate(self._table, self.grid, wrist_points(poses, self.offset), cell)
        return (score >= self._least) & inside, np.where(inside, self.index[voxel], 0.0)

    def query_one(self, pose_in_mount: pin.SE3) -> tuple[bool, float]:
        """:meth:`query` for one pose, in plain Python arithmetic (no array overhead)."""
        m = pose_in_mount.homogeneous.tolist()
        return self._query_parts(
            (m[0][3], m[1][3], m[2][3]), (m[0][2], m[1][2], m[2][2]), (m[0][0], m[1][0], m[2][0])
        )

    def _query_parts(self, p: Sequence[float], d: Sequence[float], x: Sequence[float]) -> tuple[bool, float]:
        """One pose by its position, approach axis and x axis in the mount frame."""
        grid, bins = self.grid, self.bins
        o, v, shape = self._grid_origin, grid.voxel, grid.shape
        i, j, k = math.floor((p[0] - o[0]) / v), math.floor((p[1] - o[1]) / v), math.floor((p[2] - o[2]) / v)
        if not (0 <= i < shape[0] and 0 <= j < shape[1] and 0 <= k < shape[2]):
            return False, 0.0
        voxel = (i * shape[1] + j) * shape[2] + k
        u0, u1, u2 = self._offset  # the wrist point is p - R u, R = [x, d x x, d]
        y = (d[1] * x[2] - d[2] * x[1], d[2] * x[0] - d[0] * x[2], d[0] * x[1] - d[1] * x[0])
        w = (
            p[0] - (x[0] * u0 + y[0] * u1 + d[0] * u2),
            p[1] - (x[1] * u0 + y[1] * u1 + d[1] * u2),
            p[2] - (x[2] * u0 + y[2] * u1 + d[2] * u2),
        )
        (ax0, ax1, ax2), (e10, e11, e12), (e20, e21, e22) = self._polar_frame
        polar = math.acos(max(-1.0, min(1.0, d[0] * ax0 + d[1] * ax1 + d[2] * ax2)))
        ring = min(int(polar * bins.rings / math.pi), bins.rings - 1)
        n = self._per_ring[ring]
        azimuth = math.atan2(d[0] * e20 + d[1] * e21 + d[2] * e22, d[0] * e10 + d[1] * e11 + d[2] * e12) % (
            2.0 * math.pi
        )
        cell = self._ring_start[ring] + min(int(azimuth * n / (2.0 * math.pi)), n - 1)
        if self.settings.roll_bins > 1:
            roll = roll_angle(np.array([d], dtype=float), np.array([x], dtype=float), bins)
            cell = cell * self.settings.roll_bins + int(roll_bin(roll, self.settings.roll_bins)[0])
        score = interpolate_one(self._view, o, v, shape, self._corners, w, cell)
        return score >= self._least, self._index[voxel]

    def query_world(self, q: FloatArray, targets: Sequence[pin.SE3]) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`query` for world end-effector targets, the mount placed by configuration ``q`` (nq,)."""
        if self._mount_in_base is not None and len(targets) == 1:  # the planner's usual query
            flag, index = self.query_world_one(q, targets[0])
            return np.array([flag]), np.array([index])
        if self._mount_in_base is not None and len(targets) <= 4:
            answers = [self.query_world_one(q, t) for t in targets]
            return np.array([a for a, _ in answers], dtype=bool), np.array(
                [i for _, i in answers], dtype=float
            )
        mount = self.robot.mount_pose(q, self.arm)
        world = np.array([t.homogeneous for t in targets]).reshape(-1, 4, 4)
        return self.query(np.asarray(mount.inverse().homogeneous) @ world)

    def query_world_one(self, q: FloatArray, target: pin.SE3) -> tuple[bool, float]:
        """One world target: (reachable, index), the fastest single query (a few microseconds).

        With the mount carried by a planar base at ``Rz(yaw) * M`` plus ``(x, y, 0)``, a world
        vector ``w`` is ``M.R^T (Rz^T w)`` in the mount frame, and a point also loses ``M.t``.
        """
        if self._mount_in_base is None:
            return self.query_one(self.robot.mount_pose(q, self.arm).actInv(target))
        bx, by, byaw = self._base_idx
        yaw = float(q[byaw])
        c, s = math.cos(yaw), math.sin(yaw)
        (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = self._mount_rot_t
        t0, t1, t2 = self._mount_trans
        m0, m1, m2, _ = target.homogeneous.tolist()
        px, py = m0[3] - float(q[bx]), m1[3] - float(q[by])
        v0, v1, v2 = c * px + s * py - t0, -s * px + c * py - t1, m2[3] - t2
        p = (a0 * v0 + a1 * v1 + a2 * v2, b0 * v0 + b1 * v1 + b2 * v2, c0 * v0 + c1 * v1 + c2 * v2)
        v0, v1, v2 = c * m0[2] + s * m1[2], -s * m0[2] + c * m1[2], m2[2]
        d = (a0 * v0 + a1 * v1 + a2 * v2, b0 * v0 + b1 * v1 + b2 * v2, c0 * v0 + c1 * v1 + c2 * v2)
        v0, v1, v2 = c * m0[0] + s * m1[0], -s * m0[0] + c * m1[0], m2[0]
        x = (a0 * v0 + a1 * v1 + a2 * v2, b0 * v0 + b1 * v1 + b2 * v2, c0 * v0 + c1 * v1 + c2 * v2)
        return self._query_parts(p, d, x)

    def _mount_from_base(self) -> pin.SE3 | None:
        """The mount in the base frame when the mount moves only with a planar x, y, yaw base, else None."""
        robot, arm = self.robot, self.arm
        self._base_idx = robot.indices(Agent.BASE)
        fixed = robot.mount_pose(robot.put(robot.home, Agent.BASE, np.zeros(3)), arm)
        rng = np.random.default_rng(0)
        for _ in range(3):
            q = robot.random_configuration(rng)
            x, y, yaw = (float(q[i]) for i in self._base_idx)
            base = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, yaw), np.array([x, y, 0.0]))
            if not (base * fixed).isApprox(robot.mount_pose(q, arm), 1e-9):
                return None
        return fixed

    # ------------------------------------------------------------------ cache
    @staticmethod
    def cache_key(robot: Robot, arm: Agent, settings: CapabilitySettings) -> str:
        """Hash of what the map depends on: the arm's kinematic chain and joint limits (from the
        robot model), the settings but the query threshold, and the file format.

        Two arms with the same chain and limits in their mount frames share a map.
        """
        idx = list(robot.indices(arm))
        return map_key(_chain(robot, arm), robot.lower[idx], robot.upper[idx], settings)

    @staticmethod
    def cache_path(robot: Robot, arm: Agent, settings: CapabilitySettings | None = None) -> Path:
        """Where the map for this arm and these settings is cached."""
        key = CapabilityMap.cache_key(robot, arm, settings or CapabilitySettings())
        return cache_dir() / f"capmap-{key}.npz"


def _chain(robot: Robot, arm: Agent) -> ArmChain:
    chain = arm_chain(robot, arm, robot.model.createData())
    if chain is None:
        raise RobotError(
            f"the {arm.value} arm is not a serial chain of revolute X/Y/Z joints: no capability map"
        )
    return chain
