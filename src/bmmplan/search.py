"""The two-layer search (the paper's Algorithms 1 and 2) with its caching scheme.

Layer 1 is one assignment tree per temporal window; layer 2 plans the motion of
a complete assignment window by window. ``SelectNextTree`` is the loop of
:meth:`TwoLayerSearch.run`: a branch found in window i moves on to window i+1;
an exhausted tree backs up to the latest earlier window that can change that
(:mod:`bmmplan.backjump`; window i-1 without it) and prunes that window's branch
(when a sampled check pruned something, the search draws fresh samples, see
``SearchSettings.restarts``: when no window can change the outcome, for that
window's tree alone; when the first window's tree is exhausted, from it); a
motion failure in window i goes back to window i's tree and prunes the node
whose motion failed (every branch through it would meet the same motion), then
takes the next branch, rebuilding only the later windows' trees, whose start
has changed. With caching, every earlier window keeps its motion; without it
(an ablation, see :class:`~bmmplan.search_setup.Techniques`), the next complete
assignment's motion is planned from scratch. The oracle mode plans one given
assignment.

After the first plan the search goes on for ``SearchSettings.improve_time``
(or ``improve_assignments``) and keeps the plan of least execution time, each
with its lower bound (:mod:`bmmplan.motion.bound`); see :meth:`TwoLayerSearch._improve`.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from bmmplan.assignment.heuristics import task_rule
from bmmplan.assignment.node import Node, PruneReason, Rule
from bmmplan.assignment.tree import AssignmentTree, BranchStatus, found_when_checked
from bmmplan.backjump import WindowLinks
from bmmplan.errors import BmmplanError
from bmmplan.motion.bound import PlanBound, lower_bound
from bmmplan.motion.segments import FailureKind, MotionFailure
from bmmplan.motion.window import WindowPlan
from bmmplan.parallel import compact
from bmmplan.plan import Plan
from bmmplan.problem.model import Problem
from bmmplan.problem.precheck import precheck
from bmmplan.problem.windows import temporal_windows
from bmmplan.robot.robot import Robot
from bmmplan.search_result import (
    ProgressEvent,
    SearchResult,
    SearchStatus,
    collect_stats,
    infeasibility_report,
)
from bmmplan.search_setup import (
    Components,
    Mode,
    SearchSettings,
    auto_improve_time,
    build_components,
    near_bound,
)
from bmmplan.world.state import WorldState

logger = logging.getLogger(__name__)

SAMPLED_RULES = frozenset({Rule.IK.value, Rule.COLLISION.value, Rule.CONSTRAINED.value, Rule.MOTION.value})


@dataclass
class _Loop:
    """Where the search stands: each window's tree and branch, and what it found.

    Attributes:
        t0: when the search started, ``time.perf_counter()`` [s].
        cpu0: the process's CPU time then, ``time.process_time()`` [s].
        deadline: ``time.perf_counter()`` value at which the search stops.
        trees: each window's assignment tree (``None``: not built yet).
        leaves: each window's current branch, by its last node.
        window: the window being assigned (0-based).
        round_start: index in ``Components.trees_built`` of this round's first tree.
        best: the plan of least execution time so far.
        best_bound: its lower bound.
        first: the first plan found.
        first_bound: its lower bound.
        first_time: when the first plan was found [s from the start].
        first_cpu: the CPU time the search had spent then [s].
        plans: complete plans found.
        tried_after_first: complete assignments whose motion was planned after the first plan.
        improve_until: ``time.perf_counter()`` value at which the improvement stops.
        best_trees: the trees the best plan's branches came from.
        status: how the search ends, when it does.
        conflicts: for each window, the earlier windows that can change the outcome of
            the later windows whose failures led back to it (:mod:`bmmplan.backjump`).
    """

    t0: float
    cpu0: float
    deadline: float
    trees: list[AssignmentTree | None]
    leaves: list[Node | None]
    window: int = 0
    round_start: int = 0
    best: Plan | None = None
    best_bound: PlanBound | None = None
    first: Plan | None = None
    first_bound: PlanBound | None = None
    first_time: float | None = None
    first_cpu: float | None = None
    plans: int = 0
    tried_after_first: int = 0
    improve_until: float = math.inf
    best_trees: tuple[AssignmentTree, ...] = ()
    status: SearchStatus = SearchStatus.INFEASIBLE
    conflicts: list[set[int]] = field(default_factory=list)

    @staticmethod
    def start(n: int, time_limit: float) -> _Loop:
        """Nothing built yet for ``n`` windows; the clocks start now."""
        t0 = time.perf_counter()
        loop = _Loop(t0, time.process_time(), t0 + time_limit, [None] * n, [None] * n)
        loop.conflicts = [set() for _ in range(n)]
        return loop

    def clear_from(self, j: int) -> None:
        """Forget the trees, branches and conflicts of windows j and later (their start changes)."""
        for k in range(j, len(self.trees)):
            self.trees[k], self.leaves[k] = None, None
            self.conflicts[k] = set()


@dataclass(frozen=True)
class _MotionFailure:
    """Where a complete assignment's motion failed.

    Attributes:
        window: the window (0-based).
        task: the task whose motion failed (``None``: the window as a whole, e.g. the deadline).
        message: why.
    """

    window: int
    task: str | None
    message: str


class TwoLayerSearch:
    """Finds a plan for a problem: agent assignment, schedule and trajectories."""

    def __init__(
        self,
        problem: Problem,
        robot: Robot,
        settings: SearchSettings | None = None,
        progress: Callable[[ProgressEvent], None] | None = None,
    ) -> None:
        self.problem = problem
        self.robot = robot
        self.settings = settings or SearchSettings()
        self.progress = progress or (lambda event: None)
        self.windows = temporal_windows(problem.network)
        self.parts: Components = build_components(problem, robot, self.settings)
        self.restarts = 0
        self._last_failure = ""
        self._window_cache: dict[bytes, WindowPlan] = {}
        self.findings = precheck(problem, robot)
        near = WindowLinks.default_near(robot)
        self.links = WindowLinks(problem, self.windows, near) if self.settings.backjump else None

    def run(self) -> SearchResult:
        """Search until a plan is found and improved, the trees are exhausted or time runs out."""
        loop = _Loop.start(len(self.windows), self.settings.time_limit)
        # when the pre-check names a cause, no search can succeed: the loop's status stays infeasible
        searching = not any(f.fatal for f in self.findings)
        while searching and self._step(loop):
            pass
        return self._result(loop, time.perf_counter() - loop.t0)

    def _step(self, loop: _Loop) -> bool:
        """One move of ``SelectNextTree``; False when the search ends."""
        now = time.perf_counter()
        if now > loop.deadline:
            loop.status = SearchStatus.TIMEOUT
            return False
        if loop.first is not None and self._improved_enough(loop, now):
            return False
        i = loop.window
        res = self._tree(loop).next_branch(self._deadline(loop))
        if res.status is BranchStatus.TIMEOUT:
            loop.status = SearchStatus.TIMEOUT
            return False
        if res.status is BranchStatus.EXHAUSTED:
            return self._back_up(loop)
        loop.leaves[i] = res.leaf
        loop.clear_from(i + 1)
        self.progress(ProgressEvent("branch", i, self.parts.branches(), self._planner_calls()))
        if i < len(self.windows) - 1:
            loop.window += 1
            return True
        return self._try_assignment(loop)

    def _tree(self, loop: _Loop) -> AssignmentTree:
        """The current window's tree, built when first needed."""
        i = loop.window
        tree = loop.trees[i]
        if tree is None:
            parts = self.parts
            start = parts.start if i == 0 else self._end_state(loop.leaves[i - 1])
            tree = AssignmentTree(
                self.problem,
                self.robot,
                self.windows[i],
                start,
                parts.tree_spatial,
                parts.restrict,
                task_rules=parts.techniques.task_rules,
            )
            loop.trees[i] = tree
            parts.trees_built.append(tree)
        return tree

    def _back_up(self, loop: _Loop) -> bool:
        """The current window's tree is exhausted: back up to the latest window that can change
        that (:mod:`bmmplan.backjump`; without backjumping, the one before), or restart; False
        when done."""
        i = loop.window
        conflicts = self._conflicts(loop, i)
        j = max(conflicts, default=-1)
        if j < 0 < i:
            if self._resample(loop, i):
                return True
            j = i - 1  # no fresh samples left to draw: back up as without backjumping
        if j < 0:
            if not self._restart(loop.round_start):
                return False
            loop.round_start = len(self.parts.trees_built)
            loop.clear_from(0)
            loop.window = 0
            return True
        loop.clear_from(j + 1)
        loop.conflicts[j] |= conflicts - {j}
        loop.window = j
        prev, prev_tree = loop.leaves[j], loop.trees[j]
        assert prev is not None and prev_tree is not None
        why = f"window {i + 1} has no feasible branch after it"
        if j < i - 1:
            skipped = f"window {j + 2}" if j == i - 2 else f"windows {j + 2}-{i}"
            why += f" ({skipped} cannot change that)"
        prev_tree.prune_branch(prev, PruneReason(Rule.MOTION, why))
        return True

    def _resample(self, loop: _Loop, i: int) -> bool:
        """Build window i's exhausted tree again from the same start, with fresh samples (one
        of ``SearchSettings.restarts``), when a sampled check pruned in it: nothing earlier
        can change its outcome, a new draw may. False when no restart is left or none would help."""
        tree = loop.trees[i]
        if self.restarts >= self.settings.restarts or tree is None:
            return False
        if not SAMPLED_RULES & tree.stats.pruned.keys():
            return False
        self.restarts += 1
        logger.info(
            "window %d's tree is exhausted: restart %d with fresh samples there", i + 1, self.restarts
        )
        loop.clear_from(i)
        return True

    def _conflicts(self, loop: _Loop, i: int) -> set[int]:
        """The earlier windows that can change the outcome of window i's exhausted tree."""
        tree = loop.trees[i]
        if self.links is None or tree is None:
            return {i - 1} if i > 0 else set()
        return self.links.conflicts(i, tree.start) | loop.conflicts[i]

    def _try_assignment(self, loop: _Loop) -> bool:
        """Plan a complete assignment's motion; False when the search ends."""
        if loop.first is not None:
            loop.tried_after_first += 1
        outcome = self._plan_motion(loop.leaves, self._deadline(loop))
        if isinstance(outcome, Plan):
            self._found(loop, outcome)
            loop.status = SearchStatus.SOLVED
            if self._no_improvement() or self._improved_enough(loop, time.perf_counter()):
                return False
            self._improve(loop)
            return True
        if time.perf_counter() > self._deadline(loop):
            loop.status = SearchStatus.SOLVED if loop.best else SearchStatus.TIMEOUT
            return False
        self._prune(loop, outcome)
        return True

    def _found(self, loop: _Loop, plan: Plan) -> None:
        """Keep a complete plan: the first one, and the best so far, each with its lower bound."""
        loop.plans += 1
        if loop.first is None:
            loop.first_time = time.perf_counter() - loop.t0
            loop.first_cpu = time.process_time() - loop.cpu0
            budget = self.settings.improve_time
            seconds = auto_improve_time(loop.first_time) if budget is None else budget
            loop.improve_until = loop.t0 + loop.first_time + seconds
        if loop.best is None or plan.cost < loop.best.cost:
            loop.best, loop.best_bound = plan, self._bound(plan)
            loop.best_trees = tuple(t for t in loop.trees if t is not None)
        if loop.first is None:
            loop.first, loop.first_bound = plan, loop.best_bound
        best = loop.best_bound.value if loop.best_bound is not None else 0.0
        self.progress(
            ProgressEvent(
                "plan",
                len(self.windows) - 1,
                self.parts.branches(),
                self._planner_calls(),
                plan.cost,
                loop.best.cost,
                best,
            )
        )

    def _improve(self, loop: _Loop) -> None:
        """After a plan, look for a faster one, two ways in turn: after an odd-numbered plan,
        search again from the first window with fresh samples (new IK seeds and base
        placements, so other key frames; the caches keep what is the same); after an
        even-numbered one, go on depth first with the next branch of the last window
        (other assignments). On box_assembly, seed 0, four more assignments brought the
        first plan's 62.4 s to 32.1 s by fresh samples alone and left it at 62.4 s depth
        first; on attach_board and long_part the two did about as well."""
        if loop.plans % 2 == 1:
            loop.round_start = len(self.parts.trees_built)
            loop.clear_from(0)
            loop.window = 0
        # else: the last window's tree goes on from where it is (its leaf is returned once;
        # it stays a leaf, so that the trees show the plan's branch)

    def _bound(self, plan: Plan) -> PlanBound:
        return lower_bound(self.robot, self.problem.network, plan.segments, plan.trajectory.positions[0])

    def _no_improvement(self) -> bool:
        """True when the settings ask for the first plan only."""
        s = self.settings
        return s.mode is Mode.ORACLE or (s.improve_assignments <= 0 and s.improve_time == 0)

    def _improved_enough(self, loop: _Loop, now: float) -> bool:
        """True when the improvement budget after the first plan is spent, or, with the
        default budget (``improve_time`` None), when the best plan is near its lower bound."""
        if self.settings.improve_assignments > 0:
            return loop.tried_after_first >= self.settings.improve_assignments
        best, bound = loop.best, loop.best_bound
        if self.settings.improve_time is None and best is not None and bound is not None:
            return now > loop.improve_until or near_bound(best.cost, bound.value)
        return now > loop.improve_until

    def _deadline(self, loop: _Loop) -> float:
        """When the current step must stop: the time limit, or sooner the end of a timed improvement."""
        if loop.first is None or self.settings.improve_assignments > 0:
            return loop.deadline
        return min(loop.deadline, loop.improve_until)

    def _prune(self, loop: _Loop, failure: _MotionFailure) -> None:
        """Prune the node whose motion failed (the branch's leaf when no task is named); go back to its window."""
        j = failure.window
        leaf, tree = loop.leaves[j], loop.trees[j]
        assert leaf is not None and tree is not None
        node = next((nd for nd in leaf.branch() if nd.task == failure.task), leaf)
        tree.prune_branch(node, PruneReason(Rule.MOTION, failure.message))
        loop.clear_from(j + 1)
        loop.window = j
        if j > 0:  # its first transit starts where the window before left the robot
            loop.conflicts[j].add(j - 1)

    def _result(self, loop: _Loop, elapsed: float) -> SearchResult:
        parts = self.parts
        status = SearchStatus.SOLVED if loop.best is not None else loop.status
        report = (
            None
            if loop.best is not None
            else infeasibility_report(
                parts.trees_built, self._last_failure, self.restarts, tuple(map(str, self.findings))
            )
        )
        return SearchResult(
            status,
            loop.best,
            loop.plans,
            loop.first_time,
            elapsed,
            {**collect_stats(parts, elapsed), "restarts": self.restarts},
            loop.best_trees if loop.best is not None else tuple(t for t in loop.trees if t is not None),
            tuple(self.windows),
            report,
            loop.first_cpu,
            time.process_time() - loop.cpu0,
            loop.best_bound,
            loop.first,
            loop.first_bound,
            loop.tried_after_first,
        )

    def _restart(self, round_start: int) -> bool:
        """Whether to search again after every tree of this round was exhausted."""
        if self.restarts >= self.settings.restarts:
            return False
        trees = self.parts.trees_built[round_start:]
        if not any(SAMPLED_RULES & t.stats.pruned.keys() for t in trees):
            return False  # the rules alone ruled every branch out: new samples cannot help
        self.restarts += 1
        logger.info("every window's tree is exhausted: restart %d with fresh samples", self.restarts)
        return True

    def _end_state(self, leaf: Node | None) -> WorldState:
        assert leaf is not None
        return leaf.state

    def _planner_calls(self) -> int:
        s = self.parts.motion.stats
        return s.p2p_calls + self.parts.spatial.stats.follow_calls

    def _plan_motion(self, leaves: list[Node | None], deadline: float) -> Plan | _MotionFailure:
        """Plan every window's motion in order: the plan, or where it failed."""
        parts = self.parts
        state = parts.motion_start
        plans: list[WindowPlan] = []
        branches = []
        for j, leaf in enumerate(leaves):
            assert leaf is not None
            nodes = leaf.branch()
            wp = self._window_motion(j, nodes, state, deadline)
            self.progress(ProgressEvent("motion", j, parts.branches(), self._planner_calls()))
            if not wp.ok:
                self._last_failure = f"window {j + 1}, task {wp.failed_task}: {wp.message}"
                logger.info("motion failed: %s", self._last_failure)
                return _MotionFailure(j, wp.failed_task, self._last_failure)
            plans.append(wp)
            branches.append(nodes)
            state = wp.end_state
            if time.perf_counter() > deadline:
                return _MotionFailure(j, None, "the search's time limit was reached")
        assert parts.motion_start.q is not None
        plan = Plan.build(self.problem, branches, plans, parts.motion_start.q, self.robot.wrapping)
        if not self.settings.parallel:
            return plan
        return compact(plan, self.problem, self.robot, plan.trajectory.start)

    def _window_motion(
        self, j: int, nodes: tuple[Node, ...], state: WorldState, deadline: float
    ) -> WindowPlan:
        """One window's motion: from the cache (with caching), or planned."""
        parts = self.parts
        caching = parts.techniques.caching
        # the nodes' key frames too: a search again with fresh samples gives the same labels other ones
        key = b"%d|" % j + "|".join(nd.label for nd in nodes).encode() + b"|" + state.signature()
        key += b"".join(_keyframes_signature(nd) for nd in nodes)
        wp = self._window_cache.get(key) if caching else None
        if wp is not None:
            parts.motion.stats.cache_hits += 1
            return wp
        wp = self._plan_checked(nodes, state, deadline)
        if caching:
            self._window_cache[key] = wp
        return wp

    def _plan_checked(self, nodes: tuple[Node, ...], state: WorldState, deadline: float) -> WindowPlan:
        """The window's motion; without task rules and spatial checks (the baseline), a node
        that breaks a rule has its motion planned, then fails: the rules are checked on the
        planned motion, as a planner without them would only learn from the finished plan."""
        tech = self.parts.techniques
        broken = None if tech.task_rules or tech.spatial else _first_broken(self.problem, nodes)
        if broken is None:
            return self.parts.motion.plan(nodes, state, deadline)
        k, reason = broken
        try:
            wp: WindowPlan | None = self.parts.motion.plan(nodes[: k + 1], state, deadline)
        except BmmplanError:  # the breaking node's goal cannot even be posed (see AssignmentTree)
            wp = None
        if wp is not None and not wp.ok:
            return wp
        self.parts.motion.stats.windows_failed += 1
        why = found_when_checked(reason, "its motion was planned")
        segments, end = (wp.segments, wp.end_state) if wp is not None else ((), state)
        return WindowPlan(segments, end, MotionFailure(FailureKind.RULE, str(nodes[k].task), str(why)))


def _keyframes_signature(node: Node) -> bytes:
    """The node's key frames as bytes (to 1e-9), and the world after it."""
    kf = node.keyframes
    frames = (
        b"" if kf is None or kf.q_start is None else np.round(np.vstack(kf.configurations()), 9).tobytes()
    )
    return b"|" + frames + b"|" + node.state.signature()


def _first_broken(problem: Problem, nodes: tuple[Node, ...]) -> tuple[int, PruneReason] | None:
    """The first node of a branch that breaks a task rule, with the rule's reason."""
    for k, node in enumerate(nodes):
        assert node.task is not None and node.agent_set is not None and node.parent is not None
        reason = task_rule(problem, problem.network.task(node.task), node.agent_set, node.parent.state)
        if reason is not None:
            return k, reason
    return None
