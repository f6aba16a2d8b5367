"""An independent validator of plans, written against the solution file, not the planner.

:func:`validate` reads a ``solution.json`` (docs/solution-format.md), finds its
problem and robot, rebuilds where every object is at every instant from the
file alone, and runs six families of checks (the last when there is a ``trajectory.csv``):

- :mod:`~bmmplan.validation.limits`: joint position, velocity, acceleration limits;
- :mod:`~bmmplan.validation.continuity`: time order, jumps, segment joins at rest, locked joints;
- :mod:`~bmmplan.validation.collisions`: no collision at fine resolution under the contact rules;
- :mod:`~bmmplan.validation.objects`: objects move only while held; tasks leave them at their post poses;
- :mod:`~bmmplan.validation.relations`: every task once; precedence, immediacy, concurrence;
- :mod:`~bmmplan.validation.files`: ``trajectory.csv`` agrees with ``solution.json``.

It uses the robot model, the collision checker, the problem loader and the
geometry helpers, and nothing of the planner (search, assignment, motion, plan,
solution), so that it catches the planner's bugs rather than sharing them.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from bmmplan.problem.model import Problem
from bmmplan.robot.robot import Robot
from bmmplan.validation.collisions import check_collisions
from bmmplan.validation.continuity import check_continuity
from bmmplan.validation.files import check_trajectory_file
from bmmplan.validation.limits import check_limits
from bmmplan.validation.objects import check_objects
from bmmplan.validation.plan_file import PlanFile, SolutionFileError, parse_solution, read_solution
from bmmplan.validation.relations import check_relations
from bmmplan.validation.report import (
    FamilyResult,
    ValidationReport,
    ValidationSettings,
    ValidationStatus,
    Violation,
)
from bmmplan.validation.resolve import check_against, resolve_problem, robot_for
from bmmplan.validation.timeline import Timeline

logger = logging.getLogger(__name__)

Family = Callable[[Timeline, ValidationSettings], FamilyResult]
FAMILIES: tuple[Family, ...] = (
    check_limits,
    check_continuity,
    check_objects,
    check_relations,
    check_collisions,
)


def load_plan(solution: dict[str, Any] | str | Path) -> PlanFile:
    """A solution file (path) or its data (dict), read and shape-checked.

    Raises:
        SolutionFileError: missing, unreadable or malformed.
    """
    if isinstance(solution, dict):
        return parse_solution(solution, "")
    return read_solution(solution)


def validate(
    solution: dict[str, Any] | str | Path,
    problem: Problem | None = None,
    settings: ValidationSettings | None = None,
    *,
    robot: Robot | None = None,
    trajectory: str | Path | None = None,
) -> ValidationReport:
    """Validate a plan: every check of every family, every violation reported.

    Args:
        solution: a ``solution.json`` path, or its content as a dict.
        problem: the plan's problem; default: ``problem.source`` of the file
            (a path, as given or beside the solution file, or a built-in scenario name).
        settings: tolerances and resolution (default :class:`ValidationSettings`).
        robot: the problem's robot, when already loaded (default: loaded from ``problem.robot``).
        trajectory: a ``trajectory.csv`` that must agree with the solution (default:
            the one beside a solution given as a path, when there is one).

    Returns:
        The report; ``report.valid`` is True when no check found anything.

    Raises:
        SolutionFileError: the solution is missing, unreadable, malformed, or
            names joints, tasks or objects the problem does not have.
        ProblemError: the problem file is invalid.
        RobotError: the problem's robot cannot be loaded.
    """
    settings = settings or ValidationSettings()
    t0 = time.perf_counter()
    plan = load_plan(solution)
    prob = problem if problem is not None else resolve_problem(plan)
    rob = robot if robot is not None else robot_for(prob)
    check_against(plan, prob, rob)
    timeline = Timeline(plan, prob, rob)
    results = tuple(family(timeline, settings) for family in FAMILIES)
    csv_path = _trajectory_file(solution, trajectory)
    if csv_path is not None:
        results += (check_trajectory_file(plan, csv_path),)
    violations = tuple(sorted((v for r in results for v in r.violations), key=lambda v: v.time))
    report = ValidationReport(
        status=ValidationStatus.INVALID if violations else ValidationStatus.VALID,
        violations=violations,
        checks=tuple(c for r in results for c in r.checks),
        families=results,
        samples=int(plan.times.shape[0]),
        configurations_checked=sum(r.configurations for r in results),
        elapsed_s=time.perf_counter() - t0,
        source=plan.source,
        problem=prob.name,
    )
    logger.info(
        "validated %s: %s, %d violations, %d configurations collision-checked in %.2f s",
        plan.source or "<data>",
        report.status.value,
        len(violations),
        report.configurations_checked,
        report.elapsed_s,
    )
    return report


def _trajectory_file(solution: dict[str, Any] | str | Path, given: str | Path | None) -> Path | None:
    """The ``trajectory.csv`` to compare: the one named, else the one beside the solution file."""
    if given is not None:
        if not Path(given).is_file():
            raise SolutionFileError("file not found; expected a trajectory.csv", source=str(given))
        return Path(given)
    if isinstance(solution, dict):
        return None
    beside = Path(solution).parent / "trajectory.csv"
    return beside if beside.is_file() else None


__all__ = [
    "FamilyResult",
    "PlanFile",
    "SolutionFileError",
    "ValidationReport",
    "ValidationSettings",
    "ValidationStatus",
    "Violation",
    "load_plan",
    "validate",
]
