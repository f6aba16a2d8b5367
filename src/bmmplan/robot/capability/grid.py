"""How a capability map discretises poses and fills its cells.

The grid of voxels, the bins of approach directions on the sphere, the roll
angle, the sampling of cells by forward kinematics (with turns about the first
joint axis; a sample's cell is that of its wrist point, see
:mod:`bmmplan.robot.capability.lookup`) and the smoothing of hit flags into scores.
:mod:`bmmplan.robot.capability.map` holds the map itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bmmplan.geometry import FloatArray
from bmmplan.robot.chain import ArmChain


@dataclass(frozen=True)
class CapabilitySettings:
    """How a capability map is discretised and built.

    Attributes:
        voxel: voxel edge [m].
        directions: approach directions on the sphere (rings of equal polar angle, about this many bins).
        roll_bins: bins of rotation about the approach axis (1: roll ignored; the iiwa's
            last joint turns the flange about that axis over +-175 deg).
        samples: forward-kinematics samples, counting each turn about the first axis.
        turns: turns about the first joint axis per forward-kinematics sample.
        blur_neighbours: direction bins (the bin itself included) each score averages over.
        blur_angle: angular width of the direction smoothing [rad].
        blur_position: weight of each of the 26 neighbouring voxels (the voxel's own is 1)
            per axis, i.e. the 1D kernel is (w, 1, w).
        threshold: least score, interpolated in position, of a reachable pose (not part of
            the cache key: it applies at query time). A hit flag says that some pose in the
            cell is reachable, so a score errs towards reachable and the threshold is high;
            0.7 is tuned for the default discretisation, coarser maps want less (about 0.5).
        seed: seed of the random joint vectors.
    """

    voxel: float = 0.05
    directions: int = 200
    roll_bins: int = 1
    samples: int = 100_000_000
    turns: int = 96
    blur_neighbours: int = 7
    blur_angle: float = 0.2
    blur_position: float = 0.5
    threshold: float = 0.7
    seed: int = 0


class DirectionBins:
    """Bins on the unit sphere: rings of equal polar angle about ``axis``, split in azimuth."""

    def __init__(self, count: int, axis: FloatArray) -> None:
        """About ``count`` bins of similar size around the unit vector ``axis``."""
        self.axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        helper = np.eye(3)[int(np.argmin(np.abs(self.axis)))]
        self.e1 = np.cross(self.axis, helper)
        self.e1 /= np.linalg.norm(self.e1)
        self.e2 = np.cross(self.axis, self.e1)
        rings = max(2, round(np.sqrt(np.pi * count / 4.0)))
        centres = (np.arange(rings) + 0.5) * np.pi / rings
        widths = np.sin(centres) * np.sin(np.pi / (2 * rings)) * 2.0  # ring area over 2 pi
        per_ring = np.maximum(1, np.round(count * widths / widths.sum())).astype(np.int64)
        self.rings = rings
        self.per_ring = per_ring
        self.start = np.concatenate([[0], np.cumsum(per_ring)[:-1]])
        self.count = int(per_ring.sum())

    def polar(self, dirs: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Polar angle [0, pi] and azimuth of unit vectors (n, 3)."""
        z = np.clip(dirs @ self.axis, -1.0, 1.0)
        return np.arccos(z), np.arctan2(dirs @ self.e2, dirs @ self.e1)

    def index_polar(self, polar: FloatArray, azimuth: FloatArray) -> np.ndarray:
        """Bin of each (polar angle, azimuth) [rad]."""
        ring = np.minimum((polar * (self.rings / np.pi)).astype(np.int64), self.rings - 1)
        n = self.per_ring[ring]
        cell = np.floor(np.mod(azimuth, 2.0 * np.pi) * (n / (2.0 * np.pi))).astype(np.int64)
        return np.asarray(self.start[ring] + np.minimum(cell, n - 1))

    def index(self, dirs: FloatArray) -> np.ndarray:
        """Bin of each unit vector, shape (n, 3) -> (n,)."""
        return self.index_polar(*self.polar(dirs))

    def centres(self) -> FloatArray:
        """Unit vector at the centre of every bin, shape (count, 3)."""
        out = []
        for ring, n in enumerate(self.per_ring):
            polar = (ring + 0.5) * np.pi / self.rings
            az = (np.arange(n) + 0.5) * 2.0 * np.pi / n
            out.append(
                np.cos(polar) * self.axis
                + np.sin(polar) * (np.cos(az)[:, None] * self.e1 + np.sin(az)[:, None] * self.e2)
            )
        return np.vstack(out)


def roll_angle(dirs: FloatArray, x_axes: FloatArray, bins: DirectionBins) -> FloatArray:
    """Rotation [rad] of the end effector's x axis about its approach axis, from a reference
    (the polar axis projected normal to the approach axis; ``e1`` near the poles)."""
    ref = bins.axis - (dirs @ bins.axis)[:, None] * dirs
    pole = np.linalg.norm(ref, axis=1) < 1e-3
    ref[pole] = bins.e1 - (dirs[pole] @ bins.e1)[:, None] * dirs[pole]
    ref /= np.linalg.norm(ref, axis=1)[:, None]
    return np.asarray(
        np.arctan2(np.einsum("ij,ij->i", x_axes, np.cross(dirs, ref)), np.einsum("ij,ij->i", x_axes, ref))
    )


@dataclass(frozen=True)
class Grid:
    """The voxel grid: corner [m], voxel edge [m] and voxels per axis."""

    origin: FloatArray
    voxel: float
    shape: tuple[int, int, int]

    @property
    def size(self) -> int:
        """Number of voxels."""
        return self.shape[0] * self.shape[1] * self.shape[2]

    def index(self, points: FloatArray) -> tuple[np.ndarray, np.ndarray]:
        """Flat voxel index of points (n, 3), and whether each lies inside the grid."""
        ijk = np.floor((points - self.origin) / self.voxel).astype(np.int64)
        inside = np.all((ijk >= 0) & (ijk < np.array(self.shape)), axis=1)
        ijk = np.clip(ijk, 0, np.array(self.shape) - 1)
        return (ijk[:, 0] * self.shape[1] + ijk[:, 1]) * self.shape[2] + ijk[:, 2], inside

    def centres(self) -> FloatArray:
        """Centre of every voxel in flat order, shape (size, 3) [m]."""
        axes = [self.origin[k] + (np.arange(self.shape[k]) + 0.5) * self.voxel for k in range(3)]
        return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)


