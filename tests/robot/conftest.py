"""Fixtures for robots as shipped: the built-in bmm17 rewritten with a planar,
floating or no base joint, continuous joints, mesh URIs; and the PR2 when installed."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Callable
from importlib import resources
from pathlib import Path
from typing import Any

import pytest
import yaml

from bmmplan.robot.robot import Robot
from bmmplan.robot.urdf import find_package, package_search_path

PR2_AGENTS = Path(__file__).resolve().parents[2] / "examples" / "pr2" / "pr2.yaml"

# A tetrahedron, 0.1 m, as ASCII STL (the mesh files the tests write).
TETRA = """solid t
facet normal 0 0 -1
outer loop
vertex 0 0 0
vertex 0.1 0 0
vertex 0 0.1 0
endloop
endfacet
facet normal 0 -1 0
outer loop
vertex 0 0 0
vertex 0 0 0.1
vertex 0.1 0 0
endloop
endfacet
facet normal -1 0 0
outer loop
vertex 0 0 0
vertex 0 0.1 0
vertex 0 0 0.1
endloop
endfacet
facet normal 1 1 1
outer loop
vertex 0.1 0 0
vertex 0 0 0.1
vertex 0 0.1 0
endloop
endfacet
endsolid t
"""


def has_pr2() -> bool:
    """True when example-robot-data (the PR2's URDF, meshes and SRDF) is installed."""
    return find_package("example-robot-data", package_search_path()) is not None


@pytest.fixture(scope="session")
def pr2() -> Robot:
    """The PR2 of examples/pr2 (skips the test when example-robot-data is not installed)."""
    if not has_pr2():
        pytest.skip("example-robot-data is not installed (pip install 'bmmplan[examples]')")
    return Robot.load(PR2_AGENTS)


@pytest.fixture()
def variant(tmp_path: Path) -> Callable[..., Path]:
    """``variant(**options)``: write a bmm17 variant into a temporary folder (see :func:`write_variant`)."""

    def make(**options: Any) -> Path:
        return write_variant(tmp_path, **options)

    return make


def _data(name: str) -> str:
    return (resources.files("bmmplan.robot") / "data" / name).read_text()


def bmm17_agents() -> dict[str, Any]:
    """The built-in agents description as a mapping."""
    return dict(yaml.safe_load(_data("bmm17.yaml")))


def write_variant(
    tmp: Path,
    *,
    base: str = "joints",
    continuous: tuple[str, ...] = (),
    mesh_uri: str | None = None,
    agents: dict[str, Any] | None = None,
) -> Path:
    """Write a bmm17 variant and its agents file into ``tmp``; returns the agents file.

    Args:
        tmp: the folder.
        base: ``joints`` (as built in), ``planar``, ``floating`` or ``none`` (no base joint).
        continuous: joints made continuous (their limits dropped).
        mesh_uri: a mesh added as collision geometry of the torso, by this URI; the mesh
            file is written as ``pkgs/demo_meshes/meshes/tetra.stl`` (package ``demo_meshes``).
        agents: the agents description (default: the built-in one, its base adapted).
    """
    root = ET.fromstring(_data("bmm17.urdf"))
    spec = bmm17_agents() if agents is None else agents
    if base != "joints":
        for j in list(root.findall("joint")):
            if j.get("name") in ("base_x", "base_y", "base_yaw"):
                root.remove(j)
        for link in list(root.findall("link")):
            if link.get("name") in ("base_x_link", "base_y_link") or (
                base == "none" and link.get("name") == "world"
            ):
                root.remove(link)
        if base != "none":
            joint = ET.SubElement(root, "joint", {"name": "mobile", "type": base})
            ET.SubElement(joint, "parent", {"link": "world"})
            ET.SubElement(joint, "child", {"link": "base_link"})
        if agents is None:
            spec["base"] = {"joint": "mobile", "virtual": base == "none"}
            acc = spec["acceleration_limits"]
            for axis in ("x", "y", "yaw"):
                acc[f"mobile_{axis}"] = acc.pop(f"base_{axis}")
    for j in root.findall("joint"):
        if j.get("name") in continuous:
            j.set("type", "continuous")
            limit = j.find("limit")
            assert limit is not None
            del limit.attrib["lower"], limit.attrib["upper"]
    if mesh_uri is not None:
        meshes = tmp / "pkgs" / "demo_meshes" / "meshes"
        meshes.mkdir(parents=True, exist_ok=True)
        (meshes / "tetra.stl").write_text(TETRA)
        torso = next(link for link in root.findall("link") if link.get("name") == "torso")
        geometry = ET.SubElement(ET.SubElement(torso, "collision"), "geometry")
        ET.SubElement(geometry, "mesh", {"filename": mesh_uri})
    (tmp / "bmm17_disabled_collisions.yaml").write_text(_data("bmm17_disabled_collisions.yaml"))
    (tmp / "robot.urdf").write_text(ET.tostring(root, encoding="unicode"))
    spec["urdf"] = "robot.urdf"
    path = tmp / "robot.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


@pytest.fixture()
def edited(tmp_path: Path) -> Callable[[Callable[[dict[str, Any]], None]], Path]:
    """``edited(change)``: bmm17 with its agents description changed in place by ``change``."""

    def make(change: Callable[[dict[str, Any]], None]) -> Path:
        spec = bmm17_agents()
        change(spec)
        return write_variant(tmp_path, agents=spec)

    return make
