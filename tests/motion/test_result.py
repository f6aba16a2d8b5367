"""Path helpers: the dense re-check finds a collision exactly when one of its
configurations collides, in any order; thinning keeps the ends and the spacing."""

from __future__ import annotations

import itertools
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from bmmplan.geometry import Pose
from bmmplan.paths.result import invalid_step, path_length, thinned
from bmmplan.robot.agents import Agent
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Box, Obstacle, Scene

RESOLUTION = 0.02
xy = st.tuples(st.floats(-1.5, 1.5), st.floats(-1.5, 1.5))


def _post_checker(robot: Robot) -> CollisionChecker:
    post = Obstacle("post", Box((0.2, 0.2, 1.0)), Pose.from_xyz_rpy(0.9, 0.3, 0.5))
    return CollisionChecker(robot, Scene((post,)))


def _sequential(checker: CollisionChecker, path: np.ndarray, resolution: float) -> list[np.ndarray]:
    """Every configuration the re-check covers, in order along the path."""
    out = [path[0]]
    for a, b in itertools.pairwise(path):
        n = max(1, math.ceil(float(np.linalg.norm(b - a)) / resolution))
        out.extend(a + s * (b - a) for s in np.arange(1, n + 1) / n)
    return out


@settings(max_examples=30, deadline=None)
@given(st.lists(xy, min_size=1, max_size=4))
def test_invalid_step_finds_a_collision_exactly_when_there_is_one(robot: Robot, points: list) -> None:
    """Base paths past a post: a hit lies on its segment and collides; no hit means
    that every configuration at the resolution was checked, once, and is free."""
    checker = _post_checker(robot)
    path = np.array([robot.put(robot.home, Agent.BASE, np.array([x, y, 0.0])) for x, y in points])
    hit = invalid_step(checker, path, RESOLUTION)
    used = checker.checks
    every = _sequential(checker, path, RESOLUTION)
    free = all(checker.is_valid(q) for q in every)
    assert (hit is None) == free
    if hit is None:
        assert used == len(every)  # each configuration checked once
    if hit is not None:
        k, q = hit
        assert not checker.is_valid(q)
        if k + 1 < len(path):
            a, b = path[k], path[k + 1]  # q lies on the segment from a to b
            u = float(np.dot(q - a, b - a) / max(np.dot(b - a, b - a), 1e-300))
            assert -1e-9 <= u <= 1 + 1e-9
            np.testing.assert_allclose(q, a + u * (b - a), atol=1e-9)


def test_a_collision_in_the_middle_is_found_with_few_checks(robot: Robot) -> None:
    """Coarse to fine: a 3 m base move through a 20 cm post is caught within the
    first pass of every 16th configuration, not after half the path."""
    checker = _post_checker(robot)
    a = robot.put(robot.home, Agent.BASE, np.array([-0.6, 0.3, 0.0]))
    b = robot.put(robot.home, Agent.BASE, np.array([2.4, 0.3, 0.0]))
    hit = invalid_step(checker, np.array([a, b]), 0.005)
    assert hit is not None and hit[0] == 0
    assert checker.checks <= 1 + 600 // 16


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-2.0, 2.0), min_size=2, max_size=60), st.floats(0.01, 0.5))
def test_thinned_keeps_the_ends_and_lies_on_the_samples(values: list, spacing: float) -> None:
    path = np.cumsum(np.array(values)[:, None] * np.array([[1.0, 0.5]]), axis=0)
    out = thinned(path, spacing)
    np.testing.assert_array_equal(out[0], path[0])
    np.testing.assert_array_equal(out[-1], path[-1])
    rows = {tuple(p) for p in path}
    assert all(tuple(p) in rows for p in out)
    assert path_length(out) <= path_length(path) + 1e-9
    # at most one kept sample per spacing along the path, besides the last
    assert len(out) <= 2 + path_length(path) / spacing
