"""What a solve derives from the capability maps, cached beside them: the same arrays as built, never stale."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bmmplan.robot.agents import Agent
from bmmplan.robot.capability import CapabilityMap, CapabilitySettings, load, load_or_build
from bmmplan.robot.capability.cache import read_arrays, write_arrays
from bmmplan.robot.capability.inverse import InverseMap, inverse_key, inverse_map
from bmmplan.robot.capability.lookup import padded_table, tip_scores
from bmmplan.robot.capability.store import tables_path
from bmmplan.robot.robot import Robot

COARSE = CapabilitySettings(voxel=0.1, directions=40, samples=300_000, turns=24, threshold=0.5, seed=5)


@pytest.fixture
def cached(robot: Robot, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A private cache holding a coarse map (built and saved); returns the map file."""
    monkeypatch.setenv("BMMPLAN_CACHE_DIR", str(tmp_path / "cache"))
    assert load_or_build(robot, Agent.RIGHT, COARSE).source == "built"
    return CapabilityMap.cache_path(robot, Agent.RIGHT, COARSE)


def computed(cap: CapabilityMap) -> tuple[np.ndarray, np.ndarray]:
    """The map's tip scores and padded table computed from its wrist scores."""
    score = tip_scores(cap.wrist_score, cap.grid, cap.bins, cap.settings.roll_bins, cap.offset)
    return score, padded_table(cap.wrist_score, cap.grid)


def test_tables_are_read_back_as_computed(robot: Robot, cached: Path) -> None:
    """Saving a map writes its derived tables beside it; loading reads them, equal to computing them."""
    assert tables_path(cached).is_file() and tables_path(cached).parent == cached.parent
    cap = load(cached, robot, Agent.LEFT, COARSE.threshold)
    score, table = computed(cap)
    assert np.array_equal(cap.score, score) and np.array_equal(cap.tables.padded, table)


def test_tables_of_another_build_are_not_used(robot: Robot, cached: Path) -> None:
    """Tables stamped with another build of the map are recomputed, and the file rewritten."""
    stamp, arrays = read_arrays(tables_path(cached), ("score", "padded"))
    wrong = {name: np.zeros_like(a) for name, a in arrays.items()}
    write_arrays(tables_path(cached), {**stamp, "build_s": stamp["build_s"] + 1.0}, wrong, compress=False)
    cap = load(cached, robot, Agent.RIGHT, COARSE.threshold)
    assert np.array_equal(cap.score, computed(cap)[0]) and cap.score.any()
    assert read_arrays(tables_path(cached), ())[0]["build_s"] == stamp["build_s"]


def test_inverse_map_is_cached_for_a_map_read_from_the_cache(robot: Robot, cached: Path) -> None:
    """The first inverse of a cached map is written beside it; a later one, from a new load of the
    map, is read and holds the built arrays bit for bit; each arm has its own file."""
    built = {}
    for arm in (Agent.RIGHT, Agent.LEFT):
        cap = load(cached, robot, arm, COARSE.threshold)
        built[arm] = inverse_map(robot, cap)
        assert (cached.parent / f"capinv-{inverse_key(robot, cap)}.npz").is_file()
    assert inverse_key(robot, cap) != inverse_key(robot, load(cached, robot, Agent.RIGHT, COARSE.threshold))
    for arm in (Agent.RIGHT, Agent.LEFT):
        again = inverse_map(robot, load(cached, robot, arm, COARSE.threshold))
        assert again is not built[arm]
        fresh = InverseMap.build(robot, again.map)
        for name in ("centres", "approach", "weight"):
            assert np.array_equal(getattr(again, name), getattr(fresh, name))
            assert np.array_equal(getattr(again, name), getattr(built[arm], name))


def test_inverse_map_of_another_build_is_rebuilt(robot: Robot, cached: Path) -> None:
    """An inverse file stamped with another build of its map is not read."""
    cap = load(cached, robot, Agent.RIGHT, COARSE.threshold)
    path = cached.parent / f"capinv-{inverse_key(robot, cap)}.npz"
    inverse_map(robot, cap)
    meta, arrays = read_arrays(path, ("centres", "approach", "weight"))
    wrong = {name: a + 1.0 for name, a in arrays.items()}
    write_arrays(path, {**meta, "map_build_s": cap.build_s + 1.0}, wrong, compress=False)
    again = inverse_map(robot, load(cached, robot, Agent.RIGHT, COARSE.threshold))
    assert np.array_equal(again.centres, arrays["centres"])


def test_a_map_made_in_memory_caches_no_inverse(robot: Robot, cached: Path) -> None:
    """A map that did not come from the cache (it may differ from the file) leaves no inverse file."""
    cap = load(cached, robot, Agent.RIGHT, COARSE.threshold)
    own = CapabilityMap(robot, Agent.RIGHT, COARSE, cap.grid, cap.bins, cap.wrist_score)
    inverse_map(robot, own)
    assert not list(cached.parent.glob("capinv-*.npz"))
