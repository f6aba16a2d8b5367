"""Settings of the search and the parts it is assembled from."""

from __future__ import annotations

import dataclasses
import enum
import logging
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from bmmplan.assignment.spatial import SpatialChecker, SpatialSettings
from bmmplan.assignment.tree import AssignmentTree
from bmmplan.errors import ProblemError
from bmmplan.geometry import FloatArray
from bmmplan.motion.toppra_loader import load_toppra
from bmmplan.motion.window import MotionSettings, WindowPlanner
from bmmplan.problem.build import start_configuration
from bmmplan.problem.model import Problem
from bmmplan.robot.agents import ARMS, Agent
from bmmplan.robot.checker_cache import CheckerCache
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import ArmIK, IKSettings, NumericalIK
from bmmplan.robot.robot import Robot
from bmmplan.world.state import WorldState

if TYPE_CHECKING:
    from bmmplan.robot.capability import CapabilityMap, CapabilitySettings

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class Techniques:
    """Which of the paper's three techniques a search uses.

    Everything else is the same in every mode: one goal sampler (the spatial
    checker: closed-form IK where one arm moves alone, numerical IK otherwise,
    base seeds from the inverse capability maps, the same seeds and budgets), the
    same motion planners, the same depth-first order of assignments.

    Attributes:
        task_rules: prune a node by the task-constraint rules when it is generated.
            Without them the node is kept, and a node that breaks a rule fails when
            it is checked: after its spatial check, or, without spatial checks,
            after its motion is planned; the plan still obeys every relation.
        spatial: check a node (capability map, IK, the prescribed path) when the
            search reaches it, and prune it when the check fails. Without it the
            tree assigns symbolically, every complete assignment goes to the motion
            layer, and the motion layer draws each node's goals with the same
            sampler, from the state its motion actually reached; the capability map
            prunes nothing (it still seeds the base).
        caching: after a motion failure in window i, keep the motion of windows
            1..i-1 (and the motion layer's cache of paths and timings). Without it,
            the motion of the next complete assignment is planned from scratch.
    """

    task_rules: bool = True
    spatial: bool = True
    caching: bool = True


class Mode(enum.Enum):
    """How the search runs: the paper's method, an ablation of it, or one given assignment."""

    FULL = "full"  # task rules, spatial checks and caching (the paper's method)
    NO_SPATIAL = "no-spatial"  # task rules and caching; every branch goes to motion planning
    NO_CACHING = "no-caching"  # task rules and spatial checks; a motion failure re-plans all motion
    NO_RULES = "no-rules"  # spatial checks and caching; a node breaking a rule fails when checked
    BASELINE = "baseline"  # none of the three: direct motion planning of each complete assignment
    ORACLE = "oracle"  # plan one given assignment (full mode's techniques): the unavoidable work

    @property
    def techniques(self) -> Techniques:
        """The techniques this mode uses."""
        return _TECHNIQUES[self]


_TECHNIQUES = {
    Mode.FULL: Techniques(),
    Mode.NO_SPATIAL: Techniques(spatial=False),
    Mode.NO_CACHING: Techniques(caching=False),
    Mode.NO_RULES: Techniques(task_rules=False),
    Mode.BASELINE: Techniques(task_rules=False, spatial=False, caching=False),
    Mode.ORACLE: Techniques(),
}


@dataclass(frozen=True)
class SearchSettings:
    """Settings of a whole search.

    Attributes:
        mode: full, an ablation mode (see :class:`Techniques`) or oracle.
        time_limit: t_max, the overall limit [s].
        improve_time: after the first plan, keep looking for a faster one this long [s]
            (0: stop at the first plan; ``None``: :func:`auto_improve_time` of the
            first plan's search time, what ``bmmplan solve`` does by default). The
            plan found then depends on the machine's speed; see ``improve_assignments``.
        improve_assignments: when positive, the budget is a count instead: after the
            first plan, plan the motion of at most this many more complete
            assignments (``improve_time`` is then not used; only ``time_limit``
            stops it sooner). The same seed then gives the same final plan.
        parallel: run tasks that share no agent, object or relation at the same time
            (:mod:`bmmplan.parallel`); False lays every segment end to end.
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
        backjump: when a window's tree is exhausted, back up to the latest earlier
            window that can change that (:mod:`bmmplan.backjump`), past windows of
            unrelated work; False: to the window before.
    """

    mode: Mode = Mode.FULL
    time_limit: float = 60.0
    improve_time: float | None = 0.0
    improve_assignments: int = 0
    parallel: bool = True
    seed: int = 0
    assignment: tuple[tuple[str, str], ...] = ()
    ik: IKSettings = field(default_factory=IKSettings)
    spatial: SpatialSettings = field(default_factory=SpatialSettings)
    motion: MotionSettings = field(default_factory=MotionSettings)
    capability: CapabilitySettings | None = None
    closed_form_samples: int = 16
    restarts: int = 4
    backjump: bool = True


