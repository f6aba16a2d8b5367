"""Fixtures for the view tests: one solved plan per session, and its views written once."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from bmmplan.cli import app
from bmmplan.cli.solve import resolve_problem
from bmmplan.problem.model import Problem
from bmmplan.robot.robot import Robot


@dataclass(frozen=True)
class Solved:
    """A solved run: the solution's data, its problem and robot, and where it was written."""

    data: dict[str, Any]
    problem: Problem
    robot: Robot
    out: Path


@pytest.fixture(scope="session")
def solved(tmp_path_factory: pytest.TempPathFactory, robot: Robot) -> Solved:
    """attach_board solved once through ``bmmplan solve --no-viz`` (seed 0)."""
    out = tmp_path_factory.mktemp("solve")
    result = CliRunner().invoke(app, ["solve", "attach_board", "--no-viz", "--seed", "0", "--out", str(out)])
    assert result.exit_code == 0, result.output
    data = json.loads((out / "solution.json").read_text())
    return Solved(data, resolve_problem("attach_board"), robot, out)


@pytest.fixture(scope="session")
def views(solved: Solved, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The views of the solved run, written once by ``write_views``: file name to path."""
    from bmmplan.viz import write_views

    out = tmp_path_factory.mktemp("views")
    paths = write_views(solved.data, solved.problem, solved.robot, out)
    return {p.name: p for p in paths}


@pytest.fixture
def unsolved(solved: Solved) -> dict[str, Any]:
    """The solved run's data made into a no-plan outcome: trees and a report, no plan."""
    keep = ("format", "problem", "mode", "seed", "windows", "stats", "trees")
    data = {k: json.loads(json.dumps(solved.data[k])) for k in keep}
    data["status"] = "infeasible"
    data["report"] = {
        "tasks": {"hold_part": {"right": "pick_part hands board over in the left arm <arm>"}},
        "last_motion_failure": "attach_part: RRTConnect found no path & gave up",
    }
    return data
