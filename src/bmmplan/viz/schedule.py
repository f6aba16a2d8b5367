"""``schedule.png``: the plan as a Gantt chart, one row per agent, a bar per task.

Each task gets a colour. On every agent row of its agent set it has a bar per
segment (transit, approach and retreat lighter; lift, carry and place full), and a container task's holding
time (after its own motion, while its embedded tasks run) is hatched. Grasps and
releases are marked on the arms' rows; windows are separated by dashed lines.
Where tasks run in parallel, the arms' bars overlap in time and the title gives
the plan's time end to end as well.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from bmmplan.errors import BmmplanError
from bmmplan.solution import atomic_write

logger = logging.getLogger(__name__)

ROWS = ("left", "right", "base")
"""Agent rows, top to bottom."""

BAR_HEIGHT = 0.6
APPROACH_ALPHA = 0.45
LABEL_BOX = {"boxstyle": "round,pad=0.2", "facecolor": "white", "alpha": 0.8, "edgecolor": "none"}


def task_colours(tasks: Sequence[str]) -> dict[str, tuple[float, float, float, float]]:
    """A distinct colour per task, in schedule order (RGBA in [0, 1])."""
    cmap = matplotlib.colormaps["tab10" if len(tasks) <= 10 else "tab20"]
    return {t: tuple(cmap(i % cmap.N)) for i, t in enumerate(tasks)}  # type: ignore[misc]


def draw_schedule(data: Mapping[str, Any]) -> Figure:
    """The Gantt chart of a solved plan.

    Args:
        data: the solution (``schedule``, ``segments``, ``events``, ``cost_s``).

    Raises:
        BmmplanError: the solution has no schedule (no plan was found).
    """
    if "schedule" not in data:
        raise BmmplanError("the solution has no schedule (no plan was found)")
    schedule: list[Mapping[str, Any]] = data["schedule"]
    cost = float(data["cost_s"])
    colours = task_colours([r["task"] for r in schedule])
    fig = Figure(figsize=(13, 4.2), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    for row in schedule:
        agents = str(row["agents"]).split("+")
        segs = [s for s in data.get("segments", []) if s["task"] == row["task"]]
        for agent in agents:
            _task_bars(ax, agent, row, segs, colours[row["task"]])
    _events(ax, data.get("events", []))
    _windows(ax, data)
    ax.set_yticks(range(len(ROWS)), [f"{r}" for r in ROWS], fontsize=11)
    ax.set_ylim(len(ROWS) - 0.4, -0.75)
    ax.set_xlim(0.0, cost * 1.01 if cost > 0 else 1.0)
    ax.set_xlabel("time [s]")
    ax.grid(axis="x", color="0.88", linewidth=0.8)
    ax.set_axisbelow(True)
    name = data.get("problem", {}).get("name", "")
    title = f"{name}: plan execution time {cost:.2f} s"
    execution = data.get("execution", {})
    if execution.get("layout") == "parallel":
        title += f", arms in parallel ({float(execution['sequential_time_s']):.2f} s end to end)"
    ax.set_title(f"{title}  ({data.get('mode', '')} mode)", fontsize=12)
    _legend(ax)
    _label_bars(fig, ax, schedule, colours)
    return fig


def write_schedule(data: Mapping[str, Any], path: Path) -> Path:
    """Draw the chart and write it as a PNG, atomically; returns ``path``."""
    fig = draw_schedule(data)
    with atomic_write(path, "wb") as f:
        fig.savefig(f, format="png")
    logger.info("wrote %s", path)
    return path


def _task_bars(
    ax: Axes, agent: str, row: Mapping[str, Any], segs: Sequence[Mapping[str, Any]], colour: Any
) -> None:
    """One task's bars on one agent's row.

    A segment in which the agent moves is a solid bar (lighter without the object in hand);
    one in which it is assigned but keeps still (holding an object, say) is
    hatched, and so is a container's time after its own motion, up to its end.
    """
    y = ROWS.index(agent)
    spans = [(float(s["start"]), float(s["end"]), s["kind"], str(s["agents"]).split("+")) for s in segs]
    if not spans:
        spans = [(float(row["start"]), float(row["end"]), "carry", str(row["agents"]).split("+"))]
    for start, end, kind, moving in spans:
        if agent in moving:
            alpha = 1.0 if kind in ("lift", "carry", "place") else APPROACH_ALPHA
            ax.barh(
                y, end - start, left=start, height=BAR_HEIGHT, color=colour, alpha=alpha, edgecolor="none"
            )
        else:
            _still(ax, y, start, end, colour)
    moved_until = max(span[1] for span in spans)
    first = min(span[0] for span in spans)
    if float(row["end"]) > moved_until + 1e-6:
        _still(ax, y, moved_until, float(row["end"]), colour)
    ax.barh(
        y,
        float(row["end"]) - first,
        left=first,
        height=BAR_HEIGHT,
        fill=False,
        edgecolor="0.25",
        linewidth=0.6,
    )


def _still(ax: Axes, y: int, start: float, end: float, colour: Any) -> None:
    """A hatched bar: the agent is assigned to the task but does not move."""
    ax.barh(
        y,
        end - start,
        left=start,
        height=BAR_HEIGHT,
        color="white",
        edgecolor=colour,
        hatch="///",
        linewidth=1.2,
    )


def _events(ax: Axes, events: Sequence[Mapping[str, Any]]) -> None:
    """Grasps (filled down-triangle) and releases (open up-triangle) above the arms' bars."""
    for e in events:
        for arm in e["arms"]:
            y = ROWS.index(arm) - BAR_HEIGHT / 2 - 0.06
            if e["type"] == "grasp":
                ax.plot(float(e["time"]), y, marker="v", color="black", markersize=7, zorder=5)
            else:
                ax.plot(float(e["time"]), y, marker="^", color="black", mfc="white", markersize=7, zorder=5)


