"""tree.html: every window's assignment tree, pruned nodes and their reasons, the chosen branch."""

from __future__ import annotations

import itertools
import re
from html import escape
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from bmmplan.viz.tree import tree_html
from bmmplan.viz.tree_layout import ROW_PX, chosen_branch, layout, node_label

from .conftest import Solved


def test_tree_page_has_every_node_label(solved: Solved, views: dict[str, Path]) -> None:
    """Every node of every window appears with its task(agents) label."""
    page = views["tree.html"].read_text()
    for tree in solved.data["trees"]:
        for node in tree["nodes"]:
            assert escape(node_label(node)) in page


def test_tree_page_gives_rule_and_reason_of_every_pruned_node(solved: Solved, views: dict[str, Path]) -> None:
    """Each pruned or failed node's rule and reason are on the page."""
    page = views["tree.html"].read_text()
    marked = [n for t in solved.data["trees"] for n in t["nodes"] if n["status"] in ("pruned", "failed")]
    assert marked
    for node in marked:
        assert escape(node["reason"]) in page and escape(node["rule"]) in page


def test_tree_page_is_self_contained(views: dict[str, Path]) -> None:
    """The page loads nothing: no script, no link, no URL."""
    page = views["tree.html"].read_text()
    assert "http" not in page and "<script" not in page and "<link" not in page


def test_chosen_branch_is_the_plans_assignment(solved: Solved) -> None:
    """In each window the highlighted branch assigns exactly the plan's agent sets."""
    for tree in solved.data["trees"]:
        assigned = {
            a["task"]: a["agents"] for a in solved.data["assignments"] if a["window"] == tree["window"]
        }
        branch = chosen_branch(tree["nodes"], assigned)
        got = {n["task"]: n["agents"] for n in tree["nodes"] if n["id"] in branch and n["task"] is not None}
        assert got == assigned


def test_tree_page_without_plan_shows_the_report(unsolved: dict[str, Any]) -> None:
    """With no plan, no branch is chosen and the report's reasons are listed."""
    page = tree_html(unsolved)
    assert "Chosen branch" not in page
    assert escape("pick_part hands board over in the left arm <arm>") in page
    assert escape("RRTConnect found no path & gave up") in page


def _random_tree(rng: np.random.Generator, size: int) -> list[dict[str, Any]]:
    nodes: list[dict[str, Any]] = [
        {"id": 0, "parent": None, "task": None, "agents": None, "status": "expanded"}
    ]
    for i in range(1, size):
        parent = int(rng.integers(0, i))
        status = str(rng.choice(["open", "pruned", "expanded", "failed", "leaf"]))
        nodes.append(
            {
                "id": i,
                "parent": parent,
                "task": f"t{i}",
                "agents": "left+base",
                "status": status,
                "rule": "ik" if status == "pruned" else None,
                "reason": "why" if status == "pruned" else None,
            }
        )
    return nodes


@pytest.mark.parametrize("seed", range(5))
def test_layout_never_overlaps(seed: int) -> None:
    """Children sit right of their parent, and no two boxes of a column overlap (random trees, 50-300 nodes)."""
    rng = np.random.default_rng(seed)
    nodes = _random_tree(rng, int(rng.integers(50, 301)))
    placed = layout(nodes, set()).nodes
    for p in placed.values():
        if p.node["parent"] is not None:
            up = placed[p.node["parent"]]
            assert p.x > up.x + up.width
    by_column: dict[float, list[float]] = {}
    for p in placed.values():
        by_column.setdefault(p.x, []).append(p.y)
    for ys in by_column.values():
        ys.sort()
        assert all(b - a >= ROW_PX - 1e-9 for a, b in itertools.pairwise(ys))


def test_large_tree_page_lists_every_node(solved: Solved) -> None:
    """A 300-node tree renders with one box per node."""
    nodes = _random_tree(np.random.default_rng(7), 300)
    data = dict(solved.data, trees=[{"window": 0, "tasks": ["t"], "nodes": nodes}], assignments=[])
    page = tree_html(data)
    assert len(re.findall(r"<rect ", page)) == 300
