"""``tree.html``: each window's assignment tree, drawn like the paper's Fig. 4.

One self-contained page (inline SVG and CSS, no script, no external asset). Per
window: the tree left to right from its virtual root, nodes labelled
``task(agents)``; pruned nodes red with their rule, failed branches orange,
complete branches ticked, the branch the plan uses drawn in thick green; every
node's tooltip gives its status, rule and reason. Under each tree, a table
lists every pruned or failed node with its full reason.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from html import escape
from pathlib import Path
from typing import Any

from bmmplan.solution import atomic_write
from bmmplan.viz.tree_layout import ROW_PX, PlacedNode, TreeLayout, chosen_branch, layout, node_label, tag

logger = logging.getLogger(__name__)

STYLES = {
    # status: (fill, stroke, text colour, dash)
    "root": ("#444444", "#222222", "#ffffff", ""),
    "expanded": ("#ffffff", "#1f77b4", "#111111", ""),
    "open": ("#f3f3f3", "#9a9a9a", "#777777", "4 3"),
    "pruned": ("#fde2e2", "#d62728", "#8b0000", ""),
    "failed": ("#ffe6c7", "#e06c00", "#7a3b00", ""),
    "leaf": ("#e3f4df", "#2ca02c", "#1a5e1a", ""),
}
CHOSEN = "#2ca02c"
BOX_PX = 18.0

CSS = """
body { font-family: sans-serif; margin: 1.2em; color: #222; }
h1 { font-size: 1.35em; } h2 { font-size: 1.1em; margin-top: 1.6em; }
.scroll { overflow: auto; border: 1px solid #ddd; padding: 6px; max-height: 80vh; }
svg text { font-family: "DejaVu Sans Mono", Menlo, Consolas, monospace; font-size: 12px; }
table { border-collapse: collapse; margin-top: 0.6em; font-size: 0.9em; }
td, th { border: 1px solid #ccc; padding: 2px 8px; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
.mono { font-family: monospace; }
.legend span { display: inline-block; margin-right: 1.2em; }
.sw { display: inline-block; width: 1.4em; height: 0.9em; vertical-align: middle; margin-right: 0.3em;
      border: 2px solid; border-radius: 3px; }
.pruned { color: #b00000; } .failed { color: #a04a00; }
"""


def tree_html(data: Mapping[str, Any]) -> str:
    """The whole page for a solution's ``trees`` (and its ``assignments`` when solved)."""
    name = escape(str(data.get("problem", {}).get("name", "")))
    parts = [
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>assignment trees: {name}</title>"
        f"<style>{CSS}</style></head><body>",
        f"<h1>Assignment trees: {name}</h1>",
        _summary(data),
        _legend(),
    ]
    assigned = [a for a in data.get("assignments", [])]
    for tree in data.get("trees", []):
        window = int(tree["window"])
        mine = {a["task"]: a["agents"] for a in assigned if int(a["window"]) == window}
        parts.append(_window_section(tree, mine))
    parts.append(_report(data))
    parts.append("</body></html>")
    return "\n".join(parts)


def write_tree(data: Mapping[str, Any], path: Path) -> Path:
    """Write ``tree.html`` atomically; returns ``path``."""
    with atomic_write(path) as f:
        f.write(tree_html(data))
    logger.info("wrote %s", path)
    return path


def _summary(data: Mapping[str, Any]) -> str:
    status = escape(str(data.get("status", "")))
    line = f"status <b>{status}</b>, mode {escape(str(data.get('mode', '')))}"
    if "cost_s" in data:
        line += f", plan execution time {float(data['cost_s']):.2f} s"
    stats = data.get("stats", {})
    pruned = stats.get("nodes_pruned", {})
    if stats:
        line += (
            f"; nodes generated {stats.get('nodes_generated', 0)}, expanded {stats.get('nodes_expanded', 0)},"
            f" pruned {sum(pruned.values())}"
        )
        if pruned:
            line += " (" + ", ".join(f"{escape(k)} {v}" for k, v in sorted(pruned.items())) + ")"
        line += f"; branches {stats.get('branches', 0)}"
    return f"<p>{line}.</p>"


def _legend() -> str:
    items = [
        ("root", "virtual root"),
        ("expanded", "expanded"),
        ("open", "generated, not reached (spatial check not run)"),
        ("pruned", "pruned \u2717 rule"),
        ("failed", "branch failed (motion, or nothing after it)"),
        ("leaf", "complete branch \u2713"),
    ]
    spans = [
        f"<span><i class='sw' style='background:{STYLES[s][0]};border-color:{STYLES[s][1]}'></i>{escape(t)}</span>"
        for s, t in items
    ]
    spans.append(
        f"<span><i class='sw' style='background:#fff;border-color:{CHOSEN};border-width:4px'></i>"
        "the branch the plan uses</span>"
    )
    return (
        "<p class='legend'>" + "".join(spans) + "</p><p>Hover a node for its status, rule and reason;"
        " the table under each tree lists every pruned or failed node.</p>"
    )


def _window_section(tree: Mapping[str, Any], assigned: Mapping[str, str]) -> str:
    nodes: Sequence[Mapping[str, Any]] = tree.get("nodes", [])
    window = int(tree["window"])
    tasks = ", ".join(escape(str(t)) for t in tree.get("tasks", []))
    chosen = chosen_branch(nodes, assigned)
    placed = layout(nodes, chosen)
    counts = _counts(nodes)
    branch = " \u2192 ".join(
        escape(p.label)
        for p in sorted(placed.nodes.values(), key=lambda p: p.x)
        if p.chosen and p.label != "root"
    )
    head = f"<h2>Window {window + 1}: {tasks}</h2><p>{len(nodes)} nodes; {counts}."
    head += (
        f" Chosen branch: <span class='mono'>{branch}</span>.</p>" if branch else " No branch was chosen.</p>"
    )
    return head + f"<div class='scroll'>{_svg(placed)}</div>" + _pruned_table(nodes)


def _counts(nodes: Sequence[Mapping[str, Any]]) -> str:
    by_status: dict[str, int] = {}
    for n in nodes:
        by_status[str(n.get("status"))] = by_status.get(str(n.get("status")), 0) + 1
    return ", ".join(f"{v} {escape(k)}" for k, v in sorted(by_status.items()))


def _svg(placed: TreeLayout) -> str:
    pad = 8.0
    width, height = placed.width + 2 * pad, max(placed.height, ROW_PX) + 2 * pad
    edges: list[str] = []
    branch: list[str] = []
    boxes: list[str] = []
    for p in placed.nodes.values():
        parent = p.node.get("parent")
        if parent is not None and int(parent) in placed.nodes:
            up = placed.nodes[int(parent)]
            (branch if up.chosen and p.chosen else edges).append(_edge(up, p, pad))
        boxes.append(_box(p, pad))
    # the branch's edges after the others, so they are drawn on top
    return (
        f"<svg width='{width:.0f}' height='{height:.0f}' viewBox='0 0 {width:.0f} {height:.0f}'>"
        + "".join(edges + branch + boxes)
        + "</svg>"
    )


def _edge(parent: PlacedNode, child: PlacedNode, pad: float) -> str:
    x0, y0 = parent.x + parent.width + pad, parent.y + pad
    x1, y1 = child.x + pad, child.y + pad
    mid = (x0 + x1) / 2
    on_branch = parent.chosen and child.chosen
    colour, width = (CHOSEN, 3) if on_branch else ("#b5b5b5", 1)
    return (
        f"<path d='M{x0:.1f},{y0:.1f} C{mid:.1f},{y0:.1f} {mid:.1f},{y1:.1f} {x1:.1f},{y1:.1f}'"
        f" fill='none' stroke='{colour}' stroke-width='{width}'/>"
    )


def _box(p: PlacedNode, pad: float) -> str:
    status = "root" if p.label == "root" else str(p.node.get("status", "open"))
    fill, stroke, text, dash = STYLES.get(status, STYLES["open"])
    stroke_width = 3 if p.chosen else 1.3
    stroke = CHOSEN if p.chosen else stroke
    x, y = p.x + pad, p.y + pad - BOX_PX / 2
    title = _tooltip(p.node)
    mark = tag(p.node)
    mark_svg = f"<tspan font-weight='bold'>{escape(mark)}</tspan>" if mark else ""
    weight = " font-weight='bold'" if p.chosen else ""
    return (
        f"<g><title>{escape(title)}</title>"
        f"<rect x='{x:.1f}' y='{y:.1f}' width='{p.width:.1f}' height='{BOX_PX}' rx='4' fill='{fill}'"
        f" stroke='{stroke}' stroke-width='{stroke_width}'"
        + (f" stroke-dasharray='{dash}'" if dash else "")
        + "/>"
        f"<text x='{x + 7:.1f}' y='{p.y + pad + 4:.1f}' fill='{text}'{weight}>{escape(p.label)}{mark_svg}</text></g>"
    )


def _tooltip(node: Mapping[str, Any]) -> str:
    lines = [f"node {node.get('id')}: {node_label(node)}", f"status: {node.get('status')}"]
    if node.get("rule"):
        lines.append(f"rule: {node['rule']}")
    if node.get("reason"):
        lines.append(f"reason: {node['reason']}")
    return "\n".join(lines)


def _pruned_table(nodes: Sequence[Mapping[str, Any]]) -> str:
    rows = [n for n in nodes if n.get("status") in ("pruned", "failed")]
    if not rows:
        return "<p>No node was pruned.</p>"
    body = "".join(
        f"<tr class='{escape(str(n['status']))}'><td>{n['id']}</td><td class='mono'>{escape(node_label(n))}</td>"
        f"<td>{escape(str(n['status']))}</td><td>{escape(str(n.get('rule') or ''))}</td>"
        f"<td>{escape(str(n.get('reason') or ''))}</td></tr>"
        for n in rows
    )
    return (
        f"<details open><summary>{len(rows)} pruned or failed nodes: rule and reason</summary>"
        "<table><tr><th>node</th><th>assignment</th><th>status</th><th>rule</th><th>reason</th></tr>"
        + body
        + "</table></details>"
    )


def _report(data: Mapping[str, Any]) -> str:
    report = data.get("report")
    if not report:
        return ""
    items = [
        f"<li><span class='mono'>{escape(task)}({escape(agents)})</span>: {escape(str(why))}</li>"
        for task, sets in report.get("tasks", {}).items()
        for agents, why in sets.items()
    ]
    if report.get("last_motion_failure"):
        items.append(f"<li>last motion failure: {escape(str(report['last_motion_failure']))}</li>")
    return "<h2>Why there is no plan</h2><ul>" + "".join(items) + "</ul>"
