"""Problems: the file format, its validation, the task network and its temporal windows.

The format is documented in ``docs/problem-format.md``; :func:`load_problem` reads
a file into a frozen :class:`Problem`, :func:`temporal_windows` groups its tasks.
"""

from __future__ import annotations

from bmmplan.problem.build import check_against_robot, problem_robot, start_configuration
from bmmplan.problem.loading import dump, load_problem, load_problem_text, problem_from_dict
from bmmplan.problem.model import (
    Grasp,
    MotionKind,
    ObjectSpec,
    Problem,
    Relation,
    RelationKind,
    Start,
    TaskNetwork,
    TaskSpec,
)
from bmmplan.problem.network import check_network
from bmmplan.problem.schema import problem_json_schema
from bmmplan.problem.windows import Window, temporal_windows, window_of

__all__ = [
    "Grasp",
    "MotionKind",
    "ObjectSpec",
    "Problem",
    "Relation",
    "RelationKind",
    "Start",
    "TaskNetwork",
    "TaskSpec",
    "Window",
    "check_against_robot",
    "check_network",
    "dump",
    "load_problem",
    "load_problem_text",
    "problem_from_dict",
    "problem_json_schema",
    "problem_robot",
    "start_configuration",
    "temporal_windows",
    "window_of",
]
