"""Capability maps through their on-disk cache, each file read once per process.

:func:`load_or_build` gives the cached map of an arm, building and caching it when
there is none (:func:`load` and :func:`save` read and write one file). A map is
read-only once made, so a process that asks
again for a map it has read (another search in the same run, the other arm of
the same make) gets the same arrays instead of reading and deriving them again;
the registry is weak, so a map nobody holds is freed.
"""

from __future__ import annotations

import dataclasses
import logging
import weakref
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from bmmplan.robot.agents import Agent
from bmmplan.robot.capability.cache import FORMAT_VERSION, read_arrays, read_map, write_arrays, write_map
from bmmplan.robot.capability.grid import CapabilitySettings, DirectionBins, Grid
from bmmplan.robot.capability.map import CapabilityMap, Tables
from bmmplan.robot.robot import Robot

logger = logging.getLogger(__name__)

# Maps read in this process, by file, its modification time, arm and threshold;
# weak, so a map nobody uses any more is freed.
_LOADED: weakref.WeakValueDictionary[tuple[Path, int, Agent, float], CapabilityMap] = (
    weakref.WeakValueDictionary()
)


def load_or_build(
    robot: Robot,
    arm: Agent,
    settings: CapabilitySettings | None = None,
    progress: Callable[[float], None] | None = None,
) -> CapabilityMap:
    """The cached map when its key matches, else a new build (then cached).

    Raises:
        RobotError: the arm cannot be mapped (see :meth:`CapabilityMap.build`).
    """
    s = settings or CapabilitySettings()
    path = CapabilityMap.cache_path(robot, arm, s)
    if path.is_file():
        try:
            stamp = path.stat().st_mtime_ns
            for (p, when, other, threshold), twin in list(_LOADED.items()):
                if p == path and when == stamp and threshold == s.threshold and twin.robot is robot:
                    if other is arm:
                        return twin  # maps are read-only: one per process is enough
                    return _twin(twin, arm)
            cap = load(path, robot, arm, s.threshold)
            _LOADED[(path, stamp, arm, s.threshold)] = cap
            return cap
        except (OSError, ValueError, KeyError) as exc:
            logger.warning("ignoring unreadable capability map %s: %s", path, exc)
    cap = CapabilityMap.build(robot, arm, s, progress)
    try:
        save(cap, path)
    except OSError as exc:
        logger.warning("cannot cache the capability map at %s: %s", path, exc)
    return cap


def load(
    path: Path, robot: Robot, arm: Agent, threshold: float = CapabilitySettings.threshold
) -> CapabilityMap:
    """Read a map written by :func:`save` for ``arm``, classifying cells with ``threshold``.

    Raises:
        ValueError: the file was built for another chain, other settings or another format.
        KeyError: the file lacks an entry (an older format).
    """
    meta, wrist_score = read_map(path)
    if meta["format"] != FORMAT_VERSION:
        raise ValueError(f"the map {path} has format {meta['format']}; this version reads {FORMAT_VERSION}")
    settings = CapabilitySettings(**{**meta["settings"], "threshold": threshold})
    if meta["key"] != CapabilityMap.cache_key(robot, arm, settings):
        raise ValueError(f"the map {path} (key {meta['key']}) is for another arm model")
    bins = DirectionBins(settings.directions, np.array(meta["axis"]))
    shape = meta["shape"]
    grid = Grid(np.array(meta["origin"]), settings.voxel, (shape[0], shape[1], shape[2]))
    tables = _read_tables(path, meta)
    cap = CapabilityMap(
        robot, arm, settings, grid, bins, wrist_score, build_s=meta["build_s"], source="cache", tables=tables
    )
    if tables is None:
        _write_tables(path, cap)
    return cap


def save(cap: CapabilityMap, path: Path) -> None:
    """Write ``cap`` to ``path`` (atomically: a temporary file, then a rename)."""
    meta = {
        "key": CapabilityMap.cache_key(cap.robot, cap.arm, cap.settings),
        "robot": cap.robot.name,
        "model_hash": cap.model_hash,
        "arm": cap.arm.value,
        "settings": dataclasses.asdict(cap.settings),
        "build_s": cap.build_s,
        "axis": cap.bins.axis.tolist(),
        "origin": cap.grid.origin.tolist(),
        "shape": list(cap.grid.shape),
    }
    write_map(path, meta, cap.wrist_score)
    _write_tables(path, cap)


def tables_path(path: Path) -> Path:
    """The file beside the map file ``path`` that caches the map's derived tables."""
    return path.with_name(path.name.replace("capmap-", "captab-", 1))


def _read_tables(path: Path, meta: dict[str, Any]) -> Tables | None:
    """The cached tables of the map file ``path`` (metadata ``meta``), or None when there are
    none, or they were derived from another map (another key or another build of it)."""
    cached = tables_path(path)
    if not cached.is_file():
        return None
    try:
        stamp, arrays = read_arrays(cached, Tables._fields)
    except (OSError, ValueError, KeyError) as exc:
        logger.warning("ignoring unreadable capability tables %s: %s", cached, exc)
        return None
    if (stamp["key"], stamp["build_s"], stamp["format"]) != (meta["key"], meta["build_s"], FORMAT_VERSION):
        return None
    return Tables(**arrays)


def _write_tables(path: Path, cap: CapabilityMap) -> None:
    """Cache the derived tables of ``cap``, whose map file is ``path`` (uncompressed: read fast)."""
    stamp = {"format": FORMAT_VERSION, "key": CapabilityMap.cache_key(cap.robot, cap.arm, cap.settings)}
    stamp["build_s"] = cap.build_s
    try:
        write_arrays(tables_path(path), stamp, cap.tables._asdict(), compress=False)
    except OSError as exc:
        logger.warning("cannot cache the capability tables beside %s: %s", path, exc)


def _twin(other: CapabilityMap, arm: Agent) -> CapabilityMap:
    """The map of ``arm`` from the same file as ``other``'s, sharing its arrays."""
    return CapabilityMap(
        other.robot,
        arm,
        other.settings,
        other.grid,
        other.bins,
        other.wrist_score,
        build_s=other.build_s,
        source=other.source,
        like=other,
    )
