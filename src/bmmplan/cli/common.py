"""What every command shares: the consoles, the exit-2 error line, loading a robot.

Imports no command module, so that every command may import it.
"""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console
from rich.markup import escape

from bmmplan.robot.robot import Robot

MESH_DIR_OPTION = typer.Option(
    "--mesh-dir",
    help="A folder the problem's meshes may lie in, besides the problem file's own (repeatable).",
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
