"""The motifs of the generated mixed networks (:mod:`bmmplan.bench.scaling_mixed`): small task
groups with their objects, written in a work area's frame (the table's centre on the floor,
the robot working from its -x side) and moved into the world by the area's floor pose.

============ ===== ====================================================================
motif        tasks what
============ ===== ====================================================================
``wall``     4     the attach_board network (:mod:`bmmplan.bench.scaling`): two free
                   picks, a hold on the wall (immediacy) and a drill through key frames
                   (concurrence)
``bar``      2     a rod taken with both arms: a straight two-arm lift, then a two-arm
                   free carry back onto the table (immediacy)
``shift``    3     a pick (free) ending at a ``base_post``, the object held still while
                   the base steps sideways to another ``base_post``, a put back (immediacy)
``handover`` 3     a bar lifted by one arm, passed to the other (``handover``, at a pose
                   the planner finds) and laid down by it 10 cm further on (immediacy)
``slide``    1     a straight-line slide along the table (``linear``)
``move``     1     a free pick and place along the table
``visit``    1     a pick and place through a key frame (``keyframes``)
============ ===== ====================================================================

Extension point: a motif is a function ``(raw, name, area, slot) -> tasks`` in
:data:`MOTIFS`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from bmmplan.bench.scaling import place_wall_motif
from bmmplan.geometry import Pose
from bmmplan.problem.transform import FloorTransform

_HALF_PI = math.pi / 2
_LYING = (math.pi, -_HALF_PI, 0.0)  # a tool lying on the table, its +z along the area's +x
_TOOL_GRASPS = [
    {"name": "body", "pose": [0.0, 0.0, -0.03, 0.0, -_HALF_PI, 0.0]},
    {"name": "body_flipped", "pose": [0.0, 0.0, -0.03, -0.7071068, 0.0, 0.7071068, 0.0]},
]
_ROD_GRASPS = [
    {"name": "near_end", "pose": [0.0, 0.0, -0.43, 0.0, _HALF_PI, 0.0], "arm": "right"},
    {"name": "near_end_flipped", "pose": [0.0, 0.0, -0.43, 0.0, _HALF_PI, math.pi], "arm": "right"},
    {"name": "middle", "pose": [0.0, 0.0, -0.25, 0.0, _HALF_PI, 0.0], "arm": "left"},
    {"name": "middle_flipped", "pose": [0.0, 0.0, -0.25, 0.0, _HALF_PI, math.pi], "arm": "left"},
]
_BAR_GRASPS = [  # from above at either end, fingers across its width, 1.2 cm above its axis
    {"name": "end_a", "pose": [-0.1, 0.0, 0.012, math.pi, 0.0, 0.0]},
    {"name": "end_b", "pose": [0.1, 0.0, 0.012, math.pi, 0.0, 0.0]},
]
_TOOL_Z = 0.778  # a lying tool's centre on a 0.75 m table
_STAND = -1.10  # where the base stands at a bench table (area x) [m]: the idle arm's gripper clear of it
SLOTS = (-0.5, 0.0, 0.5)  # places along a bench table (area y) [m]; an area takes two motifs


@dataclass(frozen=True)
class Area:
    """A work area: its index and its floor pose."""

    index: int
    place: FloorTransform

    def pose(self, x: float, y: float, z: float, rpy: tuple[float, float, float] = _LYING) -> list[float]:
        """A pose given in the area's frame, as 7 world numbers (x y z qx qy qz qw)."""
        return self.place.apply(Pose.from_xyz_rpy(x, y, z, *rpy)).as_list()

    def base(self, x: float, y: float, yaw: float = 0.0) -> list[float]:
        """A base pose given in the area's frame, as world (x, y, yaw)."""
        return list(self.place.apply_base((x, y, yaw)))


Motif = Callable[[dict[str, Any], str, Area, float], list[str]]


def _tool(raw: dict[str, Any], name: str, area: Area, x: float, y: float) -> None:
    shape = {"type": "box", "size": [0.05, 0.05, 0.2]}
    raw["objects"].append(
        {"name": name, "shape": shape, "pose": area.pose(x, y, _TOOL_Z), "grasps": _TOOL_GRASPS}
    )


def _slide(raw: dict[str, Any], name: str, area: Area, y: float) -> list[str]:
    _tool(raw, f"{name}_tool", area, -0.25, y - 0.075)
    post = area.pose(-0.25, y + 0.075, _TOOL_Z)  # slid along the table top
    raw["tasks"].append({"name": name, "object": f"{name}_tool", "motion": "linear", "post": [post]})
    return [name]


def _move(raw: dict[str, Any], name: str, area: Area, y: float) -> list[str]:
    _tool(raw, f"{name}_tool", area, -0.25, y - 0.1)
    post = area.pose(-0.25, y + 0.1, _TOOL_Z)
    raw["tasks"].append({"name": name, "object": f"{name}_tool", "post": [post]})
    return [name]


