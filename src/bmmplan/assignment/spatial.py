"""The spatial-constraint check: can the node's agents reach its key frames?

Single-arm sets without the base go through the arm's capability map at the
current base pose, then closed-form IK; every other set goes through numerical
IK over its joints (a few seeds without collision cost, a collision check, then
one collision-aware solve). Tasks whose object follows a prescribed path
(straight line, held still, key frames) also have that path followed here, so
the node's end key frame is the one the motion layer will reach.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from collections import Counter
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from bmmplan.assignment.heuristics import grasp_options, grip_candidates
from bmmplan.assignment.node import PruneReason, Rule
from bmmplan.assignment.pick_place import HandlingSettings, PickPlace, lifts, places
from bmmplan.geometry import FloatArray, Pose, pose_distance
from bmmplan.paths.constrained import (
    ConstrainedRequest,
    ConstrainedSettings,
    ConstraintKind,
    plan_constrained,
)
from bmmplan.problem.model import Grasp, MotionKind, Problem, TaskSpec
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.checker_cache import CheckerCache
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import ArmIK, IKResult, IKStatus, NumericalIK
from bmmplan.robot.robot import Robot
from bmmplan.world.keyframes import KeyFrames, StraightMove
from bmmplan.world.state import WorldState, grip_targets
from bmmplan.world.transition import holding_state

if TYPE_CHECKING:
    from bmmplan.robot.capability import CapabilityMap

logger = logging.getLogger(__name__)

REACH_SAMPLE = 0.05  # [m] (and 0.5 rad) between the path poses the capability map is asked about


@dataclass(frozen=True)
class SpatialSettings:
    """Settings of the spatial check.

    Attributes:
        use_capability_map: query the map before closed-form IK for single-arm sets.
        capmap_prune_below: a single-arm node is pruned when its pose's reachability
            index on the map is below this; above it, closed-form IK decides (the map's
            cells are coarse: near its threshold it errs both ways).
        closed_form: solve single-arm sets in closed form (else numerically, from
            random seeds: the baseline's goal sampling).
        pre_tolerance: how far [m] / [rad] the object may be from a listed pre pose.
        padding: collision safety margin [m].
        goal_self_clearance: IK goals keep the robot's own links (one arm from the
            other, an arm from the base) this far apart [m]: a goal where the arms
            touch leaves the motion planner no room to reach it.
        lookahead_seeds: base poses tried for a container task whose embedded tasks
            would otherwise be out of the free arm's reach.
        constrained: settings of the constrained-path follower.
        handling: settings of the straight moves around grasps (approach, lift,
            place, retreat).
    """

    use_capability_map: bool = True
    capmap_prune_below: float = 0.3
    closed_form: bool = True
    pre_tolerance: float = 1e-3
    padding: float = 0.0
    goal_self_clearance: float = 0.005
    lookahead_seeds: int = 12
    # check each followed step as finely as the p2p planner's final check (5 mm)
    constrained: ConstrainedSettings = field(default_factory=lambda: ConstrainedSettings(resolution=0.005))
    handling: HandlingSettings = field(default_factory=HandlingSettings)


class _OutOfTime(Exception):
    """The search's deadline passed during a spatial check (never leaves :meth:`SpatialChecker.check`)."""


@dataclass(frozen=True)
class SpatialOutcome:
    """Key frames for a node, or the reason it is pruned."""

    keyframes: KeyFrames | None
    reason: PruneReason | None
    timed_out: bool = False  # the search's deadline passed first: the node is neither pruned nor admitted

    @property
    def ok(self) -> bool:
        """True when the node survives."""
        return self.keyframes is not None


