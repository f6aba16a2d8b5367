"""The command-line front end: a thin typer app, one module per command. Only this package prints."""

from __future__ import annotations

import logging
from typing import Annotated

import typer

from bmmplan.cli.bench import bench
from bmmplan.cli.capmap import capmap_app
from bmmplan.cli.problem import check, schema
from bmmplan.cli.robot import robot
from bmmplan.cli.solve import scenarios, solve
from bmmplan.cli.validate import validate

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Task assignment and motion planning for bi-manual mobile manipulators.",
)


@app.callback()
def _main(
    verbose: Annotated[bool, typer.Option("--verbose", "-v", help="Log progress to stderr.")] = False,
) -> None:
    logging.basicConfig(
        level=logging.INFO if verbose else logging.WARNING, format="%(levelname)s %(name)s: %(message)s"
    )


app.command()(solve)
app.command()(scenarios)
app.command()(robot)
app.command()(schema)
app.command()(check)
app.add_typer(capmap_app, name="capmap")
app.command()(validate)
app.command()(bench)


def main() -> None:
    """Entry point of the ``bmmplan`` command."""
    app()
