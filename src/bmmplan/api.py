"""The one-call entry point: solve a problem (a file, a scenario name or a Problem)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from bmmplan.problem.build import problem_robot
from bmmplan.problem.loading import load_problem
from bmmplan.problem.model import Problem
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_path
from bmmplan.search import TwoLayerSearch
from bmmplan.search_result import ProgressEvent, SearchResult
from bmmplan.search_setup import SearchSettings


def resolve_problem(spec: Problem | str | Path, *, mesh_dirs: Sequence[str | Path] = ()) -> Problem:
    """A problem from a :class:`Problem`, a file path or a built-in scenario's name.

    Args:
        spec: the problem, its file or a scenario name.
        mesh_dirs: more folders a file's meshes may lie in (see :func:`load_problem`).

    Raises:
        ProblemError: a bad file, or neither a file nor a scenario name.
    """
    if isinstance(spec, Problem):
        return spec
    path = Path(spec)
    if isinstance(spec, str) and not path.suffix and "/" not in spec and not _exists(path):
        return load_problem(scenario_path(spec))  # a name: the built-in scenarios are listed if unknown
    return load_problem(path, mesh_dirs=mesh_dirs)


def _exists(path: Path) -> bool:
    try:
        return path.exists()
    except (OSError, ValueError):  # a name too long, a NUL character: not a file, left to the loader to say
        return True


def robot_for(problem: Problem) -> Robot:
    """The problem's robot: a built-in name or an agents description file.

    Raises:
        RobotError: the robot cannot be loaded (naming the problem file and the robot file).
    """
    return problem_robot(problem)


def solve(
    problem: Problem | str | Path,
    settings: SearchSettings | None = None,
    *,
    robot: Robot | None = None,
    progress: Callable[[ProgressEvent], None] | None = None,
) -> SearchResult:
    """Assign agents to the tasks, sequence them and plan every agent's trajectory.

    Args:
        problem: a problem, a problem file or a built-in scenario name (``attach_board``).
        settings: search settings (default :class:`SearchSettings`: full mode, seed 0).
        robot: the robot, when already loaded (default: the problem's).
        progress: called with a :class:`ProgressEvent` as the search goes.

    Returns:
        The search's result: ``result.plan`` is the plan of least execution time
        found, or ``None`` with ``result.report`` saying why.

    Raises:
        BmmplanError: the problem or robot is invalid.
    """
    prob = resolve_problem(problem)
    return TwoLayerSearch(prob, robot or robot_for(prob), settings, progress).run()
