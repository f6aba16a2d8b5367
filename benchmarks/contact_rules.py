"""Every plan of the built-in scenarios against the validator's contact rules.

For each scenario, seed and mode, ``bmmplan solve`` runs in a subprocess and its
plan is checked by ``bmmplan.validation.validate`` in this process. With
``--other-src DIR`` the solve runs from another checkout's ``src`` (an older
commit, say) while the validation stays this one's, so that older plans are
judged by the current rules, side by side with the current planner's.

    python benchmarks/contact_rules.py --seeds 10 --modes full,oracle,baseline --out DIR
    python benchmarks/contact_rules.py --seeds 5 --other-src OLD/src --out DIR

Writes ``contact_rules.json`` (one record per run) and prints a table: plans
found, plans valid, median execution time and median time to the first plan.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from bmmplan.validation import validate
from bmmplan.validation.resolve import load_problem_spec

SCENARIOS = ("attach_board", "long_part", "rod_from_box", "box_assembly")


def run_one(name: str, seed: int, mode: str, src: str | None, time_limit: float) -> dict[str, Any]:
    """One solve in a subprocess (from ``src`` when given) and its plan validated here."""
    env = dict(os.environ)
    if src:
        env["PYTHONPATH"] = src
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-c", "from bmmplan.cli import main; main()", "solve", name]
        cmd += [
            "--seed",
            str(seed),
            "--mode",
            mode,
            "--no-viz",
            "--out",
            out,
            "--time-limit",
            str(time_limit),
        ]
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
        path = Path(out) / "solution.json"
        record: dict[str, Any] = {"scenario": name, "seed": seed, "mode": mode, "exit": proc.returncode}
        if not path.is_file():
            return record | {"status": "crashed", "stderr": proc.stderr[-2000:]}
        data = json.loads(path.read_text())
        record |= {"status": data["status"], "first_plan_s": data["stats"].get("first_plan_s")}
        if "trajectory" not in data:
            return record
        data["status"] = "solved"  # judge the plan itself, whatever the planner said of it
        report = validate(data, load_problem_spec(name))
        record |= {
            "cost_s": data["cost_s"],
            "valid": report.valid,
            "violations": [
                {"check": v.check, "time": v.time, "message": v.message, "details": _plain(v.details)}
                for v in report.violations
            ],
        }
        return record


def _plain(details: Any) -> Any:
    return json.loads(json.dumps(dict(details), default=str))


def table(records: list[dict[str, Any]]) -> str:
    """Per scenario and mode: found, valid, median cost and first-plan time."""
    rows = ["| scenario | mode | plans | valid | violations | median execution [s] | median first plan [s] |"]
    rows.append("|---|---|---:|---:|---:|---:|---:|")
    keys = sorted({(r["scenario"], r["mode"]) for r in records}, key=lambda k: (SCENARIOS.index(k[0]), k[1]))
    for scenario, mode in keys:
        mine = [r for r in records if r["scenario"] == scenario and r["mode"] == mode]
        found = [r for r in mine if "cost_s" in r]
        valid = [r for r in found if r["valid"]]
        bad = sum(len(r["violations"]) for r in found)
        cost = statistics.median(r["cost_s"] for r in found) if found else float("nan")
        firsts = [r["first_plan_s"] for r in found if r.get("first_plan_s") is not None]
        first = statistics.median(firsts) if firsts else float("nan")
        rows.append(
            f"| {scenario} | {mode} | {len(found)}/{len(mine)} | {len(valid)}/{len(found)} | {bad} "
            f"| {cost:.2f} | {first:.2f} |"
        )
    return "\n".join(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0..N-1")
    parser.add_argument("--modes", default="full", help="comma-separated modes")
    parser.add_argument("--scenarios", default=",".join(SCENARIOS))
    parser.add_argument("--other-src", default=None, help="solve with this src folder on PYTHONPATH")
    parser.add_argument("--time-limit", type=float, default=120.0)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    records = []
    for name in args.scenarios.split(","):
        for mode in args.modes.split(","):
            for seed in range(args.seeds):
                record = run_one(name, seed, mode, args.other_src, args.time_limit)
                records.append(record)
                print(
                    f"{name} {mode} seed {seed}: {record['status']}, cost {record.get('cost_s', float('nan')):.2f} s, "
                    f"valid {record.get('valid')}, {len(record.get('violations', []))} violation(s)",
                    flush=True,
                )
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "contact_rules.json").write_text(json.dumps(records, indent=1))
    print(table(records))


if __name__ == "__main__":
    main()