@dataclass
class SpatialStats:
    """Counts of the spatial check's work."""

    checks: int = 0
    capmap_queries: int = 0
    closed_form_calls: int = 0
    numeric_calls: int = 0
    follow_calls: int = 0
    time_s: float = 0.0
    outcomes: Counter[str] = field(default_factory=Counter)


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
        self.arm_ik = dict(arm_ik)
        self.capability = dict(capability or {})
        self.settings = settings or SpatialSettings()
        self.rng = rng or np.random.default_rng(0)
        self.checkers = checkers or CheckerCache(robot, self.settings.padding)
        self.stats = SpatialStats()
        self.pick_place = PickPlace(
            robot, problem, numeric, self.checkers, self.settings.constrained, self.settings.handling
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
        except _OutOfTime:
            why = PruneReason(Rule.IK, "the search's time limit ran out during the spatial check")
            return SpatialOutcome(None, why, timed_out=True)
        finally:
            self.stats.time_s += time.perf_counter() - t0

    def _tick(self) -> None:
        """Raise :class:`_OutOfTime` once the deadline has passed (called before each try)."""
        if time.perf_counter() > self._deadline:
            raise _OutOfTime

    def _check(self, task: TaskSpec, agent_set: AgentSet, state: WorldState) -> SpatialOutcome:
        self.stats.checks += 1
        assert state.q is not None
        pre_pose = state.pose(task.object)
        if task.pre and not any(_near(pre_pose, p, self.settings.pre_tolerance) for p in task.pre):
            reason = PruneReason(
                Rule.PRE_CONDITION, f"{task.object} is not at any pre pose of {task.name}", pre_pose
            )
            return self._done(SpatialOutcome(None, reason))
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
        self,
        task: TaskSpec,
        agent_set: AgentSet,
        state: WorldState,
        grips: tuple[tuple[Agent, Grasp], ...],
        pre_pose: Pose,
    ) -> SpatialOutcome:
        """Key frames for one grip; with the base, other base poses are tried until
        the look-ahead holds (the next tasks stay within reach of the free arm)."""
        q0 = np.asarray(state.q, dtype=float)
        outcome = self._try_from(task, agent_set, state, grips, pre_pose, q0)
        kf = outcome.keyframes
        if kf is None or not agent_set.has_base or self._lookahead(task, kf):
            return outcome
        approach_set = kf.approach_agents or agent_set
        if kf.approach and approach_set.has_base:
            targets = {
                a: t.to_se3() for a, t in grip_targets(pre_pose, grips).items() if a in approach_set.agents
            }
            guided = self._seed_back_from_post(task, agent_set, state, grips, kf)
            seeds = self.numeric.seeder.seeds(
                q0, approach_set, targets, self.rng, self.settings.lookahead_seeds
            )
            for seed in [g for g in (guided,) if g is not None] + list(seeds):
                self._tick()
                again = self._try_from(task, agent_set, state, grips, pre_pose, seed)
                if again.keyframes is not None and self._lookahead(task, again.keyframes):
                    return dataclasses.replace(
                        again, keyframes=dataclasses.replace(again.keyframes, q_start=q0)
                    )
        return SpatialOutcome(
            None,
            PruneReason(
                Rule.IK, f"no base pose from which {self._next_names(task)} stay within reach of the free arm"
            ),
        )

    def _try_from(
        self,
        task: TaskSpec,
        agent_set: AgentSet,
        state: WorldState,
        grips: tuple[tuple[Agent, Grasp], ...],
        pre_pose: Pose,
        seed: FloatArray,
    ) -> SpatialOutcome:
        q0 = np.asarray(state.q, dtype=float)
        holding = state.holding(task.object)
        held = holding.arms if holding else frozenset()
        approach = tuple(a for a, _ in grips if a not in held)
        q_pre = q0
        # An object some arms already hold stays put while the others reach for it:
        # only the approaching arms move then.
        approach_set = self.robot.agent_set(frozenset(approach)) if held and approach else agent_set
        if approach:
            scene = state.scene(self.problem, self.robot, grasping=(task.object, frozenset(approach)))
            targets = {a: t for a, t in grip_targets(pre_pose, grips).items() if a in approach_set.agents}
            attachments = state.attachments(self.problem)
            # the checker is built only when the capability map does not rule the grip out
            result = self._ik(seed, approach_set, targets, lambda: self.checkers.get(scene, attachments))
            if isinstance(result, PruneReason):
                return SpatialOutcome(None, result)
            q_pre = result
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
            moves = self.pick_place.approaches(task, approach_set, grips, approach, pre_pose, q_pre, state)
            if isinstance(moves, PruneReason):
                return SpatialOutcome(None, moves)
            kf = dataclasses.replace(kf, q_pregrasp=moves.q_pregrasp, approaches=moves.moves)
        if held and approach:
            kf = dataclasses.replace(kf, approach_agents=approach_set)
        return SpatialOutcome(kf, None)

    def let_go(
        self, task: TaskSpec, before: WorldState, kf: KeyFrames, after: WorldState
    ) -> tuple[KeyFrames, WorldState] | PruneReason:
        """The retreats of the arms that let go when ``task`` ends: the key frames with
        them, and the world after them (``after`` with the robot where they end).

        Args:
            task: the node's task.
            before: the world when the task starts.
            kf: the node's key frames.
            after: the world after the task (:func:`~bmmplan.world.transition.advance`).
        """
        t0 = time.perf_counter()
        try:
            carrying = holding_state(self.problem, before, task, kf.grips)
            moves = self.pick_place.retreats(carrying, after, kf.q_post)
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
        grips: tuple[tuple[Agent, Grasp], ...],
        approach: tuple[Agent, ...],
        pre_pose: Pose,
        checker: CollisionChecker,
        carrying: WorldState,
    ) -> SpatialOutcome:
        """The post key frame from ``q_carry`` (where the carry starts: the grasp, or the
        lift's end), with the path there when the task prescribes one."""
        if task.motion is MotionKind.FREE and len(grips) == 1:
            first: PruneReason | None = None
            for post in task.post:
                for seed, solve_set in self._base_goals(task, agent_set, q_carry):
                    self._tick()

                    def frames(q: FloatArray, post: Pose = post) -> KeyFrames:
                        return KeyFrames(q0, q_pre, q, grips, approach, pre_pose, post)

                    targets = grip_targets(post, grips)
                    result = self._ik_with_lookahead(task, seed, solve_set, targets, frames, checker)
                    if isinstance(result, PruneReason):
                        first = first or result
                        continue
                    if not places(self.problem, task):
                        return SpatialOutcome(frames(result), None)
                    place = self.pick_place.place(task, agent_set, grips, post, result, carrying)
                    if not isinstance(place, PruneReason):
                        return SpatialOutcome(dataclasses.replace(frames(result), place=place), None)
                    first = first or place
            first = first or PruneReason(
                Rule.TYPE_COUNT, f"{task.name} must end at a base pose; {agent_set.name} cannot move the base"
            )
            return SpatialOutcome(None, first)
        first = None
        q_via: FloatArray | None = None
        if task.motion is MotionKind.KEYFRAMES:  # free to the first key frame, then straight lines
            via = self._ik(q_carry, agent_set, grip_targets(task.keyframes[0], grips), checker)
            if isinstance(via, PruneReason):
                return SpatialOutcome(None, via)
            q_via = via
        q_follow = q_carry if q_via is None else q_via
        lifted = q_carry is not q_pre
        for post, request in self._requests(task, pre_pose, grips, q_follow, lifted):
            self._tick()
            if request is None:  # held still with the base staying: nothing moves
                kf = KeyFrames(q0, q_pre, q_pre, grips, approach, pre_pose, post, q_pre[None, :])
                return SpatialOutcome(kf, None)
            unreachable = self._out_of_reach(agent_set, q_follow, request)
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
            kf = KeyFrames(q0, q_pre, res.path[-1], grips, approach, pre_pose, post, res.path, q_via)
            if task.motion is not MotionKind.FREE or not places(self.problem, task):
                return SpatialOutcome(kf, None)
            # a free two-arm carry travels above its post pose, then is set down
            set_down = self.pick_place.lower(task, agent_set, grips, post, res.path[-1], carrying)
            if isinstance(set_down, PruneReason):
                first = first or set_down
                continue
            return SpatialOutcome(dataclasses.replace(kf, q_post=set_down.end, place=set_down), None)
        return SpatialOutcome(None, first)

    def _out_of_reach(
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

    def _base_goals(
        self, task: TaskSpec, agent_set: AgentSet, q: FloatArray
    ) -> list[tuple[FloatArray, AgentSet]]:
        """Where the IK of a free task's end starts and which joints it moves.

        Without ``base_post``: from ``q``, over the whole set. With it: the base is
        put at each goal in turn and only the arms are solved; a set without the
        base qualifies only when the base already stands at a goal.
        """
        if not task.base_post:
            return [(q, agent_set)]
        here = self.robot.take(q, Agent.BASE)
        if not agent_set.has_base:
            at_goal = any(np.allclose(here, goal, atol=1e-6) for goal in task.base_post)
            return [(q, agent_set)] if at_goal else []
        arms = self.robot.agent_set(agent_set.agents - {Agent.BASE})
        return [(self.robot.put(q, Agent.BASE, np.array(goal)), arms) for goal in task.base_post]

    def _requests(
        self,
        task: TaskSpec,
        pre: Pose,
        grips: tuple[tuple[Agent, Grasp], ...],
        q_pre: FloatArray,
        lifted: bool = False,
    ) -> list[tuple[Pose, ConstrainedRequest | None]]:
        """The object's prescribed path to each candidate post pose (``lifted``: a free
        carry starts with the object lifted off ``pre``)."""
        hold = {arm: g.object_to_ee for arm, g in grips}
        if task.motion is MotionKind.STILL:
            here = tuple(float(v) for v in self.robot.take(q_pre, Agent.BASE))
            if not task.base_post:
                return [(pre, None)]
            return [(pre, ConstrainedRequest.hold_still(pre, hold, here, goal)) for goal in task.base_post]
        out: list[tuple[Pose, ConstrainedRequest | None]] = []
        for post in task.post:
            if task.motion is MotionKind.LINEAR:
                out.append((post, ConstrainedRequest.line(pre, post, hold)))
            elif task.motion is MotionKind.KEYFRAMES:
                frames = (*task.keyframes, post)
                kind = ConstraintKind.CARRY if len(hold) == 2 else ConstraintKind.KEY_FRAMES
                out.append(
                    (
                        post,
                        ConstrainedRequest(
                            kind, frames, tuple(sorted(hold.items(), key=lambda i: i[0].value))
                        ),
                    )
                )
            else:  # a free two-arm carry: straight from above pre to above post (lift and place apart)
                lift = self.problem.lift
                start = pre.translated(0, 0, lift) if lifted else pre
                end = post.translated(0, 0, lift) if places(self.problem, task) else post
                out.append((post, ConstrainedRequest.carry((start, end), hold)))
        return out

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
        result = self._ik(q, agent_set, targets, checker)
        if (
            isinstance(result, PruneReason)
            or not agent_set.has_base
            or self._lookahead(task, keyframes(result))
        ):
            return result
        se3 = {a: t.to_se3() for a, t in targets.items()}
        guided = self._guided_seed(
            q, agent_set, se3, self._lookahead_targets(task, keyframes(result)), checker
        )
        seeds = self.numeric.seeder.seeds(q, agent_set, se3, self.rng, self.settings.lookahead_seeds)
        for seed in [g for g in (guided,) if g is not None] + list(seeds):
            self._tick()
            again = self._ik(seed, agent_set, targets, checker)
            if not isinstance(again, PruneReason) and self._lookahead(task, keyframes(again)):
                return again
        return PruneReason(
            Rule.IK, f"no base pose from which {self._next_names(task)} stay within reach of the free arm"
        )

    def _next_names(self, task: TaskSpec) -> str:
        net = self.problem.network
        succ = net.immediate_successor(task.name)
        return ", ".join([*net.embedded_in(task.name), *([succ] if succ else [])])

    def _seed_back_from_post(
        self,
        task: TaskSpec,
        agent_set: AgentSet,
        state: WorldState,
        grips: tuple[tuple[Agent, Grasp], ...],
        kf: KeyFrames,
    ) -> FloatArray | None:
        """A start seed for a task whose path moves the base: solve the end with the
        free arm at its next target, then move that base back by as much as the base
        travelled along the first attempt's path."""
        ahead = self._lookahead_targets(task, kf)
        if not ahead:
            return None
        moving = holding_state(self.problem, state, task, grips)
        checker = self.checkers.get(moving.scene(self.problem, self.robot), moving.attachments(self.problem))
        targets = {a: t.to_se3() for a, t in grip_targets(kf.post_pose, grips).items()}
        end = self._guided_seed(kf.q_post, agent_set, targets, ahead, checker)
        if end is None:
            return None
        # the base travelled this far along the first attempt's path: start that much back
        bx, by, _ = self.robot.indices(Agent.BASE)
        end[bx] -= kf.q_post[bx] - kf.q_pre[bx]
        end[by] -= kf.q_post[by] - kf.q_pre[by]
        return end

    def _guided_seed(
        self,
        q: FloatArray,
        agent_set: AgentSet,
        targets: Mapping[Agent, pin.SE3],
        ahead: Mapping[Agent, pin.SE3],
        checker: CollisionChecker,
    ) -> FloatArray | None:
        """A seed whose base also lets the free arm reach what comes next.

        Collision-aware IK over the set plus the free arm, with the free arm aimed
        at its next target; a free arm outside the set is then put back where it is.
        """
        if not ahead:
            return None
        full = self.robot.agent_set(frozenset(ahead) | agent_set.agents)
        self.stats.numeric_calls += 1
        result = self.numeric.solve(q, full, {**targets, **ahead}, checker, self.rng)
        seed = np.array(result.q, dtype=float)
        for arm in ahead:
            if arm not in agent_set.agents:  # an arm outside the set keeps its joints
                idx = list(self.robot.indices(arm))
                seed[idx] = q[idx]
        return seed

    def _lookahead_targets(
        self, task: TaskSpec, kf: KeyFrames, at: Pose | None = None
    ) -> dict[Agent, pin.SE3]:
        """The free arm's first target in what comes next (see :meth:`_lookahead`).

        A hand-over's grasp is taken on the object at ``at`` (default: its post pose).
        """
        net = self.problem.network
        holding = {a for a, _ in kf.grips}
        free = [a for a in (Agent.LEFT, Agent.RIGHT) if a not in holding]
        for name in net.embedded_in(task.name):
            emb = net.task(name)
            obj = self.problem.object(emb.object)
            for arm in free:
                for g in obj.grasps_for(arm):
                    return {arm: (emb.post[0] * g.object_to_ee).to_se3()}
        succ = net.immediate_successor(task.name)
        if succ is not None and net.task(succ).agent_count > len(holding):
            obj = self.problem.object(task.object)
            for arm in free:
                for g in obj.grasps_for(arm):
                    return {arm: ((at or kf.post_pose) * g.object_to_ee).to_se3()}
        return {}

    def _lookahead(self, task: TaskSpec, kf: KeyFrames) -> bool:
        """True when what comes next is within reach of the arms that will do it.

        Checked after a task that moves the base: a container's embedded tasks
        must have a post pose the free arm reaches; a hand-over to a two-arm task
        needs the other arm to reach its grasp of the object where it now is.
        """
        net = self.problem.network
        holding = {a for a, _ in kf.grips}
        free = [a for a in (Agent.LEFT, Agent.RIGHT) if a not in holding]
        needs: list[tuple[list[Agent], list[pin.SE3]]] = []
        for name in net.embedded_in(task.name):
            emb = net.task(name)
            obj = self.problem.object(emb.object)
            needs.append(
                (
                    free,
                    [
                        (post * g.object_to_ee).to_se3()
                        for arm in free
                        for post in emb.post
                        for g in obj.grasps_for(arm)
                    ],
                )
            )
        succ = net.immediate_successor(task.name)
        if succ is not None and net.task(succ).agent_count > len(holding):
            obj = self.problem.object(task.object)
            needs.append(
                (
                    free,
                    [(kf.post_pose * g.object_to_ee).to_se3() for arm in free for g in obj.grasps_for(arm)],
                )
            )
        return all(
            any(self._reachable(arm, kf.q_post, t) for arm in arms for t in targets)
            for arms, targets in needs
        )

    def _reachable(self, arm: Agent, q: FloatArray, target: pin.SE3) -> bool:
        if arm in self.capability:
            self.stats.capmap_queries += 1
            _, index = self.capability[arm].query_world(q, [target])
            if float(index[0]) < self.settings.capmap_prune_below:  # the map rules it out
                return False
        self.stats.closed_form_calls += 1
        return len(self.arm_ik[arm].solve_all(q, target)) > 0

    def _ik(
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
                    f"{arm.value} arm cannot reach the pose from here (reachability {float(index[0]):.2f})",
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
        return PruneReason(Rule.IK, f"no IK solution for {agent_set.name}", pose)


def _near(a: Pose, b: Pose, tol: float) -> bool:
    dp, dr = pose_distance(a, b)
    return dp <= tol and dr <= 10 * tol


def symbolic_keyframes(
    problem: Problem, task: TaskSpec, agent_set: AgentSet, state: WorldState
) -> KeyFrames | None:
    """Key frames without geometry, for the baseline: grips and poses only.

    The configurations are empty arrays, shape (0,): the baseline finds them
    while planning motion, with the same IK as the spatial check.
    """
    arms_options = grip_candidates(problem, task, agent_set, state)
    if not arms_options:
        return None
    grips = grasp_options(problem, task, arms_options[0], state)[0]
    pre = state.pose(task.object)
    post = pre if task.motion is MotionKind.STILL else task.post[0]
    holding = state.holding(task.object)
    held = holding.arms if holding else frozenset()
    none = np.zeros(0)
    return KeyFrames(none, none, none, grips, tuple(a for a, _ in grips if a not in held), pre, post)
