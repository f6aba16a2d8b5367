"""One fresh attach_board plan per session, and cheap copies of it to plant violations in."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from bmmplan.cli import app
from bmmplan.problem.model import Problem
from bmmplan.validation import ValidationSettings
from bmmplan.validation.resolve import load_problem_spec

Solution = dict[str, Any]


@pytest.fixture(scope="session")
def solution_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """`bmmplan solve --no-viz` on attach_board, run once: the path of its solution.json."""
    out = tmp_path_factory.mktemp("attach_board")
    result = CliRunner().invoke(app, ["solve", "--no-viz", "--seed", "0", "--out", str(out), "attach_board"])
    assert result.exit_code == 0, result.output
    return out / "solution.json"


@pytest.fixture(scope="session")
def solution_text(solution_path: Path) -> str:
    """The solution file's text."""
    return solution_path.read_text()


@pytest.fixture
def fresh(solution_text: str) -> Callable[[], Solution]:
    """A function that returns a new copy of the solution's data, to edit."""
    return lambda: json.loads(solution_text)


@pytest.fixture(scope="session")
def problem() -> Problem:
    """The attach_board problem."""
    return load_problem_spec("attach_board")


@pytest.fixture(scope="session")
def no_collisions() -> ValidationSettings:
    """Settings that skip the (slowest) collision family, for checks that do not need it."""
    return ValidationSettings(check_collisions=False)
