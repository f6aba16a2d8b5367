"""First plans of the built-in scenarios: execution time and search time, one JSON line per run.

Solves each scenario for each seed with the first plan only (no improvement)
and prints ``{code, scenario, seed, cost, first_s, first_cpu}``. To compare two
versions of the code under the same machine load, run them in turn, one
scenario and seed at a time (the older one from an exported tree on
``PYTHONPATH``), as BENCHMARKS.md's issue-20 section did:

    python benchmarks/first_plans.py --scenario long_part --seed 0 --label new
"""

from __future__ import annotations

import argparse
import json

import bmmplan
from bmmplan.search import TwoLayerSearch
from bmmplan.search_setup import SearchSettings


def main(argv: list[str] | None = None) -> int:
    """Solve the scenario and seeds asked for; one JSON line each."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", action="append", help="a built-in scenario (default: all)")
    parser.add_argument("--seed", type=int, action="append", help="a seed (default: 0-4)")
    parser.add_argument("--label", default="", help="a name for this version of the code")
    parser.add_argument("--time-limit", type=float, default=60.0)
    args = parser.parse_args(argv)
    robot = bmmplan.Robot.builtin()
    for name in args.scenario or bmmplan.scenario_names():
        problem = bmmplan.load_problem(bmmplan.scenario_path(name))
        for seed in args.seed or range(5):
            settings = SearchSettings(seed=seed, time_limit=args.time_limit, improve_time=0.0)
            r = TwoLayerSearch(problem, robot, settings).run()
            row = {
                "code": args.label,
                "scenario": name,
                "seed": seed,
                "cost": r.plan.cost if r.plan else None,
                "first_s": r.first_plan_s,
                "first_cpu": r.first_plan_cpu_s,
            }
            print(json.dumps(row), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
