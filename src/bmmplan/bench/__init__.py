"""Benchmarks: the paper's Table II and its ablation (every search mode), scaling, and their report.

``run_bench`` runs every scenario, seed and mode and validates each plan;
``bench_summary`` turns the runs into the ``bench.json`` data; ``run_scaling``
measures full mode on generated wall networks of growing size; ``write_report``
writes ``bench.json``, ``bench.md`` (Markdown tables) and ``bench.png``.
"""

from __future__ import annotations

from bmmplan.bench.report import markdown, write_plot, write_report
from bmmplan.bench.runner import BenchResult, BenchSettings, Outcome, RunRecord, run_bench, run_one
from bmmplan.bench.scaling import WallSettings, wall_network, wall_problem
from bmmplan.bench.scaling_run import ScalingPoint, ScalingSettings, growth_exponent, run_scaling
from bmmplan.bench.summary import PAPER, bench_summary, machine_facts

__all__ = [
    "PAPER",
    "BenchResult",
    "BenchSettings",
    "Outcome",
    "RunRecord",
    "ScalingPoint",
    "ScalingSettings",
    "WallSettings",
    "bench_summary",
    "growth_exponent",
    "machine_facts",
    "markdown",
    "run_bench",
    "run_one",
    "run_scaling",
    "wall_network",
    "wall_problem",
    "write_plot",
    "write_report",
]
