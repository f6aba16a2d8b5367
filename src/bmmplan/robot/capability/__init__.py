"""Capability maps: which end-effector poses an arm reaches, relative to its mount.

The modules import one another one way only: :mod:`~bmmplan.robot.capability.grid`
(cells, settings, sampling) and :mod:`~bmmplan.robot.capability.lookup` (wrist
points, interpolation) at the bottom, :mod:`~bmmplan.robot.capability.cache` (file
names, keys, format) above them, :mod:`~bmmplan.robot.capability.map` (the map and
its queries) next, and :mod:`~bmmplan.robot.capability.store` (loading, building
and saving through the cache) on top.
"""

from __future__ import annotations

from bmmplan.robot.capability.cache import cache_dir, read_meta
from bmmplan.robot.capability.grid import CapabilitySettings, DirectionBins, Grid
from bmmplan.robot.capability.map import CapabilityMap
from bmmplan.robot.capability.store import load, load_or_build, save

__all__ = [
    "CapabilityMap",
    "CapabilitySettings",
    "DirectionBins",
    "Grid",
    "cache_dir",
    "load",
    "load_or_build",
    "read_meta",
    "save",
]
