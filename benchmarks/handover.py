"""Benchmark of hand-overs and planned two-arm carries: solved, valid, search and execution time.

Solves the built-in ``handover_tool`` scenario and the test problem of a 1.0 m
board carried with both arms from a 1.30 m cabinet to a table
(``tests/assignment/data/board_cabinet_to_table.yaml``) for seeds 0..N-1 in full
mode, checks every plan with the independent validator, and prints one JSON
line per run, then the medians (these machines are noisy: compare ratios within
one run).

    python benchmarks/handover.py [--seeds 5] [--time-limit 60] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path
from typing import Any

from bmmplan.api import solve
from bmmplan.problem.loading import load_problem
from bmmplan.problem.model import Problem
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_path
from bmmplan.search_setup import SearchSettings
from bmmplan.solution import solution_dict
from bmmplan.validation import validate

BOARD = Path(__file__).resolve().parents[1] / "tests" / "assignment" / "data" / "board_cabinet_to_table.yaml"


def run(name: str, problem: Problem, robot: Robot, seed: int, time_limit: float) -> dict[str, Any]:
    """One solve: whether it solved with a valid plan, the search's times and the plan's execution time."""
    result = solve(problem, SearchSettings(seed=seed, time_limit=time_limit), robot=robot)
    valid = (
        result.plan is not None
        and validate(solution_dict(result, problem, robot, "full", seed), problem, robot=robot).valid
    )
    return {
        "problem": name,
        "seed": seed,
        "solved": result.plan is not None,
        "valid": valid,
        "first_plan_s": result.first_plan_s,
        "first_plan_cpu_s": result.first_plan_cpu_s,
        "search_s": result.elapsed_s,
        "execution_s": result.plan.cost if result.plan is not None else None,
        "planner_calls": result.stats["planner_calls"],
    }


def medians(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Per problem: runs solved with a valid plan, and the medians of the valid runs."""
    out: dict[str, Any] = {}
    for name in dict.fromkeys(r["problem"] for r in rows):
        ok = [r for r in rows if r["problem"] == name and r["valid"]]
        summary: dict[str, Any] = {"valid": f"{len(ok)}/{sum(r['problem'] == name for r in rows)}"}
        for key in ("first_plan_s", "first_plan_cpu_s", "execution_s", "planner_calls"):
            summary[key] = statistics.median(r[key] for r in ok) if ok else None
        out[name] = summary
    return out


def main() -> None:
    """Parse the arguments, run every problem and seed, print and optionally write the results."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--json", type=Path, default=None, help="write runs and medians here")
    args = parser.parse_args()
    robot = Robot.builtin()
    problems = {
        "handover_tool": load_problem(scenario_path("handover_tool")),
        "board_cabinet_to_table": load_problem(BOARD),
    }
    rows = []
    for name, problem in problems.items():
        for seed in range(args.seeds):
            rows.append(run(name, problem, robot, seed, args.time_limit))
            print(json.dumps(rows[-1]), flush=True)
    summary = medians(rows)
    print(json.dumps(summary, indent=1))
    if args.json is not None:
        args.json.write_text(json.dumps({"runs": rows, "medians": summary}, indent=1) + "\n")


if __name__ == "__main__":
    main()
