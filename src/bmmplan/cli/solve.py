"""The ``solve`` and ``scenarios`` commands (registered on the app in :mod:`bmmplan.cli`)."""

from __future__ import annotations

import enum
import logging
import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.live import Live
from rich.markup import escape
from rich.table import Table
from rich.text import Text

from bmmplan.api import resolve_problem, robot_for
from bmmplan.cli.common import MESH_DIR_OPTION, console, fail
from bmmplan.errors import BmmplanError
from bmmplan.problem.build import check_against_robot
from bmmplan.problem.model import Problem
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_description, scenario_names
from bmmplan.search_result import ProgressEvent, SearchResult

if TYPE_CHECKING:
    from bmmplan.assignment.spatial import SpatialSettings
    from bmmplan.validation import ValidationReport

logger = logging.getLogger(__name__)


class ModeChoice(enum.StrEnum):
    """Search modes offered on the command line."""

    full = "full"
    no_spatial = "no-spatial"
    no_caching = "no-caching"
    no_rules = "no-rules"
    baseline = "baseline"


def scenarios() -> None:
    """List the built-in scenarios: their names, then a short description of each."""

    names = scenario_names()
    for name in names:
        console.print(name, highlight=False)
    console.print()
    for name in names:
        console.print(f"[bold]{name}[/]: {scenario_description(name)}", highlight=False)


def solve(
    problem: Annotated[
        str, typer.Argument(help="A problem file, or a built-in scenario name.")
    ] = "attach_board",
    out: Annotated[Path, typer.Option("--out", help="Where the outputs go.")] = Path("bmmplan-out"),
    seed: Annotated[int, typer.Option("--seed", help="Seed of every random choice.")] = 0,
    time_limit: Annotated[
        float, typer.Option("--time-limit", help=escape("Overall limit t_max [s]."))
    ] = 60.0,
    mode: Annotated[
        ModeChoice,
        typer.Option(
            "--mode",
            help=(
                "full: the paper's method (task rules, spatial checks, caching); no-spatial, "
                "no-caching, no-rules: full without that technique; baseline: none of the three."
            ),
        ),
    ] = ModeChoice.full,
    improve: Annotated[
        float | None,
        typer.Option(
            "--improve",
            help=escape(
                "After the first plan, look for a faster one this long [s]; 0: the first plan only. "
                "Default: twice the first plan's search time, within 2-10 s, or until a plan "
                "is within 1.25x its lower bound (the plan then depends on the machine's speed)."
            ),
            show_default=False,
        ),
    ] = None,
    improve_assignments: Annotated[
        int,
        typer.Option(
            "--improve-assignments",
            help=escape(
                "Instead of --improve: after the first plan, plan the motion of this many more "
                "complete assignments (the same seed then gives the same plan)."
            ),
        ),
    ] = 0,
    no_viz: Annotated[
        bool, typer.Option("--no-viz", help="Write solution.json and trajectory.csv only.")
    ] = False,
    sequential: Annotated[
        bool,
        typer.Option(
            "--sequential", help="Run the tasks one after another (default: independent tasks overlap)."
        ),
    ] = False,
    mesh_dir: Annotated[list[Path] | None, MESH_DIR_OPTION] = None,
) -> None:
    """Assign agents, sequence the tasks and plan every agent's trajectory."""

    if time_limit <= 0:
        raise fail(f"--time-limit: expected a positive number of seconds, got {time_limit}")
    if improve is not None and not improve >= 0:
        raise fail(f"--improve: expected a number of seconds >= 0, got {improve}")
    if improve_assignments < 0:
        raise fail(f"--improve-assignments: expected a count >= 0, got {improve_assignments}")
    try:
        prob = resolve_problem(problem, mesh_dirs=mesh_dir or ())
        robot = robot_for(prob)
        check_against_robot(prob, robot)  # before anything is printed: bad input is one error line
    except BmmplanError as exc:
        raise fail(str(exc)) from None
    from bmmplan.search import TwoLayerSearch
    from bmmplan.search_setup import Mode, SearchSettings

    settings = SearchSettings(
        mode=Mode(mode.value),
        time_limit=time_limit,
        improve_time=improve,
        improve_assignments=improve_assignments,
        seed=seed,
        spatial=_spatial(),
        parallel=not sequential,
    )
    console.print(
        f"[bold]{prob.name}[/]: {len(prob.network.tasks)} tasks, mode {mode.value}, seed {seed}, t_max {time_limit:g} s"
    )
    t0 = time.perf_counter()
    status = Text("preparing (capability maps, IK)...")
    improving = False  # a plan was found: the search is improving it
    with Live(status, console=console, refresh_per_second=8, transient=True) as live:

        def progress(event: ProgressEvent) -> None:
            nonlocal improving
            what = {"branch": "assigning", "motion": "planning motion", "plan": "plan found"}[event.kind]
            line = (
                f"{time.perf_counter() - t0:6.1f} s  window {event.window + 1}  {what}  "
                f"branches {event.branches}  planner calls {event.planner_calls}"
            )
            if event.kind == "plan":
                line += f"  cost {event.cost:.1f} s  best {event.best:.1f} s"
                if event.bound > 0:
                    line += f" ({event.best / event.bound:.2f}x its lower bound)"
            elif improving:
                line = f"improving: {line}"
            improving = improving or event.kind == "plan"
            live.update(Text(line))

        try:
            search = TwoLayerSearch(prob, robot, settings, progress=progress)
            live.update(Text("searching..."))
            result = search.run()
        except BmmplanError as exc:
            raise fail(str(exc)) from None
    from bmmplan.solution import solution_dict

    data = solution_dict(result, prob, robot, mode.value, seed)
    check = _validated(data, prob, robot) if result.plan is not None else None
    try:
        paths = _write(data, prob, robot, out, no_viz)
    except (BmmplanError, OSError) as exc:
        raise fail(f"{out}: cannot write the outputs: {exc}") from None
    _report(result, paths, check)
    if not result.solved or (check is not None and not check.valid):
        raise typer.Exit(1)


