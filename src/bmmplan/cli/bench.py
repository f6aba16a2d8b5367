"""The ``bench`` command (registered on the app in :mod:`bmmplan.cli`)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.markup import escape

from bmmplan.cli.common import console, fail
from bmmplan.errors import BmmplanError

if TYPE_CHECKING:
    from bmmplan.bench.runner import BenchSettings, RunRecord
    from bmmplan.bench.scaling_run import ScalingPoint, ScalingSettings


def _names(text: str) -> tuple[str, ...]:
    return tuple(part.strip() for part in text.split(",") if part.strip())


def _sizes(text: str) -> tuple[int, ...]:
    """Task counts from ``4,8,16``.

    Raises:
        BmmplanError: a part that is not a whole number.
    """
    try:
        return tuple(int(part) for part in _names(text))
    except ValueError:
        raise BmmplanError(f"--scaling: expected task counts such as 4,8,16, got {text!r}") from None


def _modes(text: str) -> tuple[str, ...]:
    from bmmplan.search_setup import Mode

    known = tuple(m.value for m in Mode)
    modes = _names(text)
    bad = [m for m in modes if m not in known]
    if bad or not modes:
        raise BmmplanError(
            f"--modes: unknown mode(s) {', '.join(bad) or '(none)'}; known: {', '.join(known)}"
        )
    return modes


def bench(
    scenarios: Annotated[
        str, typer.Option("--scenarios", help="Comma-separated built-in scenarios (default: all).")
    ] = "",
    seeds: Annotated[int, typer.Option("--seeds", help="Seeds 0..N-1, the same for every mode.")] = 3,
    first_seed: Annotated[
        int, typer.Option("--first-seed", help="Start the seeds here: K..K+N-1 (to run later seeds apart).")
    ] = 0,
    out: Annotated[Path, typer.Option("--out", help="Where bench.json, bench.md, bench.png go.")] = Path(
        "bmmplan-bench"
    ),
    time_limit: Annotated[
        float, typer.Option("--time-limit", help="t_max of full and oracle, in seconds.")
    ] = 60.0,
    baseline_time_limit: Annotated[
        float,
        typer.Option(
            "--baseline-time-limit",
            help="t_max of the ablation modes (no-spatial, no-caching, no-rules, baseline), in seconds.",
        ),
    ] = 300.0,
    modes: Annotated[
        str,
        typer.Option(
            "--modes",
            help="Modes to run: full, oracle (needs full), no-spatial, no-caching, no-rules, baseline.",
        ),
    ] = "full,oracle,no-spatial,no-caching,no-rules,baseline",
    capmap: Annotated[
        bool, typer.Option("--capmap/--no-capmap", help="Full and oracle query the capability maps.")
    ] = True,
    table: Annotated[bool, typer.Option("--table/--no-table", help="Run the Table II comparison.")] = True,
    scaling: Annotated[
        str,
        typer.Option("--scaling", help="Also run the scaling benchmark on these task counts, e.g. 4,8,16."),
    ] = "",
    scaling_time_limit: Annotated[
        float, typer.Option("--scaling-time-limit", help="t_max of each scaling size, in seconds.")
    ] = 600.0,
    improve: Annotated[
        float | None,
        typer.Option(
            "--improve",
            help="Full mode's improvement after its first plan, in seconds (default: as bmmplan solve; 0: none).",
            show_default=False,
        ),
    ] = None,
    improve_assignments: Annotated[
        int,
        typer.Option(
            "--improve-assignments",
            help="Instead of --improve: this many more complete assignments after the first plan.",
        ),
    ] = 0,
) -> None:
    """Benchmark full mode against oracle, baseline and one ablation per technique (the paper's
    Table II), and optionally the scaling."""
    from bmmplan.bench.suite import run_suite

    try:
        table_settings = (
            _table_settings(
                scenarios,
                (first_seed, seeds),
                time_limit,
                baseline_time_limit,
                modes,
                capmap,
                (improve, improve_assignments),
            )
            if table
            else None
        )
        scaling_settings = _scaling_settings(scaling, scaling_time_limit, capmap)
        if table_settings is None and scaling_settings is None:
            raise BmmplanError("nothing to run: --no-table and no --scaling sizes")
        data = run_suite(table_settings, scaling_settings, out, _print_run, _print_size)
    except BmmplanError as exc:
        raise fail(str(exc)) from None
    except OSError as exc:
        raise fail(f"{out}: cannot write the report: {exc}") from None
    _summary(data, out)


def _table_settings(
    scenarios: str,
    seeds: tuple[int, int],
    limit: float,
    baseline_limit: float,
    modes: str,
    capmap: bool,
    improve: tuple[float | None, int],
) -> BenchSettings:
    from bmmplan.bench.runner import BenchSettings
    from bmmplan.search_setup import Mode

    settings = BenchSettings(
        scenarios=_names(scenarios),
        first_seed=seeds[0],
        seeds=seeds[1],
        time_limit=limit,
        baseline_time_limit=baseline_limit,
        use_capability_map=capmap,
        modes=tuple(Mode(m) for m in _modes(modes)),
        improve_time=improve[0],
        improve_assignments=improve[1],
    )
    settings.names()  # unknown scenarios fail here, before any run
    return settings


def _scaling_settings(sizes: str, limit: float, capmap: bool) -> ScalingSettings | None:
    from bmmplan.bench.scaling import TASKS_PER_MOTIF
    from bmmplan.bench.scaling_run import ScalingSettings

    counts = _sizes(sizes)
    if not counts:
        return None
    bad = [n for n in counts if n < TASKS_PER_MOTIF or n % TASKS_PER_MOTIF]
    if bad:
        raise BmmplanError(f"--scaling: task counts must be positive multiples of 4, got {bad}")
    if limit <= 0:
        raise BmmplanError(f"--scaling-time-limit: expected a positive number of seconds, got {limit}")
    return ScalingSettings(sizes=counts, time_limit=limit, use_capability_map=capmap)


def _print_run(record: RunRecord) -> None:

    cost = f", plan {record.cost_s:.1f} s" if record.cost_s is not None else ""
    if record.bound_ratio is not None and record.first_cost_s is not None:
        cost += f" ({record.bound_ratio:.2f}x its lower bound; first plan {record.first_cost_s:.1f} s)"
    console.print(
        f"{record.scenario:<14} {record.mode:<9} seed {record.seed}: {record.outcome.value:<8} "
        f"{record.time_s:8.2f} s, planner calls {record.counts.get('planner_calls', 0)}, "
        f"IK calls {record.counts.get('ik_calls', 0)}{cost}",
        highlight=False,
    )
    for line in record.violations:
        console.print(f"    [red]violation[/] {line}", highlight=False)


def _print_size(point: ScalingPoint) -> None:

    console.print(
        f"scaling {point.tasks:>3} tasks: {'solved' if point.solved else point.search_status:<8} "
        f"{point.time_s:8.2f} s, planner calls {point.planner_calls}, peak RSS {point.rss_peak_mb:.0f} MiB",
        highlight=False,
    )


def _summary(data: dict[str, Any], out: Path) -> None:
    from rich.table import Table

    from bmmplan.bench.report import MODE_ORDER

    if data["scenarios"]:
        table = Table(title="time to the first valid plan: median (min-max) over seeds")
        for col in ("scenario", "mode", "time [s]", "solved", "planner calls", "IK calls", "time / full"):
            table.add_column(escape(col), justify="left" if col in ("scenario", "mode") else "right")
        for name, modes in data["scenarios"].items():
            for m in (x for x in MODE_ORDER if x in modes):
                s = modes[m]
                r = data["ratios"][name].get(f"{m}/full", {}).get("time", {})
                ratio = (
                    ""
                    if r.get("value") is None
                    else (">= " if r["bound"] == "lower" else "") + f"{r['value']:.1f}x"
                )
                table.add_row(
                    name,
                    m,
                    f"{s['time_s_median']:.2f} ({s['time_s_min']:.2f}-{s['time_s_max']:.2f})",
                    f"{s['solved']:.0%}",
                    f"{s['planner_calls_median']:.0f}",
                    f"{s['ik_calls_median']:.0f}",
                    ratio,
                )
        console.print(table)
    if "scaling" in data:
        sc = data["scaling"]
        console.print(
            f"scaling: time exponent {_fmt(sc['exponents']['time_s'])}, planner-call exponent "
            f"{_fmt(sc['exponents']['planner_calls'])} ({sc['verdict']})",
            highlight=False,
        )
    console.print(f"report: {out / 'bench.json'}, {out / 'bench.md'}, {out / 'bench.png'}", highlight=False)


def _fmt(value: float | None) -> str:
    return "n/a" if value is None else f"{value:.2f}"
