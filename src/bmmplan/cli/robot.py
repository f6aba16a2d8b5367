"""``bmmplan robot``: a robot's agents, agent sets and limits."""

from __future__ import annotations

from typing import Annotated

import typer
from rich.table import Table

from bmmplan.cli.common import console, fail, load_robot
from bmmplan.errors import BmmplanError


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
