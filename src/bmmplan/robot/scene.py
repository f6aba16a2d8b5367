"""Shapes, obstacles and scenes: the world the robot moves in."""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from pathlib import Path

import coal
import numpy as np

from bmmplan.errors import BmmplanError
from bmmplan.geometry import FloatArray, Pose
from bmmplan.robot.agents import Agent


@dataclass(frozen=True)
class Box:
    """A box with full side lengths (x, y, z) [m], centred on its frame."""

    size: tuple[float, float, float]

    def to_coal(self) -> coal.CollisionGeometry:
        return coal.Box(*self.size)

    @property
    def bounding_radius(self) -> float:
        return 0.5 * float(np.linalg.norm(self.size))


@dataclass(frozen=True)
class Cylinder:
    """A cylinder along its frame's z axis, centred on the frame [m]."""

    radius: float
    length: float

    def to_coal(self) -> coal.CollisionGeometry:
        return coal.Cylinder(self.radius, self.length)

    @property
    def bounding_radius(self) -> float:
        return float(np.hypot(self.radius, 0.5 * self.length))


@dataclass(frozen=True)
class Sphere:
    """A sphere centred on its frame [m]."""

    radius: float

    def to_coal(self) -> coal.CollisionGeometry:
        return coal.Sphere(self.radius)

    @property
    def bounding_radius(self) -> float:
        return self.radius


@dataclass(frozen=True)
class Mesh:
    """A triangle mesh from a file (any format coal's loader reads), scaled per axis."""

    path: str
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def to_coal(self) -> coal.CollisionGeometry:
        """The mesh's coal geometry, read once per file version and scale (every
        collision checker of a scene shares it: queries only read it)."""
        path = Path(self.path)
        if not path.is_file():
            raise BmmplanError(f"mesh file not found: {self.path}")
        return _load_mesh(str(path), self.scale, path.stat().st_mtime_ns)

    @property
    def bounding_radius(self) -> float:
        geom = self.to_coal()
        geom.computeLocalAABB()
        # coal's radius is about the box's centre, which need not be the frame's origin
        return float(np.linalg.norm(geom.aabb_center)) + float(geom.aabb_radius)


@functools.lru_cache(maxsize=64)
def _load_mesh(path: str, scale: tuple[float, float, float], mtime_ns: int) -> coal.CollisionGeometry:
    """A mesh file as a coal BVH (``mtime_ns`` keys the file's version)."""
    return coal.MeshLoader().load(path, np.array(scale, dtype=float))


Shape = Box | Cylinder | Sphere | Mesh


def _coal_transform(pose: Pose) -> coal.Transform3s:
    se3 = pose.to_se3()
    return coal.Transform3s(se3.rotation, se3.translation)


@dataclass(frozen=True)
class Obstacle:
    """A static body of the world: a named shape at a world pose."""

    name: str
    shape: Shape
    pose: Pose


@dataclass(frozen=True)
class Attachment:
    """An object held by an arm: it moves rigidly with that arm's end effector.

    Attributes:
        name: the object's name.
        shape: its collision shape.
        arm: the arm whose end effector carries it.
        ee_to_object: the object's pose in the end-effector frame.
        holders: every arm gripping it (two for a two-arm carry); contact
            between the object and these arms' grippers is not a collision.
    """

    name: str
    shape: Shape
    arm: Agent
    ee_to_object: Pose
    holders: frozenset[Agent] = frozenset()

    def holding_arms(self) -> frozenset[Agent]:
        """The arms whose grippers may touch the object."""
        return self.holders | {self.arm}


@dataclass(frozen=True)
class Scene:
    """Static obstacles, and pairs of names allowed to touch.

    A pair names two bodies: obstacles, held objects or robot links (e.g. a board
    held on a wall, or a gripper closing on the object it is about to grasp).
    """

    obstacles: tuple[Obstacle, ...] = ()
    allowed_contacts: frozenset[frozenset[str]] = field(default_factory=frozenset)

    def with_obstacles(self, *extra: Obstacle) -> Scene:
        """A new scene with more obstacles."""
        return Scene(self.obstacles + tuple(extra), self.allowed_contacts)

    def without(self, *names: str) -> Scene:
        """A new scene without the named obstacles."""
        return Scene(tuple(o for o in self.obstacles if o.name not in names), self.allowed_contacts)

    def near(self, lo: FloatArray, hi: FloatArray, reach: float) -> Scene:
        """The obstacles a body within ``reach`` [m] (horizontally) of the box
        ``lo``..``hi`` in (x, y) could touch; the same allowed contacts.

        An obstacle counts by the horizontal distance from its box to the
        centre of a sphere that encloses it.
        """
        lo_xy, hi_xy = np.asarray(lo, dtype=float)[:2], np.asarray(hi, dtype=float)[:2]
        kept = []
        for obs in self.obstacles:
            centre = np.asarray(obs.pose.position[:2], dtype=float)
            gap = float(np.linalg.norm(centre - np.clip(centre, lo_xy, hi_xy)))
            if gap <= reach + obs.shape.bounding_radius:
                kept.append(obs)
        return Scene(tuple(kept), self.allowed_contacts)

    def touching(self, body: Obstacle, tolerance: float) -> tuple[str, ...]:
        """The obstacles ``body`` touches or comes within ``tolerance`` [m] of (its supports,
        for an object resting on a table), in scene order."""
        geom = body.shape.to_coal()
        place = _coal_transform(body.pose)
        out = []
        for obs in self.obstacles:
            if obs.name == body.name:
                continue
            other, at = obs.shape.to_coal(), _coal_transform(obs.pose)
            hit = coal.collide(geom, place, other, at, coal.CollisionRequest(), coal.CollisionResult())
            if hit or coal.distance(
                geom, place, other, at, coal.DistanceRequest(), coal.DistanceResult()
            ) <= (tolerance):
                out.append(obs.name)
        return tuple(out)

    def allowing(self, a: str, b: str) -> Scene:
        """A new scene in which ``a`` and ``b`` may touch."""
        return Scene(self.obstacles, self.allowed_contacts | {frozenset((a, b))})
