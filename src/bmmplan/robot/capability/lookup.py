"""How a capability map reads its cells: wrist points and trilinear interpolation.

A map keys its scores by the arm's wrist point, not by the tip: for an arm with a
spherical wrist (the iiwa's last three axes meet in one point) that point's position
depends on the first joints only, so the workspace's reach boundary is the same for
every approach direction and a position voxel is not smeared across directions by
the tip's offset from the wrist. Scores are values at voxel centres, and a query
interpolates them trilinearly in position (the nearest voxel alone errs by up to
half a voxel at the boundary). :func:`tip_scores` reads the wrist-keyed table
from the tip's voxels, for the map's per-voxel index and inverse use.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from bmmplan.geometry import FloatArray
from bmmplan.robot.capability.grid import DirectionBins, Grid
from bmmplan.robot.chain import ArmChain

_CORNERS = np.array(list(itertools.product((0, 1), repeat=3)), dtype=np.int64)  # (8, 3)


def wrist_offset(chain: ArmChain, tolerance: float = 1e-6) -> FloatArray:
    """The tip's offset from the wrist point in the end-effector frame, shape (3,) [m].

    The wrist point is where the last three joint axes meet; an arm whose last axes do
    not meet (within ``tolerance`` [m]) is keyed by its tip (offset zero).
    """
    points = np.cumsum(chain.offsets, axis=0)  # joint origins at zero angles, then the tip
    tip = points[-1]
    if len(chain.axes) < 3:
        return np.zeros(3)
    normals = [np.eye(3) - np.outer(a, a) for a in chain.axes[-3:]]  # projectors normal to each axis
    origins = points[len(chain.axes) - 3 : len(chain.axes)]
    lhs = sum(normals, np.zeros((3, 3)))
    rhs = sum((n @ o for n, o in zip(normals, origins, strict=True)), np.zeros(3))
    if np.linalg.matrix_rank(lhs, tol=1e-9) < 3:  # parallel axes: no single point
        return np.zeros(3)
    wrist = np.linalg.solve(lhs, rhs)
    if max(float(np.linalg.norm(n @ (wrist - o))) for n, o in zip(normals, origins, strict=True)) > tolerance:
        return np.zeros(3)
    return np.round(chain.ee_rotation.T @ (tip - wrist), 12) + 0.0  # no rounding noise, no -0.0


def wrist_points(poses: FloatArray, offset: FloatArray) -> FloatArray:
    """Wrist points (n, 3) [m] of end-effector poses (n, 4, 4), given the tip's offset (3,)."""
    return np.asarray(poses[:, :3, 3] - poses[:, :3, :3] @ offset)


def padded_table(wrist_score: np.ndarray, grid: Grid) -> np.ndarray:
    """The scores (voxels, width) cell by cell with a layer of zero voxels around the grid,
    flat, in the layout :func:`interpolate` reads: the 8 voxels around a point lie close."""
    nx, ny, nz = grid.shape
    width = wrist_score.shape[1]
    out = np.zeros((width, nx + 2, ny + 2, nz + 2), dtype=wrist_score.dtype)
    out[:, 1:-1, 1:-1, 1:-1] = wrist_score.T.reshape(width, nx, ny, nz)
    return out.reshape(-1)


def corner_offsets(grid: Grid) -> tuple[int, ...]:
    """Flat offsets in the padded table from a voxel to the 8 around a point, in :data:`_CORNERS` order."""
    py, pz = grid.shape[1] + 2, grid.shape[2] + 2
    return tuple(int((dx * py + dy) * pz + dz) for dx, dy, dz in _CORNERS)


def interpolate(table: np.ndarray, grid: Grid, points: FloatArray, cells: np.ndarray) -> FloatArray:
    """Trilinear interpolation of cell scores between voxel centres, zero beyond the grid.

    Args:
        table: scores from :func:`padded_table`.
        grid: the voxel grid.
        points: where to interpolate, shape (n, 3) [m].
        cells: the cell of each point, shape (n,).

    Returns:
        Interpolated scores, shape (n,), in the units of ``table``.
    """
    f = (points - grid.origin) / grid.voxel - 0.5
    shape = np.array(grid.shape)
    ok = np.all((f > -1.0) & (f < shape), axis=1)
    lower = np.clip(np.floor(f), -1, shape - 1)
    frac = np.clip(f - lower, 0.0, 1.0)
    ijk = lower.astype(np.int64) + 1
    px, py, pz = (int(v) + 2 for v in grid.shape)
    base = ((cells * px + ijk[:, 0]) * py + ijk[:, 1]) * pz + ijk[:, 2]
    gx, gy, gz = ((1.0 - frac[:, k], frac[:, k]) for k in range(3))
    total = np.zeros(len(points))
    for (a, b, c), offset in zip(_CORNERS, corner_offsets(grid), strict=True):
        total += gx[a] * gy[b] * gz[c] * table[base + offset]
    return np.where(ok, total, 0.0)


