"""The views of a parallel plan (sort_parts): overlapping bars, both arms and both parts moving at once."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from bmmplan.cli import app
from bmmplan.cli.solve import resolve_problem
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.viz.frames import configurations, object_poses
from bmmplan.viz.schedule import ROWS, draw_schedule


@pytest.fixture(scope="module")
def parallel(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """sort_parts solved once (parallel by default): the solution's data."""
    out: Path = tmp_path_factory.mktemp("sort_parts_views")
    result = CliRunner().invoke(app, ["solve", "sort_parts", "--no-viz", "--seed", "0", "--out", str(out)])
    assert result.exit_code == 0, result.output
    return dict(json.loads((out / "solution.json").read_text()))


def _spans(data: dict[str, Any], row: str) -> list[tuple[float, float]]:
    """The x-spans of the solid bars drawn on one agent's row of the Gantt chart."""
    y = ROWS.index(row)
    ax = draw_schedule(data).axes[0]
    return [
        (p.get_x(), p.get_x() + p.get_width())
        for p in ax.patches
        if p.get_fill() and not p.get_hatch() and abs(p.get_y() + p.get_height() / 2 - y) < 1e-6
    ]


def test_gantt_bars_of_the_two_arms_overlap(parallel: dict[str, Any]) -> None:
    """The left and right rows have bars at the same time, and the title says the plan runs in parallel."""
    left, right = _spans(parallel, "left"), _spans(parallel, "right")
    assert any(a0 < b1 - 1e-3 and b0 < a1 - 1e-3 for a0, a1 in left for b0, b1 in right)
    assert "parallel" in draw_schedule(parallel).axes[0].get_title()


def test_replay_moves_both_arms_and_both_parts_together(parallel: dict[str, Any], robot: Robot) -> None:
    """At instants where both arms carry, both parts move and each stays in its gripper."""
    problem = resolve_problem("sort_parts")
    carry = {s["task"]: s for s in parallel["segments"] if s["kind"] == "carry"}
    l1, r1 = carry["sort_l1"], carry["sort_r1"]
    lo, hi = max(l1["start"], r1["start"]), min(l1["end"], r1["end"])
    assert lo < hi
    times = np.linspace(lo, hi, 5)
    qs = configurations(parallel, robot, times)
    poses = object_poses(parallel, problem, robot, times, qs)
    for name, arm in (("part_l1", Agent.LEFT), ("part_r1", Agent.RIGHT)):
        travel = np.linalg.norm(poses[name][-1][:3, 3] - poses[name][0][:3, 3])
        assert travel > 0.01, name
        for k, q in enumerate(qs):
            gap = np.linalg.norm(poses[name][k][:3, 3] - robot.ee_pose(q, arm).translation)
            assert gap < 0.1, (name, k)
