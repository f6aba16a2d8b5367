"""A left-to-right layout of one window's assignment tree, and which branch the plan took.

The layout is the classic tidy one for trees drawn sideways: depth sets the
column, every node without children gets the next row, and a parent sits
midway between its first and last child. Children keep the order the search
generated them in (the agent sets' DOF order).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

CHAR_PX = 7.3
"""Width of one character of the 12 px monospace label font [px]."""

BOX_PAD_PX = 14.0
COLUMN_GAP_PX = 46.0
ROW_PX = 24.0


@dataclass(frozen=True)
class PlacedNode:
    """One node of the drawing.

    Attributes:
        node: the node's data as in ``solution.json`` (id, parent, task, agents, status, rule, reason).
        label: ``task(agents)``, or ``root`` for the virtual root.
        x: left edge of its box [px].
        y: vertical centre of its box [px].
        width: its box's width [px].
        chosen: on the branch the plan uses.
    """

    node: Mapping[str, Any]
    label: str
    x: float
    y: float
    width: float
    chosen: bool


@dataclass(frozen=True)
class TreeLayout:
    """A placed tree: its nodes by id and the drawing's size [px]."""

    nodes: dict[int, PlacedNode]
    width: float
    height: float


def node_label(node: Mapping[str, Any]) -> str:
    """``task(agents)``, as in the paper's Fig. 4; ``root`` for the virtual root."""
    if node.get("task") is None:
        return "root"
    return f"{node['task']}({node['agents']})"


def tag(node: Mapping[str, Any]) -> str:
    """The short mark after a label: the rule of a pruned or failed node, a tick on a complete branch."""
    status = node.get("status")
    if status == "pruned":
        return f" \u2717 {node.get('rule') or 'pruned'}"
    if status == "failed":
        return f" \u2717 failed: {node.get('rule') or 'motion'}"
    if status == "leaf":
        return " \u2713"
    return ""


def chosen_branch(nodes: Sequence[Mapping[str, Any]], assigned: Mapping[str, str]) -> set[int]:
    """Ids of the nodes on the branch that gives every task of the window its assigned agent set.

    Args:
        nodes: the window's nodes.
        assigned: task to agent set name, for this window's tasks (empty when there is no plan).

    Returns:
        The branch's node ids, root included; empty when no complete branch matches.
    """
    if not assigned:
        return set()
    by_id = {int(n["id"]): n for n in nodes}
    for n in nodes:
        if n.get("status") != "leaf" or int(n.get("depth", 0)) != len(assigned):
            continue
        path = _ancestors(by_id, int(n["id"]))
        if all(
            by_id[i].get("task") is None or assigned.get(by_id[i]["task"]) == by_id[i]["agents"] for i in path
        ):
            return set(path)
    return set()


def layout(nodes: Sequence[Mapping[str, Any]], chosen: set[int]) -> TreeLayout:
    """Place every node of one tree, left to right.

    Args:
        nodes: the window's nodes, each with ``id`` and ``parent`` (``None`` for the root).
        chosen: ids on the plan's branch.
    """
    children: dict[int | None, list[int]] = {}
    by_id = {int(n["id"]): n for n in nodes}
    for n in nodes:
        parent = n.get("parent")
        children.setdefault(int(parent) if parent is not None and int(parent) in by_id else None, []).append(
            int(n["id"])
        )
    depth = {i: len(_ancestors(by_id, i)) - 1 for i in by_id}
    widths = {i: (len(node_label(n)) + len(tag(n))) * CHAR_PX + BOX_PAD_PX for i, n in by_id.items()}
    column: dict[int, float] = {}
    for i, d in depth.items():
        column[d] = max(column.get(d, 0.0), widths[i])
    left = [0.0]
    for d in range(1, max(column, default=0) + 1):
        left.append(left[-1] + column.get(d - 1, 0.0) + COLUMN_GAP_PX)
    ys = _rows(children)
    placed = {
        i: PlacedNode(n, node_label(n), left[depth[i]], ys[i], widths[i], i in chosen)
        for i, n in by_id.items()
    }
    width = max((p.x + p.width for p in placed.values()), default=0.0)
    height = max(ys.values(), default=0.0) + ROW_PX / 2
    return TreeLayout(placed, width, height)


def _rows(children: Mapping[int | None, list[int]]) -> dict[int, float]:
    """Vertical centres [px]: the next row for each childless node, the middle of its children otherwise."""
    ys: dict[int, float] = {}
    row = 0
    stack: list[tuple[int, bool]] = [(r, False) for r in reversed(children.get(None, []))]
    while stack:
        i, done = stack.pop()
        kids = children.get(i, [])
        if not kids:
            ys[i] = (row + 0.5) * ROW_PX
            row += 1
        elif done:
            ys[i] = (ys[kids[0]] + ys[kids[-1]]) / 2
        else:
            stack.append((i, True))
            stack.extend((k, False) for k in reversed(kids))
    return ys


def _ancestors(by_id: Mapping[int, Mapping[str, Any]], i: int) -> list[int]:
    """``i`` and its ancestors up to the root, in that order."""
    path = [i]
    while len(path) <= len(by_id):
        parent = by_id[path[-1]].get("parent")
        if parent is None or int(parent) not in by_id:
            break
        path.append(int(parent))
    return path