def interpolate_one(
    table: memoryview,
    origin: tuple[float, ...],
    voxel: float,
    shape: tuple[int, ...],
    offsets: tuple[int, ...],
    point: tuple[float, ...],
    cell: int,
) -> float:
    """:func:`interpolate` for one point, in plain Python arithmetic (no array overhead);
    ``table`` is a memoryview of :func:`padded_table`'s array."""
    nx, ny, nz = shape
    fx = (point[0] - origin[0]) / voxel - 0.5
    fy = (point[1] - origin[1]) / voxel - 0.5
    fz = (point[2] - origin[2]) / voxel - 0.5
    if not (-1.0 < fx < nx and -1.0 < fy < ny and -1.0 < fz < nz):
        return 0.0
    i, j, k = math.floor(fx), math.floor(fy), math.floor(fz)
    ax, ay, az = fx - i, fy - j, fz - k
    base = ((cell * (nx + 2) + i + 1) * (ny + 2) + j + 1) * (nz + 2) + k + 1
    o0, o1, o2, o3, o4, o5, o6, o7 = offsets
    bx, by, bz = 1.0 - ax, 1.0 - ay, 1.0 - az
    near = by * (bz * table[base + o0] + az * table[base + o1]) + ay * (
        bz * table[base + o2] + az * table[base + o3]
    )
    far = by * (bz * table[base + o4] + az * table[base + o5]) + ay * (
        bz * table[base + o6] + az * table[base + o7]
    )
    return bx * near + ax * far


def cell_rotations(bins: DirectionBins, roll_bins: int) -> FloatArray:
    """End-effector orientation at the centre of every (direction, roll) cell, shape (width, 3, 3)."""
    dirs = np.repeat(bins.centres(), roll_bins, axis=0)
    roll = np.tile((np.arange(roll_bins) + 0.5) * (2.0 * np.pi / roll_bins), bins.count)
    ref = bins.axis - (dirs @ bins.axis)[:, None] * dirs  # the reference of roll_angle
    pole = np.linalg.norm(ref, axis=1) < 1e-3
    ref[pole] = bins.e1 - (dirs[pole] @ bins.e1)[:, None] * dirs[pole]
    ref /= np.linalg.norm(ref, axis=1)[:, None]
    x = np.cos(roll)[:, None] * ref + np.sin(roll)[:, None] * np.cross(dirs, ref)
    return np.stack([x, np.cross(dirs, x), dirs], axis=2)


def tip_scores(
    wrist_score: np.ndarray, grid: Grid, bins: DirectionBins, roll_bins: int, offset: FloatArray
) -> np.ndarray:
    """Per tip voxel and cell, the highest wrist-keyed score a pose of that cell can read,
    same shape and dtype: an upper estimate of the cell's reach.

    A cell's tip sits at its wrist point plus a fixed vector (the cell's orientation times
    ``offset``), so each cell column is the wrist table shifted by that vector (to the
    nearest voxel); a pose in the tip voxel interpolates between the 3x3x3 wrist voxels
    around it, hence a maximum over those first.
    """
    nx, ny, nz = grid.shape
    width = wrist_score.shape[1]
    table = wrist_score.reshape(nx, ny, nz, width)
    for axis in range(3):  # separable 3x3x3 maximum, zero beyond the grid
        moved = np.moveaxis(table, axis, 0)
        out = moved.copy()
        np.maximum(out[1:], moved[:-1], out=out[1:])
        np.maximum(out[:-1], moved[1:], out=out[:-1])
        table = np.moveaxis(out, 0, axis)
    shifts = np.round(-(cell_rotations(bins, roll_bins) @ offset) / grid.voxel).astype(np.int64)
    pad = int(np.abs(shifts).max()) + 1
    padded = np.pad(table, ((pad, pad), (pad, pad), (pad, pad), (0, 0)))
    result = np.empty_like(table)
    for column, (i, j, k) in enumerate(shifts + pad):
        result[..., column] = padded[i : i + nx, j : j + ny, k : k + nz, column]
    return result.reshape(wrist_score.shape)
