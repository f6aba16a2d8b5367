"""Base poses from inverse capability maps, as seeds for numerical IK.

For agent sets with the base, the base pose matters most: a random base leaves
the target out of the arm's reach most of the time. :func:`base_candidates`
turns each arm's capability map around (which base poses put the target in a
well-reachable cell of the arm's map, see :mod:`bmmplan.robot.capability.inverse`)
and :class:`MapSeeds` completes each base candidate with arm joints from
closed-form IK where the arm has it. Random seeds and mixes of sources are in
:mod:`bmmplan.robot.seeds`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from bmmplan.geometry import FloatArray
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.capability.inverse import inverse_map
from bmmplan.robot.robot import Robot
from bmmplan.robot.seeds import RandomSeeds
from bmmplan.robot.travel import travel_times

if TYPE_CHECKING:
    from bmmplan.robot.capability.map import CapabilityMap
    from bmmplan.robot.ik import ArmIK


def base_candidates(
    robot: Robot,
    arm_maps: Mapping[Agent, CapabilityMap],
    targets: Mapping[Agent, pin.SE3],
    rng: np.random.Generator,
    n: int,
    heading: float = 0.0,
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
        heading: the base's yaw now [rad]: random yaws are drawn relative to it.

    Returns:
        Shape (n, 3): x [m], y [m], yaw [rad].
    """
    mapped = [arm for arm in targets if arm in arm_maps]
    pool = np.zeros((0, 3))
    if mapped:
        first = mapped[0]
        pool = inverse_map(robot, arm_maps[first]).candidates(targets[first], rng, 4 * n, heading)
    if len(pool):
        score = np.ones(len(pool))
        for arm in mapped:
            reachable, index = _query_at_bases(robot, arm_maps[arm], pool, targets[arm])
            score *= np.where(reachable, 0.5 + index, 0.0)
        pool = pool[np.argsort(-score, kind="stable")][:n]
    if len(pool) < n:
        pool = np.vstack([pool, RandomSeeds(robot).bases(targets, rng, n - len(pool), heading)])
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

    Of the best base candidates by reach, twice as many as asked for, the half
    quickest to reach from the start is kept, quickest first
    (:func:`~bmmplan.robot.travel.travel_time`); each arm takes its closed-form
    solution quickest to reach.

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
        base = list(robot.indices(Agent.BASE))
        heading = float(np.asarray(q_start)[base[2]])
        # of the 2n best candidates by reach, the n quickest to reach, quickest first
        pool = np.tile(np.asarray(q_start, dtype=float), (2 * n, 1))
        pool[:, base] = base_candidates(robot, self.arm_maps, targets, rng, 2 * n, heading)
        out[:, base] = pool[np.argsort(travel_times(robot, q_start, pool), kind="stable")[:n]][:, base]
        for k in range(n):
            for arm, target in targets.items():
                if arm not in agents:
                    continue
                if arm in self.arm_ik:
                    sols = self.arm_ik[arm].solve_all(out[k], target)
                    if len(sols):
                        cands = np.tile(out[k], (len(sols), 1))
                        cands[:, list(robot.indices(arm))] = sols
                        out[k] = cands[int(np.argmin(travel_times(robot, q_start, cands)))]
        return out
