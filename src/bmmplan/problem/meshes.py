"""Mesh files of a problem: they stay with the problem, and they are meshes.

A mesh ``path`` is relative to the problem file. After symbolic links are
followed it must lie inside the problem file's folder, a folder of the file's
``mesh_dirs`` key, or a folder given on the command line (``--mesh-dir``); it
must be a regular file of a supported type (:data:`MESH_TYPES`) of at most
:data:`~bmmplan.reading.MESH_LIMIT` bytes that parses to at least one triangle,
with a scaled extent within the schema's size range. Only meshes that pass are
kept in the problem, so only those are ever read again or drawn in ``replay.html``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from bmmplan.errors import ProblemError
from bmmplan.problem.placement import ErrorAt
from bmmplan.problem.schema import MAX_SIZE, MIN_SIZE
from bmmplan.reading import MESH_LIMIT, regular_file, size_limit
from bmmplan.robot.scene import Mesh

MESH_TYPES = (".obj", ".stl", ".dae")
"""The mesh file types both the collision checker and the replay read."""


def mesh_roots(
    base_dir: Path, file_dirs: Sequence[str], extra_dirs: Sequence[str | Path], error: ErrorAt
) -> tuple[Path, ...]:
    """The folders meshes may lie in, symbolic links resolved: the problem's folder,
    its ``mesh_dirs`` (relative to it) and ``extra_dirs`` (relative to the current directory).

    Raises:
        ProblemError: a folder of ``mesh_dirs`` does not exist or is not a folder.
    """
    roots = [base_dir.resolve()]
    named = [(f"mesh_dirs[{i}]", base_dir / d) for i, d in enumerate(file_dirs)]
    named += [("--mesh-dir", Path(d)) for d in extra_dirs]
    for field, folder in named:
        expected = "an existing folder (relative to the problem file)"
        try:
            resolved = folder.resolve()
            found = resolved.is_dir()
        except (OSError, ValueError, RuntimeError) as exc:
            raise error(field, f"not a usable folder name: {exc}", expected) from None
        if not found:
            raise error(field, f"folder not found: {resolved}", expected)
        roots.append(resolved)
    return tuple(roots)


def checked_mesh(
    value: str,
    scale: tuple[float, float, float],
    base_dir: Path,
    roots: Sequence[Path],
    field: str,
    error: ErrorAt,
) -> Mesh:
    """The mesh a file names at ``field`` (``field`` is the shape's ``path`` key), checked.

    Raises:
        ProblemError: at ``field``: the path leaves the allowed folders, is not a
            regular file of a supported type and size, or is no usable mesh.
    """
    folders = ", ".join(str(r) for r in roots)
    expected = f"a {'/'.join(MESH_TYPES)} mesh file inside {folders}"
    try:
        path = (base_dir / value).resolve()
    except (OSError, ValueError, RuntimeError) as exc:  # a name too long, a NUL, a loop of links
        raise error(field, f"not a usable file name: {exc}", expected) from None
    if not any(path.is_relative_to(root) for root in roots):
        raise error(
            field,
            f"{path} is outside the problem's folder and its mesh folders ({folders}); "
            "name its folder in mesh_dirs or with --mesh-dir",
            expected,
        )
    if path.suffix.lower() not in MESH_TYPES:
        raise error(
            field, f"{path.name}: not a supported mesh type; supported: {', '.join(MESH_TYPES)}", expected
        )

    def file_error(message: str, source: str = "") -> ProblemError:
        return error(field, f"{path}: {message}", expected)

    regular_file(path, expected="a mesh file", limit=size_limit(MESH_LIMIT), error=file_error)
    mesh = Mesh(str(path), scale)
    try:
        geometry = mesh.to_coal()
    except (ValueError, RuntimeError) as exc:
        raise error(field, f"{path}: not a readable mesh: {_reason(str(exc))}", expected) from None
    if geometry.num_tris < 1:
        raise error(field, f"{path}: the mesh has no triangles", expected)
    geometry.computeLocalAABB()
    extent = float(np.max(np.asarray(geometry.aabb_local.max_) - np.asarray(geometry.aabb_local.min_)))
    if not MIN_SIZE <= extent <= MAX_SIZE:
        raise error(
            field,
            f"{path}: the scaled mesh is {extent:.6g} m across; expected from {MIN_SIZE:g} to {MAX_SIZE:g} m",
            expected,
        )
    return mesh


def _reason(message: str) -> str:
    """The loader's own words from an assimp error (its source location left out)."""
    lines = message.splitlines()
    at = next((i for i, line in enumerate(lines) if line.startswith("message:")), None)
    if at is None:
        return lines[-1] if lines else "unknown error"
    kept = [lines[at].removeprefix("message:").strip(), *lines[at + 1 :]]
    kept = [k for k in kept if k and not k.startswith(("Hint", "Could not load resource"))]
    return "; ".join(kept) or "unknown error"
