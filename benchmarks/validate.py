"""Benchmark of ``bmmplan validate``: time to validate a plan, in total and per family of checks.

Validates SOLUTION (default: a fresh attach_board plan, solved first into a
temporary folder) ``--repeats`` times and prints medians (these machines are
noisy), as a table or, with ``--json``, one JSON object.

    python benchmarks/validate.py [SOLUTION] [--repeats 5] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
from pathlib import Path
from typing import Any

from bmmplan.robot.robot import Robot
from bmmplan.validation import ValidationReport, validate
from bmmplan.validation.plan_file import read_solution
from bmmplan.validation.resolve import resolve_problem


def solve_sample(out: Path) -> Path:
    """Solve attach_board with the default settings into ``out``; the solution.json path."""
    from typer.testing import CliRunner

    from bmmplan.cli import app

    result = CliRunner().invoke(app, ["solve", "--no-viz", "--out", str(out), "attach_board"])
    if result.exit_code != 0:
        raise SystemExit(f"bmmplan solve failed ({result.exit_code}):\n{result.output}")
    return out / "solution.json"


def measure(path: Path, repeats: int) -> dict[str, Any]:
    """Validate ``path`` ``repeats`` times (problem and robot loaded once); medians and counts."""
    problem = resolve_problem(read_solution(path))
    robot = Robot.builtin(problem.robot)
    reports: list[ValidationReport] = [validate(path, problem, robot=robot) for _ in range(repeats)]
    first = reports[0]
    families = {
        f.family: statistics.median(r.families[i].elapsed_s for r in reports)
        for i, f in enumerate(first.families)
    }
    collide = families["collisions"]
    return {
        "solution": str(path),
        "valid": first.valid,
        "violations": len(first.violations),
        "samples": first.samples,
        "configurations_checked": first.configurations_checked,
        "total_s": statistics.median(r.elapsed_s for r in reports),
        "families_s": families,
        "per_configuration_us": 1e6 * collide / max(first.configurations_checked, 1),
        "repeats": repeats,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("solution", nargs="?", type=Path)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = args.solution or solve_sample(Path(tmp))
        result = measure(path, args.repeats)
    if args.json:
        print(json.dumps(result, indent=1))
        return
    print(
        f"{result['solution']}: {'valid' if result['valid'] else 'invalid'} ({result['violations']} violations)"
    )
    print(
        f"  samples {result['samples']}, configurations collision-checked {result['configurations_checked']}"
    )
    print(f"  total {result['total_s']:.3f} s (median of {result['repeats']})")
    for name, seconds in result["families_s"].items():
        print(f"    {name:<11} {seconds:.4f} s")
    print(f"  collision check per configuration {result['per_configuration_us']:.1f} us")


if __name__ == "__main__":
    main()
