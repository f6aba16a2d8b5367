"""Where objects and grasps may be: grasps near their object, objects above the floor,
and the poses an object may rest in on a support (``post_on``).

Both checks catch a mistyped number that the schema's bounds let through (a
grasp 100 m from its object, an object 50 m below the floor). They use the
object's shape exactly; a mesh by its vertices (its grasps by its bounding box).
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Callable

import numpy as np

from bmmplan.errors import ProblemError
from bmmplan.geometry import FloatArray, Pose
from bmmplan.problem.model import ObjectSpec
from bmmplan.problem.schema import MAX_POSES, PostOnSpec
from bmmplan.robot.scene import Box, Cylinder, Mesh, Obstacle, Shape, Sphere

MAX_GRASP_DISTANCE = 0.3
"""How far a grasp's end-effector frame may be from its object's surface [m]."""
FLOOR_TOLERANCE = 0.01
"""How far below the floor (z = 0) an object's lowest point may reach [m]."""
REST_GAP = 0.003
"""How far above its support's top an object put down on it is posed [m]."""


ErrorAt = Callable[[str, str, str], ProblemError]
"""Builds the error of a field: ``error(field, message, expected)``."""


def check_grasps(obj: ObjectSpec, field: str, error: ErrorAt) -> None:
    """Every grasp of the object (at ``field``) lies within :data:`MAX_GRASP_DISTANCE` of it.

    Raises:
        ProblemError: at ``{field}.grasps[j].pose``, naming the distance.
    """
    for j, grasp in enumerate(obj.grasps):
        gap = distance_to_shape(obj.shape, np.asarray(grasp.object_to_ee.position))
        if gap > MAX_GRASP_DISTANCE:
            raise error(
                f"{field}.grasps[{j}].pose",
                f"the grasp is {gap:.6g} m from the surface of {obj.name!r}",
                f"an end-effector position within {MAX_GRASP_DISTANCE:g} m of the object (in its frame)",
            )


def check_above_floor(obj: ObjectSpec, pose: Pose, field: str, error: ErrorAt) -> None:
    """The object at ``pose`` (a pose given at ``field``) reaches no more than
    :data:`FLOOR_TOLERANCE` below the floor.

    Raises:
        ProblemError: at ``field``, naming how far below.
    """
    low = lowest_point(obj.shape, pose)
    if low < -FLOOR_TOLERANCE:
        raise error(
            field,
            f"{obj.name!r} would reach {-low:.6g} m below the floor (z = 0)",
            f"a pose that keeps the object above the floor (within {FLOOR_TOLERANCE:g} m)",
        )


def distance_to_shape(shape: Shape, point: FloatArray) -> float:
    """Distance [m] from a point in the shape's frame, shape (3,), to the shape (0 inside it)."""
    p = np.asarray(point, dtype=float)
    if isinstance(shape, Box):
        return float(np.linalg.norm(np.maximum(np.abs(p) - 0.5 * np.asarray(shape.size), 0.0)))
    if isinstance(shape, Cylinder):
        radial = max(float(np.hypot(p[0], p[1])) - shape.radius, 0.0)
        axial = max(abs(float(p[2])) - 0.5 * shape.length, 0.0)
        return float(np.hypot(radial, axial))
    if isinstance(shape, Sphere):
        return max(float(np.linalg.norm(p)) - shape.radius, 0.0)
    lo, hi = _mesh_box(shape)
    return float(np.linalg.norm(np.maximum(np.maximum(lo - p, p - hi), 0.0)))


def lowest_point(shape: Shape, pose: Pose) -> float:
    """The lowest world z [m] of the shape at ``pose`` (of a mesh above the floor,
    a bound from its bounding box that may lie below its lowest point)."""
    rot = np.asarray(pose.rotation(), dtype=float)
    z = float(pose.position[2])
    if isinstance(shape, Box):
        return z - 0.5 * float(np.abs(rot[2]) @ np.asarray(shape.size))
    if isinstance(shape, Cylinder):
        axis_z = abs(float(rot[2, 2]))
        return z - 0.5 * shape.length * axis_z - shape.radius * float(np.sqrt(max(0.0, 1.0 - axis_z**2)))
    if isinstance(shape, Sphere):
        return z - shape.radius
    lo, hi = _mesh_box(shape)
    corners = np.array([[a[0], b[1], c[2]] for a in (lo, hi) for b in (lo, hi) for c in (lo, hi)])
    bound = z + float(np.min(corners @ rot[2]))  # never above the mesh's lowest point
    if bound >= -FLOOR_TOLERANCE:
        return bound  # above the floor already: the vertices need not be looked at
    return z + float(np.min(_mesh_vertices(shape) @ rot[2]))


