"""Faults planted in a parallel plan (sort_parts: both arms at once) are each caught."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from bmmplan.cli import app
from bmmplan.problem.model import Problem, Relation, RelationKind, TaskNetwork
from bmmplan.robot.agents import Agent
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.robot import Robot
from bmmplan.validation import ValidationReport, ValidationSettings, validate
from bmmplan.validation.resolve import load_problem_spec

Data = dict[str, Any]


@pytest.fixture(scope="module")
def solved_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """`bmmplan solve --no-viz` on sort_parts (parallel by default), once: its output folder."""
    out = tmp_path_factory.mktemp("sort_parts")
    result = CliRunner().invoke(app, ["solve", "--no-viz", "--seed", "0", "--out", str(out), "sort_parts"])
    assert result.exit_code == 0, result.output
    return out


@pytest.fixture(scope="module")
def parallel_text(solved_dir: Path) -> str:
    """The solution.json of the solved run."""
    return (solved_dir / "solution.json").read_text()


@pytest.fixture
def fresh(parallel_text: str) -> Callable[[], Data]:
    """A new copy of the parallel solution's data."""
    return lambda: json.loads(parallel_text)


@pytest.fixture(scope="module")
def sort_parts() -> Problem:
    """The sort_parts problem."""
    return load_problem_spec("sort_parts")


def check(data: Data, problem: Problem, robot: Robot, collisions: bool = False) -> ValidationReport:
    """Validate edited data (collisions only when asked)."""
    return validate(data, problem, ValidationSettings(check_collisions=collisions), robot=robot)


def scheduled(data: Data, task: str) -> dict[str, Any]:
    """A task's schedule entry."""
    return next(r for r in data["schedule"] if r["task"] == task)


def test_the_parallel_plan_overlaps_and_is_valid(
    fresh: Callable[[], Data], sort_parts: Problem, robot: Robot
) -> None:
    """The unedited plan has both arms' tasks overlapping and passes every check, collisions included."""
    data = fresh()
    assert data["execution"]["layout"] == "parallel"
    l1, r1 = scheduled(data, "sort_l1"), scheduled(data, "sort_r1")
    assert l1["start"] < r1["end"] and r1["start"] < l1["end"]
    report = check(data, sort_parts, robot, collisions=True)
    assert report.valid, [str(v) for v in report.violations]


def _arm_collision(robot: Robot, q: np.ndarray) -> np.ndarray:
    """A right-arm configuration (seeded search) that puts the right arm into the left arm at ``q``."""
    checker = CollisionChecker(robot)
    rng = np.random.default_rng(0)
    idx = list(robot.indices(Agent.RIGHT))
    lo, hi = robot.lower[idx], robot.upper[idx]
    for _ in range(5000):
        trial = q.copy()
        trial[idx] = rng.uniform(lo, hi)
        pairs = checker.colliding_pairs(trial)
        if any(
            a.startswith("left") != b.startswith("left")
            for a, b in pairs
            if "left" in a + b and "right" in a + b
        ):
            return trial
    raise AssertionError("no colliding right-arm configuration found")


def test_overlap_that_collides(fresh: Callable[[], Data], sort_parts: Problem, robot: Robot) -> None:
    """The right arm swung into the left arm while both tasks run is a collision between the two arms."""
    data = fresh()
    l1, r1 = scheduled(data, "sort_l1"), scheduled(data, "sort_r1")
    t = 0.5 * (max(l1["start"], r1["start"]) + min(l1["end"], r1["end"]))
    times = np.asarray(data["trajectory"]["times"])
    k = int(np.searchsorted(times, t))
    bad = _arm_collision(robot, np.asarray(data["trajectory"]["positions"][k]))
    idx = list(robot.indices(Agent.RIGHT))
    for i in range(k - 2, k + 3):
        row = data["trajectory"]["positions"][i]
        for j in idx:
            row[j] = float(bad[j])
    found = check(data, sort_parts, robot, collisions=True).by_check("collision")
    assert any(
        any(b.startswith("left") for b in v.details["bodies"])
        and any(b.startswith("right") for b in v.details["bodies"])
        for v in found
    ), [v.message for v in found]


def test_agent_in_two_tasks_at_once(fresh: Callable[[], Data], sort_parts: Problem, robot: Robot) -> None:
    """sort_l2 scheduled to start while sort_l1 still runs puts the left arm in two tasks at once."""
    data = fresh()
    l1, l2 = scheduled(data, "sort_l1"), scheduled(data, "sort_l2")
    l2["start"] = l1["end"] - 0.5
    found = check(data, sort_parts, robot).by_check("exclusive")
    assert len(found) == 1 and set(found[0].details["tasks"]) == {"sort_l1", "sort_l2"}
    assert found[0].details["agents"] == "left"


def test_segments_moving_one_agent_at_once(
    fresh: Callable[[], Data], sort_parts: Problem, robot: Robot
) -> None:
    """A left-arm segment whose recorded span runs into the next left-arm segment moves the left arm twice."""
    data = fresh()
    left = [s for s in data["segments"] if s["agents"] == "left"]
    left[0]["end"] = left[1]["start"] + 0.2
    found = check(data, sort_parts, robot).by_check("segment-join")
    assert any("both move left" in v.message for v in found), [v.message for v in found]


def test_precedence_violated_by_overlap(fresh: Callable[[], Data], sort_parts: Problem, robot: Robot) -> None:
    """With sort_l1 required before sort_r1, the plan in which they overlap breaks precedence."""
    net = sort_parts.network
    ordered = dataclasses.replace(
        sort_parts,
        network=TaskNetwork(
            net.tasks, (*net.relations, Relation(RelationKind.PRECEDENCE, "sort_l1", "sort_r1"))
        ),
    )
    found = check(fresh(), ordered, robot).by_check("precedence")
    assert len(found) == 1 and found[0].details == {"first": "sort_l1", "second": "sort_r1"}


def test_trajectory_file_is_one_row_per_instant(tmp_path: Path, sort_parts: Problem) -> None:
    """trajectory.csv of a parallel plan has every joint at each instant, both arms moving in the same rows."""
    result = CliRunner().invoke(
        app, ["solve", "--no-viz", "--seed", "0", "--out", str(tmp_path), "sort_parts"]
    )
    assert result.exit_code == 0, result.output
    rows = np.loadtxt(tmp_path / "trajectory.csv", delimiter=",", skiprows=1)
    header = (tmp_path / "trajectory.csv").read_text().splitlines()[0].split(",")
    left, right = header.index("left_joint_1"), header.index("right_joint_1")
    moving = (np.abs(np.diff(rows[:, left])) > 1e-6) & (np.abs(np.diff(rows[:, right])) > 1e-6)
    assert moving.any()
