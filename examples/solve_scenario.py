"""Solve a built-in scenario through the library API and print the plan.

    python examples/solve_scenario.py [--scenario attach_board] [--out DIR] [--headless]

``--headless`` skips the views (schedule.png, replay.html, tree.html).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import bmmplan


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="attach_board", choices=bmmplan.scenario_names())
    parser.add_argument("--out", type=Path, default=Path("bmmplan-out"))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--headless", action="store_true", help="write no views")
    args = parser.parse_args(argv)

    problem = bmmplan.load_problem(bmmplan.scenario_path(args.scenario))
    robot = bmmplan.Robot.builtin(problem.robot)
    result = bmmplan.solve(problem, bmmplan.SearchSettings(seed=args.seed), robot=robot)
    if result.plan is None:
        print(f"no plan ({result.status.value}):")
        for line in result.report.lines() if result.report else []:
            print("  " + line)
        return 1
    print(f"{problem.name}: plan of {result.plan.cost:.1f} s found in {result.first_plan_s:.1f} s")
    if result.bound is not None:  # no plan with these key frames can be faster
        print(f"  lower bound {result.bound.value:.1f} s ({result.bound.ratio(result.plan.cost):.2f}x)")
    for record in result.plan.schedule:
        print(f"  {record.task:14s} {record.agents:16s} {record.start:6.1f} - {record.end:6.1f} s")
    data = bmmplan.solution_dict(result, problem, robot, "full", args.seed)
    paths = bmmplan.write_solution(data, args.out)
    if not args.headless:
        from bmmplan.viz import write_views

        paths += write_views(data, problem, robot, args.out)
    print("wrote " + ", ".join(str(p) for p in paths))
    return 0


if __name__ == "__main__":
    sys.exit(main())
