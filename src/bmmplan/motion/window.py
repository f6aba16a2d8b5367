"""The motion layer of one window (the paper's layer-2 tree t(i,2)).

For each step of a window's branch, in order: the transit (the arms that must
take hold of the object move to their pre-grasps, point to point), the straight
approaches onto the grasps, the lift off the support, the carry (the object's
motion to its post key frame: point to point while held, or the constrained path
found by the spatial check), the straight place onto the support, and the
straight retreats of the arms that let go. Everything comes from the step's
plain records (:mod:`bmmplan.world.keyframes`); this layer imports nothing of the
assignment layer. Every path is timed with TOPP-RA; consecutive segments meet at
rest. Results are cached by their inputs, so a branch that differs from an
earlier one only in its tail re-plans the tail.
"""

from __future__ import annotations

import dataclasses
import hashlib
import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from bmmplan.geometry import FloatArray
from bmmplan.motion.goals import GoalStatus, KeyFrameSource, sample_goal
from bmmplan.motion.lifted import LiftedEnds
from bmmplan.motion.p2p import P2PSettings
from bmmplan.motion.segments import FailureKind, MotionFailure, Segment, SegmentKind, WindowPlan
from bmmplan.motion.timing import TimingMethod, TimingSettings, time_parameterize
from bmmplan.motion.transit import TransitSettings, cropped, plan_transit
from bmmplan.paths.result import MotionResult, Trajectory, invalid_step, thinned
from bmmplan.problem.model import Problem
from bmmplan.robot.agents import AgentSet
from bmmplan.robot.checker_cache import CheckerCache
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.robot import Robot
from bmmplan.world.keyframes import KeyFrames, StraightMove
from bmmplan.world.state import WorldState
from bmmplan.world.transition import advance, holding_state

__all__ = ["MotionSettings", "MotionStats", "Segment", "SegmentKind", "Step", "WindowPlan", "WindowPlanner"]

logger = logging.getLogger(__name__)


class Step(Protocol):
    """One task of a window's branch, as the motion layer reads it (a node of an
    assignment tree is one): its task, agent set, key frames and the world after it."""

    @property
    def task(self) -> str | None:
        """The task's name."""

    @property
    def agent_set(self) -> AgentSet | None:
        """The agents it was given."""

    @property
    def keyframes(self) -> KeyFrames | None:
        """Its key frames (without configurations when the motion layer finds them)."""

    @property
    def state(self) -> WorldState:
        """The world after it."""


def _p2p_defaults() -> P2PSettings:
    # Plan at 5 cm / 0.05 rad steps: the planner re-checks its final path at
    # 5 mm, so the coarser search only saves collision checks (about 1.7x faster).
    # The search stops after 40,000 collision checks per moving agent (about 1 s
    # on an idle machine; an arm reaching past the other arm and a held object
    # took 2.5 s at 1 s per agent): a count, so that the same seed gives the same
    # path however busy the machine is. 30 s per agent of wall clock is only a
    # safety net; at 3 s it bit first on a machine at load 6-15 and changed plans.
    return P2PSettings(resolution=0.05, time_per_agent=30.0, checks_per_agent=40_000)


