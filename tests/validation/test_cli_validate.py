"""`bmmplan validate`: exit 0 with a one-line summary, 1 with every violation, 2 with one clear message."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from bmmplan.cli import app

Data = dict[str, Any]


def invoke(*args: str) -> Any:
    """Run the CLI with a wide terminal."""
    return CliRunner(env={"COLUMNS": "200"}).invoke(app, ["validate", *args])


def write(tmp_path: Path, data: Any, name: str = "solution.json") -> Path:
    """Write solution data to a file."""
    path = tmp_path / name
    path.write_text(json.dumps(data))
    return path


def test_valid_plan_exits_0_with_one_line(solution_path: Path) -> None:
    """A valid plan: exit 0 and one line saying valid, the checks run and the configurations checked."""
    result = invoke(str(solution_path))
    assert result.exit_code == 0, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("valid: ")
    assert "checks in 6 families" in lines[0] and "configurations collision-checked" in lines[0]


def test_output_folder_and_explicit_problem(solution_path: Path) -> None:
    """The output folder stands for its solution.json, and --problem takes a scenario name."""
    result = invoke(str(solution_path.parent), "--problem", "attach_board")
    assert result.exit_code == 0, result.output


def test_violations_exit_1_listing_each(fresh: Callable[[], Data], tmp_path: Path) -> None:
    """An invalid plan: exit 1, a table with every violation (the spike breaks two checks), and a summary line."""
    data = fresh()
    data["trajectory"]["velocities"][10][4] = 9.0
    data["trajectory"]["accelerations"][20][7] = 90.0
    data["objects"]["drill"]["final"][0] += 1.0
    result = invoke(str(write(tmp_path, data)))
    assert result.exit_code == 1
    for check in ("velocity-limit", "consistency", "acceleration-limit", "teleport", "time [s]"):
        assert check in result.output
    assert result.output.strip().splitlines()[-1].startswith("invalid: 4 violation(s)")


def _drop(key: str) -> Callable[[Data], None]:
    def edit(d: Data) -> None:
        parent, _, leaf = key.rpartition(".")
        target = d
        for part in filter(None, parent.split(".")):
            target = target[part]
        del target[leaf]

    return edit


def _set(path: list[Any], value: Any) -> Callable[[Data], None]:
    def edit(d: Data) -> None:
        target = d
        for part in path[:-1]:
            target = target[part]
        target[path[-1]] = value

    return edit


MALFORMED = [
    ("no times", _drop("trajectory.times"), "trajectory.times: required key is missing"),
    (
        "short row",
        lambda d: d["trajectory"]["positions"][5].pop(),
        "trajectory.positions[5]: 16 values for 17 joints",
    ),
    ("text time", _set(["segments", 0, "start"], "soon"), "segments[0].start: expected a number"),
    ("six numbers", lambda d: d["events"][0]["pose"].pop(), "events[0].pose"),
    (
        "zero quaternion",
        _set(["objects", "board", "initial"], [0, 0, 0, 0, 0, 0, 0]),
        "objects.board.initial",
    ),
    (
        "bad agents",
        _set(["segments", 1, "agents"], "left+elbow"),
        "segments[1].agents: unknown agent 'elbow'",
    ),
    ("not solved", _set(["status"], "infeasible"), "status: the run found no plan"),
    ("wrong format", _set(["format"], "other/2"), "format: expected 'bmmplan-solution/1'"),
    (
        "unknown object",
        _set(["segments", 2, "held", 0, "object"], "hammer"),  # transit, approach, then the lift holds
        "segments[2].held[0].object: unknown object",
    ),
    ("unknown task", _set(["segments", 0, "task"], "paint"), "segments[0].task: unknown task 'paint'"),
    ("other joints", lambda d: d["joint_names"].reverse(), "joint_names: joints"),
    (
        "no problem",
        _set(["problem", "source"], "nowhere/at/all.yaml"),
        "problem.source: 'nowhere/at/all.yaml' is neither",
    ),
    ("infinite", _set(["cost_s"], float("inf")), "cost_s"),
]


@pytest.mark.parametrize(("edit", "message"), [m[1:] for m in MALFORMED], ids=[m[0] for m in MALFORMED])
def test_malformed_solution_exits_2_naming_the_field(
    fresh: Callable[[], Data], tmp_path: Path, edit: Callable[[Data], None], message: str
) -> None:
    """A malformed solution: exit 2, one error line naming the file and the field, no traceback."""
    data = fresh()
    edit(data)
    path = write(tmp_path, data)
    result = invoke(str(path))
    assert result.exit_code == 2, result.output
    assert result.output.startswith(f"error: {path}: ")
    assert message in result.output
    assert "Traceback" not in result.output and len(result.output.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (None, "file not found"),
        ("{not json", "not valid JSON: line 1"),
        ("[1, 2]", "expected a JSON object"),
        ("", "not valid JSON"),
    ],
)
def test_unreadable_solution_exits_2(tmp_path: Path, content: str | None, message: str) -> None:
    """A missing, non-JSON or non-object file: exit 2 with what was expected."""
    path = tmp_path / "solution.json"
    if content is not None:
        path.write_text(content)
    result = invoke(str(path))
    assert result.exit_code == 2 and message in result.output


def test_bad_problem_option_exits_2(solution_path: Path, tmp_path: Path) -> None:
    """--problem naming neither a file nor a scenario, or a broken problem file: exit 2 with one message."""
    result = invoke(str(solution_path), "--problem", "no_such_scenario")
    assert result.exit_code == 2 and "built-in scenarios: attach_board" in result.output
    broken = tmp_path / "broken.yaml"
    broken.write_text("tasks: 3\n")
    result = invoke(str(solution_path), "--problem", str(broken))
    assert result.exit_code == 2 and "tasks" in result.output and "Traceback" not in result.output
