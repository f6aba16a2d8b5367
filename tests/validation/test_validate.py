"""The planner's own plan passes the validator; the API takes files, data and explicit problems."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from bmmplan.problem.model import Problem
from bmmplan.robot.robot import Robot
from bmmplan.validation import SolutionFileError, ValidationReport, ValidationStatus, validate


@pytest.fixture(scope="module")
def report(solution_path: Path, robot: Robot) -> ValidationReport:
    """The validation of the freshly solved attach_board plan, every family on."""
    return validate(solution_path, robot=robot)


def test_fresh_plan_is_valid(report: ValidationReport) -> None:
    """The plan `bmmplan solve` writes for attach_board passes every check."""
    assert report.valid, [f"{v.check} {v.time:.3f} {v.message}" for v in report.violations]
    assert report.status is ValidationStatus.VALID
    assert report.violations == ()
    assert report.problem == "attach_board"


def test_every_family_runs(report: ValidationReport) -> None:
    """All six families run (the files family for a solution read beside its trajectory.csv)."""
    assert [f.family for f in report.families] == [
        "limits",
        "continuity",
        "objects",
        "relations",
        "collisions",
        "files",
    ]
    for check in (
        "position-limit",
        "velocity-limit",
        "acceleration-limit",
        "collision",
        "jump",
        "segment-join",
        "post-pose",
        "teleport",
        "precedence",
        "immediacy",
        "concurrence",
        "schedule",
    ):
        assert check in report.checks


def test_collisions_are_checked_between_samples(report: ValidationReport) -> None:
    """More configurations are collision-checked than the file has samples (interpolation at 1 cm / 0.01 rad)."""
    assert report.configurations_checked > report.samples > 100


def test_data_and_path_give_the_same_verdict(
    fresh: Callable[[], dict[str, Any]],
    solution_path: Path,
    problem: Problem,
    robot: Robot,
    no_collisions: Any,
) -> None:
    """The solution's data in memory validates like its file, with the problem given or found from the file."""
    from_data = validate(fresh(), problem, no_collisions, robot=robot)
    from_file = validate(solution_path, None, no_collisions, robot=robot)
    assert from_data.valid and from_file.valid
    assert (*from_data.checks, "trajectory-file") == from_file.checks  # data in memory has no CSV beside it
    assert from_data.samples == from_file.samples


def test_collision_family_can_be_skipped(
    fresh: Callable[[], dict[str, Any]], problem: Problem, robot: Robot, no_collisions: Any
) -> None:
    """With check_collisions off no configuration is collision-checked and no collision check is listed."""
    report = validate(fresh(), problem, no_collisions, robot=robot)
    assert report.configurations_checked == 0
    assert "collision" not in report.checks


def test_a_problem_that_does_not_match_is_an_error(
    fresh: Callable[[], dict[str, Any]], problem: Problem, robot: Robot
) -> None:
    """A solution naming an object the problem lacks raises SolutionFileError with the field path."""
    data = fresh()
    data["events"][0]["object"] = "hammer"
    with pytest.raises(SolutionFileError) as info:
        validate(data, problem, robot=robot)
    assert info.value.field == "events[0].object"
    assert "board" in str(info.value) and "drill" in str(info.value)
