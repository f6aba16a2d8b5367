"""The benchmark's numbers as JSON data: per mode medians, ranges, solved fractions, ratios.

The layout of ``bench.json``::

    {"format": "bmmplan-bench/1", "machine": {...}, "settings": {...},
     "scenarios": {NAME: {"full": MODE, "oracle": MODE, "no-spatial": MODE, ..., "baseline": MODE}},
     "ratios": {NAME: {"full/baseline": RATIO, "full/oracle": RATIO, ...,
                       "baseline/full": FACTOR, "no-spatial/full": FACTOR, ...}},
     "paper": {NAME: {"task": ..., "with_s": ..., "without_s": ...}},
     "overall": {...}, "runs": [RUN, ...], "scaling": {...}}

MODE holds ``time_s_median`` (``_min``, ``_max``), ``cpu_s_median`` (the same, of
CPU time), ``planner_calls_median``,
``ik_calls_median``, ``cost_s_median`` (the final plan's execution time),
``first_cost_s_median`` (the first plan's), ``lower_bound_s_median``,
``bound_ratio_median`` / ``_max`` and ``first_bound_ratio_median`` / ``_max`` (each
plan's execution time over its lower bound), ``solved`` (the fraction of seeds with a
valid plan), ``invalid`` (plans the validator rejected) and ``runs``. A run that
did not solve counts with its time limit; a ratio whose denominator has such
runs is an upper bound (``bound: "upper"``), and one whose numerator has them
is not given. RATIO and FACTOR hold ``time`` and ``planner_calls``, each a
``{"value", "bound"}`` (and ``cpu``, the same for CPU time): ``full/X`` is full mode's share of mode X (as the paper's
table reads), ``X/full`` how many times full mode's median X takes (a lower
bound, ``bound: "lower"``, where X has runs that did not solve).
"""

from __future__ import annotations

import os
import platform
import shutil
import statistics
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from bmmplan.bench.runner import BenchResult, Outcome, RunRecord

FORMAT = "bmmplan-bench/1"

# The paper's Table II [s] (MATLAB, Intel Xeon 3.5 GHz): with / without spatial checks and caching,
# by the scenario of each set that stands for the paper's task (tutorial and paper-grade).
PAPER: dict[str, dict[str, Any]] = {
    "long_part": {"task": "Task 1", "with_s": 32.3, "without_s": 479.7},
    "rod_from_box": {"task": "Task 2", "with_s": 15.3, "without_s": 257.5},
    "box_assembly": {"task": "Task 3", "with_s": 71.9, "without_s": 921.3},
    "attach_board": {"task": "Fig. 1 example", "with_s": None, "without_s": None},
    "task1_long_part": {"task": "Task 1", "with_s": 32.3, "without_s": 479.7},
    "task2_rod_from_box": {"task": "Task 2", "with_s": 15.3, "without_s": 257.5},
    "task3_box_assembly": {"task": "Task 3", "with_s": 71.9, "without_s": 921.3},
    "fig1_attach_board": {"task": "Fig. 1 example", "with_s": None, "without_s": None},
}
PAPER_SAVING_TEXT = 0.86  # "about 86% lower" in the paper's text


def _median(values: Sequence[float]) -> float | None:
    return float(statistics.median(values)) if values else None


def mode_summary(runs: Sequence[RunRecord]) -> dict[str, Any]:
    """Medians and ranges over the seeds of one scenario in one mode."""
    times = [r.time_s for r in runs]
    solved = [r for r in runs if r.solved]
    return {
        "runs": len(runs),
        "solved": len(solved) / len(runs) if runs else 0.0,
        "invalid": sum(r.outcome is Outcome.INVALID for r in runs),
        "time_limit_s": runs[0].time_limit_s if runs else None,
        "time_s_median": _median(times),
        "time_s_min": min(times, default=None),
        "time_s_max": max(times, default=None),
        "cpu_s_median": _median([r.cpu_s for r in runs]),
        "cpu_s_min": min((r.cpu_s for r in runs), default=None),
        "cpu_s_max": max((r.cpu_s for r in runs), default=None),
        "setup_s_median": _median([r.setup_s for r in runs]),
        "planner_calls_median": _median([r.counts.get("planner_calls", 0) for r in runs]),
        "planner_calls_min": min((r.counts.get("planner_calls", 0) for r in runs), default=None),
        "planner_calls_max": max((r.counts.get("planner_calls", 0) for r in runs), default=None),
        "p2p_failed_median": _median([r.counts.get("p2p_failed", 0) for r in runs]),
        "ik_calls_median": _median([r.counts.get("ik_calls", 0) for r in runs]),
        "windows_planned_median": _median([r.counts.get("windows_planned", 0) for r in runs]),
        "windows_failed_median": _median([r.counts.get("windows_failed", 0) for r in runs]),
        "branches_median": _median([r.counts.get("branches", 0) for r in runs]),
        "restarts_max": max((r.counts.get("restarts", 0) for r in runs), default=None),
        "cost_s_median": _median([r.cost_s for r in solved if r.cost_s is not None]),
        "first_cost_s_median": _median([r.first_cost_s for r in solved if r.first_cost_s is not None]),
        "lower_bound_s_median": _median([r.lower_bound_s for r in solved if r.lower_bound_s is not None]),
        "bound_ratio_median": _median([x for r in solved if (x := r.bound_ratio) is not None]),
        "bound_ratio_max": max((x for r in solved if (x := r.bound_ratio) is not None), default=None),
        "first_bound_ratio_median": _median([x for r in solved if (x := r.first_bound_ratio) is not None]),
        "first_bound_ratio_max": max(
            (x for r in solved if (x := r.first_bound_ratio) is not None), default=None
        ),
        "validation_s_median": _median([r.validation_s for r in solved]),
    }


