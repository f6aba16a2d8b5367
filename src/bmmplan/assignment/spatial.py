"""The spatial-constraint check: can the node's agents reach its key frames?

The check works out a node's key frames from the world it starts in: the grasp
configuration (:mod:`bmmplan.assignment.reach`: capability map and closed-form IK
for one arm alone, numerical IK otherwise), the lift off the support, the post key
frame (with the path there when the task prescribes one,
:mod:`bmmplan.assignment.prescribed`, followed here so that the node's end key
frame is the one the motion layer will reach), the straight approaches and the
place (:mod:`bmmplan.assignment.pick_place`); a hand-over's key frames come from
:mod:`bmmplan.assignment.handover`. After a task that moves the base, the
look-ahead (:mod:`bmmplan.assignment.lookahead`) keeps what comes next within
reach of the free arm.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING

import numpy as np

from bmmplan.assignment.carry import TwoArmCarry
from bmmplan.assignment.handover import Handover, uncrossed
from bmmplan.assignment.heuristics import grasp_options, grip_candidates
from bmmplan.assignment.lookahead import LookAhead
from bmmplan.assignment.node import PruneReason, Rule
from bmmplan.assignment.pick_place import PickPlace, lifts, places
from bmmplan.assignment.prescribed import base_goals, requests
from bmmplan.assignment.reach import Reach
from bmmplan.assignment.spatial_records import OutOfTime, SpatialOutcome, SpatialSettings, SpatialStats
from bmmplan.geometry import FloatArray, Pose, pose_distance
from bmmplan.paths.constrained import plan_constrained
from bmmplan.problem.model import Grasp, MotionKind, Problem, TaskSpec
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.checker_cache import CheckerCache
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import ArmIK, NumericalIK
from bmmplan.robot.robot import Robot
from bmmplan.world.keyframes import GripChoice, KeyFrames, StraightMove
from bmmplan.world.state import WorldState, grip_targets
from bmmplan.world.transition import holding_state

if TYPE_CHECKING:
    from bmmplan.robot.capability import CapabilityMap

__all__ = ["SpatialChecker", "SpatialOutcome", "SpatialSettings", "SpatialStats", "symbolic_grips"]

logger = logging.getLogger(__name__)

Grips = tuple[tuple[Agent, Grasp], ...]


@dataclasses.dataclass(frozen=True)
class _Grasped:
    """Where the approaching arms close on the object, and who approaches."""

    q_pre: FloatArray
    approach: tuple[Agent, ...]
    approach_set: AgentSet
    held: frozenset[Agent]


class SpatialChecker:
    """Computes a node's key frames, or why it cannot have any."""

    def __init__(
        self,
        robot: Robot,
        problem: Problem,
        numeric: NumericalIK,
        arm_ik: Mapping[Agent, ArmIK],
        capability: Mapping[Agent, CapabilityMap] | None = None,
        settings: SpatialSettings | None = None,
        rng: np.random.Generator | None = None,
        checkers: CheckerCache | None = None,
    ) -> None:
        self.robot = robot
        self.problem = problem
        self.numeric = numeric
        self.settings = settings or SpatialSettings()
        self.rng = rng or np.random.default_rng(0)
        self.checkers = checkers or CheckerCache(robot, self.settings.padding)
        self.stats = SpatialStats()
        cap = dict(capability or {})
        self.reach = Reach(numeric, arm_ik, cap, self.settings, self.rng, self.checkers, self.stats)
        self.lookahead = LookAhead(robot, problem, self.reach, self.checkers, self._tick)
        self.pick_place = PickPlace(
            robot, problem, numeric, self.checkers, self.settings.constrained, self.settings.handling
        )
        self.carry = TwoArmCarry(
            robot,
            problem,
            self.reach,
            self.pick_place,
            self.settings,
            self.stats,
            self._tick,
            lambda: self._deadline,
        )
        self.handover = Handover(
            robot, problem, self.reach, self.pick_place, self.checkers, self._tick, self.settings
        )
        self._deadline = math.inf

    def check(
        self, task: TaskSpec, agent_set: AgentSet, state: WorldState, deadline: float = math.inf
    ) -> SpatialOutcome:
        """Key frames for (task, agent set) from ``state``, or the first reason it fails.

        Every grip candidate and grasp combination is tried in order; the reason
        reported on failure is the one of the first combination.

        Args:
            task, agent_set, state: the node to check.
            deadline: ``time.perf_counter()`` value after which no further grip,
                grasp, post pose or base pose is tried; the outcome is then
                ``timed_out`` (whatever the number of poses, the check ends soon after).
        """
        t0 = time.perf_counter()
        self._deadline = deadline
        try:
            return self._check(task, agent_set, state)
        except OutOfTime:
            why = PruneReason(Rule.IK, "the search's time limit ran out during the spatial check")
            return SpatialOutcome(None, why, timed_out=True)
        finally:
            self.stats.time_s += time.perf_counter() - t0

    def _tick(self) -> None:
        """Raise :class:`OutOfTime` once the deadline has passed (called before each try)."""
        if time.perf_counter() > self._deadline:
            raise OutOfTime

    def _check(self, task: TaskSpec, agent_set: AgentSet, state: WorldState) -> SpatialOutcome:
        self.stats.checks += 1
        assert state.q is not None
        pre_pose = state.pose(task.object)
        # a still task without pre poses starts where it ends: at one of its post poses
        wanted = task.pre or (task.post if task.motion is MotionKind.STILL else ())
        if wanted and not any(_near(pre_pose, p, self.settings.pre_tolerance) for p in wanted):
            which = "pre" if task.pre else "post"
            reason = PruneReason(
                Rule.PRE_CONDITION, f"{task.object} is not at any {which} pose of {task.name}", pre_pose
            )
            return self._done(SpatialOutcome(None, reason))
        if task.motion is MotionKind.HANDOVER:
            found = self.handover.check(task, agent_set, state)
            if isinstance(found, PruneReason):
                return self._done(SpatialOutcome(None, found))
            return self._done(SpatialOutcome(found, None))
        first: PruneReason | None = None
        for arms in grip_candidates(self.problem, task, agent_set, state):
            for grips in grasp_options(self.problem, task, arms, state):
                self._tick()
                outcome = self._try(task, agent_set, state, grips, pre_pose)
                if outcome.ok:
                    return self._done(outcome)
                first = first or outcome.reason
        return self._done(SpatialOutcome(None, first or PruneReason(Rule.GRASP, "no grasp to try")))

    def _done(self, outcome: SpatialOutcome) -> SpatialOutcome:
        self.stats.outcomes["ok" if outcome.ok else outcome.reason.rule.value if outcome.reason else "?"] += 1
        return outcome

    def _try(
        self, task: TaskSpec, agent_set: AgentSet, state: WorldState, grips: Grips, pre_pose: Pose
    ) -> SpatialOutcome:
        """Key frames for one grip; with the base, other base poses are tried until
        the look-ahead holds (the next tasks stay within reach of the free arm)."""
        q0 = np.asarray(state.q, dtype=float)
        outcome = self._try_from(task, agent_set, state, grips, pre_pose, q0)
        kf = outcome.keyframes
        if kf is None or not agent_set.has_base or self.lookahead.holds(task, kf):
            return outcome
        approach_set = kf.approach_agents or agent_set
        seeds: list[FloatArray] = []
        if kf.approach and approach_set.has_base:
            grasps = grip_targets(pre_pose, grips)
            targets = {a: t.to_se3() for a, t in grasps.items() if a in approach_set.agents}
            guided = self.lookahead.seed_back_from_post(task, agent_set, state, grips, kf)
            seeds = self.lookahead.seeds(q0, approach_set, targets, guided)

        def attempt(seed: FloatArray) -> KeyFrames | None:
            return self._try_from(task, agent_set, state, grips, pre_pose, seed).keyframes

        found = self.lookahead.first_that_holds(task, seeds, attempt, lambda k: k)
        if isinstance(found, PruneReason):
            return SpatialOutcome(None, found)
        return SpatialOutcome(dataclasses.replace(found, q_start=q0), None)

    def _try_from(
        self,
        task: TaskSpec,
        agent_set: AgentSet,
        state: WorldState,
        grips: Grips,
        pre_pose: Pose,
        seed: FloatArray,
    ) -> SpatialOutcome:
        """Key frames for one grip, the grasp solved from ``seed``."""
        q0 = np.asarray(state.q, dtype=float)
        grasped = self._grasp(task, agent_set, state, grips, pre_pose, seed)
        if isinstance(grasped, PruneReason):
            return SpatialOutcome(None, grasped)
        q_pre, approach = grasped.q_pre, grasped.approach
        moving = holding_state(self.problem, state, task, grips)
        lift: StraightMove | None = None
        if lifts(self.problem, task, state):
            lifted = self.pick_place.lift(task, agent_set, grips, pre_pose, q_pre, moving)
            if isinstance(lifted, PruneReason):
                return SpatialOutcome(None, lifted)
            lift = lifted
        checker = self.checkers.get(moving.scene(self.problem, self.robot), moving.attachments(self.problem))
        q_carry = q_pre if lift is None else lift.end
        outcome = self._post(task, agent_set, q0, q_pre, q_carry, grips, approach, pre_pose, checker, moving)
        if outcome.keyframes is None:
            return outcome
        kf = dataclasses.replace(outcome.keyframes, lift=lift)
        if approach:  # the approaches last: they need the grasp, not the rest of the task
            moves = self.pick_place.approaches(
                task, grasped.approach_set, grips, approach, pre_pose, q_pre, state
            )
            if isinstance(moves, PruneReason):
                return SpatialOutcome(None, moves)
            kf = dataclasses.replace(kf, q_pregrasp=moves.q_pregrasp, approaches=moves.moves)
        if grasped.held and approach:
            kf = dataclasses.replace(kf, approach_agents=grasped.approach_set)
        return SpatialOutcome(kf, None)

    def _grasp(
        self,
        task: TaskSpec,
        agent_set: AgentSet,
        state: WorldState,
        grips: Grips,
        pre_pose: Pose,
        seed: FloatArray,
    ) -> _Grasped | PruneReason:
        """The configuration with every approaching arm at its grasp (the start itself when
        the object is already held by the right arms), solved from ``seed``."""
        q0 = np.asarray(state.q, dtype=float)
        holding = state.holding(task.object)
        held = holding.arms if holding else frozenset()
        approach = tuple(a for a, _ in grips if a not in held)
        # An object some arms already hold stays put while the others reach for it:
        # only the approaching arms move then.
        approach_set = self.robot.agent_set(frozenset(approach)) if held and approach else agent_set
        if not approach:
            return _Grasped(q0, approach, approach_set, held)
        scene = state.scene(self.problem, self.robot, grasping=(task.object, frozenset(approach)))
        targets = {a: t for a, t in grip_targets(pre_pose, grips).items() if a in approach_set.agents}
        attachments = state.attachments(self.problem)
        # the checker is built only when the capability map does not rule the grip out
        result = self.reach.ik(seed, approach_set, targets, lambda: self.checkers.get(scene, attachments))
        if isinstance(result, PruneReason):
            return result
        hands = {a: t.to_se3() for a, t in grip_targets(pre_pose, grips).items()}
        if len(hands) == 2 and not uncrossed(self.robot, result, hands, self.settings.min_hand_gap):
            return PruneReason(Rule.IK, f"the arms would cross to hold {task.object} so", pre_pose)
        return _Grasped(result, approach, approach_set, held)

    def let_go(
        self,
        task: TaskSpec,
        before: WorldState,
        kf: KeyFrames,
        after: WorldState,
        deadline: float = math.inf,
    ) -> tuple[KeyFrames, WorldState] | PruneReason | None:
        """The retreats of the arms that let go when ``task`` ends: the key frames with
        them, and the world after them (``after`` with the robot where they end).

        Args:
            task: the node's task.
            before: the world when the task starts.
            kf: the node's key frames.
            after: the world after the task (:func:`~bmmplan.world.transition.advance`).
            deadline: ``time.perf_counter()`` value after which no further retreat
                is tried; ``None`` is returned then (nothing was decided).
        """
        t0 = time.perf_counter()
        self._deadline = deadline
        try:
            carrying = holding_state(self.problem, before, task, kf.grips)
            moves = self.pick_place.retreats(carrying, after, kf.q_post, self._tick)
        except OutOfTime:
            return None
        finally:
            self.stats.time_s += time.perf_counter() - t0
        if isinstance(moves, PruneReason):
            return moves
        done = dataclasses.replace(kf, retreats=moves)
        return done, after.evolve(q=done.q_end)

    def _post(
        self,
        task: TaskSpec,
        agent_set: AgentSet,
        q0: FloatArray,
        q_pre: FloatArray,
        q_carry: FloatArray,
        grips: Grips,
        approach: tuple[Agent, ...],
        pre_pose: Pose,
        checker: CollisionChecker,
        carrying: WorldState,
    ) -> SpatialOutcome:
        """The post key frame from ``q_carry`` (where the carry starts: the grasp, or the
        lift's end), with the path there when the task prescribes one."""

        def frames(
            q: FloatArray, post: Pose, path: FloatArray | None = None, via: FloatArray | None = None
        ) -> KeyFrames:
            return KeyFrames(q0, q_pre, q, grips, approach, pre_pose, post, path, via)

        if task.motion is MotionKind.FREE and len(grips) == 1:
            return self._post_free(task, agent_set, q_carry, grips, checker, carrying, frames)
        if task.motion is MotionKind.FREE:
            lifted = q_carry is not q_pre
            start = pre_pose.translated(0.0, 0.0, self.problem.lift) if lifted else pre_pose
            found = self.carry.post(task, agent_set, q_carry, grips, start, checker, carrying, frames)
            if isinstance(found, PruneReason):
                return SpatialOutcome(None, found)
            return SpatialOutcome(found, None)
        return self._post_prescribed(task, agent_set, q_pre, q_carry, grips, pre_pose, checker, frames)

    def _post_free(
        self,
        task: TaskSpec,
        agent_set: AgentSet,
        q_carry: FloatArray,
        grips: Grips,
        checker: CollisionChecker,
        carrying: WorldState,
        frames: Callable[..., KeyFrames],
    ) -> SpatialOutcome:
        """A one-arm free carry's end: IK at a post pose (from each base goal), the
        look-ahead, and the place when the task puts the object down."""
        first: PruneReason | None = None
        for post in task.post:
            for seed, solve_set in base_goals(self.robot, task, agent_set, q_carry):
                self._tick()

                def at_post(q: FloatArray, post: Pose = post) -> KeyFrames:
                    return frames(q, post)

                targets = grip_targets(post, grips)
                result = self._ik_with_lookahead(task, seed, solve_set, targets, at_post, checker)
                if not isinstance(result, PruneReason):
                    result = self._short_of_next(task, agent_set, at_post(result)) or result
                if isinstance(result, PruneReason):
                    first = first or result
                    continue
                if not places(self.problem, task):
                    return SpatialOutcome(at_post(result), None)
                place = self.pick_place.place(task, agent_set, grips, post, result, carrying)
                if not isinstance(place, PruneReason):
                    return SpatialOutcome(dataclasses.replace(at_post(result), place=place), None)
                first = first or place
        first = first or PruneReason(
            Rule.TYPE_COUNT, f"{task.name} must end at a base pose; {agent_set.name} cannot move the base"
        )
        return SpatialOutcome(None, first)

    def _post_prescribed(
        self,
        task: TaskSpec,
        agent_set: AgentSet,
        q_pre: FloatArray,
        q_carry: FloatArray,
        grips: Grips,
        pre_pose: Pose,
        checker: CollisionChecker,
        frames: Callable[..., KeyFrames],
    ) -> SpatialOutcome:
        """The end of a prescribed path (line, held still, key frames with one arm or two),
        followed from ``q_carry``, or from the first key frame reached freely."""
        first: PruneReason | None = None
        q_via: FloatArray | None = None
        if task.motion is MotionKind.KEYFRAMES:  # free to the first key frame, then straight lines
            via = self.reach.ik(q_carry, agent_set, grip_targets(task.keyframes[0], grips), checker)
            if isinstance(via, PruneReason):
                return SpatialOutcome(None, via)
            q_via = via
        q_follow = q_carry if q_via is None else q_via
        for post, request in requests(self.robot, task, pre_pose, grips, q_follow):
            self._tick()
            if request is None:  # held still with the base staying: nothing moves
                return SpatialOutcome(frames(q_pre, post, q_pre[None, :]), None)
            unreachable = self.reach.out_of_reach(agent_set, q_follow, request)
            if unreachable is not None:  # the map rules the path out: nothing to follow
                first = first or unreachable
                continue
            self.stats.follow_calls += 1
            res = plan_constrained(
                self.robot, checker, self.numeric, q_follow, agent_set, request, self.settings.constrained
            )
            if not res.ok:
                first = first or PruneReason(
                    Rule.CONSTRAINED, f"{task.motion.value} path: {res.message}", res.failed_pose
                )
                continue
            kf = frames(res.path[-1], post, res.path, q_via)
            short = self._short_of_next(task, agent_set, kf)
            if short is not None:
                first = first or short
                continue
            return SpatialOutcome(kf, None)
        return SpatialOutcome(None, first)

    def _short_of_next(self, task: TaskSpec, agent_set: AgentSet, kf: KeyFrames) -> PruneReason | None:
        """Why key frames that end at one of ``task``'s base goals leave what comes next out of
        the free arm's reach (the base cannot move off the goal to fix that: the next goal is
        tried instead), or ``None``."""
        if not (task.base_post and agent_set.has_base) or self.lookahead.holds(task, kf):
            return None
        return PruneReason(
            Rule.IK, f"no base goal from which {self.lookahead.names(task)} stay within reach of the free arm"
        )

    def _ik_with_lookahead(
        self,
        task: TaskSpec,
        q: FloatArray,
        agent_set: AgentSet,
        targets: Mapping[Agent, Pose],
        keyframes: Callable[[FloatArray], KeyFrames],
        checker: CollisionChecker,
    ) -> FloatArray | PruneReason:
        """IK for a free task's post key frame; with the base, other base poses are
        tried until the look-ahead holds."""
        result = self.reach.ik(q, agent_set, targets, checker)
        if (
            isinstance(result, PruneReason)
            or not agent_set.has_base
            or self.lookahead.holds(task, keyframes(result))
        ):
            return result
        se3 = {a: t.to_se3() for a, t in targets.items()}
        ahead = self.lookahead.targets(task, keyframes(result))
        guided = self.lookahead.guided_seed(q, agent_set, se3, ahead, checker)

        def attempt(seed: FloatArray) -> FloatArray | None:
            again = self.reach.ik(seed, agent_set, targets, checker)
            return None if isinstance(again, PruneReason) else again

        return self.lookahead.first_that_holds(
            task, self.lookahead.seeds(q, agent_set, se3, guided), attempt, keyframes
        )


def _near(a: Pose, b: Pose, tol: float) -> bool:
    dp, dr = pose_distance(a, b)
    return dp <= tol and dr <= 10 * tol


def symbolic_grips(
    problem: Problem, task: TaskSpec, agent_set: AgentSet, state: WorldState
) -> GripChoice | None:
    """Who grips what, without geometry, for the modes without a spatial check.

    No configuration is known: the motion layer finds them while planning, with
    the same IK as the spatial check. ``None`` when no arm of the set can grip
    (or two arms only by one grasp).
    """
    arms_options = grip_candidates(problem, task, agent_set, state)
    if not arms_options:
        return None
    options = grasp_options(problem, task, arms_options[0], state)
    if not options:  # the arms would need the same grasp
        return None
    grips = options[0]
    pre = state.pose(task.object)
    post = pre if task.motion is MotionKind.STILL or not task.post else task.post[0]
    holding = state.holding(task.object)
    held = holding.arms if holding else frozenset()
    return GripChoice(grips, tuple(a for a, _ in grips if a not in held), pre, post)