def grid_for(chain: ArmChain, voxel: float) -> Grid:
    """A grid holding every reachable tip: a ball about the first joint axis.

    The tip's distance to a point ``c`` on the first axis is at most the distance of
    joint 2 to ``c`` (unchanged by joint 1) plus the lengths of the links after it.
    """
    axis, p0 = chain.axes[0], chain.offsets[0]
    joint2 = p0 + chain.offsets[1]
    centre = p0 + axis * float((joint2 - p0) @ axis)
    radius = float(np.linalg.norm(joint2 - centre) + np.linalg.norm(chain.offsets[2:], axis=1).sum())
    n = int(np.ceil(2.0 * radius / voxel)) + 1
    origin = centre - 0.5 * n * voxel
    return Grid(origin, voxel, (n, n, n))


def smooth_hits(
    reached: np.ndarray, grid: Grid, bins: DirectionBins, settings: CapabilitySettings
) -> np.ndarray:
    """Hit flags (voxels, directions * rolls) -> scores in 0..255: a weighted average over the
    ``blur_neighbours`` nearest direction bins (Gaussian in angle), then over the 3x3x3 voxels."""
    centres = bins.centres()
    cosines = centres @ centres.T
    near = np.argsort(-cosines, axis=1)[:, : max(1, settings.blur_neighbours)]
    angle = np.arccos(np.clip(np.take_along_axis(cosines, near, axis=1), -1.0, 1.0))
    weight = np.exp(-((angle / max(settings.blur_angle, 1e-9)) ** 2))
    kernel = np.zeros((bins.count, bins.count), dtype=np.float32)
    np.put_along_axis(kernel, near, (weight / weight.sum(axis=1, keepdims=True)).astype(np.float32), axis=1)
    rolls = settings.roll_bins
    flags = reached.reshape(grid.size, bins.count, rolls).astype(np.float32)
    field = np.matmul(kernel, flags).reshape(*grid.shape, bins.count * rolls)
    side = np.float32(settings.blur_position / (1.0 + 2.0 * settings.blur_position))
    for axis in range(3):  # separable (w, 1, w) / (1 + 2 w) kernel, zero outside the grid
        moved = np.moveaxis(field, axis, 0)
        out = moved * np.float32(1.0 - 2.0 * side)
        out[1:] += side * moved[:-1]
        out[:-1] += side * moved[1:]
        field = np.moveaxis(out, 0, axis)
    return np.asarray(np.round(np.clip(field, 0.0, 1.0) * 255.0).astype(np.uint8).reshape(grid.size, -1))


