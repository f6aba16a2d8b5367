"""`bmmplan schema` and `bmmplan check` on good files (bad files are in test_validation.py)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from typer.testing import CliRunner

from bmmplan.cli import app
from bmmplan.problem import problem_json_schema


def test_schema_prints_the_json_schema() -> None:
    """`bmmplan schema` prints exactly the JSON Schema, as JSON."""
    result = CliRunner().invoke(app, ["schema"])
    assert result.exit_code == 0
    assert json.loads(result.output) == problem_json_schema()


def test_check_shows_tasks_relations_and_windows(fig2_path: Path) -> None:
    """`bmmplan check` on the Fig. 2 file exits 0 and shows every task, relation and window."""
    result = CliRunner(env={"COLUMNS": "120"}).invoke(app, ["check", str(fig2_path)])
    assert result.exit_code == 0, result.output
    out = result.output
    for text in ("pick_part", "pick_tool", "hold_part", "attach_part", "temporal windows"):
        assert text in out
    assert "pick_part hands its object over to hold_part" in out
    assert "pick_tool ends before attach_part starts" in out
    assert "hold_part contains attach_part" in out
    assert "pick_part, pick_tool" in out and "hold_part, attach_part" in out
    assert out.strip().endswith("4 tasks, 3 relations, 2 windows")


def test_check_tests_the_start_against_the_robot(
    fig2_raw: dict[str, Any], write_problem: Callable[..., Path]
) -> None:
    """A start outside the joint limits fails `check` (exit 2) unless --no-robot is given."""
    fig2_raw["start"]["left"] = [0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    path = write_problem(fig2_raw)
    result = CliRunner().invoke(app, ["check", str(path)])
    assert result.exit_code == 2
    assert result.output.startswith(f"error: {path}: start.left[1]: joint left_joint_2 = 3 is outside")
    assert CliRunner().invoke(app, ["check", "--no-robot", str(path)]).exit_code == 0
