"""The collision-checker cache holds a bounded number of checkers, and the search keeps no others alive."""

from __future__ import annotations

import gc
import weakref

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bmmplan.bench.scaling import WallSettings, wall_problem
from bmmplan.geometry import Pose
from bmmplan.robot.checker_cache import CheckerCache
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Box, Obstacle, Scene
from bmmplan.search import TwoLayerSearch
from bmmplan.search_setup import SearchSettings


def _scene(x: float) -> Scene:
    """A scene with one box at ``x`` [m]: a distinct world state per ``x``."""
    box = Obstacle("box", Box((0.2, 0.2, 0.2)), Pose.from_xyz_rpy(x, 0.0, 0.1))
    return Scene((box,))


def _live_checkers() -> int:
    gc.collect()
    return sum(isinstance(o, CollisionChecker) for o in gc.get_objects())


def test_cache_holds_at_most_its_capacity_and_frees_the_evicted(robot: Robot) -> None:
    """Past its capacity the cache drops the least recently used checker, which is then freed."""
    cache = CheckerCache(robot, 0.01, capacity=3)
    refs = [weakref.ref(cache.get(_scene(2.0 + 0.1 * k), ())) for k in range(8)]
    assert cache.size == 3 and cache.built == 8
    gc.collect()
    assert [r() is not None for r in refs] == [False] * 5 + [True] * 3


def test_a_hit_keeps_a_checker_and_a_rebuilt_one_has_the_same_key(robot: Robot) -> None:
    """A checker used again stays cached; an evicted one comes back rebuilt under its old key."""
    cache = CheckerCache(robot, 0.01, capacity=2)
    a = cache.get(_scene(2.0), ())
    cache.get(_scene(2.1), ())
    assert cache.get(_scene(2.0), ()) is a  # a is now the most recently used
    c = cache.get(_scene(2.2), ())  # evicts the checker at 2.1
    assert cache.get(_scene(2.0), ()) is a and cache.built == 3
    old = cache.get(_scene(2.1), ())  # rebuilt: evicts c, still held here
    assert cache.built == 4 and cache.key(c) != cache.key(old)
    assert cache.key(c) == cache.key(cache.get(_scene(2.2), ()))


def test_search_on_many_windows_keeps_a_bounded_number_of_checkers(robot: Robot) -> None:
    """After an 8-task wall network, only the cache's checkers are alive, though it built more."""
    before = _live_checkers()
    search = TwoLayerSearch(wall_problem(WallSettings(tasks=8)), robot, SearchSettings(seed=0))
    result = search.run()
    assert result.solved
    cache = search.parts.spatial.checkers
    assert search.parts.motion.checkers is cache
    assert cache.built > cache.capacity, "the network should need more checkers than the cache holds"
    assert cache.size <= cache.capacity
    assert _live_checkers() - before <= cache.capacity


@pytest.mark.parametrize("capacity", [0, 1])
def test_a_tiny_cache_still_returns_working_checkers(robot: Robot, capacity: int) -> None:
    """A cache of capacity 0 or 1 holds the last checker and still answers every request."""
    cache = CheckerCache(robot, 0.0, capacity=capacity)
    for k in range(3):
        checker = cache.get(_scene(2.0 + 0.1 * k), ())
        assert checker.is_valid(robot.home)
    assert cache.size == 1


def _wall_scene(tables: int) -> Scene:
    """A row of tables 3 m apart along x."""
    return Scene(
        tuple(
            Obstacle(f"table_{k}", Box((0.8, 1.2, 0.75)), Pose.from_xyz_rpy(3.0 * k, 1.0, 0.375))
            for k in range(tables)
        )
    )


def test_a_cropped_checker_keeps_only_what_the_robot_can_reach(robot: Robot) -> None:
    """With the base in a box near the first table, far tables are left out; a box
    that reaches everything gives the checker itself."""
    cache = CheckerCache(robot)
    full = cache.get(_wall_scene(8), ())
    near = cache.near(full, np.array([-0.5, 0.0]), np.array([0.5, 0.0]))
    kept = {o.name for o in near.scene.obstacles}
    assert "table_0" in kept and "table_7" not in kept
    assert len(kept) < 8
    assert cache.near(full, np.array([-5.0, -5.0]), np.array([30.0, 5.0])) is full
    assert cache.key(full) != cache.key(near)


@settings(max_examples=40, deadline=None)
@given(
    x=st.floats(-1.0, 7.0),
    y=st.floats(-1.0, 1.0),
    arms=st.lists(st.floats(-1.0, 1.0), min_size=14, max_size=14),
)
def test_a_cropped_checker_agrees_with_the_full_one_inside_its_box(
    robot: Robot, x: float, y: float, arms: list[float]
) -> None:
    """Every configuration with the base in the box gets the same verdict from the
    cropped checker as from the checker of the whole scene."""
    cache = CheckerCache(robot)
    full = cache.get(_wall_scene(6), ())
    near = cache.near(full, np.array([-1.0, -1.0]), np.array([7.0, 1.0]))
    assert len(near.scene.obstacles) < 6
    q = robot.home.copy()
    q[:3] = [x, y, 0.0]
    q[3:] = np.clip(robot.home[3:] + 2.0 * np.array(arms), robot.lower[3:], robot.upper[3:])
    assert near.is_valid(q) == full.is_valid(q)
