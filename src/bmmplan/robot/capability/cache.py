"""Where capability maps are cached on disk, their keys and their file format.

A map file is an ``.npz`` with a JSON ``meta`` entry (key, robot, arm, settings, build
time, grid) and the wrist-keyed ``wrist_score`` table. The key hashes what the map
depends on in the robot model (the arm's kinematic chain in its mount frame and its
joint limits), the settings but the query threshold, and :data:`FORMAT_VERSION`.
:mod:`bmmplan.robot.capability.store` reads and writes maps through these.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from bmmplan.geometry import FloatArray
from bmmplan.robot.capability.grid import CapabilitySettings
from bmmplan.robot.chain import ArmChain

FORMAT_VERSION = 2  # 2: scores keyed by the wrist point


def cache_dir() -> Path:
    """The directory maps are cached in: ``$BMMPLAN_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/bmmplan``, else ``~/.cache/bmmplan``."""
    env = os.environ.get("BMMPLAN_CACHE_DIR")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "bmmplan"


def map_key(chain: ArmChain, lower: FloatArray, upper: FloatArray, settings: CapabilitySettings) -> str:
    """Hash of a chain, its joint limits [rad] (dof,) and the settings but the threshold."""
    fields = dataclasses.asdict(settings)
    fields.pop("threshold")
    digest = hashlib.sha256(json.dumps([FORMAT_VERSION, fields], sort_keys=True).encode())
    for array in (chain.axes, chain.offsets, chain.ee_rotation, lower, upper):
        digest.update((np.round(np.asarray(array, dtype=float), 9) + 0.0).tobytes())  # no -0.0
    return digest.hexdigest()[:16]


def write_map(path: Path, meta: dict[str, Any], wrist_score: np.ndarray) -> None:
    """Write a map file (atomically: a temporary file, then a rename); ``format`` is added to ``meta``."""
    write_arrays(path, {"format": FORMAT_VERSION, **meta}, {"wrist_score": wrist_score}, compress=True)


def write_arrays(
    path: Path, meta: dict[str, Any], arrays: Mapping[str, np.ndarray], *, compress: bool
) -> None:
    """Write an ``.npz`` of ``arrays`` with ``meta`` as a JSON ``meta`` entry, atomically
    (a temporary file, then a rename); ``compress``: zip-compressed entries."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    save = np.savez_compressed if compress else np.savez
    entries: dict[str, Any] = {"meta": np.array(json.dumps(meta)), **arrays}
    with tmp.open("wb") as fh:
        save(fh, **entries)
    os.replace(tmp, path)


def read_arrays(path: Path, names: Sequence[str]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The ``meta`` entry and the named arrays of a file written by :func:`write_arrays`.

    Raises:
        KeyError: the file lacks an entry.
    """
    with np.load(path) as data:
        meta: dict[str, Any] = json.loads(str(data["meta"]))
        return meta, {name: data[name] for name in names}


def read_meta(path: Path) -> dict[str, Any]:
    """The metadata of a map file."""
    with np.load(path) as data:
        meta: dict[str, Any] = json.loads(str(data["meta"]))
    return meta


def read_map(path: Path) -> tuple[dict[str, Any], np.ndarray]:
    """The metadata and the wrist-keyed table of a map file.

    Raises:
        KeyError: the file lacks an entry (it was written by another format).
    """
    with np.load(path) as data:
        meta: dict[str, Any] = json.loads(str(data["meta"]))
        return meta, data["wrist_score"]
