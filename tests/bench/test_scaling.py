"""The generated wall networks: they load like files, have the shape asked for, and are seeded."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from bmmplan.bench.scaling import WallSettings, wall_network, wall_problem
from bmmplan.bench.scaling_run import growth_exponent, local_exponents, verdict
from bmmplan.cli import app
from bmmplan.errors import ProblemError
from bmmplan.problem import check_against_robot, dump, problem_from_dict, temporal_windows
from bmmplan.problem.model import RelationKind
from bmmplan.robot.robot import Robot


@pytest.mark.parametrize("tasks", [4, 8, 16, 32, 64])
def test_every_benchmark_size_loads_and_fits_the_robot(tasks: int, robot: Robot) -> None:
    """Each scaling size loads through problem_from_dict, passes the robot check and has two windows a motif."""
    problem = wall_problem(WallSettings(tasks=tasks))
    check_against_robot(problem, robot)
    assert len(problem.network.tasks) == tasks
    assert len(problem.objects) == tasks // 2
    windows = temporal_windows(problem.network)
    assert len(windows) == tasks // 2
    assert all(len(w.tasks) == 2 for w in windows)
    assert problem_from_dict(dump(problem), problem.source) == problem


def test_unordered_motifs_share_two_windows() -> None:
    """Without order between motifs every pick is in window 0 and every hold-and-drill in window 1."""
    problem = wall_problem(WallSettings(tasks=12, ordered=False))
    windows = temporal_windows(problem.network)
    assert [len(w.tasks) for w in windows] == [6, 6]
    assert not any(r.kind is RelationKind.PRECEDENCE for r in problem.network.relations)


def test_generated_file_passes_bmmplan_check(tmp_path: Path) -> None:
    """A generated network written as JSON passes `bmmplan check` (exit 0) with the robot check."""
    path = tmp_path / "wall_8.json"
    path.write_text(json.dumps(wall_network(WallSettings(tasks=8, jitter=0.05, seed=3))))
    result = CliRunner().invoke(app, ["check", str(path)])
    assert result.exit_code == 0, result.output
    assert "8 tasks" in result.output and "4 windows" in result.output


def test_jitter_is_seeded() -> None:
    """The same seed gives the same network; another seed moves the objects; no jitter ignores the seed."""
    a = wall_network(WallSettings(tasks=8, jitter=0.1, seed=1))
    assert a == wall_network(WallSettings(tasks=8, jitter=0.1, seed=1))
    assert a["objects"] != wall_network(WallSettings(tasks=8, jitter=0.1, seed=2))["objects"]
    assert wall_network(WallSettings(tasks=8, seed=1)) == wall_network(WallSettings(tasks=8, seed=2))


@pytest.mark.parametrize(
    ("settings", "field"),
    [
        (WallSettings(tasks=6), "tasks"),
        (WallSettings(tasks=0), "tasks"),
        (WallSettings(spacing=1.0), "spacing"),
    ],
)
def test_bad_settings_are_problem_errors(settings: WallSettings, field: str) -> None:
    """A task count that is not a positive multiple of 4, or motifs too close, is a ProblemError naming the field."""
    with pytest.raises(ProblemError) as info:
        wall_network(settings)
    assert info.value.field == field


def test_growth_exponent_recovers_powers() -> None:
    """The fitted exponent of c n^k is k; fewer than two sizes give None."""
    ns = [4, 8, 16, 32, 64]
    assert growth_exponent(ns, [3.0 * n for n in ns]) == pytest.approx(1.0)
    assert growth_exponent(ns, [0.5 * n**2 for n in ns]) == pytest.approx(2.0)
    assert growth_exponent([4], [1.0]) is None
    assert (
        verdict(1.05) == "near-linear" and verdict(1.9) == "super-linear" and verdict(None) == "not measured"
    )


def test_uneven_growth_is_called_uneven() -> None:
    """Local exponents between successive sizes are reported, and a steep step makes the verdict say uneven."""
    assert local_exponents([4, 8, 16], [1.0, 2.0, 8.0]) == pytest.approx([1.0, 2.0])
    assert verdict(1.05, [0.5, 0.9]) == "near-linear"
    assert "uneven" in verdict(1.05, [0.5, 2.9]) and "2.90" in verdict(1.05, [0.5, 2.9])
