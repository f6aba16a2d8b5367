"""The scaling benchmark over several seeds: one JSON object per seed, then medians.

``bmmplan bench --scaling`` runs one seed; the time to a first plan varies from seed
to seed (a hard point-to-point query, a backtrack), so this runs seeds 0..N-1 of the
same sizes, each size in a fresh process, and prints every point and the median
time, planner calls and peak memory per size::

    python benchmarks/scaling_seeds.py --seeds 3 --sizes 4,8,16,32,64 --out DIR
"""

from __future__ import annotations

import argparse
import json
import statistics
from dataclasses import asdict
from pathlib import Path

from bmmplan.bench.scaling_run import ScalingSettings, growth_exponent, run_scaling


def main() -> None:
    """Run the sizes for every seed and write ``DIR/scaling_seeds.json``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--sizes", default="4,8,16,32,64")
    parser.add_argument("--time-limit", type=float, default=600.0)
    parser.add_argument("--out", type=Path, default=Path("bmmplan-scaling"))
    args = parser.parse_args()
    sizes = tuple(int(s) for s in args.sizes.split(","))
    runs = []
    for seed in range(args.seeds):
        settings = ScalingSettings(sizes=sizes, seed=seed, time_limit=args.time_limit)
        runs.append(
            run_scaling(settings, lambda p, s=seed: print(json.dumps({"seed": s, **asdict(p)}), flush=True))
        )
    medians = {}
    for k, n in enumerate(sizes):
        pts = [r["points"][k] for r in runs if len(r["points"]) > k]
        medians[n] = {
            key: statistics.median(p[key] for p in pts)
            for key in ("time_s", "planner_calls", "ik_calls", "rss_peak_mb")
        }
        medians[n]["solved"] = sum(bool(p["solved"]) for p in pts) / len(pts)
        medians[n]["time_per_task_s"] = statistics.median(p["time_s"] / n for p in pts)
    exponent = growth_exponent(list(sizes), [medians[n]["time_s"] for n in sizes])
    out = {"sizes": sizes, "seeds": args.seeds, "runs": runs, "median": medians, "time_exponent": exponent}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "scaling_seeds.json").write_text(json.dumps(out, indent=2))
    print(json.dumps({"median": medians, "time_exponent": exponent}, indent=2))


if __name__ == "__main__":
    main()
