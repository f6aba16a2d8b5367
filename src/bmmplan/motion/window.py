"""The motion layer of one window (the paper's layer-2 tree t(i,2)).

For each node of a window's branch, in order: the transit (the arms that must
take hold of the object move to their pre-grasps, point to point), the straight
approaches onto the grasps, the lift off the support, the carry (the object's
motion to its post key frame: point to point while held, or the constrained path
found by the spatial check), the straight place onto the support, and the
straight retreats of the arms that let go. The straight moves come from the
spatial check (:mod:`bmmplan.assignment.pick_place`). Every path is timed with
TOPP-RA; consecutive segments meet at rest. Results are cached by their inputs,
so a branch that differs from an earlier one only in its tail re-plans the tail.
"""

from __future__ import annotations

import dataclasses
import enum
import hashlib
import logging
import time
from dataclasses import dataclass, field

import numpy as np

from bmmplan.assignment.handling import StraightMove
from bmmplan.assignment.node import KeyFrames, Node, PruneReason
from bmmplan.assignment.spatial import SpatialChecker, holding_state
from bmmplan.assignment.state import WorldState
from bmmplan.assignment.transition import advance
from bmmplan.geometry import FloatArray
from bmmplan.motion.goals import GoalStatus, sample_goal
from bmmplan.motion.p2p import P2PSettings, base_box, plan_p2p
from bmmplan.motion.result import MotionResult, MotionStatus, Trajectory, invalid_step, thinned
from bmmplan.motion.retreat import lifted
from bmmplan.motion.timing import TimingMethod, TimingSettings, time_parameterize
from bmmplan.problem.model import Problem
from bmmplan.robot.agents import AgentSet
from bmmplan.robot.checker_cache import CheckerCache
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.robot import Robot

logger = logging.getLogger(__name__)


class SegmentKind(enum.Enum):
    """What a segment of a task's motion does."""

    TRANSIT = "transit"  # move freely to the pre-grasp, holding nothing new
    APPROACH = "approach"  # move straight onto the grasp and close on the object
    LIFT = "lift"  # lift the object straight off its support
    CARRY = "carry"  # take the object from its pre pose to its post pose
    PLACE = "place"  # lower the object straight onto its support
    RETREAT = "retreat"  # move straight back from the object let go of


@dataclass(frozen=True, eq=False)
class Segment:
    """One timed piece of a task's motion.

    Attributes:
        task: the task it belongs to.
        kind: transit, approach, lift, carry, place or retreat.
        agents: the agent set moving (its name).
        planner: which planner made the path (OMPL name or ``constrained``).
        trajectory: the timed trajectory, times from 0 [s].
        state: the world during the segment (what is held, where objects rest).
    """

    task: str
    kind: SegmentKind
    agents: str
    planner: str
    trajectory: Trajectory
    state: WorldState


@dataclass(frozen=True, eq=False)
class WindowPlan:
    """The motion of one window's branch, or where it failed."""

    ok: bool
    segments: tuple[Segment, ...]
    end_state: WorldState
    failed_task: str | None = None
    message: str = ""


def _p2p_defaults() -> P2PSettings:
    # Plan at 5 cm / 0.05 rad steps: the planner re-checks its final path at
    # 5 mm, so the coarser search only saves collision checks (about 1.7x faster).
    # At most 40,000 collision checks per moving agent (about 1 s here; an arm
    # reaching past the other arm and a held object took 2.5 s at 1 s per agent),
    # with 3 s per agent (3 : 6 : 9 s) as a backstop on a busy machine.
    return P2PSettings(resolution=0.05, time_per_agent=3.0, checks_per_agent=40_000)


