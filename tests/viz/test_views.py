"""write_views: every view of a solution, written atomically into the output folder."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from bmmplan.viz import write_views

from .conftest import Solved


def test_write_views_writes_the_three_views(views: dict[str, Path]) -> None:
    """A solved run gets schedule.png, replay.html and tree.html, none empty."""
    assert set(views) == {"schedule.png", "replay.html", "tree.html"}
    assert all(p.stat().st_size > 1000 for p in views.values())


def test_write_views_leaves_no_temporary_files(views: dict[str, Path]) -> None:
    """Only the views are left in the folder: the atomic writes cleaned up."""
    folder = next(iter(views.values())).parent
    assert sorted(p.name for p in folder.iterdir()) == sorted(views)


def test_write_views_without_plan_writes_only_the_tree(
    solved: Solved, unsolved: dict[str, Any], tmp_path: Path
) -> None:
    """A run without a plan gets tree.html only."""
    paths = write_views(unsolved, solved.problem, solved.robot, tmp_path / "out")
    assert [p.name for p in paths] == ["tree.html"]


def test_core_does_not_import_viz() -> None:
    """Loading the library and its CLI does not import bmmplan.viz or meshcat (toppra itself loads matplotlib)."""
    import subprocess
    import sys

    code = (
        "import sys, bmmplan, bmmplan.cli, bmmplan.search, bmmplan.solution;"
        "print(any(m.split('.')[0] == 'meshcat' or m.startswith('bmmplan.viz') for m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