def roll_bin(roll: FloatArray, bins: int) -> np.ndarray:
    return np.minimum(np.floor(np.mod(roll, 2.0 * np.pi) * (bins / (2.0 * np.pi))).astype(np.int64), bins - 1)


def sample_cells(
    chain: ArmChain,
    bins: DirectionBins,
    grid: Grid,
    settings: CapabilitySettings,
    qs: FloatArray,
    first_range: tuple[float, float],
    rng: np.random.Generator,
    offset: FloatArray,
) -> np.ndarray:
    """Flat cell indices reached by joint vectors ``qs`` with joint 1 replaced by ``turns`` values.

    A sample's voxel is that of its wrist point, the tip less its rotation times ``offset``
    (3,) [m]. Turning by theta about the first axis (through ``p0``) keeps the point's
    height along the axis, its polar angle and its roll, and adds theta to both azimuths.
    """
    qs = qs.copy()
    qs[:, 0] = 0.0
    rot, tip = chain.forward(qs)
    pos = tip - rot @ offset
    m, turns = len(qs), max(1, settings.turns)
    lo, hi = first_range
    theta = lo + (np.arange(turns) + rng.uniform(0.0, 1.0, (m, turns))) * ((hi - lo) / turns)
    rel = pos - chain.offsets[0]
    h, u, w = rel @ bins.axis, rel @ bins.e1, rel @ bins.e2
    c, s = np.cos(theta), np.sin(theta)
    a_coord, b_coord = u[:, None] * c - w[:, None] * s, u[:, None] * s + w[:, None] * c
    base = chain.offsets[0] + h[:, None] * bins.axis  # (m, 3)
    voxel = np.zeros((m, turns), dtype=np.int64)
    inside = np.ones((m, turns), dtype=bool)
    for k in range(3):
        coord = base[:, k, None] + a_coord * bins.e1[k] + b_coord * bins.e2[k]
        ijk = np.floor((coord - grid.origin[k]) / grid.voxel).astype(np.int64)
        inside &= (ijk >= 0) & (ijk < grid.shape[k])
        voxel = voxel * grid.shape[k] + np.clip(ijk, 0, grid.shape[k] - 1)
    polar, azimuth = bins.polar(rot[:, :, 2])
    cell = bins.index_polar(np.repeat(polar[:, None], turns, axis=1), azimuth[:, None] + theta)
    if settings.roll_bins > 1:
        roll = roll_bin(roll_angle(rot[:, :, 2], rot[:, :, 0], bins), settings.roll_bins)
        cell = cell * settings.roll_bins + roll[:, None]
    flat = voxel * (bins.count * settings.roll_bins) + cell
    return np.asarray(flat[inside])