@dataclass(frozen=True)
class MotionSettings:
    """Settings of the motion layer: its planners, timing and cache.

    ``verify_resolution`` [rad, m] is the step at which a timed spline is checked
    for collision before it is accepted. ``goal_draws_per_agent`` is how many IK
    goals the baseline's planner draws per moving agent before it gives up (see
    :mod:`bmmplan.motion.goals`; 5 take about 1 s per agent on a 2-core machine, what
    its former wall-clock limit gave); ``goal_time_per_agent`` [s] is only a safety
    net far above the budget's normal time. A point-to-point call that spends its
    budget without a path tries once more, with ``retreat_share`` of that budget,
    between its ends with the grippers lifted ``retreat_lift`` [m] (0: never),
    joined to the ends by straight, checked segments, with ``retreat_planner``
    (KPIECE1: where RRTConnect ran out, on a 32-task wall it found the path
    RRTConnect took 80,000 more checks for; as the first planner it costs about
    four times RRTConnect's checks).
    """

    p2p: P2PSettings = field(default_factory=_p2p_defaults)
    timing: TimingSettings = field(default_factory=TimingSettings)
    cache: bool = True
    verify_resolution: float = 0.02
    goal_draws_per_agent: int = 5
    goal_time_per_agent: float = 10.0
    retreat_lift: float = 0.1
    retreat_share: float = 0.5
    retreat_planner: str = "KPIECE1"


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


