"""The scaling benchmark: full mode on generated wall networks of growing size.

Each size runs in a fresh process (``spawn``), so that its peak resident memory
(``getrusage`` maxrss) is its own and not the largest of every size before it.
The growth exponent is the slope of a least-squares line through
(log n, log value) over the sizes that solved.
"""

from __future__ import annotations

import itertools
import logging
import math
import multiprocessing
import resource
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from bmmplan.assignment.spatial import SpatialSettings
from bmmplan.bench.scaling import WallSettings, wall_problem
from bmmplan.problem.windows import temporal_windows
from bmmplan.robot.robot import Robot
from bmmplan.search import TwoLayerSearch
from bmmplan.search_setup import SearchSettings
from bmmplan.solution import solution_dict
from bmmplan.validation import validate

logger = logging.getLogger(__name__)

SIZES = (4, 8, 16, 32, 64)


@dataclass(frozen=True)
class ScalingSettings:
    """Settings of the scaling benchmark.

    Attributes:
        sizes: numbers of tasks (multiples of 4).
        seed: the search's seed.
        time_limit: t_max of each size [s].
        spacing: distance between motifs along the wall [m].
        ordered: motifs in sequence (2 windows each) rather than all in two windows.
        use_capability_map: full mode queries the capability maps.
        isolate: run each size in its own process (for its own peak memory).
    """

    sizes: tuple[int, ...] = SIZES
    seed: int = 0
    time_limit: float = 600.0
    spacing: float = 3.0
    ordered: bool = True
    use_capability_map: bool = True
    isolate: bool = True


@dataclass(frozen=True)
class ScalingPoint:
    """One size of the scaling benchmark.

    Attributes:
        tasks: number of tasks.
        windows: number of temporal windows.
        solved: a plan was found and passed the validator.
        search_status: the search's status.
        time_s: time to the first plan [s] (the limit when not solved).
        elapsed_s: the search's wall time [s].
        setup_s: building the search [s].
        planner_calls: motion-planner calls (point-to-point and constrained).
        ik_calls: IK calls of the spatial checks.
        nodes_generated: assignment-tree nodes generated.
        cache_hits: window motions taken from the cache.
        cost_s: the plan's execution time [s] (``None`` without a plan).
        rss_before_mb: peak resident memory before the search [MiB].
        rss_peak_mb: peak resident memory at the end of the search [MiB].
        violations: violations the validator found (0 when valid or no plan).
    """

    tasks: int
    windows: int
    solved: bool
    search_status: str
    time_s: float
    elapsed_s: float
    setup_s: float
    planner_calls: int
    ik_calls: int
    nodes_generated: int
    cache_hits: int
    cost_s: float | None
    rss_before_mb: float
    rss_peak_mb: float
    violations: int


def _rss_mb() -> float:
    """Peak resident memory of this process so far [MiB] (Linux reports KiB, macOS bytes)."""
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / (1024 * 1024) if sys.platform == "darwin" else peak / 1024


def measure_size(tasks: int, settings: ScalingSettings) -> ScalingPoint:
    """Generate the network of ``tasks`` tasks, search it in full mode and validate the plan."""
    problem = wall_problem(WallSettings(tasks=tasks, spacing=settings.spacing, ordered=settings.ordered))
    robot = Robot.builtin("bmm17")
    search_settings = SearchSettings(
        time_limit=settings.time_limit,
        seed=settings.seed,
        spatial=SpatialSettings(use_capability_map=settings.use_capability_map),
    )
    t0 = time.perf_counter()
    search = TwoLayerSearch(problem, robot, search_settings)
    setup = time.perf_counter() - t0
    before = _rss_mb()
    result = search.run()
    peak = _rss_mb()
    violations = 0
    if result.plan is not None:
        report = validate(solution_dict(result, problem, robot, "full", settings.seed), problem, robot=robot)
        violations = len(report.violations)
    solved = result.plan is not None and violations == 0 and result.first_plan_s is not None
    st = result.stats
    return ScalingPoint(
        tasks=tasks,
        windows=len(temporal_windows(problem.network)),
        solved=solved,
        search_status=result.status.value,
        time_s=float(result.first_plan_s)
        if solved and result.first_plan_s is not None
        else settings.time_limit,
        elapsed_s=result.elapsed_s,
        setup_s=setup,
        planner_calls=int(st["planner_calls"]),
        ik_calls=int(st["ik_calls"]),
        nodes_generated=int(st["nodes_generated"]),
        cache_hits=int(st["cache_hits"]),
        cost_s=result.plan.cost if result.plan is not None else None,
        rss_before_mb=before,
        rss_peak_mb=peak,
        violations=violations,
    )