def _windows(ax: Axes, data: Mapping[str, Any]) -> None:
    """A dashed line where each window after the first begins, and the windows' names above.

    A name goes on the higher of two lines unless the previous name there would
    overlap it; a window too short for ``window N`` is named ``wN``.
    """
    window_of = {a["task"]: int(a["window"]) for a in data.get("assignments", [])}
    starts: dict[int, float] = {}
    for r in data["schedule"]:
        if r["task"] in window_of:
            w = window_of[r["task"]]
            starts[w] = min(starts.get(w, float("inf")), float(r["start"]))
    order = sorted(starts.items(), key=lambda item: item[1])
    ends = [t for _, t in order[1:]] + [float(data["cost_s"])]
    seconds_per_char = 0.0085 * float(data["cost_s"])  # 9 pt characters on a 13 in wide axis
    free_from = [-float("inf"), -float("inf")]
    for (w, t), end in zip(order, ends, strict=True):
        if t > order[0][1]:
            ax.axvline(t, color="0.35", linestyle="--", linewidth=1.0, zorder=1)
        label = f" window {w + 1}" if end - t > 10 * seconds_per_char else f" w{w + 1}"
        level = 0 if free_from[0] <= t else 1
        ax.text(t, -0.72 + 0.17 * level, label, fontsize=9, color="0.3", va="top", ha="left")
        free_from[level] = t + len(label) * seconds_per_char


def _legend(ax: Axes) -> None:
    handles = [
        Patch(facecolor="0.55", alpha=APPROACH_ALPHA, label="transit, approach, retreat"),
        Patch(facecolor="0.55", label="lift, carry, place"),
        Patch(facecolor="white", edgecolor="0.4", hatch="///", label="assigned, still (holding)"),
        Line2D([], [], marker="v", color="black", linestyle="none", label="grasp"),
        Line2D([], [], marker="^", color="black", mfc="white", linestyle="none", label="release"),
    ]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.005, 1.0), fontsize=9, frameon=False)


def _label_bars(
    fig: Figure, ax: Axes, schedule: Sequence[Mapping[str, Any]], colours: Mapping[str, Any]
) -> None:
    """The task's name inside each of its bars when it fits, otherwise just below the bar."""
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    for row in schedule:
        start, end = float(row["start"]), float(row["end"])
        for agent in str(row["agents"]).split("+"):
            y = ROWS.index(agent)
            text = ax.text(
                (start + end) / 2,
                y,
                row["task"],
                ha="center",
                va="center",
                fontsize=9,
                zorder=6,
                bbox=LABEL_BOX,
            )
            left, right = ax.transData.transform([(start, y), (end, y)])[:, 0]
            if text.get_window_extent(renderer).width + 6 > right - left:
                text.set_position((start, y + BAR_HEIGHT / 2 + 0.02))
                text.set_horizontalalignment("left")
                text.set_verticalalignment("top")
                text.set_fontsize(8)
                text.set_bbox(None)
                text.set_color(colours[row["task"]])
