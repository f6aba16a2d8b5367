"""`bmmplan solve` and `bmmplan scenarios`: outputs, exit codes 0 / 1 / 2, no tracebacks."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

import yaml
from typer.testing import CliRunner

from bmmplan.cli import app
from bmmplan.scenarios import scenario_names, scenario_path

runner = CliRunner()


def test_scenarios_lists_names_first() -> None:
    """One name per line first, then a description of each."""
    out = runner.invoke(app, ["scenarios"])
    assert out.exit_code == 0
    lines = out.output.splitlines()
    names = scenario_names()
    assert lines[: len(names)] == list(names)
    assert all(any(line.startswith(f"{n}:") for line in lines) for n in names)


def test_solve_writes_every_output(tmp_path: Path) -> None:
    """The default scenario solves: exit 0, a summary table with the plan's lower bound and what the
    improvement after the first plan (on by default) did, and all five files."""
    out = runner.invoke(app, ["solve", "--out", str(tmp_path), "--seed", "0"])
    assert out.exit_code == 0, out.output
    assert "pick_part" in out.output and "execution time" in out.output
    assert "lower bound" in out.output and "first plan" in out.output
    for name in ("solution.json", "trajectory.csv", "schedule.png", "replay.html", "tree.html"):
        assert (tmp_path / name).is_file(), name
    data = json.loads((tmp_path / "solution.json").read_text())
    assert data["status"] == "solved" and len(data["assignments"]) == 4
    assert 0 < data["lower_bound_s"] <= data["cost_s"] <= data["first_plan"]["cost_s"]
    assert data["bound_ratio"] == data["cost_s"] / data["lower_bound_s"]
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_infeasible_problem_exits_1_with_reasons(tmp_path: Path) -> None:
    """A drill 2.05 m up (below the bound the pre-check knows, above what the arm reaches with
    a grasp from above) ends with exit 1 and says which tasks and agent sets failed why."""
    raw = yaml.safe_load(scenario_path("attach_board").read_text())
    raw["objects"][1]["pose"][2] = 2.05  # the drill floats out of reach
    raw["tasks"][1]["post"][0][2] = 2.2
    path = tmp_path / "far.yaml"
    path.write_text(yaml.safe_dump(raw))
    # t_max far above the search's need (its five searches take seconds on an idle machine):
    # at load 7 on 2 cores a 30 s limit came after the second search, and the restarts
    # asserted below count the search's own budget, not how fast the machine is
    out = runner.invoke(
        app, ["solve", str(path), "--out", str(tmp_path / "out"), "--no-viz", "--time-limit", "300"]
    )
    assert out.exit_code == 1, out.output
    assert "no plan" in out.output and "pick_tool" in out.output
    assert "Traceback" not in out.output
    data = json.loads((tmp_path / "out" / "solution.json").read_text())
    assert data["status"] in ("infeasible", "timeout")
    assert data["report"]["causes"] == []
    # numerical IK is sampled: the search tried again with fresh samples before giving up
    assert data["report"]["restarts"] == 4 and "searched 5 times" in out.output


def test_a_pose_far_out_of_reach_is_the_reported_cause_before_any_search(tmp_path: Path) -> None:
    """A drill 2.6 m up: exit 1 at once, the report's first line says where the pose is and
    how far above every reach; the search does not start (no restarts)."""
    raw = yaml.safe_load(scenario_path("attach_board").read_text())
    raw["objects"][1]["pose"][2] = 2.6
    raw["tasks"][1]["post"][0][2] = 2.75
    path = tmp_path / "far.yaml"
    path.write_text(yaml.safe_dump(raw))
    out = runner.invoke(app, ["solve", str(path), "--out", str(tmp_path / "out"), "--no-viz"])
    assert out.exit_code == 1, out.output
    data = json.loads((tmp_path / "out" / "solution.json").read_text())
    assert data["status"] == "infeasible" and data["report"]["restarts"] == 0
    cause = data["report"]["causes"][0]
    assert cause.startswith("pick_tool: its pre pose(s) (2.15, -0.25, 2.60) are out of reach")
    assert "m above the highest point any arm reaches" in cause
    assert "cause: pick_tool" in out.output


def test_bad_input_exits_2_with_one_message(tmp_path: Path) -> None:
    """A missing file, an unknown scenario, a bad file or a bad option: exit 2, one message, no traceback."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("tasks: [{name: t, object: nothing, post: [[0, 0, 0, 0, 0, 0]]}]\n")
    cases = [
        (["solve", str(tmp_path / "missing.yaml")], "missing.yaml"),
        (["solve", "no_such_scenario"], "built-in scenarios"),
        (["solve", str(bad)], "tasks[0].object"),
        (["solve", "--time-limit", "-1"], "--time-limit"),
        (["solve", "--improve", "-2"], "--improve"),
        (["solve", "--improve-assignments", "-1"], "--improve-assignments"),
    ]
    for args, needle in cases:
        out = runner.invoke(app, args)
        assert out.exit_code == 2, (args, out.output)
        assert needle in out.output.replace("\n", ""), (args, out.output)
        assert "Traceback" not in out.output


def test_solve_validates_its_plan_and_says_so(tmp_path: Path) -> None:
    """The summary says the plan passed the validator; solution.json records the check."""
    out = runner.invoke(
        app, ["solve", "rod_from_box", "--out", str(tmp_path), "--no-viz", "--seed", "1", "--improve", "0"]
    )
    assert out.exit_code == 0, out.output
    assert "validated:" in out.output and "no violation" in out.output
    data = json.loads((tmp_path / "solution.json").read_text())
    assert data["validation"]["valid"] is True and data["validation"]["violations"] == []
    assert data["validation"]["configurations"] > 0


def test_a_plan_that_fails_validation_is_not_reported_as_solved(tmp_path: Path, monkeypatch: Any) -> None:
    """When the validator finds a violation: exit 1, the violation printed, status 'invalid',
    and no trajectory.csv to run."""
    import bmmplan.validation as validation

    real = validation.validate

    def planted(*args: Any, **kwargs: Any) -> validation.ValidationReport:
        report = real(*args, **kwargs)
        bad = validation.Violation("collision", 1.25, "right_gripper and drill collide (planted)", {})
        return dataclasses.replace(report, status=validation.ValidationStatus.INVALID, violations=(bad,))

    monkeypatch.setattr(validation, "validate", planted)
    out = runner.invoke(
        app, ["solve", "rod_from_box", "--out", str(tmp_path), "--no-viz", "--seed", "1", "--improve", "0"]
    )
    assert out.exit_code == 1, out.output
    assert "invalid plan" in out.output and "(planted)" in out.output
    data = json.loads((tmp_path / "solution.json").read_text())
    assert data["status"] == "invalid" and data["validation"]["violations"][0]["time"] == 1.25
    assert not (tmp_path / "trajectory.csv").exists()


def test_solve_takes_every_ablation_mode(tmp_path: Path) -> None:
    """--mode no-rules solves and records its mode; an unknown mode exits 2 naming the choices."""
    out = runner.invoke(
        app, ["solve", "--mode", "no-rules", "--out", str(tmp_path), "--no-viz", "--improve", "0"]
    )
    assert out.exit_code == 0, out.output
    assert "mode no-rules" in out.output
    assert json.loads((tmp_path / "solution.json").read_text())["mode"] == "no-rules"
    bad = runner.invoke(app, ["solve", "--mode", "fastest", "--out", str(tmp_path / "x"), "--no-viz"])
    assert bad.exit_code == 2 and "no-caching" in bad.output and "Traceback" not in bad.output
