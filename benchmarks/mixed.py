"""Mixed networks: solve rate and time of full mode on generated networks of 8, 16 and 32 tasks.

Each network comes from :func:`bmmplan.bench.scaling_mixed.mixed_problem` (every
motion kind and relation over several work areas, the layout from the seed); the
search runs with seed 0 and the per-run limit, and every plan is checked by the
validator (a plan that fails it counts as not solved). Runs go seed by seed, every
size for each seed, and each run is appended to ``DIR/mixed.jsonl`` as it ends, so
that a run cut short still leaves every size measured on the seeds it reached::

    nice -n 10 python benchmarks/mixed.py --sizes 8,16,32 --seeds 20 --time-limit 60 --out DIR
    nice -n 10 python benchmarks/mixed.py --counts ...     # planners on budgets in checks only
    python benchmarks/mixed.py --summary DIR/mixed.jsonl     # the table of a (partial) run
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections import Counter
from pathlib import Path
from typing import Any

from bmmplan.api import solve
from bmmplan.bench.scaling_mixed import MixedSettings, mixed_problem
from bmmplan.robot.robot import Robot
from bmmplan.search_result import ProgressEvent
from bmmplan.search_setup import SearchSettings
from bmmplan.solution import solution_dict
from bmmplan.validation import validate
from invariance import count_budgets  # benchmarks/invariance.py, beside this script


def run_one(robot: Robot, tasks: int, seed: int, limit: float, counts: bool = False) -> dict[str, Any]:
    """One generated network solved and validated (``counts``: planners on budgets in checks only)."""
    problem = mixed_problem(MixedSettings(tasks=tasks, seed=seed))
    t0 = time.perf_counter()
    settings = count_budgets(0, limit) if counts else SearchSettings(seed=0, time_limit=limit)
    reached = {"branch": -1, "motion": -1}

    def progress(event: ProgressEvent) -> None:
        if event.kind in reached:
            reached[event.kind] = max(reached[event.kind], event.window)

    result = solve(problem, settings, robot=robot, progress=progress)
    stats = result.stats
    row: dict[str, Any] = {
        "tasks": tasks,
        "seed": seed,
        "status": result.status.value,
        "time_s": result.first_plan_s if result.plan is not None else result.elapsed_s,
        "search_s": result.elapsed_s,
        "cpu_s": result.first_plan_cpu_s if result.plan is not None else result.cpu_s,
        "wall_s": time.perf_counter() - t0,
        "planner_calls": stats.get("planner_calls"),
        "windows": len(result.windows),
        # the deepest window assigned and the deepest whose motion was planned (1-based; 0: none)
        "deepest_branch": reached["branch"] + 1,
        "deepest_motion": reached["motion"] + 1,
        "time_by_phase_s": stats.get("time_by_phase_s"),
        "trees_built": stats.get("trees_built"),
        "nodes_pruned": stats.get("nodes_pruned"),
        "restarts": stats.get("restarts"),
        "p2p_failed": stats.get("p2p_failed"),
        "p2p_widened": stats.get("p2p_widened"),
    }
    if result.plan is None:
        lines = result.report.lines() if result.report else []
        row.update(solved=False, valid=False, report=lines[:40])
        row["last_motion_failure"] = result.report.last_motion_failure if result.report else ""
        return row
    report = validate(solution_dict(result, problem, robot, "full", 0), problem, robot=robot)
    row.update(
        solved=report.valid,
        valid=report.valid,
        cost_s=result.plan.cost,
        violations=[str(v) for v in report.violations][:10],
    )
    return row


def summary(rows: list[dict[str, Any]]) -> str:
    """The Markdown table of solve rate and time per size (unsolved runs count at the limit)."""
    out = [
        "| tasks | seeds | solved | time to first plan [s], median (min-max) | CPU [s], median | "
        "execution [s], median | not solved: why |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for n in sorted({r["tasks"] for r in rows}):
        mine = [r for r in rows if r["tasks"] == n]
        ok = [r for r in mine if r["solved"]]
        times = [r["time_s"] for r in mine]
        why = Counter(_why(r) for r in mine if not r["solved"])
        cost = f"{statistics.median(r['cost_s'] for r in ok):.1f}" if ok else "—"
        cpu = statistics.median(r["cpu_s"] for r in mine)
        out.append(
            f"| {n} | {len(mine)} | {len(ok)} / {len(mine)} | {statistics.median(times):.1f} "
            f"({min(times):.1f}-{max(times):.1f}) | {cpu:.1f} | {cost} | "
            + (", ".join(f"{k}: {v}" for k, v in why.most_common()) or "—")
            + " |"
        )
    return "\n".join(out)


def _why(row: dict[str, Any]) -> str:
    if row.get("valid") is False and "cost_s" in row:
        return "plan invalid"
    if row["status"] == "timeout":
        return "time limit"
    causes = [line for line in row.get("report", []) if line.startswith("cause:")]
    return "pre-check" if causes else row["status"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="8,16,32")
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--out", type=Path, default=Path("bmmplan-mixed"))
    parser.add_argument(
        "--summary", type=Path, nargs="+", help="print the table of mixed.jsonl files and stop"
    )
    parser.add_argument(
        "--counts", action="store_true", help="budgets in checks only, no time backstops (load-proof)"
    )
    args = parser.parse_args()
    if args.summary:
        rows = [json.loads(line) for f in args.summary for line in f.read_text().splitlines() if line.strip()]
        print(summary(rows))
        return
    robot = Robot.builtin()
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "mixed.jsonl"
    rows = []
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        for n in (int(s) for s in args.sizes.split(",")):
            row = run_one(robot, n, seed, args.time_limit, args.counts)
            rows.append(row)
            with path.open("a") as f:
                f.write(json.dumps(row) + "\n")
            print(
                json.dumps({k: row[k] for k in ("tasks", "seed", "status", "solved", "time_s")}), flush=True
            )
    print(summary(rows))


if __name__ == "__main__":
    main()