def _visit(raw: dict[str, Any], name: str, area: Area, y: float) -> list[str]:
    _tool(raw, f"{name}_tool", area, -0.25, y)
    via = area.pose(-0.3, y, _TOOL_Z + 0.2)
    post = area.pose(-0.2, y + 0.1, _TOOL_Z)
    raw["tasks"].append(
        {"name": name, "object": f"{name}_tool", "motion": "keyframes", "keyframes": [via], "post": [post]}
    )
    return [name]


def _shift(raw: dict[str, Any], name: str, area: Area, y: float) -> list[str]:
    obj = f"{name}_tool"
    _tool(raw, obj, area, -0.35, y)  # near the edge: within reach of the base standing clear
    up = area.pose(-0.35, y, _TOOL_Z + 0.15)
    pick, hold, put = f"{name}_pick", f"{name}_hold", f"{name}_put"
    # the pick ends with the base squarely in front of the tool, the hold steps it sideways,
    # the put lays the tool back where it was
    bases = [area.base(_STAND, y + side, 0.0) for side in (-0.2, 0.2)]
    raw["tasks"] += [
        {"name": pick, "object": obj, "post": [up], "base_post": [area.base(_STAND, y, 0.0)]},
        {"name": hold, "object": obj, "motion": "still", "post": [up], "base_post": bases},
        {"name": put, "object": obj, "post": [area.pose(-0.35, y, _TOOL_Z)]},
    ]
    raw["relations"] += [
        {"type": "immediacy", "from": pick, "to": hold},
        {"type": "immediacy", "from": hold, "to": put},
    ]
    return [pick, hold, put]


def _handover(raw: dict[str, Any], name: str, area: Area, y: float) -> list[str]:
    obj = f"{name}_baton"
    along = (0.0, 0.0, _HALF_PI)  # its length along the table's edge (the area's y)
    shape = {"type": "box", "size": [0.3, 0.04, 0.04]}
    z = 0.773  # its centre, 3 mm above the table top
    raw["objects"].append(
        {"name": obj, "shape": shape, "pose": area.pose(-0.3, y - 0.05, z, along), "grasps": _BAR_GRASPS}
    )
    pick, give, put = f"{name}_pick", f"{name}_pass", f"{name}_put"
    # one arm lifts it, gives it to the other (at a pose the planner finds), which lays it down
    raw["tasks"] += [
        {"name": pick, "object": obj, "post": [area.pose(-0.3, y - 0.05, z + 0.15, along)]},
        {"name": give, "object": obj, "motion": "handover"},
        {"name": put, "object": obj, "post": [area.pose(-0.3, y + 0.05, z, along)]},
    ]
    raw["relations"] += [
        {"type": "immediacy", "from": pick, "to": give},
        {"type": "immediacy", "from": give, "to": put},
    ]
    return [pick, give, put]


def _bar(raw: dict[str, Any], name: str, area: Area, y: float) -> list[str]:
    rod = f"{name}_rod"
    rpy = (0.0, _HALF_PI, 0.0)  # the rod's axis along the area's +x, half of it over the table's edge
    shape = {"type": "cylinder", "radius": 0.02, "length": 0.9}
    raw["objects"].append(
        {"name": rod, "shape": shape, "pose": area.pose(-0.4, y, 0.786, rpy), "grasps": _ROD_GRASPS}
    )
    lift, put = f"{name}_lift", f"{name}_put"
    raw["tasks"] += [
        {
            "name": lift,
            "object": rod,
            "agents": {"count": 2},
            "motion": "linear",
            "post": [area.pose(-0.4, y, 0.936, rpy)],
        },
        {"name": put, "object": rod, "agents": {"count": 2}, "post": [area.pose(-0.4, y + 0.15, 0.786, rpy)]},
    ]
    raw["relations"].append({"type": "immediacy", "from": lift, "to": put})
    return [lift, put]


def wall_motif(raw: dict[str, Any], name: str, area: Area, y: float) -> list[str]:
    """The attach_board network on a wall of its own in ``area`` (``y`` is not used)."""
    del y  # the wall motif takes its whole area
    return place_wall_motif(raw, name, area.pose, wall=str(area.index))


EVERY_KIND = ("wall", "bar", "shift", "handover")  # between them, every motion kind and relation
ALL_KINDS_FROM = 12  # tasks; the four motifs take 12

#: Bench motifs by name: (tasks, function); ``wall`` takes an area of its own.
MOTIFS: dict[str, tuple[int, Motif]] = {
    "bar": (2, _bar),
    "shift": (3, _shift),
    "handover": (3, _handover),
    "slide": (1, _slide),
    "move": (1, _move),
    "visit": (1, _visit),
}
