"""Finding a plan's problem and robot, and checking that the plan names only what they have."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from bmmplan.problem.build import problem_robot
from bmmplan.problem.loading import load_problem
from bmmplan.problem.model import Problem
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_names, scenario_path
from bmmplan.validation.plan_file import PlanFile, SolutionFileError


def load_problem_spec(spec: str) -> Problem:
    """A problem from a file path, or from a built-in scenario's name.

    Raises:
        ProblemError: a bad file, or neither a file nor a scenario name (the message lists the scenarios).
    """
    path = Path(spec)
    if _probe(path.exists) or path.suffix in (".yaml", ".yml", ".json"):
        return load_problem(path)
    return load_problem(scenario_path(spec))


def _probe(test: Callable[[], bool]) -> bool:
    """``test()`` (``path.exists``, ``path.is_file``); True for a name the system refuses
    (too long, a NUL), so that the loader says why."""
    try:
        return test()
    except (OSError, ValueError):
        return True


def resolve_problem(plan: PlanFile) -> Problem:
    """The plan's problem from ``problem.source``: a file (as given, or beside the solution) or a scenario name.

    Raises:
        SolutionFileError: no source, or neither a file nor a built-in scenario.
        ProblemError: the problem file is invalid.
    """
    spec = plan.problem_source
    field = "problem.source"
    if not spec:
        raise SolutionFileError(
            "no problem source; pass the problem explicitly", source=plan.source, field=field
        )
    path = Path(spec)
    candidates = [path]
    if plan.source and not path.is_absolute():
        candidates.append(Path(plan.source).parent / path)
    for candidate in candidates:
        if _probe(candidate.is_file):
            return load_problem(candidate)
    if spec in scenario_names():
        return load_problem(scenario_path(spec))
    raise SolutionFileError(
        f"{spec!r} is neither a problem file nor a built-in scenario ({', '.join(scenario_names())}); "
        "pass the problem explicitly",
        source=plan.source,
        field=field,
        expected="a problem file or a scenario name",
    )


def robot_for(problem: Problem) -> Robot:
    """The problem's robot: a built-in name or an agents file.

    Raises:
        RobotError: unknown robot or bad description (naming the problem file and the robot file).
    """
    return problem_robot(problem)


def check_against(plan: PlanFile, problem: Problem, robot: Robot) -> None:
    """Check that the plan is for this problem and robot: joints, tasks and objects it names.

    Raises:
        SolutionFileError: naming the first field that refers to something unknown.
    """
    if plan.joint_names != robot.joint_names:
        raise SolutionFileError(
            f"joints {list(plan.joint_names)} are not those of robot {robot.name!r}",
            source=plan.source,
            field="joint_names",
            expected=f"the robot's joints in order: {', '.join(robot.joint_names)}",
        )
    objects = [o.name for o in problem.objects]
    tasks = list(problem.network.names)

    def known(name: str, names: list[str], field: str, what: str) -> None:
        if name not in names:
            raise SolutionFileError(
                f"unknown {what} {name!r}; {what}s of problem {problem.name!r}: {', '.join(names)}",
                source=plan.source,
                field=field,
                expected=f"a {what} of the problem",
            )

    for s in plan.segments:
        known(s.task, tasks, f"segments[{s.index}].task", "task")
        for j, h in enumerate(s.held):
            known(h.object, objects, f"segments[{s.index}].held[{j}].object", "object")
    for e in plan.events:
        known(e.object, objects, f"events[{e.index}].object", "object")
    for name in plan.initial:
        known(name, objects, f"objects.{name}", "object")
    for name in objects:
        if name not in plan.initial:
            raise SolutionFileError(
                f"no entry for object {name!r}", source=plan.source, field="objects", expected="every object"
            )
