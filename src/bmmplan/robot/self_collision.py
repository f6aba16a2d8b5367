"""Which link pairs of a robot need no collision check, found the way MoveIt's setup assistant does.

A pair is *adjacent* (joined by a joint, links without geometry looked through),
*default* (in collision at the home pose), *always* (in collision in every
random sample) or *never* (in collision in none). Each sample is first checked
with the convex hulls of the collision meshes, which contain the meshes: only
the pairs whose hulls touch are checked again with the exact meshes, so the
verdicts are those of the meshes at the cost of the hulls.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass
from itertools import combinations
from pathlib import Path

import numpy as np
import pinocchio as pin

from bmmplan.errors import RobotError
from bmmplan.robot.collision import CollisionChecker, robot_geometry
from bmmplan.robot.robot import Robot

LinkPair = tuple[str, str]


@dataclass(frozen=True)
class PairVerdicts:
    """Link pairs that need no check, by reason (each pair sorted by name)."""

    adjacent: tuple[LinkPair, ...]
    default: tuple[LinkPair, ...]
    always: tuple[LinkPair, ...]
    never: tuple[LinkPair, ...]
    checked: tuple[LinkPair, ...]
    samples: int

    def by_reason(self) -> dict[str, tuple[LinkPair, ...]]:
        """The pairs under MoveIt's reason names."""
        return {
            "Adjacent": self.adjacent,
            "Default": self.default,
            "Always": self.always,
            "Never": self.never,
        }


def adjacent_links(robot: Robot, with_geometry: set[str]) -> set[LinkPair]:
    """Pairs of links with geometry joined by a joint, links without geometry looked through."""
    root = ET.fromstring(robot.urdf.xml)
    parent: dict[str, str] = {}
    for joint in root.findall("joint"):
        p, c = joint.find("parent"), joint.find("child")
        if p is not None and c is not None:
            parent[c.get("link", "")] = p.get("link", "")
    out: set[LinkPair] = set()
    for link in with_geometry:
        up = parent.get(link)
        while up is not None and up not in with_geometry:
            up = parent.get(up)
        if up is not None:
            out.add(_pair(link, up))
    return out


def _pair(a: str, b: str) -> LinkPair:
    return (a, b) if a <= b else (b, a)


def classify_pairs(
    robot: Robot, samples: int, rng: np.random.Generator, progress: Callable[[int], None] | None = None
) -> PairVerdicts:
    """Sort every pair of links with geometry (on different joints) by reason.

    Args:
        robot: the robot; its own disabled pairs are ignored.
        samples: random configurations (within limits) to check.
        rng: where the samples come from.
        progress: called with the number of samples done, every 50 samples.
    """
    exact = pin.GeometryModel(robot_geometry(robot))
    link = [robot.model.frames[g.parentFrame].name for g in exact.geometryObjects]
    joint = [g.parentJoint for g in exact.geometryObjects]
    adjacent = adjacent_links(robot, set(link))
    pairs = [
        (i, j) for i, j in combinations(range(exact.ngeoms), 2) if joint[i] != joint[j] and link[i] != link[j]
    ]
    pairs = [(i, j) for i, j in pairs if _pair(link[i], link[j]) not in adjacent]
    hulls = pin.GeometryModel(robot_geometry(robot, exact=False))
    for i, j in pairs:
        exact.addCollisionPair(pin.CollisionPair(i, j))
        hulls.addCollisionPair(pin.CollisionPair(i, j))
    data, exact_data, hull_data = robot.model.createData(), pin.GeometryData(exact), pin.GeometryData(hulls)

    def colliding(q: np.ndarray) -> set[LinkPair]:
        pin.computeCollisions(robot.model, data, hulls, hull_data, q, False)
        hits = [k for k, res in enumerate(hull_data.collisionResults) if res.isCollision()]
        if not hits:
            return set()
        pin.updateGeometryPlacements(robot.model, data, exact, exact_data)
        i_j = [pairs[k] for k in hits if pin.computeCollision(exact, exact_data, k)]
        return {_pair(link[i], link[j]) for i, j in i_j}

    candidates = {_pair(link[i], link[j]) for i, j in pairs}
    default = colliding(robot.home)
    counts = dict.fromkeys(candidates - default, 0)
    for k in range(samples):
        for p in colliding(robot.random_configuration(rng)):
            if p in counts:
                counts[p] += 1
        if progress is not None and ((k + 1) % 50 == 0 or k + 1 == samples):
            progress(k + 1)
    always = {p for p, n in counts.items() if samples and n == samples}
    never = {p for p, n in counts.items() if n == 0}
    checked = set(counts) - always - never
    adj, dft, alw, nev, chk = (tuple(sorted(s)) for s in (adjacent, default, always, never, checked))
    return PairVerdicts(adj, dft, alw, nev, chk, samples)


def write_srdf(verdicts: PairVerdicts, robot_name: str, path: Path) -> None:
    """Write the pairs as an SRDF of ``disable_collisions`` entries (temporary file, then renamed)."""
    root = ET.Element("robot", {"name": robot_name})
    root.append(ET.Comment(f" disabled collision pairs from {verdicts.samples} random samples (bmmplan) "))
    for reason, pairs in verdicts.by_reason().items():
        for a, b in pairs:
            ET.SubElement(root, "disable_collisions", {"link1": a, "link2": b, "reason": reason})
    ET.indent(root)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text('<?xml version="1.0" ?>\n' + ET.tostring(root, encoding="unicode") + "\n")
    os.replace(tmp, path)


def check_home_free(robot: Robot) -> None:
    """The home pose is free of self-collision (disabled pairs left out).

    Raises:
        RobotError: naming the first colliding pair.
    """
    pairs = CollisionChecker(robot).colliding_pairs(robot.home)
    if pairs:
        a, b = pairs[0]
        more = f" (and {len(pairs) - 1} more pairs)" if len(pairs) > 1 else ""
        raise RobotError(
            f"the home pose is in collision: {a} with {b}{more}; change 'home', or disable the pair "
            "in 'disabled_collisions' if the two never touch in fact (bmmplan robot collisions)",
            source=robot.source,
            field="home",
        )