@functools.lru_cache(maxsize=64)
def _mesh_vertices(mesh: Mesh) -> FloatArray:
    """The mesh's scaled vertices in its frame, shape (n, 3), read once per mesh."""
    return np.asarray(mesh.to_coal().vertices(), dtype=float).reshape(-1, 3)


@functools.lru_cache(maxsize=64)
def _mesh_box(mesh: Mesh) -> tuple[FloatArray, FloatArray]:
    """The corners (lowest, highest) of the mesh's bounding box in its frame."""
    vertices = _mesh_vertices(mesh)
    return vertices.min(axis=0), vertices.max(axis=0)


def poses_on(
    spec: PostOnSpec, field: str, obj: ObjectSpec, obstacles: tuple[Obstacle, ...], error: ErrorAt
) -> tuple[Pose, ...]:
    """The poses a task's ``post_on`` (at ``field``) gives: ``obj`` resting on a box's level top.

    Raises:
        ProblemError: the support is no box obstacle with a level top, the object fits
            nowhere on it, or there would be more than :data:`MAX_POSES` poses.
    """
    boxes = {o.name: o for o in obstacles if level_box(o)}
    support = boxes.get(spec.support)
    if support is None:
        known = ", ".join(boxes) or "none"
        raise error(
            f"{field}.support",
            f"{spec.support!r} is no box obstacle with a level top; those are: {known}",
            "the name of a box obstacle turned about z only",
        )
    rpy = spec.orientation
    rot = obj.pose.rotation() if rpy is None else Pose.from_xyz_rpy(0, 0, 0, *rpy).rotation()
    poses = resting_poses(obj, support, spec.step, spec.turns, rot)
    if not poses:
        raise error(
            field, f"{obj.name!r} does not fit on the top of {support.name!r}", "a support it fits on"
        )
    if len(poses) > MAX_POSES:
        raise error(
            f"{field}.step", f"{len(poses)} poses on {support.name!r}, more than {MAX_POSES}", "a larger step"
        )
    return poses


def resting_poses(
    obj: ObjectSpec, support: Obstacle, step: float, turns: int, orientation: FloatArray
) -> tuple[Pose, ...]:
    """The poses of ``obj`` resting on the top of box ``support``, nearest its middle first.

    The object keeps ``orientation`` (a rotation matrix, shape (3, 3)) turned about
    the vertical by ``2 pi k / turns`` (k = 0 .. turns - 1); its centre runs over a
    grid of spacing ``step`` [m] on the top, centred there, wherever its bounding box
    seen from above lies within the top; it is :data:`REST_GAP` above the top.
    """
    assert isinstance(support.shape, Box)
    frame = support.pose.rotation()
    half = 0.5 * np.asarray(support.shape.size)
    top = float(support.pose.position[2]) + half[2]
    corners = _corners(obj.shape)
    out: list[tuple[float, Pose]] = []
    for k in range(turns):
        spin = np.asarray(Pose.from_xyz_rpy(0, 0, 0, 0, 0, 2.0 * math.pi * k / turns).rotation())
        rot = spin @ orientation
        local = corners @ rot.T @ frame  # the corners in the support's frame
        lo, hi = -half[:2] - local[:, :2].min(axis=0), half[:2] - local[:, :2].max(axis=0)
        if np.any(lo > hi + 1e-9):
            continue
        mid = 0.5 * (lo + hi)
        counts = np.floor(0.5 * (hi - lo) / step + 1e-9).astype(int)
        z = top - float(np.min(corners @ rot[2])) + REST_GAP
        for i, j in itertools.product(range(-counts[0], counts[0] + 1), range(-counts[1], counts[1] + 1)):
            at = mid + step * np.array([i, j])
            world = np.asarray(support.pose.position[:2]) + frame[:2, :2] @ at
            out.append((float(np.hypot(*at - mid)), Pose.from_rotation((world[0], world[1], z), rot)))
    out.sort(key=lambda item: item[0])
    return tuple(p for _, p in out)


def level_box(support: Obstacle) -> bool:
    """True when ``support`` is a box whose top is level (its frame turned about z only)."""
    return isinstance(support.shape, Box) and float(support.pose.rotation()[2, 2]) > 1.0 - 1e-9


def _corners(shape: Shape) -> FloatArray:
    """The corners of the shape's bounding box in its frame, shape (8, 3)."""
    if isinstance(shape, Box):
        hi = 0.5 * np.asarray(shape.size)
    elif isinstance(shape, Cylinder):
        hi = np.array([shape.radius, shape.radius, 0.5 * shape.length])
    elif isinstance(shape, Sphere):
        hi = np.full(3, shape.radius)
    else:
        lo_m, hi_m = _mesh_box(shape)
        return np.array(
            [[a[0], b[1], c[2]] for a in (lo_m, hi_m) for b in (lo_m, hi_m) for c in (lo_m, hi_m)]
        )
    return np.array([[a * hi[0], b * hi[1], c * hi[2]] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)])
