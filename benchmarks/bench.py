"""The paper's Table II with its ablation (every mode) and the scaling benchmark: the harness of ``bmmplan bench``.

Runs the same :func:`bmmplan.bench.suite.run_suite` as the command, writes
``bench.json``, ``bench.md`` and ``bench.png`` into ``--out`` and prints a short
table or, with ``--json``, the whole ``bench.json`` object.

    python benchmarks/bench.py [--scenarios a,b] [--seeds 3] [--out DIR] [--time-limit 60]
        [--baseline-time-limit 300] [--scaling 4,8,16,32,64] [--no-table] [--no-capmap] [--json]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from bmmplan.bench.report import scaling_table, table_ii
from bmmplan.bench.runner import BenchSettings
from bmmplan.bench.scaling_run import ScalingSettings
from bmmplan.bench.suite import run_suite


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", default="", help="comma-separated built-in scenarios (default: all)")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--out", type=Path, default=Path("bmmplan-bench"))
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--baseline-time-limit", type=float, default=300.0)
    parser.add_argument("--scaling", default="", help="task counts, e.g. 4,8,16,32,64")
    parser.add_argument("--scaling-time-limit", type=float, default=600.0)
    parser.add_argument("--no-table", action="store_true")
    parser.add_argument("--no-capmap", action="store_true")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    table = None
    if not args.no_table:
        table = BenchSettings(
            scenarios=tuple(s for s in args.scenarios.split(",") if s),
            seeds=args.seeds,
            time_limit=args.time_limit,
            baseline_time_limit=args.baseline_time_limit,
            use_capability_map=not args.no_capmap,
        )
    sizes = tuple(int(n) for n in args.scaling.split(",") if n)
    scaling = (
        ScalingSettings(
            sizes=sizes, time_limit=args.scaling_time_limit, use_capability_map=not args.no_capmap
        )
        if sizes
        else None
    )
    data = run_suite(table, scaling, args.out)
    if args.json:
        print(json.dumps(data, indent=1))
        return
    if data["scenarios"]:
        print(table_ii(data))
    if "scaling" in data:
        print(scaling_table(data["scaling"]))
    print(f"report in {args.out}/: bench.json, bench.md, bench.png")


if __name__ == "__main__":
    main()
