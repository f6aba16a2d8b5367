"""Reach: can an arm, or an agent set, get its end effectors to given poses from here?

Single-arm sets without the base go through the arm's capability map at the
current base pose, then closed-form IK; every other set goes through numerical
IK over its joints (a few seeds without collision cost, a collision check, then
one collision-aware solve). A prescribed path the map says the arms cannot follow
from where the base stands is ruled out before anything follows it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from bmmplan.assignment.node import PruneReason, Rule
from bmmplan.assignment.spatial_records import SpatialSettings, SpatialStats
from bmmplan.geometry import FloatArray, Pose
from bmmplan.paths.constrained import ConstrainedRequest
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.checker_cache import CheckerCache
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import ArmIK, IKResult, IKStatus, NumericalIK

if TYPE_CHECKING:
    from bmmplan.robot.capability import CapabilityMap
    from bmmplan.robot.robot import Robot

REACH_SAMPLE = 0.05  # [m] (and 0.5 rad) between the path poses the capability map is asked about


class Reach:
    """The IK side of the spatial check: capability map, closed-form and numerical IK."""

    def __init__(
        self,
        numeric: NumericalIK,
        arm_ik: Mapping[Agent, ArmIK],
        capability: Mapping[Agent, CapabilityMap],
        settings: SpatialSettings,
        rng: np.random.Generator,
        checkers: CheckerCache,
        stats: SpatialStats,
    ) -> None:
        self.numeric = numeric
        self.arm_ik = dict(arm_ik)
        self.capability = dict(capability)
        self.settings = settings
        self.rng = rng
        self.checkers = checkers
        self.stats = stats

    def ik(
        self,
        q: FloatArray,
        agent_set: AgentSet,
        targets: Mapping[Agent, Pose | pin.SE3],
        world: CollisionChecker | Callable[[], CollisionChecker],
    ) -> FloatArray | PruneReason:
        """A collision-free configuration reaching every target, or why there is none
        (``world``: the checker, or a function that builds it)."""
        se3 = {a: t.to_se3() if isinstance(t, Pose) else t for a, t in targets.items()}
        arms = [a for a in se3 if a in agent_set.agents]
        closed_form = self.settings.closed_form and not agent_set.has_base and len(agent_set.arms) == 1
        arm = arms[0] if closed_form and len(arms) == 1 and arms[0] in self.arm_ik else None
        if arm is not None and self.settings.use_capability_map and arm in self.capability:
            self.stats.capmap_queries += 1
            _, index = self.capability[arm].query_world(q, [se3[arm]])
            if float(index[0]) < self.settings.capmap_prune_below:
                return PruneReason(
                    Rule.CAPABILITY_MAP,
                    f"{arm.value} arm cannot reach the pose at ({_xyz(se3[arm])}) from here, "
                    f"{_from_shoulder(self.numeric.robot, arm, q, se3[arm]):.2f} m from its shoulder "
                    f"(reachability {float(index[0]):.2f})",
                    Pose.from_se3(se3[arm]),
                )
        checker = world if isinstance(world, CollisionChecker) else world()
        if self.settings.goal_self_clearance > 0.0:
            checker = self.checkers.strict(checker, self.settings.goal_self_clearance)
        if arm is not None:
            self.stats.closed_form_calls += 1
            result: IKResult = self.arm_ik[arm].solve(q, se3[arm], checker)
        else:
            self.stats.numeric_calls += 1
            result = self.numeric.solve(q, agent_set, se3, checker, self.rng)
        if result.ok:
            return np.asarray(result.q, dtype=float)
        pose = Pose.from_se3(next(iter(se3.values())))
        if result.status is IKStatus.IN_COLLISION:
            pair = result.colliding_pair
            detail = (
                f"every IK solution collides ({pair[0]} with {pair[1]})"
                if pair
                else "every IK solution collides"
            )
            return PruneReason(Rule.COLLISION, detail, pose, pair)
        where = ", ".join(f"{v:.2f}" for v in pose.position)
        detail = (
            f"no IK solution for {agent_set.name} to the gripper pose at ({where}): the closest "
            f"is {result.position_error:.3f} m, {result.rotation_error:.2f} rad off"
        )
        return PruneReason(Rule.IK, detail, pose)

    def reachable(self, arm: Agent, q: FloatArray, target: pin.SE3) -> bool:
        """True when ``arm`` reaches ``target`` from ``q``'s base pose (the map, then closed-form IK,
        without collision)."""
        if arm in self.capability:
            self.stats.capmap_queries += 1
            _, index = self.capability[arm].query_world(q, [target])
            if float(index[0]) < self.settings.capmap_prune_below:  # the map rules it out
                return False
        self.stats.closed_form_calls += 1
        return len(self.arm_ik[arm].solve_all(q, target)) > 0

    def out_of_reach(
        self, agent_set: AgentSet, q: FloatArray, request: ConstrainedRequest
    ) -> PruneReason | None:
        """Why the capability map rules out following ``request`` from ``q`` with the base
        standing (an arms-only set), or ``None``: each gripping arm's targets every
        :data:`REACH_SAMPLE` along the path, past its start (``q`` reaches that already).

        A path the arms cannot follow from where the base stands fails only after its
        follower has halved its steps down to nothing (0.13-0.17 s for rod_from_box's
        two-arm lift and carry); the map answers in microseconds.
        """
        if agent_set.has_base or request.base_key_frames or not self.settings.use_capability_map:
            return None
        length, turn = request.extent()
        n = max(1, math.ceil(max(length / REACH_SAMPLE, turn / (10.0 * REACH_SAMPLE))))
        fractions = np.arange(1, n + 1) / n
        targets = [request.targets(float(f)) for f in fractions]
        for arm, _ in request.grips:
            if arm not in self.capability:
                continue
            self.stats.capmap_queries += 1
            _, index = self.capability[arm].query_world(q, [t[arm] for t in targets])
            worst = int(np.argmin(index))
            if float(index[worst]) < self.settings.capmap_prune_below:
                return PruneReason(
                    Rule.CAPABILITY_MAP,
                    f"the {arm.value} arm cannot follow the {request.kind.value} path from here "
                    f"(reachability {float(index[worst]):.2f} at s = {fractions[worst]:.2f})",
                    request.object_pose(float(fractions[worst])),
                )
        return None


def _xyz(target: pin.SE3) -> str:
    return ", ".join(f"{v:.2f}" for v in target.translation)


def _from_shoulder(robot: Robot, arm: Agent, q: FloatArray, target: pin.SE3) -> float:
    """Distance [m] from ``arm``'s mount at ``q`` to ``target``'s position."""
    return float(np.linalg.norm(target.translation - robot.mount_pose(q, arm).translation))
