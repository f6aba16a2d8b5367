"""Generated mixed task networks: every motion kind and relation, over several work areas.

A network of n tasks is a sequence of *motifs* (small task groups with their
objects), each placed in a *work area*: a table, with a wall for the
hold-and-drill motif, at a random floor pose (x, y, yaw) drawn from the seed on a
grid of cells ``cell`` metres apart around the robot's start. Motifs are written
in their area's frame (the table's centre on the floor, the robot working from
its -x side) and moved into the world with
:class:`~bmmplan.problem.transform.FloorTransform`. The motifs (``wall``, ``bar``,
``shift``, ``handover``, ``slide``, ``move``, ``visit``) are in
:mod:`bmmplan.bench.motifs`.

A motif waits for the one before it (precedence from its last tasks to the next
one's first) when either holds an object from one task to the next (two motifs
holding at once could need three arms), and at random otherwise. Every network of
12 tasks or more starts with one ``wall``, ``bar``, ``shift`` and ``handover`` motif
(in a random order), so that it holds every motion kind and every relation.

Extension point: a motif is a function ``(raw, name, area, slot) -> tasks`` in
:data:`~bmmplan.bench.motifs.MOTIFS`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from bmmplan.bench.motifs import ALL_KINDS_FROM, EVERY_KIND, MOTIFS, SLOTS, Area, wall_motif
from bmmplan.bench.scaling import TASKS_PER_MOTIF, box_obstacle
from bmmplan.errors import ProblemError
from bmmplan.problem.loading import problem_from_dict
from bmmplan.problem.model import Problem
from bmmplan.problem.transform import FloorTransform


@dataclass(frozen=True)
class MixedSettings:
    """The shape of a generated mixed network.

    Attributes:
        tasks: number of tasks (at least 1).
        cell: distance between the centres of two work areas' cells [m].
        precedence: chance that a motif waits for the one before it.
        kinds: the motif kinds to draw from (``wall`` and the names in :data:`MOTIFS`);
            empty: all, with ``wall``, ``bar``, ``shift`` and ``handover`` first from
            12 tasks on.
        seed: seed of the layout, the motifs and the relations.
    """

    tasks: int = 8
    cell: float = 6.0
    precedence: float = 0.5
    kinds: tuple[str, ...] = ()
    seed: int = 0


def mixed_network(settings: MixedSettings) -> dict[str, Any]:
    """The problem as plain data in the file layout (``docs/problem-format.md``).

    Raises:
        ProblemError: fewer than one task, or cells too close for two areas (< 5 m).
    """
    if settings.tasks < 1:
        raise ProblemError(
            f"expected at least 1, got {settings.tasks}", source="mixed_network", field="tasks"
        )
    if settings.cell < 5.0:
        raise ProblemError(
            f"expected at least 5.0 m, got {settings.cell}", source="mixed_network", field="cell"
        )
    rng = np.random.default_rng(settings.seed)
    unknown = sorted(set(settings.kinds) - {"wall", *MOTIFS})
    if unknown:
        raise ProblemError(
            f"unknown motif kinds {unknown}; known: wall, {', '.join(MOTIFS)}",
            source="mixed_network",
            field="kinds",
        )
    plan = _motif_sequence(settings.tasks, settings.kinds, rng)
    raw: dict[str, Any] = {
        "name": f"mixed_{settings.tasks}_seed{settings.seed}",
        "description": f"{settings.tasks} tasks in {len(plan)} motifs over generated work areas (seed {settings.seed}).",
        "robot": "bmm17",
        "start": {"base": [0.0, 0.0, float(rng.uniform(-math.pi, math.pi))]},
        "scene": {"obstacles": []},
        "objects": [],
        "tasks": [],
        "relations": [],
    }
    cells = _cells(len(plan), rng)
    area: Area | None = None
    slots: list[float] = []
    previous: list[str] = []
    for k, kind in enumerate(plan):
        if kind == "wall" or not slots:
            area = Area(area.index + 1 if area else 0, _cell_place(cells.pop(0), settings.cell, rng))
            slots = [] if kind == "wall" else [float(v) for v in rng.choice(SLOTS, 2, replace=False)]
            if kind != "wall":
                raw["scene"]["obstacles"].append(
                    box_obstacle(f"table_{area.index}", (0.8, 1.6, 0.75), (0.0, 0.0, 0.375), area.pose)
                )
        assert area is not None
        if kind == "wall":
            names = wall_motif(raw, f"m{k}", area, 0.0)
        else:
            names = MOTIFS[kind][1](raw, f"m{k}_{kind}", area, slots.pop())
        _order(raw, previous, names, rng.random() < settings.precedence)
        previous = names
    return raw


def _order(raw: dict[str, Any], before: list[str], after: list[str], chance: bool) -> None:
    """Make motif ``after`` wait for motif ``before`` when either holds objects from one
    task to the next (else their arms could be needed twice in a window), or by ``chance``."""
    handed = {(r["from"], r["to"]) for r in raw["relations"] if r["type"] == "immediacy"}
    if not before or not (len(before) > 1 or len(after) > 1 or chance):
        return
    ends = [a for a in before if not any(a == f for f, _ in handed)]
    starts = [b for b in after if not any(b == t for _, t in handed)]
    for a in ends:
        for b in starts:
            raw["relations"].append({"type": "precedence", "before": a, "after": b})


def mixed_problem(settings: MixedSettings) -> Problem:
    """The generated problem, loaded and checked like a file (:func:`problem_from_dict`).

    Raises:
        ProblemError: bad settings, or (a bug) a network the loader rejects.
    """
    return problem_from_dict(
        mixed_network(settings), source=f"<mixed_network {settings.tasks} tasks, seed {settings.seed}>"
    )


def _motif_sequence(tasks: int, only: tuple[str, ...], rng: np.random.Generator) -> list[str]:
    """Motif kinds adding up to ``tasks``: wall, bar, shift and handover first (from 12 tasks, unless
    ``only`` names the kinds), then random ones (of ``only`` when given)."""
    first = (
        [str(k) for k in rng.permutation(list(EVERY_KIND))] if tasks >= ALL_KINDS_FROM and not only else []
    )
    plan = first
    left = tasks - sum(_size(k) for k in plan)
    kinds = list(only) or ["wall", *MOTIFS]
    while left > 0:
        fits = [k for k in kinds if _size(k) <= left] or ["slide"]
        kind = str(fits[int(rng.integers(len(fits)))])
        plan.append(kind)
        left -= _size(kind)
    return plan


def _size(kind: str) -> int:
    return TASKS_PER_MOTIF if kind == "wall" else MOTIFS[kind][0]


def _cells(n: int, rng: np.random.Generator) -> list[tuple[int, int]]:
    """``n`` distinct grid cells around the start's cell (not the start's own), nearest rings first."""
    ring = 1
    out: list[tuple[int, int]] = []
    while len(out) < n:
        cells = [
            (i, j)
            for i in range(-ring, ring + 1)
            for j in range(-ring, ring + 1)
            if max(abs(i), abs(j)) == ring
        ]
        out += [cells[int(k)] for k in rng.permutation(len(cells))]
        ring += 1
    return out[:n]


def _cell_place(cell: tuple[int, int], size: float, rng: np.random.Generator) -> FloorTransform:
    """An area's floor pose: its cell's centre, shifted a little, turned any way."""
    dx, dy = rng.uniform(-0.15 * size, 0.15 * size, 2)
    return FloorTransform(
        float(rng.uniform(-math.pi, math.pi)), cell[0] * size + float(dx), cell[1] * size + float(dy)
    )
