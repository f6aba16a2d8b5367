"""The command-line front end: a thin typer app. Only this module prints."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from bmmplan.errors import BmmplanError
from bmmplan.robot.robot import Robot

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Task assignment and motion planning for bi-manual mobile manipulators.",
)
console = Console()
err_console = Console(stderr=True)


def fail(message: str, code: int = 2) -> typer.Exit:
    """Print one clear error line and return the exit to raise."""
    err_console.print(f"[bold red]error:[/] {message}", highlight=False)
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


def main() -> None:
    """Entry point of the ``bmmplan`` command."""
    app()
