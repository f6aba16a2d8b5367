"""Seeds for numerical IK: random ones, and base poses from inverse capability maps.

For agent sets with the base, the base pose matters most: a random base leaves
the target out of the arm's reach most of the time. :func:`base_candidates`
turns each arm's capability map around (which base poses put the target in a
well-reachable cell of the arm's map) and :class:`MapSeeds` completes each base
candidate with arm joints from closed-form IK where the arm has it.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Mapping
from typing import TYPE_CHECKING, Protocol

import numpy as np
import pinocchio as pin

from bmmplan.geometry import FloatArray
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.robot import Robot

if TYPE_CHECKING:
    from bmmplan.robot.capability import CapabilityMap
    from bmmplan.robot.ik import ArmIK


class SeedSource(Protocol):
    """Makes starting configurations for the first stage."""

    def seeds(
        self,
        q_start: FloatArray,
        agents: AgentSet,
        targets: Mapping[Agent, pin.SE3],
        rng: np.random.Generator,
        n: int,
    ) -> FloatArray:
        """``n`` full configurations, shape (n, nq), equal to ``q_start`` outside ``agents``."""
        ...


class RandomSeeds:
    """Arm joints uniform within limits; the base within ``radius`` of the targets, yaw uniform."""

    def __init__(self, robot: Robot, radius: float = 1.0) -> None:
        """Seeds for ``robot``; ``radius`` [m] bounds the base's distance to the targets' centre."""
        self.robot = robot
        self.radius = radius

    def seeds(
        self,
        q_start: FloatArray,
        agents: AgentSet,
        targets: Mapping[Agent, pin.SE3],
        rng: np.random.Generator,
        n: int,
    ) -> FloatArray:
        """See :class:`SeedSource`."""
        robot = self.robot
        idx = list(agents.indices)
        out = np.tile(np.asarray(q_start, dtype=float), (n, 1))
        out[:, idx] = rng.uniform(robot.lower[idx], robot.upper[idx], (n, len(idx)))
        if agents.has_base:
            out[:, list(robot.indices(Agent.BASE))] = self.bases(targets, rng, n)
        return out

    def bases(self, targets: Mapping[Agent, pin.SE3], rng: np.random.Generator, n: int) -> FloatArray:
        """Random base poses (n, 3): x, y uniform within ``radius`` of the targets' centre, yaw uniform."""
        centre = np.mean([t.translation[:2] for t in targets.values()], axis=0)
        r = self.radius * np.sqrt(rng.uniform(0.0, 1.0, n))
        phi = rng.uniform(-math.pi, math.pi, n)
        return np.stack(
            [centre[0] + r * np.cos(phi), centre[1] + r * np.sin(phi), rng.uniform(-math.pi, math.pi, n)],
            axis=1,
        )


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


def base_candidates(
    robot: Robot,
    arm_maps: Mapping[Agent, CapabilityMap],
    targets: Mapping[Agent, pin.SE3],
    rng: np.random.Generator,
    n: int,
) -> FloatArray:
    """Base poses (x, y, yaw) likely to let the arms reach their targets, best first.

    Candidates come from the first target's inverse map; each is then checked on the
    forward map of every target's arm and ranked by the product of the voxels'
    indices (unreachable ones last). Where a map gives too few, random poses near the
    targets fill up.

    Args:
        robot: the robot.
        arm_maps: capability map per arm (an arm without one is not checked).
        targets: world pose per end effector.
        rng: random generator.
        n: number of candidates.

    Returns:
        Shape (n, 3): x [m], y [m], yaw [rad].
    """
    mapped = [arm for arm in targets if arm in arm_maps]
    pool = np.zeros((0, 3))
    if mapped:
        first = mapped[0]
        pool = inverse_map(robot, arm_maps[first]).candidates(targets[first], rng, 4 * n)
    if len(pool):
        score = np.ones(len(pool))
        for arm in mapped:
            reachable, index = _query_at_bases(robot, arm_maps[arm], pool, targets[arm])
            score *= np.where(reachable, 0.5 + index, 0.0)
        pool = pool[np.argsort(-score, kind="stable")][:n]
    if len(pool) < n:
        pool = np.vstack([pool, RandomSeeds(robot).bases(targets, rng, n - len(pool))])
    return pool


