"""The ``validate`` command (registered on the app in :mod:`bmmplan.cli`)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape
from rich.table import Table

from bmmplan.cli.common import console, fail
from bmmplan.errors import BmmplanError


def validate(
    solution: Annotated[
        Path, typer.Argument(help="A solution.json, or the output folder that holds one.", show_default=False)
    ],
    problem: Annotated[
        str | None,
        typer.Option(
            "--problem",
            help="The problem file or built-in scenario name; default: problem.source of the solution.",
        ),
    ] = None,
) -> None:
    """Check a plan independently of the planner: limits, collisions, continuity, objects, relations.

    Exit 0 when the plan is valid, 1 with every violation listed, 2 when the
    solution or problem cannot be read.
    """
    from bmmplan.validation import validate as run_validation
    from bmmplan.validation.resolve import load_problem_spec

    try:
        inside = solution.is_dir() and (solution / "solution.json").is_file()
    except (OSError, ValueError):  # a name too long: left to the reader to say
        inside = False
    path = solution / "solution.json" if inside else solution
    try:
        prob = load_problem_spec(problem) if problem is not None else None
        report = run_validation(path, prob)
    except BmmplanError as exc:
        raise fail(str(exc)) from None
    families = len(report.families)
    summary = (
        f"{len(report.checks)} checks in {families} families, {report.samples} samples, "
        f"{report.configurations_checked} configurations collision-checked, {report.elapsed_s:.2f} s"
    )
    if report.valid:
        console.print(
            f"[bold green]valid:[/] {escape(str(path))}: {summary}", highlight=False, soft_wrap=True
        )
        return
    table = Table(title=f"{len(report.violations)} violation(s) in {escape(str(path))}")
    table.add_column("check", no_wrap=True)
    table.add_column(escape("time [s]"), justify="right", no_wrap=True)
    table.add_column("message")
    for v in report.violations:
        table.add_row(v.check, f"{v.time:.3f}", escape(v.message))
    console.print(table)
    counts = ", ".join(f"{check} {n}" for check, n in sorted(report.counts().items()))
    console.print(
        f"[bold red]invalid:[/] {len(report.violations)} violation(s) ({counts}); {summary}",
        highlight=False,
        soft_wrap=True,
    )
    raise typer.Exit(1)