AUTO_IMPROVE_FACTOR = 2.0  # the default budget: twice the first plan's search time,
AUTO_IMPROVE_MIN_S = 2.0  # but at least 2 s
AUTO_IMPROVE_MAX_S = 10.0  # and at most 10 s
AUTO_IMPROVE_NEAR_BOUND = 1.25  # and no longer once the plan is within 25% of its lower bound


def auto_improve_time(first_plan_s: float) -> float:
    """The default improvement budget [s] after a first plan found in ``first_plan_s`` [s]:
    twice that, within 2-10 s (a user who waited for the first plan waits about as long
    again, never more than 10 s for a plan that is already valid)."""
    return min(AUTO_IMPROVE_MAX_S, max(AUTO_IMPROVE_MIN_S, AUTO_IMPROVE_FACTOR * first_plan_s))


def near_bound(cost: float, bound: float) -> bool:
    """True when a plan's execution time ``cost`` [s] is within :data:`AUTO_IMPROVE_NEAR_BOUND`
    of its lower bound ``bound`` [s]. The default improvement stops there: such a plan
    is close to the least time its own key frames allow, and the few seconds the
    improvement costs are spent only where it has room to help (other key frames
    may still be quicker; an explicit budget, ``improve_time`` or
    ``improve_assignments``, keeps searching for them)."""
    return cost <= AUTO_IMPROVE_NEAR_BOUND * bound


@dataclass
class Components:
    """The parts one search is built from (shared by its trees and planners)."""

    start: WorldState
    motion_start: WorldState
    spatial: SpatialChecker
    tree_spatial: SpatialChecker | None
    motion: WindowPlanner
    restrict: dict[str, str]
    techniques: Techniques = field(default_factory=Techniques)
    trees_built: list[AssignmentTree] = field(default_factory=list)

    def branches(self) -> int:
        """Complete window branches found so far, all trees together."""
        return sum(t.stats.branches for t in self.trees_built)


def build_components(problem: Problem, robot: Robot, settings: SearchSettings) -> Components:
    """Assemble the spatial check, the motion layer and the start state for a search.

    The goal sampler is built the same way in every mode; the mode's
    :class:`Techniques` decide only who calls it and what a failure prunes.
    """
    tech = settings.mode.techniques
    rng = np.random.default_rng(settings.seed)
    arm_ik = {arm: ArmIK(robot, arm, settings.closed_form_samples) for arm in ARMS}
    maps = _capability_maps(robot, settings)
    seeder = None
    if maps:
        from bmmplan.robot.base_placement import MapSeeds
        from bmmplan.robot.seeds import MixedSeeds, RandomSeeds

        # base poses from the inverse maps, alternating with random ones
        seeder = MixedSeeds(RandomSeeds(robot, settings.ik.base_radius), MapSeeds(robot, maps, arm_ik))
    ik = NumericalIK(robot, settings.ik, seeder=seeder)
    checkers = CheckerCache(robot, settings.spatial.padding)
    spatial_settings = settings.spatial
    if not tech.spatial:  # the map seeds the base but prunes nothing
        spatial_settings = dataclasses.replace(spatial_settings, use_capability_map=False)
    pruning_maps = maps if tech.spatial else {}
    spatial = SpatialChecker(robot, problem, ik, arm_ik, pruning_maps, spatial_settings, rng, checkers)
    motion_settings = settings.motion
    if not tech.caching and motion_settings.cache:
        motion_settings = dataclasses.replace(motion_settings, cache=False)
    motion = WindowPlanner(
        robot, problem, spatial, checkers, motion_settings, rng, keyframes_while_planning=not tech.spatial
    )
    q0 = start_configuration(problem, robot)  # checks the start against the robot
    check_start_free(problem, robot, q0)
    if motion_settings.timing.spline:
        # TOPP-RA loads SciPy's interpolation (matplotlib is kept out): a one-off
        # cost of the process, paid here, in the set-up, rather than by the first plan
        load_toppra()
    return Components(
        start=WorldState.initial(problem, q0 if tech.spatial else None),
        motion_start=WorldState.initial(problem, q0),
        spatial=spatial,
        tree_spatial=spatial if tech.spatial else None,
        motion=motion,
        restrict=dict(settings.assignment) if settings.mode is Mode.ORACLE else {},
        techniques=tech,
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


def _capability_maps(robot: Robot, settings: SearchSettings) -> dict[Agent, CapabilityMap]:
    """Each arm's capability map, its inverse map built (empty when the settings turn the maps off)."""
    if not settings.spatial.use_capability_map:
        return {}
    from bmmplan.robot.capability import load_or_build
    from bmmplan.robot.capability.inverse import inverse_map

    maps = {arm: load_or_build(robot, arm, settings.capability) for arm in ARMS}
    for cap in maps.values():  # precomputation, like the maps: built here, not in the search
        inverse_map(robot, cap)
    return maps
