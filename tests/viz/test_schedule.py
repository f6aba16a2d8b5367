"""schedule.png: a Gantt chart with a row per agent and a bar per task."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from bmmplan.errors import BmmplanError
from bmmplan.viz.schedule import ROWS, draw_schedule, task_colours

from .conftest import Solved


def _pixels(path: Path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGB"), dtype=float)


def test_schedule_is_a_png_of_sensible_size(views: dict[str, Path]) -> None:
    """schedule.png is a PNG, wider than tall, of a readable size."""
    path = views["schedule.png"]
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = Image.open(path).size
    assert 900 <= width <= 3000 and 300 <= height <= 1500 and width > height


def test_schedule_is_not_blank(views: dict[str, Path]) -> None:
    """The chart has real content: its pixels vary."""
    assert _pixels(views["schedule.png"]).std() > 20


def test_schedule_shows_every_task_colour(solved: Solved, views: dict[str, Path]) -> None:
    """Each task's bar colour appears in the image."""
    pixels = _pixels(views["schedule.png"])
    for task, rgba in task_colours([r["task"] for r in solved.data["schedule"]]).items():
        target = np.asarray(rgba[:3]) * 255
        near = np.all(np.abs(pixels - target) < 6, axis=-1).sum()
        assert near > 500, task


def test_schedule_labels_each_task_on_each_of_its_agents(solved: Solved) -> None:
    """Every task's name is written once per agent of its agent set."""
    fig = draw_schedule(solved.data)
    labels = [t.get_text() for t in fig.axes[0].texts]
    for row in solved.data["schedule"]:
        assert labels.count(row["task"]) == len(row["agents"].split("+"))
    ticks = [t.get_text() for t in fig.axes[0].get_yticklabels()]
    assert ticks == list(ROWS)


def test_schedule_hatches_agents_that_keep_still(solved: Solved) -> None:
    """An assigned agent gets a hatched bar for each segment it does not move in, and for a container's holding time."""
    data: dict[str, Any] = solved.data
    expected = 0
    for row in data["schedule"]:
        agents = set(row["agents"].split("+"))
        segs = [s for s in data["segments"] if s["task"] == row["task"]]
        expected += sum(len(agents - set(s["agents"].split("+"))) for s in segs)
        if row["end"] > max(s["end"] for s in segs) + 1e-6:
            expected += len(agents)
    fig = draw_schedule(data)
    hatched = [p for p in fig.axes[0].patches if p.get_hatch()]
    assert expected > 0 and len(hatched) == expected


def test_schedule_title_names_scenario_and_cost(solved: Solved) -> None:
    """The title gives the scenario and the plan's execution time."""
    title = draw_schedule(solved.data).axes[0].get_title()
    assert "attach_board" in title and f"{solved.data['cost_s']:.2f} s" in title


def test_schedule_needs_a_plan(unsolved: dict[str, Any]) -> None:
    """Drawing the schedule of a run without a plan is an error."""
    with pytest.raises(BmmplanError, match="no schedule"):
        draw_schedule(unsolved)
