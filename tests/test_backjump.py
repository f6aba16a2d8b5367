"""Backjumping: an exhausted window backs up past windows of unrelated work, and only those."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from bmmplan.assignment.node import PruneReason, Rule
from bmmplan.assignment.spatial_records import SpatialOutcome
from bmmplan.assignment.tree import AssignmentTree
from bmmplan.backjump import WindowLinks
from bmmplan.bench.scaling_mixed import MixedSettings, mixed_network
from bmmplan.problem.loading import problem_from_dict
from bmmplan.problem.model import Problem
from bmmplan.problem.windows import temporal_windows
from bmmplan.robot.robot import Robot
from bmmplan.search import TwoLayerSearch
from bmmplan.search_result import SearchResult, SearchStatus
from bmmplan.search_setup import SearchSettings


def _near_far_near() -> Problem:
    """Three free pick-and-places in turn (precedence): the first and last on one table,
    the middle one on a table in another cell, 6 m away."""
    raw = mixed_network(MixedSettings(tasks=3, kinds=("move",), precedence=1.0, seed=0))
    a, c, b = (t["name"] for t in raw["tasks"])  # motifs fill a table two at a time
    raw["relations"] = [
        {"type": "precedence", "before": a, "after": b},
        {"type": "precedence", "before": b, "after": c},
    ]
    return problem_from_dict(raw, source="<near-far-near>")


def test_windows_link_by_object_relation_and_place_not_by_precedence(robot: Robot) -> None:
    """The last window is linked to the first (same table), not to the middle one (another
    cell, only a precedence between them); the middle one to neither."""
    problem = _near_far_near()
    windows = temporal_windows(problem.network)
    assert [len(w.tasks) for w in windows] == [1, 1, 1]
    links = WindowLinks(problem, windows, WindowLinks.default_near(robot))
    assert links.links(2) == {0} and links.links(1) == frozenset() and links.links(0) == frozenset()
    assert WindowLinks(problem, windows, 0.0).links(2) == frozenset()


def _count_budgets(base: SearchSettings) -> SearchSettings:
    """The planners stopped by their budgets in checks only (time backstops far above them),
    so that a busy machine cannot prune a node the counts rely on."""
    motion = dataclasses.replace(base.motion, p2p=dataclasses.replace(base.motion.p2p, time_per_agent=120.0))
    constrained = dataclasses.replace(base.spatial.constrained, time_per_agent=120.0)
    spatial = dataclasses.replace(base.spatial, constrained=constrained)
    return dataclasses.replace(base, motion=motion, spatial=spatial)


def _run(
    problem: Problem, robot: Robot, backjump: bool, failing: int = -1, restarts: int = 0
) -> tuple[SearchResult, list[AssignmentTree]]:
    """The search with every check of window ``failing``'s task failing (as a sampled IK
    would): its result, and every tree it built, in order."""
    settings = _count_budgets(SearchSettings(seed=0, time_limit=1800.0, restarts=restarts, backjump=backjump))
    search = TwoLayerSearch(problem, robot, settings)
    last = search.windows[failing].tasks[0]
    spatial = search.parts.tree_spatial
    assert spatial is not None
    real = spatial.check

    def check(task: Any, agent_set: Any, state: Any, deadline: float = math.inf) -> SpatialOutcome:
        if task.name == last:
            return SpatialOutcome(None, PruneReason(Rule.IK, "no IK solution (injected)"))
        return real(task, agent_set, state, deadline)

    spatial.check = check  # type: ignore[method-assign]
    return search.run(), search.parts.trees_built


def _built(trees: list[AssignmentTree], k: int) -> int:
    return sum(t.window.index == k for t in trees)


def _branches(trees: list[AssignmentTree], k: int) -> int:
    return sum(t.stats.branches for t in trees if t.window.index == k)


def test_an_exhausted_window_skips_the_unrelated_window_before_it(robot: Robot) -> None:
    """With the last task infeasible, backing up one window tries every branch of the middle
    window (another cell) after every branch of the first; backjumping goes from the last
    window to the first straight away, so it builds the middle and last windows' trees once
    per branch of the first, says so in the pruned nodes, and ends the same way."""
    problem = _near_far_near()
    result, chrono = _run(problem, robot, backjump=False)
    assert result.status is SearchStatus.INFEASIBLE
    result, jump = _run(problem, robot, backjump=True)
    assert result.status is SearchStatus.INFEASIBLE
    built, branches = _built, _branches
    assert built(jump, 0) == 1 and branches(jump, 0) >= 2
    assert built(jump, 1) == built(jump, 2) == branches(jump, 0)
    assert branches(chrono, 0) == branches(jump, 0)
    assert built(chrono, 2) == branches(chrono, 1) > built(jump, 2)
    reasons = [n.reason.detail for t in jump if t.window.index == 0 for n in t.nodes if n.reason is not None]
    skips = [d for d in reasons if "cannot change that" in d]
    assert len(skips) == branches(jump, 0)
    assert all(d == "window 3 has no feasible branch after it (window 2 cannot change that)" for d in skips)


def test_a_window_nothing_earlier_can_change_draws_fresh_samples_then_backs_up(robot: Robot) -> None:
    """The middle window (another cell, linked to nothing before it) exhausted: its tree is
    built again from the same start with fresh samples while restarts are left, then the
    search backs up to the window before, as without backjumping, until that is exhausted."""
    result, trees = _run(_near_far_near(), robot, backjump=True, failing=1, restarts=2)
    assert result.status is SearchStatus.INFEASIBLE and result.stats["restarts"] == 2
    assert _built(trees, 0) == 1 and _branches(trees, 0) >= 2
    assert [t.window.index for t in trees[:4]] == [0, 1, 1, 1]  # two draws again, then back up
    assert trees[1].start is trees[2].start is trees[3].start
    assert _built(trees, 1) == 2 + _branches(trees, 0)
    assert _built(trees, 2) == 0
