"""One benchmark run end to end: Table II and/or scaling, summarised and written to a folder.

``bmmplan bench`` and ``benchmarks/bench.py`` both call :func:`run_suite`.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from bmmplan.bench.report import write_report
from bmmplan.bench.runner import BenchResult, BenchSettings, RunRecord, run_bench
from bmmplan.bench.scaling_run import ScalingPoint, ScalingSettings, run_scaling, scaling_summary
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
        out_dir: where ``bench.json``, ``bench.md`` and ``bench.png`` go (``None``: nowhere);
            ``bench.json`` and ``bench.md`` are rewritten after every run (with
            ``"partial": true``), so a benchmark cut short keeps what it measured.
        on_run: called after each Table II run.
        on_size: called after each scaling size.

    Returns:
        The ``bench.json`` data.

    Raises:
        ProblemError: an unknown or invalid scenario, or a size that is not a multiple of 4.
    """
    machine = machine_facts()
    t0 = time.perf_counter()
    records: list[RunRecord] = []
    points: list[ScalingPoint] = []
    table = bench or BenchSettings()

    def snapshot(done: bool) -> dict[str, Any]:
        data = bench_summary(BenchResult(table, tuple(records), time.perf_counter() - t0), machine)
        data["settings"] = data["settings"] if bench is not None else {}
        if scaling is not None and (points or done):
            data["scaling"] = scaling_summary(scaling, points)
        data["partial"] = not done
        return data

    def save_partial() -> None:
        if out_dir is not None:
            write_report(snapshot(done=False), out_dir, plot=False)

    def run_done(record: RunRecord) -> None:
        records.append(record)
        save_partial()
        if on_run is not None:
            on_run(record)

    def size_done(point: ScalingPoint) -> None:
        points.append(point)
        save_partial()
        if on_size is not None:
            on_size(point)

    if bench is not None:
        run_bench(bench, progress=run_done)
    if scaling is not None:
        run_scaling(scaling, size_done)
    machine["load_average_end"] = machine_facts()["load_average"]
    data = snapshot(done=True)
    if out_dir is not None:
        write_report(data, out_dir)
    return data
