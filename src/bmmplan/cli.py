"""The command-line front end: a thin typer app. Only this module prints."""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from bmmplan.errors import BmmplanError
from bmmplan.robot.robot import Robot

if TYPE_CHECKING:
    from bmmplan.problem import Problem, Window

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Task assignment and motion planning for bi-manual mobile manipulators.",
)
console = Console()
err_console = Console(stderr=True)


def fail(message: str, code: int = 2) -> typer.Exit:
    """Print one unwrapped error line (file and field paths stay on it) and return the exit to raise."""
    err_console.print(f"[bold red]error:[/] {escape(message)}", highlight=False, soft_wrap=True)
    return typer.Exit(code)


def load_robot(name_or_path: str) -> Robot:
    """A built-in robot by name, or an agents YAML by path."""
    if Path(name_or_path).suffix in (".yaml", ".yml"):
        return Robot.load(name_or_path)
    return Robot.builtin(name_or_path)


@app.callback()
def _main(
    verbose: Annotated[bool, typer.Option("--verbose", "-v", help="Log progress to stderr.")] = False,
) -> None:
    logging.basicConfig(
        level=logging.INFO if verbose else logging.WARNING, format="%(levelname)s %(name)s: %(message)s"
    )


@app.command()
def robot(
    name: Annotated[str, typer.Argument(help="A built-in robot name or an agents YAML path.")] = "bmm17",
) -> None:
    """Show a robot's agents, agent sets and joint limits."""
    try:
        rob = load_robot(name)
    except BmmplanError as exc:
        raise fail(str(exc)) from None
    console.print(
        f"[bold]{rob.name}[/]: {rob.nq} DOF, URDF {rob.urdf_path.name}, model hash {rob.model_hash}"
    )
    sets = Table(title="agent sets (expansion order)")
    for col in ("rank", "agent set", "DOF", "joints"):
        sets.add_column(col)
    for s in rob.agent_sets:
        sets.add_row(
            str(s.rank),
            s.name,
            str(s.dof),
            f"{rob.joint_names[s.indices[0]]} .. {rob.joint_names[s.indices[-1]]}",
        )
    console.print(sets)
    lim = Table(title="joint limits")
    for col in ("joint", "lower", "upper", "velocity", "acceleration", "home"):
        lim.add_column(col, justify="right" if col != "joint" else "left")
    for i, (n, jl) in enumerate(rob.limits().items()):
        lim.add_row(
            n,
            f"{jl.lower:.3f}",
            f"{jl.upper:.3f}",
            f"{jl.velocity:.3f}",
            f"{jl.acceleration:.2f}",
            f"{rob.home[i]:.2f}",
        )
    console.print(lim)


def _error_line(message: str) -> typer.Exit:
    """The exit-2 error line (kept for the commands that call it by this name)."""
    return fail(message)


@app.command()
def schema() -> None:
    """Print the JSON Schema of problem files."""
    from bmmplan.problem import problem_json_schema

    typer.echo(json.dumps(problem_json_schema(), indent=2))


@app.command()
def check(
    problem: Annotated[str, typer.Argument(help="A problem file (.yaml, .yml or .json).")],
    with_robot: Annotated[
        bool, typer.Option("--robot/--no-robot", help="Also check the start and contacts against the robot.")
    ] = True,
) -> None:
    """Validate a problem file; show its tasks, relations and temporal windows."""
    from bmmplan.problem import check_against_robot, load_problem, temporal_windows

    try:
        prob = load_problem(problem)
        windows = temporal_windows(prob.network, source=prob.source)
        if with_robot:
            check_against_robot(prob, load_robot(prob.robot))
    except BmmplanError as exc:
        raise _error_line(str(exc)) from None
    for table in _problem_tables(prob, windows):
        console.print(table)
    console.print(
        f"[bold green]valid:[/] {escape(problem)}: {len(prob.network.tasks)} tasks, "
        f"{len(prob.network.relations)} relations, {len(windows)} windows",
        highlight=False,
        soft_wrap=True,
    )


def _problem_tables(prob: Problem, windows: tuple[Window, ...]) -> tuple[Table, Table, Table]:
    """The tasks, relations and windows of a checked problem as tables."""
    from bmmplan.problem import RelationKind, window_of

    tasks = Table(title=f"tasks of {prob.name} (robot {Path(prob.robot).name})")
    for col in ("window", "task", "object", "arms", "motion", "pre", "post", "hold"):
        tasks.add_column(col, no_wrap=col == "task")
    for t in prob.network.tasks:
        tasks.add_row(
            str(window_of(windows, t.name)),
            t.name,
            t.object,
            str(t.agent_count),
            t.motion.value,
            str(len(t.pre)) if t.pre else "as found",
            str(len(t.post)),
            "yes" if t.hold else "",
        )
    words = {
        RelationKind.PRECEDENCE: "ends before {b} starts",
        RelationKind.IMMEDIACY: "hands its object over to {b}",
        RelationKind.CONCURRENCE: "contains {b}",
    }
    relations = Table(title="relations")
    for col in ("#", "type", "meaning"):
        relations.add_column(col)
    for i, r in enumerate(prob.network.relations):
        relations.add_row(str(i), r.kind.value, f"{r.first} " + words[r.kind].format(b=r.second))
    table = Table(title="temporal windows")
    for col in ("window", "tasks"):
        table.add_column(col)
    for w in windows:
        table.add_row(str(w.index), ", ".join(w.tasks))
    return tasks, relations, table


def main() -> None:
    """Entry point of the ``bmmplan`` command."""
    app()


def _register() -> None:
    from bmmplan.cli_bench import bench
    from bmmplan.cli_capmap import capmap_app
    from bmmplan.cli_solve import scenarios, solve
    from bmmplan.cli_validate import validate

    app.command()(solve)
    app.command()(scenarios)
    app.add_typer(capmap_app, name="capmap")
    app.command()(validate)
    app.command()(bench)


_register()
