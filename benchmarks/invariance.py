"""Invariance: a built-in scenario moved by rigid floor transforms solves with the same execution time.

For each scenario, seed and transform (a rotation about z and a shift of a few
metres, drawn from a seed), the original and the moved problem are solved with the
same settings and seed, each plan is checked by the validator, and the ratio of
execution times (moved / original) is written as JSON.

    python benchmarks/invariance.py --scenarios attach_board,rod_from_box --seeds 3 --moves 2 --out F.json
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
from pathlib import Path

import numpy as np

from bmmplan.api import solve
from bmmplan.problem.loading import load_problem
from bmmplan.problem.transform import FloorTransform, moved_problem
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_path
from bmmplan.search_setup import SearchSettings
from bmmplan.solution import solution_dict
from bmmplan.validation import validate


def _run(problem, robot: Robot, seed: int, limit: float) -> dict:
    result = solve(problem, SearchSettings(seed=seed, time_limit=limit), robot=robot)
    if result.plan is None:
        return {"solved": False, "valid": False, "cost_s": None, "time_s": result.elapsed_s}
    report = validate(solution_dict(result, problem, robot, "full", seed), problem, robot=robot)
    yaw = result.plan.trajectory.positions[:, robot.indices(Agent.BASE)[2]]
    return {
        "solved": True,
        "valid": report.valid,
        "cost_s": result.plan.cost,
        "time_s": result.elapsed_s,
        "yaw_travel_rad": float(np.abs(np.diff(yaw)).sum()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", default="attach_board,rod_from_box")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--moves", type=int, default=2, help="transforms per scenario")
    parser.add_argument("--time-limit", type=float, default=120.0)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    robot = Robot.builtin()
    rng = np.random.default_rng(2026)
    rows = []
    for name in args.scenarios.split(","):
        problem = load_problem(scenario_path(name))
        moves = [
            FloorTransform(float(rng.uniform(-math.pi, math.pi)), *map(float, rng.uniform(-4.0, 4.0, 2)))
            for _ in range(args.moves)
        ]
        for seed in range(args.seeds):
            original = _run(problem, robot, seed, args.time_limit)
            for move in moves:
                moved = _run(moved_problem(problem, move), robot, seed, args.time_limit)
                ratio = (
                    moved["cost_s"] / original["cost_s"] if moved["solved"] and original["solved"] else None
                )
                rows.append(
                    {
                        "scenario": name,
                        "seed": seed,
                        "move": [move.yaw, move.dx, move.dy],
                        "original": original,
                        "moved": moved,
                        "ratio": ratio,
                    }
                )
                print(name, seed, move, original.get("cost_s"), moved.get("cost_s"), ratio, flush=True)
    ratios = [r["ratio"] for r in rows if r["ratio"] is not None]
    summary = {
        "runs": len(rows),
        "solved_both": len(ratios),
        "median_ratio": statistics.median(ratios) if ratios else None,
        "min_ratio": min(ratios, default=None),
        "max_ratio": max(ratios, default=None),
        "within_10_percent": sum(abs(r - 1.0) <= 0.10 for r in ratios),
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"summary": summary, "rows": rows}, indent=1))
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
