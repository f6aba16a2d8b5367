"""Settings of the search and the parts it is assembled from."""

from __future__ import annotations

import dataclasses
import enum
import importlib
import logging
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from bmmplan.assignment.spatial import SpatialChecker, SpatialSettings
from bmmplan.assignment.tree import AssignmentTree
from bmmplan.errors import ProblemError
from bmmplan.geometry import FloatArray
from bmmplan.motion.window import MotionSettings, WindowPlanner
from bmmplan.problem.build import start_configuration
from bmmplan.problem.model import Problem
from bmmplan.robot.agents import ARMS
from bmmplan.robot.checker_cache import CheckerCache
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import ArmIK, IKSettings, NumericalIK
from bmmplan.robot.robot import Robot
from bmmplan.world.state import WorldState

if TYPE_CHECKING:
    from bmmplan.robot.capability import CapabilitySettings

logger = logging.getLogger(__name__)


class Mode(enum.Enum):
    """How the search runs."""

    FULL = "full"  # spatial checks and caching (the paper's method)
    BASELINE = "baseline"  # task rules only; every failure re-plans from scratch
    ORACLE = "oracle"  # plan one given assignment: the unavoidable work


@dataclass(frozen=True)
class SearchSettings:
    """Settings of a whole search.

    Attributes:
        mode: full, baseline or oracle.
        time_limit: t_max, the overall limit [s].
        improve_time: after the first plan, keep looking for a faster one this long [s].
        seed: the seed of every random choice.
        assignment: for the oracle, (task, agent-set name) pairs to plan.
        ik: numerical IK settings.
        spatial: spatial-check settings.
        motion: motion-layer settings.
        capability: capability-map settings (``None``: the default map).
        closed_form_samples: samples of the free joint in closed-form IK.
        restarts: when every tree is exhausted and a sampled check (IK, collision,
            constrained path, motion) pruned a node, search again from the first
            window with fresh samples, at most this many times: a node holds one
            IK sample, and an unlucky one early on can leave later windows without
            a branch.
    """

    mode: Mode = Mode.FULL
    time_limit: float = 60.0
    improve_time: float = 0.0
    seed: int = 0
    assignment: tuple[tuple[str, str], ...] = ()
    ik: IKSettings = field(default_factory=IKSettings)
    spatial: SpatialSettings = field(default_factory=SpatialSettings)
    motion: MotionSettings = field(default_factory=MotionSettings)
    capability: CapabilitySettings | None = None
    closed_form_samples: int = 16
    restarts: int = 4


@dataclass
class Components:
    """The parts one search is built from (shared by its trees and planners)."""

    start: WorldState
    motion_start: WorldState
    spatial: SpatialChecker
    tree_spatial: SpatialChecker | None
    motion: WindowPlanner
    restrict: dict[str, str]
    trees_built: list[AssignmentTree] = field(default_factory=list)

    def branches(self) -> int:
        """Complete window branches found so far, all trees together."""
        return sum(t.stats.branches for t in self.trees_built)


def build_components(problem: Problem, robot: Robot, settings: SearchSettings) -> Components:
    """Assemble the spatial check, the motion layer and the start state for a search."""
    rng = np.random.default_rng(settings.seed)
    arm_ik = {arm: ArmIK(robot, arm, settings.closed_form_samples) for arm in ARMS}
    maps = {}
    seeder = None
    if settings.mode is not Mode.BASELINE and settings.spatial.use_capability_map:
        from bmmplan.robot.base_placement import MapSeeds
        from bmmplan.robot.capability import load_or_build
        from bmmplan.robot.capability.inverse import inverse_map
        from bmmplan.robot.seeds import MixedSeeds, RandomSeeds

        maps = {arm: load_or_build(robot, arm, settings.capability) for arm in ARMS}
        for cap in maps.values():  # precomputation, like the maps: built here, not in the search
            inverse_map(robot, cap)
        # base poses from the inverse maps, alternating with random ones
        seeder = MixedSeeds(RandomSeeds(robot, settings.ik.base_radius), MapSeeds(robot, maps, arm_ik))
    ik = NumericalIK(robot, settings.ik, seeder=seeder)
    checkers = CheckerCache(robot, settings.spatial.padding)
    baseline = settings.mode is Mode.BASELINE
    spatial_settings = settings.spatial
    if baseline:  # no capability map, goals sampled numerically (see WindowPlanner)
        spatial_settings = dataclasses.replace(spatial_settings, use_capability_map=False, closed_form=False)
    spatial = SpatialChecker(robot, problem, ik, arm_ik, maps, spatial_settings, rng, checkers)
    motion_settings = settings.motion
    if baseline and motion_settings.cache:
        motion_settings = dataclasses.replace(motion_settings, cache=False)
    motion = WindowPlanner(
        robot, problem, spatial, checkers, motion_settings, rng, keyframes_while_planning=baseline
    )
    q0 = start_configuration(problem, robot)  # checks the start against the robot
    check_start_free(problem, robot, q0)
    if motion_settings.timing.spline:
        # TOPP-RA loads SciPy's interpolation and matplotlib (about 0.8 s): a one-off
        # cost of the process, paid here, in the set-up, rather than by the first plan
        importlib.import_module("toppra")
    return Components(
        start=WorldState.initial(problem, None if baseline else q0),
        motion_start=WorldState.initial(problem, q0),
        spatial=spatial,
        tree_spatial=None if baseline else spatial,
        motion=motion,
        restrict=dict(settings.assignment) if settings.mode is Mode.ORACLE else {},
    )


def check_start_free(problem: Problem, robot: Robot, q0: FloatArray) -> None:
    """The robot's start touches nothing (objects where the problem puts them).

    Raises:
        ProblemError: naming the first colliding pair.
    """
    scene = WorldState.initial(problem, q0).scene(problem, robot)
    pairs = CollisionChecker(robot, scene).colliding_pairs(q0)
    if pairs:
        a, b = pairs[0]
        more = f" (and {len(pairs) - 1} more pairs)" if len(pairs) > 1 else ""
        raise ProblemError(
            f"the robot's start is in collision: {a} with {b}{more}", source=problem.source, field="start"
        )
