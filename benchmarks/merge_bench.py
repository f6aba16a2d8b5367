"""Merge the runs of several ``bench.json`` files (benchmarks run side by side) into one report.

Each input keeps its own runs; the merged ``bench.json``, ``bench.md`` and
``bench.png`` summarise them all as one benchmark would (the settings of the
first input, its scenarios joined; the machine facts of each input kept under
``machine_parts``). The inputs must share their time limits; their seeds may differ (``--first-seed``).

    python benchmarks/merge_bench.py OUT_DIR IN_DIR [IN_DIR ...]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path
from typing import Any

from bmmplan.bench.report import write_report
from bmmplan.bench.runner import BenchResult, BenchSettings, Outcome, RunRecord
from bmmplan.bench.summary import bench_summary
from bmmplan.search_setup import Mode


def record(run: dict[str, Any]) -> RunRecord:
    """One run of a ``bench.json``, back as a record."""
    # keys a record computes (its bound ratios) are written with its fields; keep the fields
    names = {f.name for f in dataclasses.fields(RunRecord)}
    fields = {k: v for k, v in run.items() if k in names}
    fields["outcome"] = Outcome(run["outcome"])
    fields["assignment"] = tuple(sorted(run["assignment"].items()))
    fields["violations"] = tuple(run["violations"])
    return RunRecord(**fields)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("inputs", type=Path, nargs="+")
    args = parser.parse_args()
    parts = [json.loads((d / "bench.json").read_text()) for d in args.inputs]
    first = parts[0]["settings"]
    for p in parts[1:]:
        if any(p["settings"][k] != first[k] for k in ("time_limit", "baseline_time_limit")):
            raise SystemExit(f"merge_bench: {p['settings']} differs from {first} in its time limits")
    records = tuple(record(r) for p in parts for r in p["runs"])
    names = tuple(dict.fromkeys(r.scenario for r in records))
    seeds = sorted({r.seed for r in records})
    settings = BenchSettings(
        scenarios=names,
        seeds=len(seeds),
        first_seed=seeds[0],
        time_limit=first["time_limit"],
        baseline_time_limit=first["baseline_time_limit"],
        use_capability_map=first["use_capability_map"],
        modes=tuple(Mode(m) for m in first["modes"]),
    )
    result = BenchResult(settings, records, sum(p["wall_s"] for p in parts))
    data = bench_summary(result, parts[0]["machine"])
    data["machine_parts"] = [p["machine"] for p in parts]
    data["partial"] = any(p.get("partial", False) for p in parts)
    args.out.mkdir(parents=True, exist_ok=True)
    for path in write_report(data, args.out):
        print(path)


if __name__ == "__main__":
    main()
