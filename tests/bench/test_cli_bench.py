"""`bmmplan bench`: a tiny real run writes the report; bad options exit 2 with one message."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from bmmplan.bench.scaling_run import ScalingPoint, ScalingSettings, run_scaling
from bmmplan.bench.suite import run_suite
from bmmplan.cli import app

# t_max far above what the search needs: it ends when it finds its plan, and a
# busy machine (which stretches wall time, the search's clock) cannot make it fail
NO_LIMIT = 1800.0


@pytest.mark.slow
def test_tiny_bench_writes_json_markdown_and_plot(tmp_path: Path) -> None:
    """One scenario, one seed, full and oracle, plus 4-task scaling: exit 0 and the three files."""
    args = ["bench", "--scenarios", "attach_board", "--seeds", "1", "--modes", "full,oracle"]
    # full mode's first plan only: the improvement by default is tested in tests/bench/test_runner.py
    args += ["--improve", "0"]
    result = CliRunner().invoke(app, [*args, "--scaling", "4", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    data = json.loads((tmp_path / "bench.json").read_text())
    modes = data["scenarios"]["attach_board"]
    assert set(modes) == {"full", "oracle"} and modes["full"]["solved"] == 1.0
    assert data["ratios"]["attach_board"]["full/oracle"]["time"]["value"] > 0
    assert [p["tasks"] for p in data["scaling"]["points"]] == [4]
    assert data["machine"]["cores"] >= 1
    assert "attach_board" in (tmp_path / "bench.md").read_text()
    assert (tmp_path / "bench.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--scenarios", "atach_board"], "attach_board"),
        (["--modes", "oracle"], "oracle"),
        (["--modes", "full,fast"], "unknown mode"),
        (["--seeds", "0"], "seeds"),
        (["--scaling", "4,6"], "multiples of 4"),
        (["--scaling", "four"], "--scaling"),
        (["--no-table"], "nothing to run"),
    ],
)
def test_bad_options_exit_2_with_a_message(args: list[str], message: str, tmp_path: Path) -> None:
    """Each bad option is refused before any run, with exit 2, one error line and no traceback."""
    result = CliRunner().invoke(app, ["bench", *args, "--out", str(tmp_path)])
    assert result.exit_code == 2
    assert result.output.startswith("error:") and message in result.output
    assert "Traceback" not in result.output and not (tmp_path / "bench.json").exists()


@pytest.mark.slow
def test_scaling_size_runs_in_its_own_process() -> None:
    """An isolated size solves in a spawned process and reports its own peak memory."""
    data = run_scaling(ScalingSettings(sizes=(4,), time_limit=NO_LIMIT))
    (point,) = data["points"]
    assert point["solved"] and point["windows"] == 2 and point["planner_calls"] >= 1
    assert point["rss_peak_mb"] >= point["rss_before_mb"] > 50
    assert data["exponents"]["time_s"] is None and data["verdict"] == "not measured"


def test_report_is_saved_after_every_run(tmp_path: Path) -> None:
    """bench.json is rewritten (partial) after each measured size, and marked complete at the end."""
    seen: list[dict[str, object]] = []

    def on_size(point: ScalingPoint) -> None:
        seen.append(json.loads((tmp_path / "bench.json").read_text()))

    data = run_suite(
        None, ScalingSettings(sizes=(4,), time_limit=NO_LIMIT, isolate=False), tmp_path, on_size=on_size
    )
    (partial,) = seen
    assert partial["partial"] is True and len(partial["scaling"]["points"]) == 1  # type: ignore[index]
    assert data["partial"] is False and json.loads((tmp_path / "bench.json").read_text()) == data
    assert (tmp_path / "bench.png").exists()