def growth_exponent(sizes: Sequence[float], values: Sequence[float]) -> float | None:
    """The slope k of log(value) = k log(n) + c, least squares; ``None`` with fewer than 2 points."""
    pairs = [(n, v) for n, v in zip(sizes, values, strict=True) if n > 0 and v > 0]
    if len({n for n, _ in pairs}) < 2:
        return None
    x = np.log([n for n, _ in pairs])
    y = np.log([v for _, v in pairs])
    return float(np.polyfit(x, y, 1)[0])


def local_exponents(sizes: Sequence[float], values: Sequence[float]) -> list[float]:
    """The exponent between each pair of successive sizes: log(v2 / v1) / log(n2 / n1)."""
    pairs = [(n, v) for n, v in zip(sizes, values, strict=True) if n > 0 and v > 0]
    return [
        math.log(v2 / v1) / math.log(n2 / n1) for (n1, v1), (n2, v2) in itertools.pairwise(pairs) if n2 != n1
    ]


def verdict(exponent: float | None, local: Sequence[float] = ()) -> str:
    """Plain words for a growth exponent, saying so when successive sizes grow unevenly."""
    if exponent is None or math.isnan(exponent):
        return "not measured"
    word = "near-linear" if exponent <= 1.15 else "mildly super-linear" if exponent <= 1.5 else "super-linear"
    if local and max(local) > 1.5:
        word += f" by the fit, but uneven: between successive sizes k runs from {min(local):.2f} to {max(local):.2f}"
    return word


def run_scaling(
    settings: ScalingSettings, progress: Callable[[ScalingPoint], None] | None = None
) -> dict[str, Any]:
    """Measure every size; the points and the growth exponents as JSON data."""
    report = progress or (lambda point: None)
    points = []
    for n in settings.sizes:
        if settings.isolate:
            with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
                point = pool.submit(measure_size, n, settings).result()
        else:
            point = measure_size(n, settings)
        logger.info("scaling %d tasks: solved %s in %.2f s", n, point.solved, point.time_s)
        points.append(point)
        report(point)
    return scaling_summary(settings, points)


def scaling_summary(settings: ScalingSettings, points: Sequence[ScalingPoint]) -> dict[str, Any]:
    """The points of the sizes measured so far and their growth exponents, as JSON data."""
    solved = [p for p in points if p.solved]
    exponents = {
        key: growth_exponent([p.tasks for p in solved], [float(getattr(p, key)) for p in solved])
        for key in ("time_s", "planner_calls", "ik_calls", "nodes_generated")
    }
    exponents["rss_growth_mb"] = growth_exponent(
        [p.tasks for p in solved], [p.rss_peak_mb - p.rss_before_mb for p in solved]
    )
    local = local_exponents([p.tasks for p in solved], [p.time_s for p in solved])
    settings_data = asdict(settings)
    settings_data["sizes"] = list(settings.sizes)
    return {
        "settings": settings_data,
        "points": [asdict(p) for p in points],
        "exponents": exponents,
        "local_time_exponents": local,
        "verdict": verdict(exponents["time_s"], local),
    }