class WindowPlanner:
    """Plans the motion of a window's branch."""

    def __init__(
        self,
        robot: Robot,
        problem: Problem,
        spatial: SpatialChecker,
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
            spatial: the spatial check; used for the key frames when
                ``keyframes_while_planning`` (the baseline has no spatial layer).
            checkers: shared collision-checker cache.
            settings: motion settings.
            rng: source of every planner seed.
            keyframes_while_planning: find each node's key frames here, from the
                actual state, instead of taking them from the node.
        """
        self.robot = robot
        self.problem = problem
        self.spatial = spatial
        self.checkers = checkers
        self.settings = settings
        self.rng = rng
        self.keyframes_while_planning = keyframes_while_planning
        self.stats = MotionStats()
        self._p2p_cache: dict[bytes, MotionResult] = {}
        self._timing_cache: dict[bytes, Trajectory] = {}
        self._deadline = float("inf")

    def plan(self, nodes: tuple[Node, ...], start: WorldState, deadline: float = float("inf")) -> WindowPlan:
        """Plan the motion of one window's branch from ``start``.

        Args:
            nodes: the window's branch, first task first.
            start: the world when the window starts.
            deadline: ``time.perf_counter()`` value no planner call may run past.
        """
        self.stats.windows_planned += 1
        self._deadline = deadline
        state = start
        segments: list[Segment] = []
        for node in nodes:
            assert node.task is not None and node.agent_set is not None
            kf = self._keyframes(node, state)
            if isinstance(kf, str):
                return self._fail(segments, state, node.task, kf)
            after = self._after(node, kf, state)
            if isinstance(after, str):
                return self._fail(segments, state, node.task, after)
            kf, next_state = after
            done = self._node_segments(node, kf, state, next_state, segments)
            if done is not None:
                return self._fail(segments, state, node.task, done)
            state = next_state
        return WindowPlan(True, tuple(segments), state)

    def _node_segments(
        self, node: Node, kf: KeyFrames, state: WorldState, after: WorldState, segments: list[Segment]
    ) -> str | None:
        """Append one node's segments; why one failed, else ``None``."""
        assert node.task is not None
        task = self.problem.network.task(node.task)
        if kf.approach:
            checker = self.checkers.get(
                state.scene(self.problem, self.robot), state.attachments(self.problem)
            )
            goal = kf.q_pregrasp if kf.q_pregrasp is not None else kf.q_pre
            seg = self._p2p(node, checker, kf.q_start, goal, state, SegmentKind.TRANSIT, kf.approach_agents)
            if isinstance(seg, str):
                return seg
            segments.append(seg)
            segments += [self._straight(node, m, state) for m in kf.approaches]
        carrying = holding_state(self.problem, state, task, kf.grips)
        if kf.lift is not None:
            segments.append(self._straight(node, kf.lift, carrying))
        checker = self.checkers.get(
            carrying.scene(self.problem, self.robot), carrying.attachments(self.problem)
        )
        if kf.q_via is not None:
            seg = self._p2p(node, checker, kf.q_carry_start, kf.q_via, carrying, SegmentKind.CARRY)
            if isinstance(seg, str):
                return seg
            segments.append(seg)
        if kf.path is not None:
            segments.append(self._timed(node, kf.path, carrying, SegmentKind.CARRY, "constrained", checker))
        else:
            seg = self._p2p(node, checker, kf.q_carry_start, kf.q_carry_end, carrying, SegmentKind.CARRY)
            if isinstance(seg, str):
                return seg
            segments.append(seg)
        if kf.place is not None:
            segments.append(self._straight(node, kf.place, carrying))
        segments += [self._straight(node, m, after) for m in kf.retreats]
        return None

    def _straight(self, node: Node, move: StraightMove, state: WorldState) -> Segment:
        """A straight move timed, in ``state``'s world with its contacts allowed."""
        scene = state.scene(self.problem, self.robot)
        for a, b in move.touching:
            scene = scene.allowing(a, b)
        checker = self.checkers.get(scene, state.attachments(self.problem))
        seg = self._timed(
            node, move.path, state, SegmentKind(move.kind.value), "straight", checker, move.agents
        )
        return dataclasses.replace(seg, task=move.task)

    def _fail(self, segments: list[Segment], state: WorldState, task: str, message: str) -> WindowPlan:
        self.stats.windows_failed += 1
        return WindowPlan(False, tuple(segments), state, task, message)

    def _keyframes(self, node: Node, state: WorldState) -> KeyFrames | str:
        assert node.task is not None and node.agent_set is not None
        if not self.keyframes_while_planning:
            assert node.keyframes is not None
            return node.keyframes
        # Without a spatial layer the planner finds its own goals (motion/goals.py).
        n_agents = len(node.agent_set.agents)
        limit = min(time.perf_counter() + self.settings.goal_time_per_agent * n_agents, self._deadline)
        task = self.problem.network.task(node.task)
        sampled = sample_goal(
            self.spatial, task, node.agent_set, state, self.settings.goal_draws_per_agent, limit
        )
        self.stats.keyframe_checks += sampled.draws
        self.stats.keyframe_time_s += sampled.time_s
        if sampled.keyframes is None:
            self.stats.keyframe_failed += 1
            if sampled.status is GoalStatus.BUDGET:
                self.stats.keyframe_budget_stops += 1
            else:
                self.stats.keyframe_time_stops += 1
            return sampled.message
        return sampled.keyframes

    def _after(self, node: Node, kf: KeyFrames, state: WorldState) -> tuple[KeyFrames, WorldState] | str:
        """The node's key frames with its retreats, and the world after it (or why not)."""
        if not self.keyframes_while_planning:
            return kf, node.state
        assert node.task is not None and node.agent_set is not None
        task = self.problem.network.task(node.task)
        after = advance(self.problem, state, task, node.agent_set, kf.grips, kf.post_pose, kf.q_post)
        done = self.spatial.let_go(task, state, kf, after)
        return str(done) if isinstance(done, PruneReason) else done

    def _p2p(
        self,
        node: Node,
        checker: CollisionChecker,
        q_start: FloatArray,
        q_goal: FloatArray,
        state: WorldState,
        kind: SegmentKind,
        agents: AgentSet | None = None,
    ) -> Segment | str:
        assert node.task is not None and node.agent_set is not None
        agents = agents or node.agent_set
        key = _key(q_start, q_goal, agents.name, self.checkers.key(checker))
        # only the obstacles within reach of the base's box: the same verdicts, fewer pairs
        near = self.checkers.near(
            checker, *base_box(self.robot, q_start, q_goal, agents, self.settings.p2p.base_margin)
        )
        result = self._p2p_cache.get(key) if self.settings.cache else None
        if result is not None:
            self.stats.cache_hits += 1
        else:
            t0 = time.perf_counter()
            seed = int(self.rng.integers(1, 2**31 - 1))
            p2p = self.settings.p2p
            left = self._deadline - t0
            n_agents = len(agents.agents)
            if left < p2p.time_per_agent * n_agents:  # never run past the search's time limit
                p2p = dataclasses.replace(p2p, time_per_agent=max(left, 1e-3) / n_agents)
            result = self._plan_p2p(near, q_start, q_goal, agents, p2p, seed)
            self.stats.p2p_time_s += time.perf_counter() - t0
            self.stats.p2p_calls += 1
            if not result.ok:
                self.stats.p2p_failed += 1
            if result.status is MotionStatus.TIMEOUT and p2p is not self.settings.p2p:
                return "the search's time limit was reached"  # cut short: not cached
            if self.settings.cache:
                self._p2p_cache[key] = result
        if not result.ok:
            return f"{kind.value} of {node.task} with {agents.name}: {result.status.value} {result.message}".strip()
        return self._timed(node, result.path, state, kind, result.planner, near, agents)

    def _plan_p2p(
        self,
        checker: CollisionChecker,
        q_start: FloatArray,
        q_goal: FloatArray,
        agents: AgentSet,
        p2p: P2PSettings,
        seed: int,
    ) -> MotionResult:
        """Point to point; when the budget is spent without a path, a second try
        between the ends with the grippers lifted (see :mod:`bmmplan.motion.retreat`),
        with ``retreat_share`` of the budget, within the search's deadline."""
        cfg = self.settings
        result = plan_p2p(self.robot, checker, q_start, q_goal, agents, p2p, np.random.default_rng(seed))
        if result.status is not MotionStatus.TIMEOUT or cfg.retreat_lift <= 0.0 or not agents.arms:
            return result
        n = len(agents.agents)
        limit = min(p2p.time_per_agent * cfg.retreat_share, (self._deadline - time.perf_counter()) / n)
        if limit <= 0.0:
            return result
        ends = [
            lifted(
                self.robot, self.spatial.numeric, checker, q, agents, cfg.retreat_lift, p2p.verify_resolution
            )
            for q in (q_start, q_goal)
        ]
        if ends[0] is None and ends[1] is None:
            return result
        up_start = q_start if ends[0] is None else ends[0]
        up_goal = q_goal if ends[1] is None else ends[1]
        second = dataclasses.replace(
            p2p,
            planner=cfg.retreat_planner or p2p.planner,
            checks_per_agent=int(p2p.checks_per_agent * cfg.retreat_share),
            time_per_agent=limit,
        )
        middle = plan_p2p(
            self.robot, checker, up_start, up_goal, agents, second, np.random.default_rng(seed + 1)
        )
        if not middle.ok:
            return dataclasses.replace(middle, time_s=result.time_s + middle.time_s)
        self.stats.p2p_retreats += 1
        path = np.vstack([q_start, middle.path, q_goal])
        path = path[np.r_[True, np.any(np.abs(np.diff(path, axis=0)) > 0.0, axis=1)]]  # no repeated points
        return dataclasses.replace(
            middle,
            path=path,
            time_s=result.time_s + middle.time_s,
            collision_checks=result.collision_checks + middle.collision_checks,
            planner=f"{middle.planner} via lifted ends",
        )

    def _timed(
        self,
        node: Node,
        path: FloatArray,
        state: WorldState,
        kind: SegmentKind,
        planner: str,
        checker: CollisionChecker,
        agents: AgentSet | None = None,
    ) -> Segment:
        """The path timed; where the timed spline cuts a corner into a collision,
        timed stop-and-go along the path itself instead."""
        assert node.task is not None and node.agent_set is not None
        key = hashlib.sha1(
            np.ascontiguousarray(path).tobytes() + self.checkers.key(checker).encode()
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
                hit = invalid_step(checker, thinned(traj.positions, res), res)
                if hit is not None:
                    exact = dataclasses.replace(self.settings.timing, spline=False)
                    traj = time_parameterize(self.robot, path, exact).trajectory
                    self.stats.timing_fallbacks += 1
            self.stats.timing_time_s += time.perf_counter() - t0
            self.stats.timing_calls += 1
            if self.settings.cache:
                self._timing_cache[key] = traj
        return Segment(node.task, kind, (agents or node.agent_set).name, planner, traj, state)


def _key(q_start: FloatArray, q_goal: FloatArray, agents: str, checker_key: str) -> bytes:
    h = hashlib.sha1(np.round(q_start, 10).tobytes())
    h.update(np.round(q_goal, 10).tobytes())
    h.update(agents.encode())
    h.update(checker_key.encode())
    return h.digest()
