"""The benchmark's report: Markdown tables (like the paper's Table II) and a plot, from ``bench.json``.

Everything here reads the JSON data of :mod:`bmmplan.bench.summary`, so a report
can be drawn again from a stored ``bench.json``. matplotlib is imported only
when a plot is drawn (Agg backend).
"""

from __future__ import annotations

import io
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from bmmplan.solution import atomic_write

MODE_ORDER = ("full", "oracle", "no-spatial", "no-caching", "no-rules", "baseline")
COLOURS = {
    "full": "#1f77b4",
    "oracle": "#2ca02c",
    "no-spatial": "#ff7f0e",
    "no-caching": "#9467bd",
    "no-rules": "#8c564b",
    "baseline": "#d62728",
}
PAPER_MODES = ("full", "oracle", "baseline")  # the paper's Table II: with and without its techniques
# the paper's techniques each mode uses: task rules, spatial checks, caching
TECHNIQUES = {
    "full": "R S C",
    "oracle": "R S C, one assignment",
    "no-spatial": "R · C",
    "no-caching": "R S ·",
    "no-rules": "· S C",
    "baseline": "· · ·",
}


def _num(value: float | None, fmt: str = ".2f") -> str:
    return "—" if value is None else format(value, fmt)


def _range(mode: dict[str, Any]) -> str:
    """``median (min–max)`` of a mode's times, with ``≥`` where a run hit its limit."""
    low = "≥ " if mode["solved"] < 1 else ""
    return f"{low}{_num(mode['time_s_median'])} ({_num(mode['time_s_min'])}–{_num(mode['time_s_max'])})"


def _ratio(entry: dict[str, Any] | None) -> str:
    if entry is None or entry["value"] is None:
        return "—"
    return ("≤ " if entry["bound"] == "upper" else "") + f"{entry['value']:.3f}"


def table_ii(data: dict[str, Any]) -> str:
    """Time to the first valid plan per scenario and mode, beside the paper's Table II."""
    lines = [
        "| scenario | paper | paper with [s] | paper without [s] | paper ratio "
        "| full [s] | oracle [s] | baseline [s] | full/baseline | full/oracle | solved f / o / b |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|:---:|",
    ]
    for name, modes in data["scenarios"].items():
        paper = data.get("paper", {}).get(name, {})
        with_s, without_s = paper.get("with_s"), paper.get("without_s")
        paper_ratio = with_s / without_s if with_s and without_s else None
        ratios = data["ratios"].get(name, {})
        cells = [_range(modes[m]) if m in modes else "—" for m in PAPER_MODES]
        solved = " / ".join(_num(modes[m]["solved"], ".0%") if m in modes else "—" for m in PAPER_MODES)
        lines.append(
            f"| {name} | {paper.get('task', '')} | {_num(with_s, '.1f')} | {_num(without_s, '.1f')} "
            f"| {_num(paper_ratio, '.3f')} | {' | '.join(cells)} "
            f"| {_ratio(ratios.get('full/baseline', {}).get('time'))} "
            f"| {_ratio(ratios.get('full/oracle', {}).get('time'))} | {solved} |"
        )
    return "\n".join(lines)


def _factor(entry: dict[str, Any] | None) -> str:
    if entry is None or entry["value"] is None:
        return "—"
    return ("≥ " if entry["bound"] == "lower" else "") + f"{entry['value']:.1f}×"