@dataclass(frozen=True)
class MotionSettings:
    """Settings of the motion layer: its planners, timing and cache.

    ``verify_resolution`` [rad, m] is the step at which a timed spline is checked
    for collision before it is accepted: the point-to-point planner's own final
    check's (a spline checked at 2 cm steps let a held hammer and the other
    gripper graze 0.2 mm between two checks); a point-to-point path's spline is
    checked keeping the planner's clearance, as its path was. ``goal_draws_per_agent`` is how many IK
    goals the baseline's planner draws per moving agent before it gives up (see
    :mod:`bmmplan.motion.goals`; 5 take about 1 s per agent on a 2-core machine, what
    its former wall-clock limit gave); ``goal_time_per_agent`` [s] is only a safety
    net far above the budget's normal time. A point-to-point call that spends its
    budget without a path tries once more, with ``retreat_share`` of that budget,
    between its ends with the grippers lifted ``retreat_lift`` [m] (0: never),
    joined to the ends by straight, checked segments, with ``retreat_planner``
    (KPIECE1: where RRTConnect ran out, on a 32-task wall it found the path
    RRTConnect took 80,000 more checks for; as the first planner it costs about
    four times RRTConnect's checks); see :mod:`bmmplan.motion.lifted`.
    A point-to-point path keeps ``self_clearance`` [m] between the links of
    different agents (one arm and the other, an arm and the base) where its ends
    do: the final check at 5 mm steps let two grippers graze (0.1 mm) between
    two checks. A query with the base that spends its budget is planned again
    with the base sampled within each of ``wider_base_margins`` [m] of its ends
    (the way round a wall between work areas; see :mod:`bmmplan.motion.transit`).
    """

    p2p: P2PSettings = field(default_factory=_p2p_defaults)
    timing: TimingSettings = field(default_factory=TimingSettings)
    cache: bool = True
    verify_resolution: float = 0.005
    goal_draws_per_agent: int = 5
    goal_time_per_agent: float = 10.0
    retreat_lift: float = 0.1
    retreat_share: float = 0.5
    retreat_planner: str = "KPIECE1"
    self_clearance: float = 0.002
    wider_base_margins: tuple[float, ...] = (3.0,)

    @property
    def lifted_ends(self) -> LiftedEnds:
        """The lifted-ends retry's settings."""
        return LiftedEnds(self.retreat_lift, self.retreat_share, self.retreat_planner)

    @property
    def transit(self) -> TransitSettings:
        """How a point-to-point query is posed (:mod:`bmmplan.motion.transit`)."""
        return TransitSettings(self.p2p, self.lifted_ends, self.wider_base_margins, self.self_clearance)


@dataclass
class MotionStats:
    """Counts and times of the motion layer's work."""

    p2p_calls: int = 0
    p2p_failed: int = 0
    p2p_time_s: float = 0.0
    timing_calls: int = 0
    timing_fallbacks: int = 0
    timing_time_s: float = 0.0
    cache_hits: int = 0
    keyframe_checks: int = 0
    keyframe_failed: int = 0
    keyframe_time_s: float = 0.0
    keyframe_budget_stops: int = 0  # goal samplings that spent their budget of draws
    keyframe_time_stops: int = 0  # goal samplings that the safety net or the deadline cut short
    windows_planned: int = 0
    windows_failed: int = 0
    p2p_retreats: int = 0  # p2p calls solved between lifted ends
    p2p_widened: int = 0  # p2p calls solved in a wider base box than the first


