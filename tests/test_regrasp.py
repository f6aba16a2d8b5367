"""A regrasp through a table: one task puts the tool down anywhere on a table (post_on), the next picks it up."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bmmplan.api import solve
from bmmplan.problem.loading import load_problem
from bmmplan.robot.robot import Robot
from bmmplan.search_setup import SearchSettings
from bmmplan.solution import solution_dict
from bmmplan.validation import validate

# t_max far above what the search needs: it ends when it finds its plan, and a
# busy machine (which stretches wall time, the search's clock) cannot make it fail
NO_LIMIT = 1800.0

PROBLEM = Path(__file__).parent / "assignment" / "data" / "regrasp_through_table.yaml"


def test_the_tool_goes_through_the_table_in_a_valid_plan(robot: Robot) -> None:
    """The plan puts the tool on the front table at one of its post_on poses, then on the right
    table, and the validator finds nothing (post-pose included)."""
    problem = load_problem(PROBLEM)
    result = solve(problem, SearchSettings(seed=0, time_limit=NO_LIMIT), robot=robot)
    assert result.plan is not None, result.report.lines() if result.report else result.status
    data = solution_dict(result, problem, robot, "full", 0)
    report = validate(data, problem, robot=robot)
    assert report.valid, [str(v) for v in report.violations]
    releases = [e for e in data["events"] if e["type"] == "release"]
    first = np.asarray(releases[0]["pose"][:3])
    assert 0.6 <= first[0] <= 1.0 and -0.3 <= first[1] <= 0.3  # on front_table
    assert any(np.allclose(first, p.position, atol=1e-3) for p in problem.network.task("put_down").post)
