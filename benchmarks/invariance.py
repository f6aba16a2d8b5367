"""Invariance: a built-in scenario moved by rigid floor transforms solves with the same execution time.

For each scenario, seed and transform (a rotation about z and a shift of a few
metres, drawn from a seed), the original and the moved problem are solved with the
same settings and seed, each plan is checked by the validator, and the ratio of
execution times (moved / original) is written as JSON.

    python benchmarks/invariance.py --scenarios attach_board,rod_from_box --seeds 3 --moves 2 --out F.json
    python benchmarks/invariance.py --counts ...    # budgets in checks only: the same on a busy machine
"""

from __future__ import annotations

import argparse
import dataclasses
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

#: attach_board turned a quarter turn and shifted: the robot then works facing yaw ~ +-pi
QUARTER_TURN = FloorTransform(math.pi / 2, 3.0, -2.0)


def count_budgets(seed: int, limit: float) -> SearchSettings:
    """Settings whose planners stop on their budgets in collision checks and IK iterations
    only: the time backstops (3 s per agent for a transit, 1 s for a followed path) far
    above them, so that the same problem gives the same plan however busy the machine is."""
    base = SearchSettings(seed=seed, time_limit=limit)
    motion = dataclasses.replace(base.motion, p2p=dataclasses.replace(base.motion.p2p, time_per_agent=60.0))
    constrained = dataclasses.replace(base.spatial.constrained, time_per_agent=60.0)
    spatial = dataclasses.replace(base.spatial, constrained=constrained)
    return dataclasses.replace(base, motion=motion, spatial=spatial)


def _run(problem, robot: Robot, seed: int, limit: float, counts: bool) -> dict:
    settings = count_budgets(seed, limit) if counts else SearchSettings(seed=seed, time_limit=limit)
    result = solve(problem, settings, robot=robot)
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
    parser.add_argument(
        "--quarter-turn", action="store_true", help="also the move of issue 18: 90 degrees, (3, -2) m"
    )
    parser.add_argument(
        "--counts", action="store_true", help="budgets in checks only, no time backstops (load-proof)"
    )
    args = parser.parse_args()
    robot = Robot.builtin()
    rng = np.random.default_rng(2026)
    rows = []
    for name in args.scenarios.split(","):
        problem = load_problem(scenario_path(name))
        moves = [QUARTER_TURN] if args.quarter_turn else []
        moves += [
            FloorTransform(float(rng.uniform(-math.pi, math.pi)), *map(float, rng.uniform(-4.0, 4.0, 2)))
            for _ in range(args.moves)
        ]
        for seed in range(args.seeds):
            original = _run(problem, robot, seed, args.time_limit, args.counts)
            for move in moves:
                moved = _run(moved_problem(problem, move), robot, seed, args.time_limit, args.counts)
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
