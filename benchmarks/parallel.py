"""Sequential vs parallel execution time of the same plan, per built-in scenario and seed.

Each run solves with the default (parallel) layout; the plan records the time of
its own motion laid end to end, so both numbers describe one plan. Each plan is
checked with the independent validator.

    nice -n 10 .venv/bin/python benchmarks/parallel.py --seeds 3 --out benchmarks/results/parallel.json
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

from bmmplan.api import solve
from bmmplan.problem.loading import load_problem
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_names, scenario_path
from bmmplan.search_setup import SearchSettings
from bmmplan.solution import solution_dict
from bmmplan.validation import validate


def main() -> None:
    """Run every scenario over the seeds; write the rows and print a Markdown table."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--scenarios", default=",".join(scenario_names()))
    parser.add_argument("--time-limit", type=float, default=120.0)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    robot = Robot.builtin()
    rows = []
    for name in args.scenarios.split(","):
        problem = load_problem(scenario_path(name))
        for seed in range(args.seeds):
            result = solve(problem, SearchSettings(seed=seed, time_limit=args.time_limit), robot=robot)
            row: dict[str, object] = {"scenario": name, "seed": seed, "solved": result.plan is not None}
            if result.plan is not None:
                report = validate(solution_dict(result, problem, robot, "full", seed), problem, robot=robot)
                plan = result.plan
                row.update(
                    parallel_s=plan.cost,
                    sequential_s=plan.sequential_time,
                    ratio=plan.sequential_time / plan.cost,
                    valid=report.valid,
                )
            rows.append(row)
            print(row, flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(rows, indent=1))
    print("| scenario | solved | sequential [s] (median) | parallel [s] (median) | ratio (median, range) |")
    print("| --- | --- | --- | --- | --- |")
    for name in args.scenarios.split(","):
        mine = [r for r in rows if r["scenario"] == name and r["solved"]]
        if not mine:
            print(f"| {name} | 0/{args.seeds} | | | |")
            continue
        ratios = [float(r["ratio"]) for r in mine]  # type: ignore[arg-type]
        print(
            f"| {name} | {len(mine)}/{args.seeds} | {statistics.median(float(r['sequential_s']) for r in mine):.2f} "  # type: ignore[arg-type]
            f"| {statistics.median(float(r['parallel_s']) for r in mine):.2f} "  # type: ignore[arg-type]
            f"| {statistics.median(ratios):.2f} ({min(ratios):.2f}-{max(ratios):.2f}) |"
        )


if __name__ == "__main__":
    main()