def _validated(data: dict[str, Any], prob: Problem, robot: Robot) -> ValidationReport:
    """The plan checked by the independent validator before it is written; an invalid
    plan's data is marked ``status: invalid`` with its violations (docs/solution-format.md)."""
    from bmmplan.validation import validate

    report = validate(data, prob, robot=robot)
    data["validation"] = {
        "valid": report.valid,
        "checks": len(report.checks),
        "configurations": report.configurations_checked,
        "elapsed_s": report.elapsed_s,
        "violations": [{"check": v.check, "time": v.time, "message": v.message} for v in report.violations],
    }
    if not report.valid:
        data["status"] = "invalid"
    return report


def _spatial() -> SpatialSettings:
    """Spatial settings: the capability map only where its module is installed."""
    import importlib.util

    from bmmplan.assignment.spatial import SpatialSettings

    return SpatialSettings(
        use_capability_map=importlib.util.find_spec("bmmplan.robot.capability") is not None
    )


def _write(data: dict[str, Any], prob: Problem, robot: Robot, out: Path, no_viz: bool) -> list[Path]:
    from bmmplan.solution import write_solution

    paths = write_solution(data, out)
    if not no_viz:
        from bmmplan.viz import write_views

        paths += write_views(data, prob, robot, out)
    return paths


def _report(result: SearchResult, paths: list[Path], check: ValidationReport | None) -> None:

    st = result.stats
    if result.plan is not None:
        plan = result.plan
        title = f"plan: execution time {plan.cost:.2f} s"
        if plan.parallel:
            title += f" (parallel; {plan.sequential_time:.2f} s sequential, {plan.sequential_time / plan.cost:.2f}x)"
        table = Table(title=escape(title + _gap(result)))
        for col in ("task", "agent set", "start [s]", "end [s]", "duration [s]"):
            table.add_column(escape(col), justify="left" if col in ("task", "agent set") else "right")
        for r in result.plan.schedule:
            table.add_row(r.task, r.agents, f"{r.start:.2f}", f"{r.end:.2f}", f"{r.duration:.2f}")
        console.print(table)
        console.print(_improvement(result), highlight=False)
        console.print(
            f"first plan after {result.first_plan_s:.2f} s; search {result.elapsed_s:.2f} s; "
            f"planner calls {st['planner_calls']} ({st['p2p_failed']} failed); IK calls {st['ik_calls']}; "
            f"nodes {st['nodes_generated']} ({sum(st['nodes_pruned'].values())} pruned); cache hits {st['cache_hits']}"
        )
        assert check is not None
        if check.valid:
            console.print(
                f"[bold green]validated:[/] {len(check.checks)} checks, "
                f"{check.configurations_checked} configurations collision-checked, no violation"
            )
        else:
            console.print(
                f"[bold red]invalid plan:[/] the validator found {len(check.violations)} violation(s); "
                "written with status 'invalid', without trajectory.csv:"
            )
            for v in check.violations:
                console.print(f"  {v.check} at {v.time:.3f} s: {escape(v.message)}", highlight=False)
    else:
        console.print(f"[bold red]no plan[/] ({result.status.value} after {result.elapsed_s:.1f} s). Why:")
        assert result.report is not None
        for line in result.report.lines():
            console.print(f"  {line}", highlight=False)
    console.print("outputs: " + ", ".join(str(p) for p in paths), highlight=False)


def _gap(result: SearchResult) -> str:
    """ ", lower bound B s (R x)" for the plan's title."""
    if result.bound is None or result.plan is None:
        return ""
    return f", lower bound {result.bound.value:.2f} s ({result.bound.ratio(result.plan.cost):.2f}x)"


def _improvement(result: SearchResult) -> str:
    """What the improvement after the first plan did, in one line."""
    first, bound = result.first_plan, result.first_bound
    if first is None or result.plan is None or result.first_plan_s is None:
        return ""
    ratio = f" ({bound.ratio(first.cost):.2f}x its lower bound)" if bound is not None else ""
    if result.improve_assignments == 0:
        return f"first plan {first.cost:.2f} s{ratio}; no other assignment tried after it"
    return (
        f"first plan {first.cost:.2f} s{ratio}; improved to {result.plan.cost:.2f} s in "
        f"{result.elapsed_s - result.first_plan_s:.1f} s ({result.improve_assignments} more assignments "
        f"planned, {result.plans_found} plans)"
    )
