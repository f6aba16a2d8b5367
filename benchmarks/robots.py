"""The PR2 (from its own URDF, meshes and SRDF) against bmm17 on the same jobs.

Each problem of ``examples/pr2`` named below is solved as it is (PR2) and with
its ``robot`` field removed (the built-in bmm17: the same scene, objects, grasps
and tasks), seeds 0..N-1, in this process, one search after another. Per run it
records the search's time to its first plan (wall, on the search's own clock,
and CPU), whether a plan was found and whether the validator accepts it.

    python benchmarks/robots.py --seeds 5 --out benchmarks/results/robots

Needs ``bmmplan[examples]`` (example-robot-data). Writes ``robots.json`` and
prints medians and the PR2/bmm17 ratio per problem.
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path
from typing import Any

import yaml

from bmmplan.api import robot_for, solve
from bmmplan.problem.loading import load_problem, problem_from_dict
from bmmplan.problem.model import Problem
from bmmplan.search_setup import SearchSettings
from bmmplan.solution import solution_dict
from bmmplan.validation import validate

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "pr2"
PROBLEMS = ("board_between_tables", "two_planks_between_tables", "board_on_wall", "tray_carry")


def variants(name: str) -> dict[str, Problem]:
    """The problem on the PR2 (as written) and on bmm17 (its ``robot`` field removed)."""
    path = EXAMPLES / f"{name}.yaml"
    raw = yaml.safe_load(path.read_text())
    raw.pop("robot")
    return {"pr2": load_problem(path), "bmm17": problem_from_dict(raw, str(path))}


def run_one(problem: Problem, seed: int, time_limit: float) -> dict[str, Any]:
    """One search and the validation of its plan."""
    robot = robot_for(problem)
    result = solve(problem, SearchSettings(seed=seed, time_limit=time_limit), robot=robot)
    valid = None
    if result.plan is not None:
        valid = validate(solution_dict(result, problem, robot, "full", seed), problem, robot=robot).valid
    return {
        "seed": seed,
        "solved": result.plan is not None,
        "valid": valid,
        "first_plan_s": result.first_plan_s,
        "first_plan_cpu_s": result.first_plan_cpu_s,
        "search_s": result.elapsed_s,
        "execution_time_s": result.plan.cost if result.plan else None,
        "assignment": result.plan.assignment() if result.plan else None,
    }


def _median(rows: list[dict[str, Any]], key: str) -> str:
    values = [r[key] for r in rows if r[key] is not None]
    return f"{statistics.median(values):.2f}" if values else "-"


def main() -> None:
    """Run every problem on both robots and print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--time-limit", type=float, default=120.0)
    ap.add_argument("--problems", default=",".join(PROBLEMS))
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results/robots"))
    args = ap.parse_args()
    records: list[dict[str, Any]] = []
    for name in args.problems.split(","):
        for robot_name, problem in variants(name).items():
            for seed in range(args.seeds):
                rec = {"problem": name, "robot": robot_name, **run_one(problem, seed, args.time_limit)}
                records.append(rec)
                print(json.dumps(rec), flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "robots.json").write_text(json.dumps(records, indent=1))
    print("| problem | robot | solved | valid | first plan, wall [s] | first plan, CPU [s] |")
    print("|---|---|---:|---:|---:|---:|")
    for name in args.problems.split(","):
        for robot_name in ("pr2", "bmm17"):
            rows = [r for r in records if r["problem"] == name and r["robot"] == robot_name]
            print(
                f"| {name} | {robot_name} | {sum(r['solved'] for r in rows)}/{len(rows)} "
                f"| {sum(bool(r['valid']) for r in rows)} | {_median(rows, 'first_plan_s')} "
                f"| {_median(rows, 'first_plan_cpu_s')} |"
            )


if __name__ == "__main__":
    main()