def ablation_table(data: dict[str, Any]) -> str:
    """One row per scenario and mode: time and planner calls, each against full mode, and valid plans."""
    lines = [
        "| scenario | mode | techniques | time [s] | × full | CPU [s] | × full | planner calls | × full "
        "| valid plans |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|:---:|",
    ]
    for name, modes in data["scenarios"].items():
        ratios = data["ratios"].get(name, {})
        for m in (x for x in MODE_ORDER if x in modes):
            s = modes[m]
            against = ratios.get(f"{m}/full", {})
            calls = f"{_num(s['planner_calls_median'], '.0f')} ({s['planner_calls_min']}–{s['planner_calls_max']})"
            valid = round(s["solved"] * s["runs"])
            cpu = f"{_num(s.get('cpu_s_median'))} ({_num(s.get('cpu_s_min'))}–{_num(s.get('cpu_s_max'))})"
            cells = [_range(s), "time", cpu, "cpu", calls, "planner_calls"]
            for k in (1, 3, 5):
                cells[k] = "1" if m == "full" else _factor(against.get(cells[k]))
            lines.append(
                f"| {name} | {m} | {TECHNIQUES.get(m, '')} | {' | '.join(cells)} | {valid} / {s['runs']} |"
            )
    return "\n".join(lines)


