"""Seeds for numerical IK: random ones, and base poses from inverse capability maps.

For agent sets with the base, the base pose matters most: a random base leaves
the target out of the arm's reach most of the time. :func:`base_candidates`
turns each arm's capability map around (which base poses put the target in a
well-reachable cell of the arm's map) and :class:`MapSeeds` completes each base
candidate with arm joints from closed-form IK where the arm has it.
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
            centre = np.mean([t.translation[:2] for t in targets.values()], axis=0)
            r = self.radius * np.sqrt(rng.uniform(0.0, 1.0, n))
            phi = rng.uniform(-math.pi, math.pi, n)
            bx, by, byaw = robot.indices(Agent.BASE)
            out[:, bx] = centre[0] + r * np.cos(phi)
            out[:, by] = centre[1] + r * np.sin(phi)
            out[:, byaw] = rng.uniform(-math.pi, math.pi, n)
        return out
