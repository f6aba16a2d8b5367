"""Generated task networks for the scaling benchmark: pick-hold-drill motifs along a long wall.

One motif is the paper's Fig. 1/2 network (the ``attach_board`` scenario): pick a
board and a drill from a table, hold the board on the wall and drill it (4
tasks). A network of n tasks repeats the motif n / 4 times along a wall that
grows with it, each motif with its own table, board and drill, ``spacing``
metres further along +x than the one before. With ``ordered`` the motifs are
done one after the other (the next picks wait for the board before to be held
and drilled), so every motif adds two temporal windows; without it every pick
shares window 0 and every hold-and-drill window 1.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from bmmplan.errors import ProblemError
from bmmplan.problem.loading import problem_from_dict
from bmmplan.problem.model import Problem

TASKS_PER_MOTIF = 4
_HALF_PI = 1.5707963
_PI = 3.1415927


@dataclass(frozen=True)
class WallSettings:
    """The shape of a generated wall network.

    Attributes:
        tasks: number of tasks, a positive multiple of 4.
        spacing: distance between two motifs along the wall [m].
        jitter: largest random shift of a motif's board and drill along its
            table (y), and of the board's place on the wall with its hole (x) [m].
        ordered: the motifs are done in sequence (precedence between them).
        seed: seed of the jitter.
    """

    tasks: int = 4
    spacing: float = 3.0
    jitter: float = 0.0
    ordered: bool = True
    seed: int = 0


def wall_network(settings: WallSettings) -> dict[str, Any]:
    """The problem as plain data in the file layout (``docs/problem-format.md``).

    Raises:
        ProblemError: ``tasks`` is not a positive multiple of 4, or ``spacing``
            leaves no room for a table between two motifs (< 2 m).
    """
    if settings.tasks < TASKS_PER_MOTIF or settings.tasks % TASKS_PER_MOTIF:
        raise ProblemError(
            f"expected a positive multiple of {TASKS_PER_MOTIF}, got {settings.tasks}",
            source="wall_network",
            field="tasks",
        )
    if settings.spacing < 2.0:
        raise ProblemError(
            f"expected at least 2.0 m, got {settings.spacing}", source="wall_network", field="spacing"
        )
    rng = np.random.default_rng(settings.seed)
    motifs = settings.tasks // TASKS_PER_MOTIF
    length = motifs * settings.spacing
    raw: dict[str, Any] = {
        "name": f"wall_{settings.tasks}",
        "description": f"{motifs} pick-hold-drill motifs along a {length:g} m wall (generated).",
        "robot": "bmm17",
        "start": {"base": [0.0, 0.0, 0.0]},
        "scene": {"obstacles": [_box("wall", (length, 0.1, 2.0), (length / 2, 2.05, 1.0))]},
        "objects": [],
        "tasks": [],
        "relations": [],
    }
    for k in range(motifs):
        shift = rng.uniform(-settings.jitter, settings.jitter, size=3)
        _add_motif(raw, k, k * settings.spacing, shift)
        if settings.ordered and k > 0:
            for first in (f"hold_part_{k - 1}", f"attach_part_{k - 1}"):
                for then in (f"pick_part_{k}", f"pick_tool_{k}"):
                    raw["relations"].append({"type": "precedence", "before": first, "after": then})
    return raw


def wall_problem(settings: WallSettings) -> Problem:
    """The generated problem, loaded and checked like a file (:func:`problem_from_dict`).

    Raises:
        ProblemError: bad settings, or (a bug) a network the loader rejects.
    """
    return problem_from_dict(wall_network(settings), source=f"<wall_network {settings.tasks} tasks>")


PoseAt = Callable[..., list[float]]
"""Maps a pose given in a motif's frame, ``(x, y, z, (roll, pitch, yaw))``, to its world numbers."""


def box_obstacle(
    name: str, size: tuple[float, float, float], at: tuple[float, float, float], place: PoseAt | None = None
) -> dict[str, Any]:
    """A box obstacle in the file layout, centred at ``at`` (mapped by ``place`` when given)."""
    pose = place(*at, (0.0, 0.0, 0.0)) if place is not None else [*at, 0.0, 0.0, 0.0]
    return {"name": name, "shape": {"type": "box", "size": list(size)}, "pose": pose}


def _box(name: str, size: tuple[float, float, float], at: tuple[float, float, float]) -> dict[str, Any]:
    return box_obstacle(name, size, at)