class WindowPlanner:
    """Plans the motion of a window's branch."""

    def __init__(
        self,
        robot: Robot,
        problem: Problem,
        spatial: KeyFrameSource,
        checkers: CheckerCache,
        settings: MotionSettings,
        rng: np.random.Generator,
        *,
        keyframes_while_planning: bool = False,
    ) -> None:
        """Build the planner.

        Args:
            robot: the robot.
            problem: the problem.
            spatial: where key frames come from when ``keyframes_while_planning``
                (the baseline has no spatial layer), and the numerical IK.
            checkers: shared collision-checker cache.
            settings: motion settings.
            rng: source of every planner seed.
            keyframes_while_planning: find each step's key frames here, from the
                actual state, instead of taking them from the step.
        """
        self.robot = robot
        self.problem = problem
        self.spatial = spatial
        self.checkers = checkers
        self.settings = settings
        self.rng = rng
        self.keyframes_while_planning = keyframes_while_planning
        self.stats = MotionStats()
        self._p2p_cache: dict[bytes, tuple[MotionResult, float]] = {}
        self._timing_cache: dict[bytes, Trajectory] = {}
        self._deadline = float("inf")

    def plan(self, steps: Sequence[Step], start: WorldState, deadline: float = float("inf")) -> WindowPlan:
        """Plan the motion of one window's branch from ``start``.

        Args:
            steps: the window's branch, first task first.
            start: the world when the window starts.
            deadline: ``time.perf_counter()`` value no planner call may run past.
        """
        self.stats.windows_planned += 1
        self._deadline = deadline
        state = start
        segments: list[Segment] = []
        for step in steps:
            if time.perf_counter() > deadline:
                assert step.task is not None
                why = MotionFailure(FailureKind.DEADLINE, step.task, "the search's time limit was reached")
                return self._failed(segments, state, why)
            ready = self._ready(step, state)
            if isinstance(ready, MotionFailure):
                return self._failed(segments, state, ready)
            kf, after = ready
            failure = self._step_segments(step, kf, state, after, segments)
            if failure is not None:
                return self._failed(segments, state, failure)
            state = after
        return WindowPlan(tuple(segments), state)

    def _failed(self, segments: list[Segment], state: WorldState, failure: MotionFailure) -> WindowPlan:
        self.stats.windows_failed += 1
        return WindowPlan(tuple(segments), state, failure)

    def _ready(self, step: Step, state: WorldState) -> tuple[KeyFrames, WorldState] | MotionFailure:
        """The step's key frames (with their retreats) and the world after it."""
        assert step.task is not None and step.agent_set is not None
        if not self.keyframes_while_planning:
            assert step.keyframes is not None
            return step.keyframes, step.state
        task = self.problem.network.task(step.task)
        kf = self._sampled(step, state)
        if isinstance(kf, MotionFailure):
            return kf
        after = advance(
            self.problem, state, task, step.agent_set, kf.grips, kf.post_pose, kf.q_post, robot=self.robot
        )
        done = self.spatial.let_go(task, state, kf, after)
        if isinstance(done, tuple):
            return done
        return MotionFailure(FailureKind.RETREAT, step.task, str(done))

    def _sampled(self, step: Step, state: WorldState) -> KeyFrames | MotionFailure:
        """Key frames found from the actual state: the baseline's own goals (motion/goals.py)."""
        assert step.task is not None and step.agent_set is not None
        n_agents = len(step.agent_set.agents)
        limit = min(time.perf_counter() + self.settings.goal_time_per_agent * n_agents, self._deadline)
        task = self.problem.network.task(step.task)
        sampled = sample_goal(
            self.spatial, task, step.agent_set, state, self.settings.goal_draws_per_agent, limit
        )
        self.stats.keyframe_checks += sampled.draws
        self.stats.keyframe_time_s += sampled.time_s
        if sampled.keyframes is None:
            self.stats.keyframe_failed += 1
            if sampled.status is GoalStatus.BUDGET:
                self.stats.keyframe_budget_stops += 1
            else:
                self.stats.keyframe_time_stops += 1
            return MotionFailure(FailureKind.GOAL, step.task, sampled.message)
        return sampled.keyframes

    def _step_segments(
        self, step: Step, kf: KeyFrames, state: WorldState, after: WorldState, segments: list[Segment]
    ) -> MotionFailure | None:
        """Append one step's segments; why one failed, else ``None``."""
        assert step.task is not None
        task = self.problem.network.task(step.task)
        # where the arms close on the object (a hand-over's transit moves it there in one hand)
        grasping = state.with_pose(task.object, kf.pre_pose)
        if kf.approach:
            checker = self._checker(state)
            goal = kf.q_pregrasp if kf.q_pregrasp is not None else kf.q_pre
            seg = self._p2p(step, checker, kf.q_start, goal, state, SegmentKind.TRANSIT, kf.approach_agents)
            if isinstance(seg, MotionFailure):
                return seg
            segments.append(seg)
            segments += [self._straight(step, m, grasping) for m in kf.approaches]
        carrying = holding_state(self.problem, grasping, task, kf.grips)
        if kf.lift is not None:
            segments.append(self._straight(step, kf.lift, carrying))
        checker = self._checker(carrying)
        carry: list[Segment | MotionFailure] = []
        if kf.q_via is not None:
            carry.append(self._p2p(step, checker, kf.q_carry_start, kf.q_via, carrying, SegmentKind.CARRY))
        if kf.path is not None:
            carry.append(self._timed(step, kf.path, carrying, SegmentKind.CARRY, "constrained", checker))
        else:
            carry.append(
                self._p2p(step, checker, kf.q_carry_start, kf.q_carry_end, carrying, SegmentKind.CARRY)
            )
        for seg in carry:
            if isinstance(seg, MotionFailure):
                return seg
            segments.append(seg)
        if kf.place is not None:
            segments.append(self._straight(step, kf.place, carrying))
        segments += [self._straight(step, m, after) for m in kf.retreats]
        return None

    def _checker(self, state: WorldState) -> CollisionChecker:
        """The checker of ``state``'s world: its obstacles and resting objects, what it holds."""
        return self.checkers.get(state.scene(self.problem, self.robot), state.attachments(self.problem))

    def _straight(self, step: Step, move: StraightMove, state: WorldState) -> Segment:
        """A straight move timed, in ``state``'s world with its contacts allowed."""
        scene = state.scene(self.problem, self.robot)
        for a, b in move.touching:
            scene = scene.allowing(a, b)
        checker = self.checkers.get(scene, state.attachments(self.problem))
        kind = SegmentKind(move.kind.value)
        seg = self._timed(step, move.path, state, kind, "straight", checker, move.agents)
        return dataclasses.replace(seg, task=move.task)

    def _p2p(
        self,
        step: Step,
        checker: CollisionChecker,
        q_start: FloatArray,
        q_goal: FloatArray,
        state: WorldState,
        kind: SegmentKind,
        agents: AgentSet | None = None,
    ) -> Segment | MotionFailure:
        """A point-to-point segment (cached by its ends, agents and world), or why there is none."""
        assert step.task is not None and step.agent_set is not None
        agents = agents or step.agent_set
        key = _key(q_start, q_goal, agents.name, self.checkers.key(checker))
        cached = self._p2p_cache.get(key) if self.settings.cache else None
        if cached is not None:
            self.stats.cache_hits += 1
            result, margin = cached
            near = cropped(
                self.robot, self.checkers, checker, q_start, q_goal, agents, margin, self.settings.transit
            )
        else:
            t0 = time.perf_counter()
            seed = int(self.rng.integers(1, 2**31 - 1))
            transit = plan_transit(
                self.robot,
                self.spatial.numeric,
                self.checkers,
                checker,
                q_start,
                q_goal,
                agents,
                self.settings.transit,
                seed,
                self._deadline,
            )
            result = transit.result
            self.stats.p2p_time_s += time.perf_counter() - t0
            self.stats.p2p_calls += 1
            self.stats.p2p_retreats += int(transit.lifted)
            self.stats.p2p_widened += int(transit.margin > self.settings.p2p.base_margin and result.ok)
            if not result.ok:
                self.stats.p2p_failed += 1
            if transit.cut and time.perf_counter() >= self._deadline:
                # cut short by the search's time limit, not its budget: not cached
                return MotionFailure(FailureKind.DEADLINE, step.task, "the search's time limit was reached")
            if self.settings.cache:  # the result and its box, not the checker (the cache owns those)
                self._p2p_cache[key] = (result, transit.margin)
            near = transit.checker
        if not result.ok:
            message = (
                f"{kind.value} of {step.task} with {agents.name}: {result.status.value} {result.message}"
            )
            return MotionFailure(FailureKind.PATH, step.task, message.strip())
        clearance = self.settings.p2p.clearance
        return self._timed(step, result.path, state, kind, result.planner, near, agents, clearance)

    def _timed(
        self,
        step: Step,
        path: FloatArray,
        state: WorldState,
        kind: SegmentKind,
        planner: str,
        checker: CollisionChecker,
        agents: AgentSet | None = None,
        clearance: float = 0.0,
    ) -> Segment:
        """The path timed; where the timed spline cuts a corner into a collision (or
        closer than ``clearance`` [m] to what the path kept clear of, see
        :meth:`CollisionChecker.keeping_clear`), timed stop-and-go along the path itself instead."""
        assert step.task is not None and step.agent_set is not None
        key = hashlib.sha1(
            np.ascontiguousarray(path).tobytes() + f"{self.checkers.key(checker)}|{clearance!r}".encode()
        ).digest()
        traj = self._timing_cache.get(key) if self.settings.cache else None
        if traj is None:
            t0 = time.perf_counter()
            timed = time_parameterize(self.robot, path, self.settings.timing)
            traj = timed.trajectory
            # stop-and-go follows the (checked) path exactly; a spline may cut its corners
            if timed.method is TimingMethod.TOPPRA:
                # the samples near rest lie far closer together than the resolution
                res = self.settings.verify_resolution
                probe = checker.keeping_clear(clearance, (path[0], path[-1])) if clearance > 0 else checker
                hit = invalid_step(probe, thinned(traj.positions, res), res)
                if hit is not None:
                    exact = dataclasses.replace(self.settings.timing, spline=False)
                    traj = time_parameterize(self.robot, path, exact).trajectory
                    self.stats.timing_fallbacks += 1
            self.stats.timing_time_s += time.perf_counter() - t0
            self.stats.timing_calls += 1
            if self.settings.cache:
                self._timing_cache[key] = traj
        return Segment(step.task, kind, (agents or step.agent_set).name, planner, traj, state)


def _key(q_start: FloatArray, q_goal: FloatArray, agents: str, checker_key: str) -> bytes:
    h = hashlib.sha1(np.round(q_start, 10).tobytes())
    h.update(np.round(q_goal, 10).tobytes())
    h.update(agents.encode())
    h.update(checker_key.encode())
    return h.digest()