def work_table(data: dict[str, Any]) -> str:
    """Planner calls, IK calls, plan execution time and set-up per scenario and mode (medians)."""
    lines = [
        "| scenario | mode | planner calls | failed p2p | IK calls | window branches | windows planned (failed) "
        "| restarts (most) | plan execution [s] | set-up [s] | validation [s] | invalid plans |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for name, modes in data["scenarios"].items():
        for m in (x for x in MODE_ORDER if x in modes):
            s = modes[m]
            calls = f"{_num(s['planner_calls_median'], '.0f')} ({s['planner_calls_min']}–{s['planner_calls_max']})"
            lines.append(
                f"| {name} | {m} | {calls} | {_num(s['p2p_failed_median'], '.0f')} "
                f"| {_num(s['ik_calls_median'], '.0f')} | {_num(s.get('branches_median'), '.0f')} "
                f"| {_num(s.get('windows_planned_median'), '.0f')} ({_num(s.get('windows_failed_median'), '.0f')}) "
                f"| {_num(s.get('restarts_max'), '.0f')} | {_num(s['cost_s_median'])} "
                f"| {_num(s['setup_s_median'])} | {_num(s['validation_s_median'])} | {s['invalid']} |"
            )
    return "\n".join(lines)


def bound_table(data: dict[str, Any]) -> str:
    """Full mode's first and final plans against their lower bounds (medians, and the worst ratio)."""
    lines = [
        "| scenario | first [s] | first / LB | final [s] | final / LB | LB [s] |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for name, modes in data["scenarios"].items():
        s = modes.get("full")
        if s is None:
            continue
        lines.append(
            f"| {name} | {_num(s.get('first_cost_s_median'))} "
            f"| {_num(s.get('first_bound_ratio_median'))} ({_num(s.get('first_bound_ratio_max'))}) "
            f"| {_num(s.get('cost_s_median'))} "
            f"| {_num(s.get('bound_ratio_median'))} ({_num(s.get('bound_ratio_max'))}) "
            f"| {_num(s.get('lower_bound_s_median'))} |"
        )
    return "\n".join(lines)


def scaling_table(scaling: dict[str, Any]) -> str:
    """One row per size, then the growth exponents."""
    lines = [
        "| tasks | windows | solved | first plan [s] | planner calls | IK calls | nodes "
        "| cache hits | peak RSS [MiB] | RSS growth in search [MiB] | plan execution [s] |",
        "|---:|---:|:---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for p in scaling["points"]:
        lines.append(
            f"| {p['tasks']} | {p['windows']} | {'yes' if p['solved'] else 'no (' + p['search_status'] + ')'} "
            f"| {'' if p['solved'] else '≥ '}{p['time_s']:.2f} | {p['planner_calls']} | {p['ik_calls']} "
            f"| {p['nodes_generated']} | {p['cache_hits']} | {p['rss_peak_mb']:.0f} "
            f"| {p['rss_peak_mb'] - p['rss_before_mb']:.0f} | {_num(p['cost_s'])} |"
        )
    ex = scaling["exponents"]
    lines.append("")
    lines.append(
        "Growth exponents k (value ∝ n^k, least squares over the solved sizes): "
        + ", ".join(f"{key} {_num(v)}" for key, v in ex.items())
        + f"; between successive sizes, time: {', '.join(f'{k:.2f}' for k in scaling.get('local_time_exponents', []))}"
        + f"; time is **{scaling['verdict']}**."
    )
    return "\n".join(lines)


def markdown(data: dict[str, Any]) -> str:
    """The whole report of one ``bench.json`` as Markdown."""
    m = data["machine"]
    load = ", ".join(f"{v:.2f}" for v in m.get("load_average") or [])
    end = ", ".join(f"{v:.2f}" for v in m.get("load_average_end") or [])
    parts = [
        "# bmmplan benchmark" + (" (partial: still running, or cut short)" if data.get("partial") else ""),
        "",
        f"Machine: {m['cpu']}, {m['cores']} cores, GPU: {m['gpu']}, Python {m['python']}, {m['system']}; "
        f"load average (1, 5, 15 min) at the start {load}, at the end {end}.",
        f"Code: {_code(m.get('code', {}))}.",
    ]
    if data["scenarios"]:
        parts += ["", *_table_ii_section(data)]
    if "scaling" in data:
        parts += ["", "## Scaling (full mode, generated wall networks)", "", scaling_table(data["scaling"])]
    return "\n".join(parts) + "\n"


def _seeds(n: int, first: int = 0) -> str:
    return f"{first}" if n == 1 else f"{first}..{first + n - 1}"


def _code(code: dict[str, Any]) -> str:
    text = f"bmmplan {code.get('version', '?')}"
    if "commit" in code:
        text += f", commit {code['commit'][:10]}"
        changed = code.get("modified_files", [])
        text += f" with {len(changed)} uncommitted file(s)" if changed else " (clean)"
    return text


def _table_ii_section(data: dict[str, Any]) -> list[str]:
    s, o = data["settings"], data["overall"]
    return [
        f"Seeds {_seeds(s['seeds'], s.get('first_seed', 0))}; t_max {s['time_limit']:g} s (full, oracle), "
        f"{s['baseline_time_limit']:g} s (the ablation modes); capability map {'on' if s['use_capability_map'] else 'off'}; "
        f"Table II part {data['wall_s']:.0f} s in all.",
        "",
        "## Time to the first valid plan (median (min–max) over seeds) [s]",
        "",
        table_ii(data),
        "",
        f"Mean saving of full over baseline: {'at least ' if o.get('mean_saving_bound') == 'lower' else ''}"
        f"{_num(o['mean_saving'], '.1%')} over "
        f"{o['scenarios_in_mean']} scenarios (the paper's table: {o['paper_mean_saving_from_table']:.1%}, "
        f"its text: about {o['paper_saving_in_text']:.0%}).",
        "",
        "## Ablation: each technique's part (R task rules, S spatial checks, C caching)",
        "",
        "Time (the search's wall clock) and CPU time to the first valid plan, median (min–max) over "
        "seeds, and planner calls; × full is the mode's median over full mode's (≥: the mode has runs "
        "that hit their limit).",
        "",
        ablation_table(data),
        "",
        "## Work per run (medians)",
        "",
        work_table(data),
        "",
        "## Execution time against its lower bound (full mode; median (worst) over seeds)",
        "",
        "First: the first plan; final: after the improvement"
        + (
            f" ({s['improve_assignments']} assignments)"
            if s.get("improve_assignments")
            else " (the default budget)"
            if s.get("improve_time") is None
            else f" ({s['improve_time']:g} s)"
        )
        + "; LB: the final plan's lower bound (docs/solution-format.md#lower-bound).",
        "",
        bound_table(data),
    ]


def write_plot(data: dict[str, Any], path: Path) -> Path:
    """Draw the times per scenario and mode (log scale, min–max bars) and the scaling, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    drawers: list[Callable[[Any, dict[str, Any]], None]] = [_bars] if data["scenarios"] else []
    if "scaling" in data:
        drawers.append(_scaling)
    fig, axes = plt.subplots(
        1, max(len(drawers), 1), figsize=(6.5 * max(len(drawers), 1), 4.5), squeeze=False
    )
    for ax, draw in zip(axes[0], drawers, strict=False):
        draw(ax, data)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    with atomic_write(path, "wb") as f:
        f.write(buffer.getvalue())
    return path


def _bars(ax: Any, data: dict[str, Any]) -> None:
    names = list(data["scenarios"])
    shown = [m for m in MODE_ORDER if any(m in modes for modes in data["scenarios"].values())]
    width = 0.8 / (len(shown) + 1)
    for k, m in enumerate(shown):
        xs, med, lo, hi = _series(data, names, m)
        if not xs:
            continue
        offset = (k - len(shown) / 2) * width
        ax.bar([x + offset for x in xs], med, width, color=COLOURS[m], label=f"{m} (ours)")
        ax.errorbar([x + offset for x in xs], med, yerr=[lo, hi], fmt="none", ecolor="black", capsize=2)
    paper = data.get("paper", {})
    for key, marker, label in (("with_s", "o", "paper: with"), ("without_s", "s", "paper: without")):
        pts = [(i, paper[n][key]) for i, n in enumerate(names) if paper.get(n, {}).get(key)]
        if pts:
            ax.scatter(
                [i + (len(shown) / 2) * width for i, _ in pts],
                [v for _, v in pts],
                marker=marker,
                facecolors="none",
                edgecolors="black",
                label=label,
                zorder=3,
            )
    ax.set_xticks(range(len(names)), names, rotation=15)
    ax.set_yscale("log")
    low, high = ax.get_ylim()
    ax.set_ylim(min(low, high / 100), high * 1.5)
    ax.set_ylabel("time to first valid plan [s]")
    ax.set_title("Table II and its ablation: time to the first valid plan")
    ax.legend(fontsize=8)


def _series(
    data: dict[str, Any], names: Sequence[str], mode: str
) -> tuple[list[int], list[float], list[float], list[float]]:
    xs, med, lo, hi = [], [], [], []
    for i, n in enumerate(names):
        s = data["scenarios"][n].get(mode)
        if s is None or s["time_s_median"] is None:
            continue
        xs.append(i)
        med.append(s["time_s_median"])
        lo.append(s["time_s_median"] - s["time_s_min"])
        hi.append(s["time_s_max"] - s["time_s_median"])
    return xs, med, lo, hi


def _scaling(ax: Any, data: dict[str, Any]) -> None:
    scaling = data["scaling"]
    pts = [p for p in scaling["points"] if p["solved"]]
    ns = [p["tasks"] for p in pts]
    ax.loglog(ns, [p["time_s"] for p in pts], "o-", label="first plan [s]")
    ax.loglog(ns, [p["planner_calls"] for p in pts], "s--", label="planner calls")
    if ns:
        ref = [pts[0]["time_s"] * n / ns[0] for n in ns]
        ax.loglog(ns, ref, ":", color="grey", label="linear reference")
    ax.set_xticks(ns, [str(n) for n in ns])
    ax.minorticks_off()
    ax.set_xlabel("tasks")
    ax.grid(True, which="major", alpha=0.3)
    ax.set_title(f"Scaling (time exponent {_num(scaling['exponents']['time_s'])})")
    ax.legend(fontsize=8)


def write_report(data: dict[str, Any], out_dir: Path, plot: bool = True) -> list[Path]:
    """Write ``bench.json``, ``bench.md`` and (with ``plot``) ``bench.png`` into ``out_dir``, each atomically."""
    import json

    paths = [out_dir / "bench.json", out_dir / "bench.md"]
    with atomic_write(paths[0]) as f:
        json.dump(data, f, indent=1)
    with atomic_write(paths[1]) as f:
        f.write(markdown(data))
    if plot:
        paths.append(write_plot(data, out_dir / "bench.png"))
    return paths
