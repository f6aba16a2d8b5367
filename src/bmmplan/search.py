"""The two-layer search (the paper's Algorithms 1 and 2) with its caching scheme.

Layer 1 is one assignment tree per temporal window; layer 2 plans the motion of
a complete assignment window by window. ``SelectNextTree`` is the loop in
:meth:`TwoLayerSearch.run`: a branch found in window i moves on to window i+1;
an exhausted tree backs up to window i-1 and prunes that window's branch (when
the first window's tree is exhausted and a sampled check pruned something, the
search restarts from it with fresh samples, see ``SearchSettings.restarts``); a
motion failure in window i goes back to window i's tree, prunes that branch and
takes the next, keeping every earlier window's motion (cached) and rebuilding
only the later windows' trees, whose start has changed. The baseline mode
enumerates complete assignments in the same order with task rules only and
re-plans all motion from scratch after each failure; the oracle mode plans one
given assignment.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable

from bmmplan.assignment.node import Node, PruneReason, Rule
from bmmplan.assignment.tree import AssignmentTree, BranchStatus
from bmmplan.motion.window import WindowPlan
from bmmplan.plan import Plan
from bmmplan.problem.model import Problem
from bmmplan.problem.windows import temporal_windows
from bmmplan.robot.robot import Robot
from bmmplan.search_result import (
    ProgressEvent,
    SearchResult,
    SearchStatus,
    collect_stats,
    infeasibility_report,
)
from bmmplan.search_setup import Components, Mode, SearchSettings, build_components
from bmmplan.world.state import WorldState

logger = logging.getLogger(__name__)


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
        self._window_cache: dict[bytes, WindowPlan] = {}

    def run(self) -> SearchResult:
        """Search until a plan is found and improved, the trees are exhausted or time runs out."""
        cfg = self.settings
        t0 = time.perf_counter()
        deadline = t0 + cfg.time_limit
        parts = self.parts
        n = len(self.windows)
        trees: list[AssignmentTree | None] = [None] * n
        leaves: list[Node | None] = [None] * n
        best: Plan | None = None
        first_time: float | None = None
        plans = 0
        i = 0
        round_start = 0
        status = SearchStatus.INFEASIBLE
        while True:
            if time.perf_counter() > deadline:
                status = SearchStatus.TIMEOUT
                break
            if (
                best is not None
                and first_time is not None
                and time.perf_counter() - t0 > first_time + cfg.improve_time
            ):
                break
            tree = trees[i]
            if tree is None:
                start = parts.start if i == 0 else self._end_state(leaves[i - 1])
                tree = AssignmentTree(
                    self.problem, self.robot, self.windows[i], start, parts.tree_spatial, parts.restrict
                )
                trees[i] = tree
                parts.trees_built.append(tree)
            res = tree.next_branch(deadline)
            if res.status is BranchStatus.TIMEOUT:
                status = SearchStatus.TIMEOUT
                break
            if res.status is BranchStatus.EXHAUSTED:
                if i == 0:
                    if not self._restart(round_start):
                        break
                    round_start = len(parts.trees_built)
                    trees, leaves = [None] * n, [None] * n
                    continue
                trees[i], leaves[i] = None, None
                i -= 1
                prev, prev_tree = leaves[i], trees[i]
                assert prev is not None and prev_tree is not None
                why = PruneReason(Rule.MOTION, f"window {i + 2} has no feasible branch after it")
                prev_tree.prune_branch(prev, why)
                continue
            leaves[i] = res.leaf
            for j in range(i + 1, n):
                trees[j], leaves[j] = None, None
            self.progress(ProgressEvent("branch", i, parts.branches(), self._planner_calls()))
            if i < n - 1:
                i += 1
                continue
            fail_at, plan = self._plan_motion(leaves, deadline)
            if plan is not None:
                plans += 1
                if best is None or plan.cost < best.cost:
                    best = plan
                if first_time is None:
                    first_time = time.perf_counter() - t0
                self.progress(
                    ProgressEvent("plan", n - 1, parts.branches(), self._planner_calls(), plan.cost)
                )
                status = SearchStatus.SOLVED
                if cfg.improve_time <= 0 or cfg.mode is Mode.ORACLE:
                    break
                fail_at = n - 1
                reason = PruneReason(Rule.MOTION, "explored (a plan was found)")
            else:
                if time.perf_counter() > deadline:
                    status = SearchStatus.SOLVED if best else SearchStatus.TIMEOUT
                    break
                reason = PruneReason(Rule.MOTION, self._last_failure)
                if cfg.mode is Mode.BASELINE:
                    fail_at = n - 1  # no caching: take the next complete assignment in order
            assert fail_at is not None
            leaf, fail_tree = leaves[fail_at], trees[fail_at]
            assert leaf is not None and fail_tree is not None
            fail_tree.prune_branch(leaf, reason)
            for j in range(fail_at + 1, n):
                trees[j], leaves[j] = None, None
            i = fail_at
        if best is not None:
            status = SearchStatus.SOLVED
        elapsed = time.perf_counter() - t0
        report = (
            None
            if best is not None
            else infeasibility_report(parts.trees_built, self._last_failure, self.restarts)
        )
        return SearchResult(
            status,
            best,
            plans,
            first_time,
            elapsed,
            {**collect_stats(parts, elapsed), "restarts": self.restarts},
            tuple(t for t in trees if t is not None),
            tuple(self.windows),
            report,
        )

    _last_failure: str = ""
    restarts: int = 0

    def _restart(self, round_start: int) -> bool:
        """Whether to search again after every tree of this round was exhausted."""
        if self.restarts >= self.settings.restarts:
            return False
        sampled = {Rule.IK.value, Rule.COLLISION.value, Rule.CONSTRAINED.value, Rule.MOTION.value}
        trees = self.parts.trees_built[round_start:]
        if not any(sampled & t.stats.pruned.keys() for t in trees):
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

    def _plan_motion(self, leaves: list[Node | None], deadline: float) -> tuple[int | None, Plan | None]:
        """Plan every window's motion in order; the index of the window that failed, or the plan."""
        parts = self.parts
        state = parts.motion_start
        plans: list[WindowPlan] = []
        branches = []
        for j, leaf in enumerate(leaves):
            assert leaf is not None
            nodes = leaf.branch()
            key = b"%d|" % j + "|".join(nd.label for nd in nodes).encode() + b"|" + state.signature()
            wp = self._window_cache.get(key) if self.settings.mode is not Mode.BASELINE else None
            if wp is None:
                wp = parts.motion.plan(nodes, state, deadline)
                if self.settings.mode is not Mode.BASELINE:
                    self._window_cache[key] = wp
            else:
                parts.motion.stats.cache_hits += 1
            self.progress(ProgressEvent("motion", j, parts.branches(), self._planner_calls()))
            if not wp.ok:
                self._last_failure = f"window {j + 1}, task {wp.failed_task}: {wp.message}"
                logger.info("motion failed: %s", self._last_failure)
                return j, None
            plans.append(wp)
            branches.append(nodes)
            state = wp.end_state
            if time.perf_counter() > deadline:
                return j, None
        assert parts.motion_start.q is not None
        return None, Plan.build(self.problem, branches, plans, parts.motion_start.q)
