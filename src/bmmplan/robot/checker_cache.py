"""Collision checkers shared across the search, by world state, and cropped to a region.

Building a checker costs 5-20 ms, so the search keeps the ones it used last. A
motion whose base stays in a known box needs only the obstacles within the
robot's reach of that box (:meth:`CheckerCache.near`): on a long wall with many
tables, a checker of the whole scene pays for every table on every check.
"""

from __future__ import annotations

import hashlib
import weakref
from collections.abc import Callable

import numpy as np

from bmmplan.geometry import FloatArray
from bmmplan.robot.collision import CollisionChecker, held_reach, robot_reach
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Attachment, Scene

CROP_STEP = 0.5
"""The grid [m] a cropped region's corners are rounded out to, so that nearby
motions share one checker."""

CROP_MARGIN = 0.25
"""Extra reach [m] a cropped checker keeps beyond the robot's, for a timed spline
that bulges a little past its path."""


class CheckerCache:
    """Collision checkers by scene and attachments, the ``capacity`` most recently used.

    Building a checker costs 5-20 ms, but each holds its pinocchio geometry data,
    about 5.7 kB per body pair and two copies (8 MiB per checker at 25 obstacles),
    and almost every window adds world states of its own: unbounded, the cache
    held 112 checkers, most of the memory, after a 32-task network. The search
    uses a checker again mostly within the next few distinct ones (the spatial
    check's retries, the motion layer planning the window just built); the rest
    come a window's search later, and a rebuilt checker gives the same answers.
    """

    def __init__(self, robot: Robot, padding: float = 0.0, capacity: int = 16) -> None:
        """A cache for ``robot`` whose checkers keep ``padding`` [m], holding at most ``capacity``."""
        self.robot = robot
        self.padding = padding
        self.capacity = capacity
        self._cache: dict[str, CollisionChecker] = {}  # least recently used first
        # keys of every live checker this cache built, evicted ones still in use too
        self._keys: weakref.WeakKeyDictionary[CollisionChecker, str] = weakref.WeakKeyDictionary()
        self.built = 0

    def get(self, scene: Scene, attachments: tuple[Attachment, ...]) -> CollisionChecker:
        """The checker for this scene and these held objects."""
        key = hashlib.sha1(repr((scene, attachments)).encode()).hexdigest()
        return self._lookup(
            key, lambda: CollisionChecker(self.robot, scene, attachments, padding=self.padding)
        )

    def strict(self, checker: CollisionChecker, self_padding: float) -> CollisionChecker:
        """``checker``'s scene and held objects, with ``self_padding`` [m] between different
        agents' links (keyed by ``checker``'s key: the scene is not hashed again)."""
        key = f"{self.key(checker)}|self {self_padding!r}"
        return self._lookup(key, lambda: checker.with_self_padding(self_padding))

    def near(self, checker: CollisionChecker, lo: FloatArray, hi: FloatArray) -> CollisionChecker:
        """``checker`` with only the obstacles that the robot and what it holds can
        touch while its base stays in the box ``lo``..``hi`` (x, y) [m].

        Exact for every configuration with the base in the box: the robot's reach
        (:func:`~bmmplan.robot.collision.robot_reach`) bounds where its bodies can
        be. The box is rounded out to a :data:`CROP_STEP` grid, and
        :data:`CROP_MARGIN` is kept beyond the reach. ``checker`` itself when no
        obstacle is left out.
        """
        lo_r = np.floor(np.asarray(lo, dtype=float)[:2] / CROP_STEP) * CROP_STEP
        hi_r = np.ceil(np.asarray(hi, dtype=float)[:2] / CROP_STEP) * CROP_STEP
        key = f"{self.key(checker)}|near {lo_r.tolist()} {hi_r.tolist()}"

        def build() -> CollisionChecker:
            reach = max([robot_reach(self.robot)] + [held_reach(self.robot, a) for a in checker.attachments])
            scene = checker.scene.near(lo_r, hi_r, reach + CROP_MARGIN)
            if len(scene.obstacles) == len(checker.scene.obstacles):
                return checker
            return CollisionChecker(
                self.robot,
                scene,
                checker.attachments,
                padding=checker.padding,
                self_padding=checker.self_padding,
            )

        return self._lookup(key, build)

    def _lookup(self, key: str, build: Callable[[], CollisionChecker]) -> CollisionChecker:
        checker = self._cache.pop(key, None)
        if checker is None:
            checker = build()
            if checker not in self._keys:  # not an existing checker under a second key
                self._keys[checker] = key
                self.built += 1
            if self._cache and len(self._cache) >= self.capacity:
                del self._cache[next(iter(self._cache))]
        self._cache[key] = checker
        return checker

    @property
    def size(self) -> int:
        """Checkers held now (not ``__len__``: an empty cache must not be falsy)."""
        return len(self._cache)

    def key(self, checker: CollisionChecker) -> str:
        """The cache key of a checker this cache built (its scene and attachments)."""
        return self._keys[checker]
