"""Capability maps: which end-effector poses an arm reaches, relative to its mount.

A map is a voxel grid in the arm's mount frame; each voxel holds a score per
approach direction (the end effector's z axis, binned on the sphere) and roll
bin (rotation about that axis). It is built from forward kinematics of random
joint vectors, vectorised, with one trick: turning the whole arm about its first
joint axis moves the tip on a circle and turns the approach direction with it,
so each forward-kinematics sample yields ``turns`` samples for the cost of a 2D
rotation.

A cell that any sample hit is only partly reachable near the workspace's
boundary, and marking it reachable errs there. So the hit flags are smoothed
over neighbouring directions and voxels into a score in [0, 1] (the weighted
fraction of the neighbourhood reached; this also fills cells that sampling
missed), and a pose is reachable when its cell's score reaches ``threshold``.
The reachability index of a voxel is the fraction of its (direction, roll)
cells that are reachable. The map ignores collisions: the IK that follows checks
them.

Maps are cached as ``.npz`` files keyed by a hash of what they depend on in the
robot model (the arm's kinematic chain in its mount frame and its joint limits)
and of the settings, in ``$BMMPLAN_CACHE_DIR`` (else ``$XDG_CACHE_HOME/bmmplan``,
else ``~/.cache/bmmplan``); a changed arm or setting has another key, so the map
is rebuilt on first use. Two arms of the same make share one file.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from bmmplan.errors import RobotError
from bmmplan.geometry import FloatArray
from bmmplan.robot.agents import Agent
from bmmplan.robot.capability_grid import (
    CapabilitySettings,
    DirectionBins,
    Grid,
    grid_for,
    roll_angle,
    roll_bin,
    sample_cells,
    smooth_hits,
)
from bmmplan.robot.chain import ArmChain, arm_chain
from bmmplan.robot.robot import Robot

logger = logging.getLogger(__name__)

__all__ = ["CapabilityMap", "CapabilitySettings", "DirectionBins", "Grid", "cache_dir"]

FORMAT_VERSION = 1


def cache_dir() -> Path:
    """The directory maps are cached in (see the module docstring)."""
    env = os.environ.get("BMMPLAN_CACHE_DIR")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "bmmplan"


class CapabilityMap:
    """Reachability of one arm's end-effector poses, in the arm's mount frame.

    Attributes:
        robot: the robot it was built for.
        arm: the arm.
        settings: how the map was built.
        model_hash: the robot model's hash.
        grid: the voxel grid.
        bins: the approach-direction bins.
        score: smoothed reach per cell, shape (voxels, directions * roll_bins), uint8 (255 = 1).
        reachable: ``score >= threshold``, same shape (bools).
        index: reachability index per voxel, shape (voxels,), in [0, 1].
        build_s: build time [s] (0 when unknown).
        source: ``"built"`` or ``"cache"``.
    """

    def __init__(
        self,
        robot: Robot,
        arm: Agent,
        settings: CapabilitySettings,
        grid: Grid,
        bins: DirectionBins,
        score: np.ndarray,
        *,
        build_s: float = 0.0,
        source: str = "built",
    ) -> None:
        """Wrap built or loaded arrays (use :meth:`build` or :meth:`load_or_build`)."""
        self.robot = robot
        self.arm = arm
        self.settings = settings
        self.model_hash = robot.model_hash
        self.grid = grid
        self.bins = bins
        self.score = score
        self.reachable: np.ndarray = score >= np.uint8(min(255, max(1, round(255 * settings.threshold))))
        self.index: FloatArray = self.reachable.mean(axis=1)
        self.build_s = build_s
        self.source = source
        self._flat = self.reachable.reshape(-1)
        self._polar_frame = tuple(tuple(float(v) for v in vec) for vec in (bins.axis, bins.e1, bins.e2))
        self._per_ring = [int(v) for v in bins.per_ring]
        self._ring_start = [int(v) for v in bins.start]
        self._base_idx: tuple[int, ...] = ()
        self._mount_in_base: pin.SE3 | None = None
        self._mount_in_base = self._mount_from_base()
        self._grid_origin = tuple(float(v) for v in grid.origin)
        self._width = int(self.reachable.shape[1])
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
            reached[sample_cells(chain, bins, grid, s, qs, (lower[0], upper[0]), rng)] = True
            if progress is not None:
                progress(min(1.0, (start + m) / total))
        score = smooth_hits(reached.reshape(grid.size, width), grid, bins, s)
        build_s = time.perf_counter() - t0
        logger.info("capability map of the %s arm built in %.1f s", arm.value, build_s)
        return CapabilityMap(robot, arm, s, grid, bins, score, build_s=build_s)

    # ------------------------------------------------------------------ queries
    def query(self, poses_in_mount: FloatArray) -> tuple[np.ndarray, np.ndarray]:
        """Reachability of end-effector poses given in the mount frame.

        Args:
            poses_in_mount: homogeneous matrices, shape (n, 4, 4) (or (4, 4)).

        Returns:
            ``reachable`` (n,) bools and the voxel's reachability ``index`` (n,) in [0, 1]
            (0 outside the grid).
        """
        poses = np.asarray(poses_in_mount, dtype=float).reshape(-1, 4, 4)
        voxel, inside = self.grid.index(poses[:, :3, 3])
        cell = self.bins.index(poses[:, :3, 2])
        if self.settings.roll_bins > 1:
            roll = roll_angle(poses[:, :3, 2], poses[:, :3, 0], self.bins)
            cell = cell * self.settings.roll_bins + roll_bin(roll, self.settings.roll_bins)
        width = self.reachable.shape[1]
        reachable = self._flat[voxel * width + cell] & inside
        return reachable, np.where(inside, self.index[voxel], 0.0)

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
        ax, e1, e2 = self._polar_frame
        polar = math.acos(max(-1.0, min(1.0, _dot(d, ax))))
        ring = min(int(polar * bins.rings / math.pi), bins.rings - 1)
        n = self._per_ring[ring]
        azimuth = math.atan2(_dot(d, e2), _dot(d, e1)) % (2.0 * math.pi)
        cell = self._ring_start[ring] + min(int(azimuth * n / (2.0 * math.pi)), n - 1)
        if self.settings.roll_bins > 1:
            roll = roll_angle(np.array([d], dtype=float), np.array([x], dtype=float), bins)
            cell = cell * self.settings.roll_bins + int(roll_bin(roll, self.settings.roll_bins)[0])
        return bool(self._flat.item(voxel * self._width + cell)), float(self.index.item(voxel))

    def query_world(self, q: FloatArray, targets: Sequence[pin.SE3]) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`query` for world end-effector targets, the mount placed by configuration ``q`` (nq,)."""
        if self._mount_in_base is not None and len(targets) <= 4:
            answers = [self.query_world_one(q, t) for t in targets]
            return np.array([a[0] for a in answers], dtype=bool), np.array([a[1] for a in answers])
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
        (r0, r1, r2), t = self._mount_rot_t, self._mount_trans
        m = target.homogeneous.tolist()
        px, py, pz = m[0][3] - float(q[bx]), m[1][3] - float(q[by]), m[2][3]
        v = (c * px + s * py - t[0], -s * px + c * py - t[1], pz - t[2])
        p = (_dot(r0, v), _dot(r1, v), _dot(r2, v))
        v = (c * m[0][2] + s * m[1][2], -s * m[0][2] + c * m[1][2], m[2][2])
        d = (_dot(r0, v), _dot(r1, v), _dot(r2, v))
        v = (c * m[0][0] + s * m[1][0], -s * m[0][0] + c * m[1][0], m[2][0])
        return self._query_parts(p, d, (_dot(r0, v), _dot(r1, v), _dot(r2, v)))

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
        chain = _chain(robot, arm)
        idx = list(robot.indices(arm))
        fields = dataclasses.asdict(settings)
        fields.pop("threshold")
        digest = hashlib.sha256(json.dumps([FORMAT_VERSION, fields], sort_keys=True).encode())
        for array in (chain.axes, chain.offsets, chain.ee_rotation, robot.lower[idx], robot.upper[idx]):
            digest.update((np.round(np.asarray(array, dtype=float), 9) + 0.0).tobytes())  # no -0.0
        return digest.hexdigest()[:16]

    @staticmethod
    def cache_path(robot: Robot, arm: Agent, settings: CapabilitySettings | None = None) -> Path:
        """Where the map for this arm and these settings is cached."""
        key = CapabilityMap.cache_key(robot, arm, settings or CapabilitySettings())
        return cache_dir() / f"capmap-{key}.npz"

    @staticmethod
    def load_or_build(
        robot: Robot,
        arm: Agent,
        settings: CapabilitySettings | None = None,
        progress: Callable[[float], None] | None = None,
    ) -> CapabilityMap:
        """The cached map when its key matches, else a new build (then cached).

        Raises:
            RobotError: the arm cannot be mapped (see :meth:`build`).
        """
        s = settings or CapabilitySettings()
        path = CapabilityMap.cache_path(robot, arm, s)
        if path.is_file():
            try:
                return CapabilityMap.load(path, robot, arm, s.threshold)
            except (OSError, ValueError, KeyError) as exc:
                logger.warning("ignoring unreadable capability map %s: %s", path, exc)
        cap = CapabilityMap.build(robot, arm, s, progress)
        try:
            cap.save(path)
        except OSError as exc:
            logger.warning("cannot cache the capability map at %s: %s", path, exc)
        return cap

    def save(self, path: Path) -> None:
        """Write the map to ``path`` (atomically: a temporary file, then a rename)."""
        path.parent.mkdir(parents=True, exist_ok=True)
        meta = {
            "format": FORMAT_VERSION,
            "key": CapabilityMap.cache_key(self.robot, self.arm, self.settings),
            "robot": self.robot.name,
            "model_hash": self.model_hash,
            "arm": self.arm.value,
            "settings": dataclasses.asdict(self.settings),
            "build_s": self.build_s,
            "axis": self.bins.axis.tolist(),
            "origin": self.grid.origin.tolist(),
            "shape": list(self.grid.shape),
        }
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        with tmp.open("wb") as fh:
            np.savez_compressed(fh, meta=np.array(json.dumps(meta)), score=self.score)
        os.replace(tmp, path)

    @staticmethod
    def read_meta(path: Path) -> dict[str, Any]:
        """The metadata of a cached map file: key, robot, arm, settings, build time, grid."""
        with np.load(path) as data:
            meta: dict[str, Any] = json.loads(str(data["meta"]))
        return meta

    @staticmethod
    def load(
        path: Path, robot: Robot, arm: Agent, threshold: float = CapabilitySettings.threshold
    ) -> CapabilityMap:
        """Read a map written by :meth:`save` for ``arm``, classifying cells with ``threshold``.

        Raises:
            ValueError: the file was built for another chain, other settings or another format.
        """
        with np.load(path) as data:
            meta = json.loads(str(data["meta"]))
            score = data["score"]
        settings = CapabilitySettings(**{**meta["settings"], "threshold": threshold})
        if meta["format"] != FORMAT_VERSION or meta["key"] != CapabilityMap.cache_key(robot, arm, settings):
            raise ValueError(f"the map (key {meta['key']}, format {meta['format']}) is for another arm model")
        bins = DirectionBins(settings.directions, np.array(meta["axis"]))
        grid = Grid(
            np.array(meta["origin"]), settings.voxel, (meta["shape"][0], meta["shape"][1], meta["shape"][2])
        )
        return CapabilityMap(robot, arm, settings, grid, bins, score, build_s=meta["build_s"], source="cache")


def _dot(a: Sequence[float], b: Sequence[float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _chain(robot: Robot, arm: Agent) -> ArmChain:
    chain = arm_chain(robot, arm, robot.model.createData())
    if chain is None:
        raise RobotError(
            f"the {arm.value} arm is not a serial chain of revolute X/Y/Z joints: no capability map"
        )
    return chain