def ratio(num: dict[str, Any], den: dict[str, Any], key: str) -> dict[str, Any]:
    """``num[key] / den[key]`` of two mode summaries, with its bound when runs did not solve."""
    a, b = num.get(key), den.get(key)
    if a is None or b is None or b == 0 or num["solved"] < 1:
        return {"value": None, "bound": "none", "why": "the numerator has unsolved runs or no data"}
    return {"value": a / b, "bound": "upper" if den["solved"] < 1 else "exact"}


def factor(mode: dict[str, Any], full: dict[str, Any], key: str) -> dict[str, Any]:
    """``mode[key] / full[key]``: how many times full mode's median a mode takes.

    A lower bound where the mode has runs that hit their limit (they count with
    it); not given where full mode has such runs.
    """
    a, b = mode.get(key), full.get(key)
    if a is None or b is None or b == 0 or full["solved"] < 1:
        return {"value": None, "bound": "none", "why": "full mode has unsolved runs or no data"}
    return {"value": a / b, "bound": "lower" if mode["solved"] < 1 else "exact"}


def scenario_ratios(modes: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """full/X and X/full for every other mode X, for time and planner calls."""
    out: dict[str, Any] = {}
    if "full" not in modes:
        return out
    keys = {"time": "time_s_median", "cpu": "cpu_s_median", "planner_calls": "planner_calls_median"}
    for other in (m for m in modes if m != "full"):
        out[f"full/{other}"] = {k: ratio(modes["full"], modes[other], v) for k, v in keys.items()}
        out[f"{other}/full"] = {k: factor(modes[other], modes["full"], v) for k, v in keys.items()}
    return out


def overall(ratios: dict[str, Any]) -> dict[str, Any]:
    """The mean saving of full over baseline, like the paper's "about 86%"."""
    times = [r["full/baseline"]["time"] for r in ratios.values() if "full/baseline" in r]
    known = [t["value"] for t in times if t["value"] is not None]
    censored = any(t["bound"] == "upper" for t in times if t["value"] is not None)
    tasks = {p["task"]: p for p in PAPER.values() if p["with_s"] is not None}  # each paper task once
    paper = [p["with_s"] / p["without_s"] for p in tasks.values()]
    return {
        "mean_saving": 1 - sum(known) / len(known) if known else None,
        "mean_saving_bound": "lower" if censored else "exact",
        "scenarios_in_mean": len(known),
        "max_full_over_baseline": max(known, default=None),
        "paper_mean_saving_from_table": 1 - sum(paper) / len(paper),
        "paper_saving_in_text": PAPER_SAVING_TEXT,
    }


def bench_summary(result: BenchResult, machine: dict[str, Any] | None = None) -> dict[str, Any]:
    """The whole ``bench.json`` for one benchmark run."""
    scenarios: dict[str, dict[str, Any]] = {}
    for name in dict.fromkeys(r.scenario for r in result.records):
        modes = dict.fromkeys(r.mode for r in result.records if r.scenario == name)
        scenarios[name] = {m: mode_summary(result.runs(name, m)) for m in modes}
    ratios = {name: scenario_ratios(modes) for name, modes in scenarios.items()}
    settings = asdict(result.settings)
    settings["modes"] = [m.value for m in result.settings.modes]
    return {
        "format": FORMAT,
        "machine": machine if machine is not None else machine_facts(),
        "settings": settings,
        "wall_s": result.wall_s,
        "scenarios": scenarios,
        "ratios": ratios,
        "paper": {name: PAPER[name] for name in scenarios if name in PAPER},
        "overall": overall(ratios),
        "runs": [r.as_dict() for r in result.records],
    }


def code_version() -> dict[str, Any]:
    """The package version and, in a git checkout, its commit and whether the tree had changes."""
    import subprocess

    from bmmplan import __version__

    out: dict[str, Any] = {"version": __version__}
    here = str(Path(__file__).resolve().parent)
    try:
        commit = subprocess.run(
            ["git", "-C", here, "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10
        )
        dirty = subprocess.run(
            ["git", "-C", here, "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return out
    if commit.returncode == 0:
        out["commit"] = commit.stdout.strip()
        out["modified_files"] = [line[3:] for line in dirty.stdout.splitlines()]
    return out


def machine_facts() -> dict[str, Any]:
    """What the numbers were measured on: CPU, cores, load, Python, GPU, code version."""
    cpu = platform.processor() or platform.machine()
    info = Path("/proc/cpuinfo")
    if info.exists():
        for line in info.read_text(errors="replace").splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
        "python": platform.python_version(),
        "system": f"{platform.system()} {platform.release()}",
        "gpu": "NVIDIA (nvidia-smi found)" if shutil.which("nvidia-smi") else "none found",
        "code": code_version(),
    }
