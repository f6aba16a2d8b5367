"""Seeds for numerical IK: the protocol every source follows, random seeds and a mix of sources.

Map-based seeds, whose base comes from the inverse capability maps, are in
:mod:`bmmplan.robot.base_placement`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Protocol

import numpy as np
import pinocchio as pin

from bmmplan.geometry import FloatArray
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.robot import Robot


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
            base = list(robot.indices(Agent.BASE))
            out[:, base] = self.bases(targets, rng, n, float(np.asarray(q_start)[base[2]]))
        return out

    def bases(
        self, targets: Mapping[Agent, pin.SE3], rng: np.random.Generator, n: int, heading: float = 0.0
    ) -> FloatArray:
        """Random base poses (n, 3): x, y uniform within ``radius`` of the targets' centre, yaw uniform.

        The angles are drawn relative to ``heading`` [rad] (the base's yaw now), so
        that the same draws give the same poses relative to the robot wherever the
        world's axes point.
        """
        centre = np.mean([t.translation[:2] for t in targets.values()], axis=0)
        r = self.radius * np.sqrt(rng.uniform(0.0, 1.0, n))
        phi = heading + rng.uniform(-math.pi, math.pi, n)
        yaw = np.remainder(heading + rng.uniform(-math.pi, math.pi, n) + math.pi, 2.0 * math.pi) - math.pi
        return np.stack([centre[0] + r * np.cos(phi), centre[1] + r * np.sin(phi), yaw], axis=1)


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