def _query_at_bases(
    robot: Robot, cap: CapabilityMap, bases: FloatArray, target: pin.SE3
) -> tuple[np.ndarray, np.ndarray]:
    """The map's answer for ``target`` with the base at each of ``bases`` (k, 3)."""
    q = robot.put(robot.home, Agent.BASE, np.zeros(3))
    mount = robot.mount_pose(q, cap.arm)
    c, s = np.cos(bases[:, 2]), np.sin(bases[:, 2])
    world = np.zeros((len(bases), 4, 4))
    world[:, 0, 0], world[:, 0, 1], world[:, 1, 0], world[:, 1, 1] = c, -s, s, c
    world[:, 2, 2] = world[:, 3, 3] = 1.0
    world[:, 0, 3], world[:, 1, 3] = bases[:, 0], bases[:, 1]
    mounts = world @ np.asarray(mount.homogeneous)
    return cap.query(np.linalg.inv(mounts) @ np.asarray(target.homogeneous))


class MapSeeds:
    """Seeds whose base comes from inverse capability maps and whose arms come from closed-form IK.

    For agent sets without the base, or targets without a map, it falls back to
    :class:`RandomSeeds`.
    """

    def __init__(
        self,
        robot: Robot,
        arm_maps: Mapping[Agent, CapabilityMap],
        arm_ik: Mapping[Agent, ArmIK] | None = None,
        radius: float = 1.0,
    ) -> None:
        """Seeds for ``robot`` from ``arm_maps``; ``arm_ik`` completes the arms (else random joints)."""
        self.robot = robot
        self.arm_maps = dict(arm_maps)
        self.arm_ik = dict(arm_ik or {})
        self.fallback = RandomSeeds(robot, radius)

    def seeds(
        self,
        q_start: FloatArray,
        agents: AgentSet,
        targets: Mapping[Agent, pin.SE3],
        rng: np.random.Generator,
        n: int,
    ) -> FloatArray:
        """See :class:`SeedSource`."""
        out = self.fallback.seeds(q_start, agents, targets, rng, n)
        if not agents.has_base or not any(arm in self.arm_maps for arm in targets):
            return out
        robot = self.robot
        out[:, list(robot.indices(Agent.BASE))] = base_candidates(robot, self.arm_maps, targets, rng, n)
        for k in range(n):
            for arm, target in targets.items():
                if arm not in agents:
                    continue
                if arm in self.arm_ik:
                    sols = self.arm_ik[arm].solve_all(out[k], target)
                    if len(sols):
                        here = robot.take(q_start, arm)
                        out[k] = robot.put(
                            out[k], arm, sols[int(np.argmin(np.linalg.norm(sols - here, axis=1)))]
                        )
        return out


class MixedSeeds:
    """Seeds taken in turn from several sources (e.g. map-based and random).

    The inverse maps know reach but not the base's footprint: near furniture
    their base poses can all collide, where random ones still find room.
    """

    def __init__(self, *sources: SeedSource) -> None:
        """Draw from ``sources`` in turn, the first one first."""
        self.sources = sources

    def seeds(
        self,
        q_start: FloatArray,
        agents: AgentSet,
        targets: Mapping[Agent, pin.SE3],
        rng: np.random.Generator,
        n: int,
    ) -> FloatArray:
        """See :class:`SeedSource`: source k gives seeds k, k + m, k + 2m, ... of the ``n``."""
        m = len(self.sources)
        parts = [
            src.seeds(q_start, agents, targets, rng, len(range(k, n, m)))
            for k, src in enumerate(self.sources)
        ]
        out = np.empty((n, np.asarray(q_start).shape[0]))
        for k, part in enumerate(parts):
            out[k::m] = part
        return out
