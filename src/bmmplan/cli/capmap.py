"""The ``capmap`` command group: build and inspect cached capability maps.

Registered on the app in :mod:`bmmplan.cli`.
"""

from __future__ import annotations

import enum
from typing import Annotated

import typer
from rich.markup import escape
from rich.progress import BarColumn, Progress, TaskID, TextColumn, TimeElapsedColumn
from rich.table import Table

from bmmplan.cli.common import console, fail, load_robot
from bmmplan.errors import BmmplanError
from bmmplan.robot.agents import ARMS, Agent
from bmmplan.robot.capability import CapabilityMap, cache_dir, load_or_build, read_meta

capmap_app = typer.Typer(
    no_args_is_help=True, help="Capability maps: build them into the cache, list what is cached."
)


class ArmChoice(enum.StrEnum):
    """Which arm's map to build."""

    left = "left"
    right = "right"
    both = "both"


@capmap_app.command("build")
def build(
    robot: Annotated[str, typer.Option(help="A built-in robot name or an agents YAML path.")] = "bmm17",
    arm: Annotated[ArmChoice, typer.Option(help="Which arm.")] = ArmChoice.both,
    force: Annotated[bool, typer.Option(help="Rebuild even when a cached map matches.")] = False,
) -> None:
    """Build the default capability map of an arm (or both) into the cache."""

    try:
        rob = load_robot(robot)
    except BmmplanError as exc:
        raise fail(str(exc)) from None
    arms = ARMS if arm is ArmChoice.both else (Agent(arm.value),)
    columns = (TextColumn("{task.description}"), BarColumn(), TextColumn("{task.percentage:>3.0f}%"))
    for which in arms:
        path = CapabilityMap.cache_path(rob, which)
        if force:
            path.unlink(missing_ok=True)
        with Progress(*columns, TimeElapsedColumn(), console=console, transient=True) as bar:
            task = bar.add_task(f"{rob.name} {which.value} arm", total=1.0)

            def advance(fraction: float, bar: Progress = bar, task: TaskID = task) -> None:
                bar.update(task, completed=fraction)

            try:
                cap = load_or_build(rob, which, progress=advance)
            except BmmplanError as exc:
                raise fail(str(exc)) from None
        how = f"built in {cap.build_s:.1f} s" if cap.source == "built" else "already cached"
        console.print(
            f"[bold]{which.value}[/] arm: {how}; {cap.grid.size} voxels x {cap.reachable.shape[1]} cells, "
            f"{cap.reachable.mean():.1%} reachable -> {path}",
            highlight=False,
        )


@capmap_app.command("info")
def info() -> None:
    """List the cached capability maps."""

    folder = cache_dir()
    files = sorted(folder.glob("capmap-*.npz")) if folder.is_dir() else []
    console.print(f"cache directory: {folder} (set BMMPLAN_CACHE_DIR to move it)", highlight=False)
    if not files:
        console.print("no capability maps cached; build them with 'bmmplan capmap build'")
        return
    table = Table()
    for col in (
        "file",
        "robot",
        "built for",
        "voxel [m]",
        "directions",
        "roll bins",
        "samples",
        "build [s]",
        "MB",
    ):
        table.add_column(escape(col))
    for path in files:
        try:
            meta = read_meta(path)
        except (OSError, ValueError, KeyError):
            table.add_row(path.name, "unreadable", "", "", "", "", "", "", "")
            continue
        s = meta["settings"]
        table.add_row(
            path.name,
            str(meta["robot"]),
            str(meta["arm"]),
            f"{s['voxel']:.3f}",
            str(s["directions"]),
            str(s["roll_bins"]),
            f"{s['samples']:.2e}",
            f"{meta['build_s']:.1f}",
            f"{path.stat().st_size / 1e6:.1f}",
        )
    console.print(table)