def _add_motif(raw: dict[str, Any], k: int, dx: float, shift: np.ndarray) -> None:
    """Motif ``k``: the attach_board network moved ``dx`` along x; ``shift``: (board y, drill y, hole x)."""

    def along(x: float, y: float, z: float, rpy: tuple[float, float, float]) -> list[float]:
        return [x + 2.4 + dx, y, z, *rpy]

    raw["scene"]["obstacles"].append(_box(f"table_{k}", (0.8, 1.2, 0.75), (2.4 + dx, 0.0, 0.375)))
    place_wall_motif(raw, str(k), along, shift=tuple(float(v) for v in shift))


def place_wall_motif(
    raw: dict[str, Any],
    suffix: str,
    place: PoseAt,
    wall: str | None = None,
    shift: tuple[float, ...] = (0.0, 0.0, 0.0),
) -> list[str]:
    """Add the attach_board network to ``raw``: its objects, tasks and relations, named
    ``..._<suffix>``, in a frame whose origin is the table's centre on the floor (the
    robot works from the table's -x side, the wall 2 m to its +y), mapped by ``place``.

    Args:
        raw: the problem data to extend.
        suffix: ends every name the motif adds.
        place: the motif frame to world numbers.
        wall: when given, add a table and a 3 m wall of this area, named with it.
        shift: (board y, drill y, hole x) [m], random shifts of the motif's poses.

    Returns:
        The motif's task names, first to last.
    """
    board_y, drill_y, hole_x = shift
    board, drill = f"board_{suffix}", f"drill_{suffix}"
    if wall is not None:
        raw["scene"]["obstacles"] += [
            box_obstacle(f"table_{wall}", (0.8, 1.2, 0.75), (0.0, 0.0, 0.375), place),
            box_obstacle(f"wall_{wall}", (3.0, 0.1, 2.0), (-0.9, 2.05, 1.0), place),
        ]
    raw["objects"] += [
        {
            "name": board,
            "shape": {"type": "box", "size": [0.4, 0.3, 0.02]},
            "pose": place(-0.25, 0.25 + board_y, 0.903, (_HALF_PI, 0.0, -_HALF_PI)),
            "grasps": [
                {"name": "face_left", "pose": [-0.12, 0.0, 0.035, 0.0, _PI, 0.0]},
                {"name": "face_left_flipped", "pose": [-0.12, 0.0, 0.035, _PI, 0.0, 0.0]},
            ],
        },
        {
            "name": drill,
            "shape": {"type": "box", "size": [0.05, 0.05, 0.2]},
            "pose": place(-0.25, -0.25 + drill_y, 0.778, (_PI, -_HALF_PI, 0.0)),
            "grasps": [
                {"name": "body", "pose": [0.0, 0.0, -0.03, 0.0, -_HALF_PI, 0.0]},
                {"name": "body_flipped", "pose": [0.0, 0.0, -0.03, -0.7071068, 0.0, 0.7071068, 0.0]},
            ],
        },
    ]
    hole_rpy = (-_HALF_PI, -_HALF_PI, 0.0)
    names = [f"pick_part_{suffix}", f"pick_tool_{suffix}", f"hold_part_{suffix}", f"attach_part_{suffix}"]
    raw["tasks"] += [
        {
            "name": names[0],
            "object": board,
            "post": [place(-0.25, 0.25 + board_y, 1.05, (_HALF_PI, 0, -_HALF_PI))],
        },
        {
            "name": names[1],
            "object": drill,
            "post": [place(-0.25, -0.25 + drill_y, 0.93, (_PI, -_HALF_PI, 0))],
        },
        {
            "name": names[2],
            "object": board,
            "post": [place(-0.9 + hole_x, 1.987, 1.05, (_HALF_PI, 0.0, 0.0))],
            "hold": True,
        },
        {
            "name": names[3],
            "object": drill,
            "motion": "keyframes",
            "keyframes": [place(-0.78 + hole_x, 1.774, 1.0, hole_rpy)],
            "post": [place(-0.78 + hole_x, 1.874, 1.0, hole_rpy)],
        },
    ]
    raw["relations"] += [
        {"type": "immediacy", "from": names[0], "to": names[2]},
        {"type": "immediacy", "from": names[1], "to": names[3]},
        {"type": "concurrence", "container": names[2], "embedded": names[3]},
    ]
    return names
