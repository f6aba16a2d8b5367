"""One benchmark run end to end: Table II and/or scaling, summarised and written to a folder.

``bmmplan bench`` and ``benchmarks/bench.py`` both call :func:`run_suite`.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path
from typing import Any

from bmmplan.bench.report import write_report
from bmmplan.bench.runner import BenchResult, BenchSettings, RunRecord, run_bench
from bmmplan.bench.scaling_run import ScalingPoint, ScalingSettings, run_scaling
from bmmplan.bench.summary import bench_summary, machine_facts

logger = logging.getLogger(__name__)


def run_suite(
    bench: BenchSettings | None,
    scaling: ScalingSettings | None,
    out_dir: Path | None,
    on_run: Callable[[RunRecord], None] | None = None,
    on_size: Callable[[ScalingPoint], None] | None = None,
) -> dict[str, Any]:
    """Run the Table II benchmark and/or the scaling benchmark; write the report when ``out_dir`` is given.

    Args:
        bench: Table II settings (``None``: skip it).
        scaling: scaling settings (``None``: skip it).
        out_dir: where ``bench.json``, ``bench.md`` and ``bench.png`` go (``None``: nowhere).
        on_run: called after each Table II run.
        on_size: called after each scaling size.

    Returns:
        The ``bench.json`` data.

    Raises:
        ProblemError: an unknown or invalid scenario, or a size that is not a multiple of 4.
    """
    machine = machine_facts()
    if bench is not None:
        data = bench_summary(run_bench(bench, progress=on_run), machine)
    else:
        data = bench_summary(BenchResult(BenchSettings(), (), 0.0), machine)
        data["settings"] = {}
    if scaling is not None:
        data["scaling"] = run_scaling(scaling, on_size)
    data["machine"]["load_average_end"] = machine_facts()["load_average"]
    if out_dir is not None:
        write_report(data, out_dir)
    return data
