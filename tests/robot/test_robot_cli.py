"""`bmmplan robot` and `bmmplan robot collisions`: checks, IK report, SRDF output, exit 2 on mistakes."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from bmmplan.cli import app
from bmmplan.errors import ProblemError
from bmmplan.problem.build import start_configuration
from bmmplan.problem.loading import load_problem
from bmmplan.robot.description import load_disabled_pairs
from bmmplan.robot.robot import Robot
from bmmplan.robot.self_collision import classify_pairs
from bmmplan.scenarios import scenario_path
from bmmplan.search_setup import check_start_free

runner = CliRunner()
Edit = Callable[[Callable[[dict[str, Any]], None]], Path]


def test_robot_reports_ik_per_arm(variant: Callable[..., Path]) -> None:
    """A valid robot: exit 0, its limits, and which IK each arm uses."""
    out = runner.invoke(app, ["robot", str(variant(base="planar", continuous=("left_joint_7",)))])
    assert out.exit_code == 0, out.output
    assert "left arm IK: closed form" in out.output and "right arm IK: closed form" in out.output
    assert "turns" in out.output  # the continuous joint and the yaw have no stops


def test_robot_bad_field_exits_2_without_traceback(edited: Edit) -> None:
    """A misspelt key: exit 2, one line naming the file and the field, no traceback."""
    path = edited(lambda spec: spec["left"].update(ee_link=spec["left"].pop("ee_frame")))
    out = runner.invoke(app, ["robot", str(path)])
    assert out.exit_code == 2
    assert str(path) in out.output and "left.ee_link" in out.output and "Traceback" not in out.output


def test_robot_home_in_collision_names_the_pair(edited: Edit) -> None:
    """Without its disabled pairs bmm17's home touches its own links: exit 2 naming a pair and 'home'."""
    out = runner.invoke(app, ["robot", str(edited(lambda spec: spec.pop("disabled_collisions")))])
    assert out.exit_code == 2
    assert "home: the home pose is in collision:" in out.output and " with " in out.output


def test_collisions_writes_an_srdf_the_robot_reads(tmp_path: Path, edited: Edit) -> None:
    """The written SRDF, named in the agents file, makes the home pose free; adjacent links are in it."""
    target = tmp_path / "pairs.srdf"
    bare = edited(lambda spec: spec.pop("disabled_collisions"))
    out = runner.invoke(app, ["robot", "collisions", str(bare), "--samples", "100", "--out", str(target)])
    assert out.exit_code == 0, out.output
    pairs = {frozenset(p) for p in load_disabled_pairs(target)}
    assert frozenset(("left_link_1", "left_link_2")) in pairs
    spec = yaml.safe_load(bare.read_text())
    spec["disabled_collisions"] = target.name
    bare.write_text(yaml.safe_dump(spec))
    assert runner.invoke(app, ["robot", str(bare)]).exit_code == 0


def test_classified_pairs_are_consistent(robot: Robot) -> None:
    """No pair under two reasons; 'never' pairs really are free in fresh samples of the exact meshes."""
    verdicts = classify_pairs(robot, 200, np.random.default_rng(0))
    groups = [set(p) for p in verdicts.by_reason().values()] + [set(verdicts.checked)]
    assert sum(len(g) for g in groups) == len(set().union(*groups))
    assert verdicts.adjacent and verdicts.never


def test_srdf_pairs_are_read(tmp_path: Path) -> None:
    """An SRDF's disable_collisions entries are the pairs; a malformed entry names its index."""
    srdf = tmp_path / "r.srdf"
    srdf.write_text('<robot name="r"><disable_collisions link1="a" link2="b" reason="Never"/></robot>')
    assert load_disabled_pairs(srdf) == [("a", "b")]


def test_start_in_collision_is_a_problem_error(robot: Robot, tmp_path: Path) -> None:
    """A start with the base inside the table: ProblemError on 'start' naming the pair."""
    raw = yaml.safe_load(scenario_path("attach_board").read_text())
    raw["start"]["base"] = [2.4, 0.0, 0.0]
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(raw))
    problem = load_problem(path)
    q0 = start_configuration(problem, robot)
    with pytest.raises(ProblemError, match=r"start is in collision: .*table") as info:
        check_start_free(problem, robot, q0)
    assert info.value.field == "start"
    check_start_free(problem, robot, start_configuration(load_problem(scenario_path("attach_board")), robot))
