"""post_on: a task's post poses as every pose resting on a support's top."""

from __future__ import annotations

import copy
import itertools
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from bmmplan.errors import ProblemError
from bmmplan.problem.loading import dump, problem_from_dict
from bmmplan.problem.placement import REST_GAP, lowest_point

DATA = Path(__file__).resolve().parents[1] / "assignment" / "data" / "regrasp_through_table.yaml"


@pytest.fixture
def raw() -> dict[str, Any]:
    """The regrasp problem as plain data: the tool put down on front_table (0.4 x 0.6, top at 0.7 m)."""
    return yaml.safe_load(DATA.read_text())


def test_every_pose_rests_on_the_top_with_the_object_inside_it(raw: dict[str, Any]) -> None:
    """Each pose puts the tool 3 mm above the table's top, its corners within the top, level,
    and in as many headings as turns, nearest the middle first."""
    problem = problem_from_dict(raw, str(DATA), base_dir=DATA.parent)
    tool = problem.object("tool")
    poses = problem.network.task("put_down").post
    assert len(poses) > 8
    half = 0.5 * np.asarray(tool.shape.size)
    corners = np.array([[a * half[0], b * half[1], 0.0] for a in (-1, 1) for b in (-1, 1)])
    headings = set()
    for pose in poses:
        assert lowest_point(tool.shape, pose) == pytest.approx(0.7 + REST_GAP, abs=1e-9)
        rot = pose.rotation()
        assert rot[2, 2] == pytest.approx(1.0)
        world = corners @ rot.T + np.asarray(pose.position)
        assert np.all(world[:, 0] >= 0.6 - 1e-9) and np.all(world[:, 0] <= 1.0 + 1e-9)
        assert np.all(world[:, 1] >= -0.3 - 1e-9) and np.all(world[:, 1] <= 0.3 + 1e-9)
        headings.add(round(float(np.arctan2(rot[1, 0], rot[0, 0])) % np.pi, 6))
    assert len(headings) == 2  # 4 turns of a box: 0 and pi/2, each twice over
    spread = [float(np.hypot(p.position[0] - 0.8, p.position[1])) for p in poses]
    assert all(b >= a - 1e-9 for a, b in itertools.pairwise(spread))
    assert problem_from_dict(dump(problem), str(DATA), base_dir=DATA.parent) == problem


@pytest.mark.parametrize(
    ("change", "field", "message"),
    [
        (lambda t: t["post_on"].update(support="nowhere"), "tasks[0].post_on.support", "no box obstacle"),
        (lambda t: t["post_on"].update(step=0.001), "tasks[0].post_on.step", "0.01"),
        (
            lambda t: t.update(motion="linear", post=[[0.8, 0, 0.72, 0, 0, 0]]),
            "tasks[0].post_on",
            "only for motion: free",
        ),
        (lambda t: t["post_on"].update(orientation=[0, 1.5707963, 0]), "tasks[0].post_on", "does not fit"),
    ],
)
def test_a_bad_post_on_names_its_field(raw: dict[str, Any], change: Any, field: str, message: str) -> None:
    """An unknown support, a step below 1 cm, post_on on another motion, or an object that does not fit."""
    bad = copy.deepcopy(raw)
    change(bad["tasks"][0])
    if "does not fit" in message:
        bad["scene"]["obstacles"][2]["shape"]["size"] = [0.2, 0.2, 0.7]
        bad["objects"][0]["shape"]["size"] = [0.3, 0.04, 0.3]
    with pytest.raises(ProblemError) as info:
        problem_from_dict(bad, str(DATA), base_dir=DATA.parent)
    assert info.value.field == field
    assert message in str(info.value)
