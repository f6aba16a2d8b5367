"""bench.json data from run records: medians, solved fractions, censored ratios, the report files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bmmplan.bench.report import markdown, write_report
from bmmplan.bench.runner import BenchResult, BenchSettings, Outcome, RunRecord
from bmmplan.bench.summary import bench_summary, mode_summary


def _run(scenario: str, mode: str, seed: int, time_s: float, outcome: Outcome = Outcome.SOLVED) -> RunRecord:
    limit = 300.0 if mode == "baseline" else 60.0
    return RunRecord(
        scenario=scenario,
        mode=mode,
        seed=seed,
        outcome=outcome,
        time_s=time_s if outcome is Outcome.SOLVED else limit,
        time_limit_s=limit,
        setup_s=0.1,
        elapsed_s=time_s,
        validation_s=0.2,
        search_status="solved" if outcome is not Outcome.UNSOLVED else "timeout",
        cost_s=10.0 + seed if outcome is not Outcome.UNSOLVED else None,
        assignment=(("pick", "left"),),
        violations=("collision at 1.000 s: left_link_5 hits table",) if outcome is Outcome.INVALID else (),
        counts={"planner_calls": 10 * (seed + 1), "ik_calls": 5, "p2p_failed": 0},
        cpu_s=(time_s if outcome is Outcome.SOLVED else limit) / 2,
        lower_bound_s=5.0 if outcome is not Outcome.UNSOLVED else None,
        first_cost_s=12.0 + seed if outcome is not Outcome.UNSOLVED else None,
        first_lower_bound_s=5.0 if outcome is not Outcome.UNSOLVED else None,
    )


MACHINE = {
    "cpu": "test cpu",
    "cores": 2,
    "load_average": [0.1, 0.2, 0.3],
    "python": "3.11",
    "system": "x",
    "gpu": "none found",
}


def _result(baseline_unsolved: bool = False) -> BenchResult:
    records = []
    for seed, (f, o, b) in enumerate([(1.0, 0.8, 20.0), (2.0, 1.0, 30.0), (4.0, 2.0, 40.0)]):
        records += [_run("long_part", "full", seed, f), _run("long_part", "oracle", seed, o)]
        outcome = Outcome.UNSOLVED if baseline_unsolved and seed == 2 else Outcome.SOLVED
        records.append(_run("long_part", "baseline", seed, b, outcome))
    return BenchResult(BenchSettings(scenarios=("long_part",)), tuple(records), 99.0)


def test_mode_summary_gives_medians_ranges_and_fractions() -> None:
    """Medians, minima and maxima over seeds; the solved fraction; plan cost only over solved runs."""
    runs = [_run("s", "full", 0, 1.0), _run("s", "full", 1, 3.0), _run("s", "full", 2, 2.0, Outcome.INVALID)]
    s = mode_summary(runs)
    assert s["runs"] == 3 and s["solved"] == pytest.approx(2 / 3) and s["invalid"] == 1
    assert s["time_s_median"] == 3.0 and s["time_s_min"] == 1.0 and s["time_s_max"] == 60.0
    assert s["planner_calls_median"] == 20 and s["cost_s_median"] == pytest.approx(10.5)


def test_bench_json_has_the_issue_layout() -> None:
    """scenarios -> NAME -> full/baseline/oracle with time_s_median, planner_calls_median, solved; ratios beside."""
    data = bench_summary(_result(), MACHINE)
    modes = data["scenarios"]["long_part"]
    assert set(modes) == {"full", "baseline", "oracle"}
    for m in modes.values():
        assert {"time_s_median", "planner_calls_median", "solved"} <= set(m)
    ratio = data["ratios"]["long_part"]
    assert ratio["full/baseline"]["time"] == {"value": pytest.approx(2.0 / 30.0), "bound": "exact"}
    assert ratio["full/oracle"]["time"]["value"] == pytest.approx(2.0)
    assert data["overall"]["mean_saving"] == pytest.approx(1 - 2.0 / 30.0)
    assert data["paper"]["long_part"] == {"task": "Task 1", "with_s": 32.3, "without_s": 479.7}
    assert len(data["runs"]) == 9
    json.dumps(data)  # plain JSON data


def test_unsolved_baseline_makes_the_ratio_an_upper_bound() -> None:
    """A baseline run that hit its limit counts with the limit, and full/baseline becomes an upper bound."""
    data = bench_summary(_result(baseline_unsolved=True), MACHINE)
    base = data["scenarios"]["long_part"]["baseline"]
    assert base["solved"] == pytest.approx(2 / 3) and base["time_s_max"] == 300.0
    assert data["ratios"]["long_part"]["full/baseline"]["time"]["bound"] == "upper"
    assert "≤ 0.067" in markdown(data) and "at least" in markdown(data)
    assert data["overall"]["mean_saving_bound"] == "lower"


def test_report_files_are_written_and_show_the_paper(tmp_path: Path) -> None:
    """write_report writes bench.json (the same data), bench.md (with the paper's numbers) and a PNG."""
    data = bench_summary(_result(), MACHINE)
    paths = write_report(data, tmp_path)
    assert [p.name for p in paths] == ["bench.json", "bench.md", "bench.png"]
    assert json.loads(paths[0].read_text()) == json.loads(json.dumps(data))
    text = paths[1].read_text()
    assert "32.3" in text and "479.7" in text and "Task 1" in text and "2 cores" in text
    assert paths[2].read_bytes().startswith(b"\x89PNG\r\n\x1a\n")


def test_each_mode_has_its_ratio_to_full_and_a_row_in_the_ablation_table() -> None:
    """X/full is the mode's median over full's; a lower bound (≥) where the mode hit its limit."""
    records = list(_result(baseline_unsolved=True).records)
    for seed, t in enumerate([10.0, 20.0, 30.0]):
        records.append(_run("long_part", "no-spatial", seed, t))
    data = bench_summary(BenchResult(BenchSettings(scenarios=("long_part",)), tuple(records), 99.0), MACHINE)
    ratios = data["ratios"]["long_part"]
    assert ratios["no-spatial/full"]["time"] == {"value": pytest.approx(10.0), "bound": "exact"}
    assert ratios["full/no-spatial"]["time"]["value"] == pytest.approx(0.1)
    assert ratios["baseline/full"]["time"] == {"value": pytest.approx(15.0), "bound": "lower"}
    assert ratios["no-spatial/full"]["planner_calls"]["value"] == pytest.approx(1.0)
    assert ratios["no-spatial/full"]["cpu"] == {"value": pytest.approx(10.0), "bound": "exact"}
    assert data["scenarios"]["long_part"]["baseline"]["cpu_s_max"] == 150.0
    text = markdown(data)
    assert (
        "| long_part | no-spatial | R · C | 20.00 (10.00–30.00) | 10.0× | 10.00 (5.00–15.00) | 10.0× |"
        in text
    )
    assert (
        "| long_part | baseline | · · · | ≥ 30.00 (20.00–300.00) | ≥ 15.0× | 15.00 (10.00–150.00) | ≥ 15.0× |"
        in text
    )
    assert "| 2 / 3 |" in text  # the baseline's valid plans


def test_the_paper_table_keeps_its_three_modes_beside_the_ablation() -> None:
    """Table II against the paper has full, oracle and baseline columns whatever else ran."""
    records = list(_result().records) + [_run("long_part", "no-rules", s, 3.0) for s in range(3)]
    data = bench_summary(BenchResult(BenchSettings(scenarios=("long_part",)), tuple(records), 9.0), MACHINE)
    row = next(line for line in markdown(data).splitlines() if line.startswith("| long_part | Task 1 |"))
    assert row.count("|") == 12 and "100% / 100% / 100% |" in row


def test_first_and_final_plans_are_reported_against_their_lower_bounds() -> None:
    """Full mode's first and final execution times, each over its lower bound: medians and the worst."""
    data = bench_summary(_result(), MACHINE)
    full = data["scenarios"]["long_part"]["full"]
    assert full["first_cost_s_median"] == 13.0 and full["cost_s_median"] == 11.0
    assert full["bound_ratio_median"] == pytest.approx(2.2) and full["bound_ratio_max"] == pytest.approx(2.4)
    assert full["first_bound_ratio_median"] == pytest.approx(2.6)
    assert data["runs"][0]["bound_ratio"] == pytest.approx(2.0)
    assert "| long_part | 13.00 | 2.60 (2.80) | 11.00 | 2.20 (2.40) | 5.00 |" in markdown(data)
