"""``bmmplan schema`` and ``bmmplan check``: the problem file's schema, and a problem checked."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.markup import escape
from rich.table import Table

from bmmplan.cli.common import MESH_DIR_OPTION, console, fail
from bmmplan.errors import BmmplanError

if TYPE_CHECKING:
    from bmmplan.problem import Problem, Window


def schema() -> None:
    """Print the JSON Schema of problem files."""
    from bmmplan.problem import problem_json_schema

    typer.echo(json.dumps(problem_json_schema(), indent=2))


def check(
    problem: Annotated[
        str, typer.Argument(help="A problem file (.yaml, .yml or .json), or a built-in scenario name.")
    ],
    with_robot: Annotated[
        bool,
        typer.Option(
            "--robot/--no-robot", help="Also check the start, base poses and contacts against the robot."
        ),
    ] = True,
    mesh_dir: Annotated[list[Path] | None, MESH_DIR_OPTION] = None,
) -> None:
    """Validate a problem file; show its tasks, relations and temporal windows."""
    from bmmplan.api import resolve_problem
    from bmmplan.problem import check_against_robot, problem_robot, temporal_windows

    try:
        prob = resolve_problem(problem, mesh_dirs=mesh_dir or ())
        windows = temporal_windows(prob.network, source=prob.source)
        if with_robot:
            check_against_robot(prob, problem_robot(prob))
    except BmmplanError as exc:
        raise fail(str(exc)) from None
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
