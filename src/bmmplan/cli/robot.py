"""``bmmplan robot``: a robot's agents, agent sets, limits and IK; ``bmmplan robot collisions``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from bmmplan.cli.common import console, fail, load_robot
from bmmplan.errors import BmmplanError
from bmmplan.robot.agents import ARMS
from bmmplan.robot.robot import Robot


def robot(
    name: Annotated[
        str, typer.Argument(help="A built-in robot name or an agents YAML path; or 'collisions'.")
    ] = "bmm17",
    agents: Annotated[
        str | None, typer.Argument(help="With 'collisions': the agents YAML (or built-in name).")
    ] = None,
    samples: Annotated[int, typer.Option("--samples", help="collisions: random configurations.")] = 5000,
    out: Annotated[
        Path | None,
        typer.Option("--out", help="collisions: the SRDF to write (default: NAME_disabled.srdf)."),
    ] = None,
    seed: Annotated[int, typer.Option("--seed", help="collisions: seed of the samples.")] = 0,
) -> None:
    """Load a robot with its collision geometry, check it, and show its agents, limits and IK.

    ``bmmplan robot collisions AGENTS_YAML`` instead writes the link pairs that need
    no collision check (adjacent, in collision at home, always, never), as an SRDF.
    """
    if name == "collisions":
        if agents is None:
            raise fail("robot collisions: give the agents YAML (or a built-in robot name)")
        _collisions(agents, samples, out, seed)
        return
    try:
        rob = load_robot(name)
        from bmmplan.robot.ik import ArmIK
        from bmmplan.robot.self_collision import check_home_free

        check_home_free(rob)
        iks = {arm: ArmIK(rob, arm) for arm in ARMS}
    except BmmplanError as exc:
        raise fail(str(exc)) from None
    _show(rob)
    for arm, ik in iks.items():
        how = (
            f"closed form (EAIK, {len(ik.solvers)} solver(s)"
            + (
                f", free joint {rob.joint_names[rob.indices(arm)[ik.free_joint]]})"
                if ik.free_joint is not None
                else ")"
            )
            if ik.closed_form
            else "numerical (no usable closed form)"
        )
        console.print(f"{arm.value} arm IK: {how}")


def _show(rob: Robot) -> None:
    console.print(
        f"[bold]{rob.name}[/]: {rob.nq} DOF, URDF {rob.urdf_path.name}, {len(rob.urdf.meshes)} mesh files, "
        f"{len(rob.disabled_pairs)} disabled pairs, model hash {rob.model_hash}"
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
        turn = rob.wrapping[i]
        lim.add_row(
            n,
            "turns" if turn else f"{jl.lower:.3f}",
            "turns" if turn else f"{jl.upper:.3f}",
            f"{jl.velocity:.3f}",
            f"{jl.acceleration:.2f}",
            f"{rob.home[i]:.2f}",
        )
    console.print(lim)


def _collisions(agents: str, samples: int, out: Path | None, seed: int) -> None:
    if samples < 1:
        raise fail(f"--samples: expected a positive number, got {samples}")
    try:
        rob = load_robot(agents)
        from bmmplan.robot.self_collision import classify_pairs, write_srdf

        target = out or Path(f"{rob.name}_disabled.srdf")
        with Progress(
            TextColumn("sampling"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), console=console
        ) as bar:
            task = bar.add_task("samples", total=samples)
            verdicts = classify_pairs(
                rob, samples, np.random.default_rng(seed), lambda done: bar.update(task, completed=done)
            )
        write_srdf(verdicts, rob.name, target)
    except BmmplanError as exc:
        raise fail(str(exc)) from None
    except OSError as exc:
        raise fail(f"{target}: cannot write: {exc.strerror}") from None
    counts = ", ".join(f"{len(p)} {reason.lower()}" for reason, p in verdicts.by_reason().items())
    console.print(f"{target}: {counts}; {len(verdicts.checked)} pairs stay checked ({samples} samples)")
    console.print(f"use it with 'disabled_collisions: {target.name}' in the agents file")
