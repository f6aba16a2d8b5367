"""The files a user gets agree: ``trajectory.csv`` holds the trajectory of ``solution.json``.

A robot is driven from one file or the other; a plan whose two files differ (one
edited by hand, one left from another run) is not the plan that was checked.
The CSV (docs/solution-format.md) has a header ``time,<joint names>`` and one
row per sample, times to 1e-6 s and positions to 1e-9.
"""

from __future__ import annotations

import csv
import math
import time
from pathlib import Path

import numpy as np

from bmmplan.validation.plan_file import PlanFile
from bmmplan.validation.report import FamilyResult, Violation

CHECKS = ("trajectory-file",)
TIME_TOLERANCE = 1e-6  # [s] the CSV's times are rounded to 1e-6 s
POSITION_TOLERANCE = 1e-8  # [rad, m] its positions to 1e-9
MAX_CSV_BYTES = 512 * 1024 * 1024  # a larger file is not a plan's trajectory


def check_trajectory_file(plan: PlanFile, path: Path) -> FamilyResult:
    """Compare ``path`` (a ``trajectory.csv``) with the plan's trajectory, sample by sample.

    Returns:
        The ``files`` family's result: one violation per kind of disagreement (the
        header, the number of rows, an unreadable row, the first differing sample).
    """
    t0 = time.perf_counter()
    problems = _compare(plan, path)
    out = tuple(
        Violation("trajectory-file", t, f"{path.name}: {message}", {"file": str(path)})
        for t, message in problems
    )
    return FamilyResult("files", CHECKS, out, elapsed_s=time.perf_counter() - t0)


def _compare(plan: PlanFile, path: Path) -> list[tuple[float, str]]:
    try:
        if path.stat().st_size > MAX_CSV_BYTES:
            return [(0.0, f"larger than {MAX_CSV_BYTES} bytes; not a trajectory file")]
        with path.open(encoding="utf-8", newline="") as f:
            rows = list(csv.reader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        return [(0.0, f"cannot be read: {exc}")]
    if not rows:
        return [(0.0, "is empty; expected a header and one row per sample")]
    header = ["time", *plan.joint_names]
    if rows[0] != header:
        return [
            (0.0, f"header {','.join(rows[0])[:200]!r} differs from solution.json's 'time' and joint names")
        ]
    body = rows[1:]
    k = plan.times.shape[0]
    if len(body) != k:
        return [(0.0, f"has {len(body)} rows; solution.json has {k} samples")]
    try:
        values = np.array([[float(v) for v in row] for row in body], dtype=float)
    except ValueError as exc:
        return [(0.0, f"a row is not all numbers: {exc}")]
    if values.shape != (k, 1 + len(plan.joint_names)) or not np.all(np.isfinite(values)):
        return [(0.0, "a row has the wrong number of columns or a value that is not finite")]
    out: list[tuple[float, str]] = []
    dt = np.abs(values[:, 0] - plan.times)
    if float(dt.max()) > TIME_TOLERANCE:
        n = int(np.argmax(dt > TIME_TOLERANCE))
        out.append(
            (
                float(plan.times[n]),
                f"row {n + 1}: time {values[n, 0]} differs from solution.json's {plan.times[n]}",
            )
        )
    dq = np.abs(values[:, 1:] - plan.positions)
    if float(dq.max()) > POSITION_TOLERANCE:
        n, j = (int(i) for i in np.unravel_index(int(np.argmax(dq)), dq.shape))
        out.append(
            (
                float(plan.times[n]),
                f"row {n + 1}: {plan.joint_names[j]} = {values[n, j + 1]} differs from solution.json's "
                f"{plan.positions[n, j]} by {dq[n, j]:.3g} (worst of the file)",
            )
        )
    return [(t, m) for t, m in out if math.isfinite(t)]
