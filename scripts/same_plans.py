"""Solve the built-in scenarios over several seeds and compare the trajectories with an earlier run.

A restructuring that keeps behaviour keeps every plan: this script runs
``bmmplan solve NAME --seed S --no-viz --out OUT/NAME-sS`` for each scenario and
seed, then, given ``--reference REF`` (the ``OUT`` of an earlier run), compares
each ``trajectory.csv`` with the reference's byte for byte and lists the ones
that differ. ``solution.json`` is not compared: it records run times.

Usage: ``python scripts/same_plans.py OUT [--reference REF] [--seeds 0 1 2 3 4] [--scenarios ...]``.
Exit status 1 when a run failed or a trajectory differs from the reference.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

SCENARIOS = ("attach_board", "long_part", "rod_from_box", "box_assembly")


def solve(name: str, seed: int, out: Path) -> bool:
    """Run one solve into ``out``; True when it wrote a trajectory."""
    command = [sys.executable, "-c", "from bmmplan.cli import main; main()"]
    command += ["solve", name, "--seed", str(seed), "--no-viz", "--out", str(out)]
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        print(f"{out.name}: exit {done.returncode}\n{done.stdout[-2000:]}{done.stderr[-2000:]}")
    return (out / "trajectory.csv").is_file()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="where each run's outputs go (OUT/NAME-sSEED)")
    parser.add_argument("--reference", type=Path, help="an earlier run's OUT to compare with")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--scenarios", nargs="+", default=list(SCENARIOS))
    args = parser.parse_args()

    failed, differ, same = [], [], 0
    for name in args.scenarios:
        for seed in args.seeds:
            run = f"{name}-s{seed}"
            if not solve(name, seed, args.out / run):
                failed.append(run)
                continue
            if args.reference is None:
                continue
            ours = (args.out / run / "trajectory.csv").read_bytes()
            theirs = args.reference / run / "trajectory.csv"
            if theirs.is_file() and theirs.read_bytes() == ours:
                same += 1
            else:
                differ.append(run)
    total = len(args.scenarios) * len(args.seeds)
    print(f"{total} runs, {len(failed)} without a trajectory: {', '.join(failed) or '-'}")
    if args.reference is not None:
        print(f"same trajectory as {args.reference}: {same} of {total}; differ: {', '.join(differ) or '-'}")
    return 1 if failed or differ else 0


if __name__ == "__main__":
    sys.exit(main())
