"""meshcat geometry for the robot's visual bodies and for the scene's shapes.

meshcat draws a cylinder along its own y axis, URDF and coal along z: each body
therefore gets an intrinsic transform (a fixed rotation, or a mesh's scale) that
sits under the node the animation moves.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import coal
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin

from bmmplan.errors import BmmplanError
from bmmplan.geometry import FloatArray
from bmmplan.reading import MESH_LIMIT, regular_file, size_limit
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Box, Cylinder, Mesh, Shape, Sphere

logger = logging.getLogger(__name__)

_Z_FROM_Y = np.array(
    [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)
"""Rotation by +90 deg about x: takes meshcat's cylinder axis (y) to z."""

_MESH_LOADERS = {".obj": mg.ObjMeshGeometry, ".stl": mg.StlMeshGeometry, ".dae": mg.DaeMeshGeometry}


@dataclass(frozen=True)
class Drawable:
    """A meshcat geometry with its fixed transform in the body's frame.

    Attributes:
        geometry: what meshcat draws.
        intrinsic: 4x4 transform from the body's frame to the geometry's own frame.
    """

    geometry: mg.Geometry
    intrinsic: FloatArray


@dataclass(frozen=True)
class RobotBody:
    """One visual geometry of the robot.

    Attributes:
        name: a name usable in a meshcat path.
        drawable: its geometry.
        colour: RGBA in [0, 1], from the URDF's material.
        index: its index in the pinocchio visual GeometryModel.
    """

    name: str
    drawable: Drawable
    colour: tuple[float, float, float, float]
    index: int


def shape_drawable(shape: Shape) -> Drawable | None:
    """The meshcat geometry of a scene or object shape; ``None`` for a mesh meshcat cannot read."""
    if isinstance(shape, Box):
        return Drawable(mg.Box(list(shape.size)), np.eye(4))
    if isinstance(shape, Cylinder):
        return Drawable(mg.Cylinder(shape.length, shape.radius), _Z_FROM_Y)
    if isinstance(shape, Sphere):
        return Drawable(mg.Sphere(shape.radius), np.eye(4))
    if isinstance(shape, Mesh):  # a problem's meshes passed bmmplan.problem.meshes at loading
        return _mesh(shape.path, np.asarray(shape.scale, dtype=float))
    return None


def robot_bodies(robot: Robot) -> tuple[pin.GeometryModel, list[RobotBody]]:
    """The robot's URDF visual geometry, read with pinocchio, as meshcat bodies.

    Geometry kinds meshcat cannot draw are logged and left out.
    """
    model = pin.buildGeomFromUrdfString(robot.model, robot.urdf.xml, pin.VISUAL)
    bodies: list[RobotBody] = []
    names: set[str] = set()
    for index, obj in enumerate(model.geometryObjects):
        drawable = _coal_drawable(obj)
        if drawable is None:
            logger.warning("robot visual %r: cannot draw a %s", obj.name, type(obj.geometry).__name__)
            continue
        rgba = tuple(float(c) for c in obj.meshColor)
        colour = (rgba[0], rgba[1], rgba[2], rgba[3]) if len(rgba) == 4 else (0.7, 0.7, 0.7, 1.0)
        name = path_name(obj.name)
        name = name if name not in names else f"{name}_{index}"
        names.add(name)
        bodies.append(RobotBody(name, drawable, colour, index))
    return model, bodies


def material(colour: tuple[float, float, float, float]) -> mg.MeshLambertMaterial:
    """A matte material of an RGBA colour in [0, 1] (alpha under 1 is see-through)."""
    r, g, b, a = (min(max(c, 0.0), 1.0) for c in colour)
    hex_colour = (round(r * 255) << 16) | (round(g * 255) << 8) | round(b * 255)
    return mg.MeshLambertMaterial(color=hex_colour, opacity=a)


def _coal_drawable(obj: pin.GeometryObject) -> Drawable | None:
    geom = obj.geometry
    if isinstance(geom, coal.Box):
        return Drawable(mg.Box([2.0 * float(h) for h in geom.halfSide]), np.eye(4))
    if isinstance(geom, coal.Cylinder):
        return Drawable(mg.Cylinder(2.0 * geom.halfLength, geom.radius), _Z_FROM_Y)
    if isinstance(geom, coal.Sphere):
        return Drawable(mg.Sphere(geom.radius), np.eye(4))
    if obj.meshPath and Path(obj.meshPath).suffix.lower() in _MESH_LOADERS:
        return _mesh(obj.meshPath, np.asarray(obj.meshScale, dtype=float))
    return None


def _mesh(path: str, scale: FloatArray) -> Drawable | None:
    """A mesh file to embed: only a regular file of a drawable type within the mesh size limit."""
    loader = _MESH_LOADERS.get(Path(path).suffix.lower())
    try:
        if loader is None:
            raise BmmplanError("not a .obj, .stl or .dae file")
        regular_file(path, expected="a mesh file", limit=size_limit(MESH_LIMIT), error=_plain_error)
    except BmmplanError as exc:
        logger.warning("mesh %s: left out of the replay: %s", path, exc)
        return None
    intrinsic = np.diag([*scale, 1.0])
    return Drawable(loader.from_file(path), intrinsic)


def _plain_error(message: str, source: str = "") -> BmmplanError:
    return BmmplanError(message)


def path_name(name: str) -> str:
    """A meshcat path element: no slashes, no spaces."""
    return "".join(c if c.isalnum() or c in "_-." else "_" for c in name) or "body"


def bounding_radius(shape: Shape) -> float:
    """A radius that encloses the shape [m]; 0 for a mesh whose file cannot be read."""
    try:
        return float(shape.bounding_radius)
    except (BmmplanError, RuntimeError, ValueError):
        return 0.0
