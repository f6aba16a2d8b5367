"""Where the search backs up to when a window's tree has no branch left (backjumping).

A window's tree runs out of branches for reasons that lie in the world it starts
in. Backing up one window and taking that window's next branch helps only when
that window can change those reasons; over windows of unrelated work elsewhere it
enumerates their agent sets to no end (a 32-task mixed network spent 1,453 planner
calls so). The search backs up instead to the latest earlier window that can
change the outcome (conflict-directed backjumping), one of:

- a window with a task on the same object (or one linked to it by resting on it),
  or related to one of the window's tasks by immediacy (it hands the grips over)
  or concurrence (it shares out the arms); not by precedence alone, which only
  orders them (every window has a task that must follow one of the window before);
- a window working within :attr:`WindowLinks.near` metres of the window's work:
  the base ends each task within reach of that task's poses, so only a window
  working nearby can leave it where the window's arms reach without the base, or
  put an object in the way;
- the window of the task that last moved an object still in a hand when the
  window starts (it decided which arm is busy and what must stay still);
- the window just before, when the window's motion failed (its first transit
  starts where that window left the robot);
- a window that a later window, whose failures led back here, could be changed
  by (its conflicts are passed on).

With none left, nothing earlier changes the outcome: the window's tree is built
again from the same start with fresh samples (one of ``SearchSettings.restarts``)
when a sampled check pruned in it; with no restart left, the search backs up to the
window before, as without backjumping. What this leaves out: a set with the base
solves its IK from where the robot stands, so a window far away changes that
solve's seed, not its answer; the restarts draw fresh samples for that.
"""

from __future__ import annotations

import numpy as np

from bmmplan.problem.model import Problem, RelationKind, TaskSpec
from bmmplan.problem.windows import Window
from bmmplan.robot.collision import robot_reach
from bmmplan.robot.robot import Robot
from bmmplan.world.state import WorldState

GRASP_MARGIN = 0.5
"""How far [m] an object's centre may lie beyond the hand that holds it, in
:meth:`WindowLinks.default_near`."""


class WindowLinks:
    """Which earlier windows can change a window's outcome, from the problem alone."""

    def __init__(self, problem: Problem, windows: tuple[Window, ...], near: float) -> None:
        """Links between ``windows`` of ``problem``; ``near`` [m]: see the module docstring."""
        self.near = near
        self.window_of = {t: w.index for w in windows for t in w.tasks}
        groups = _object_groups(problem)
        net = problem.network
        objects = [set().union(*(groups[net.task(t).object] for t in w.tasks)) for w in windows]
        places = [np.vstack([_places(problem, net.task(t)) for t in w.tasks]) for w in windows]
        # precedence only orders tasks (every window has a task that must follow one of the
        # window before): immediacy hands grips over, concurrence shares the arms
        related = {
            frozenset((self.window_of[r.first], self.window_of[r.second]))
            for r in net.relations
            if r.kind is not RelationKind.PRECEDENCE
        }
        self._links: list[frozenset[int]] = []
        for k in range(len(windows)):
            self._links.append(
                frozenset(
                    j
                    for j in range(k)
                    if objects[j] & objects[k]
                    or frozenset((j, k)) in related
                    or _closest(places[j], places[k]) <= near
                )
            )

    @staticmethod
    def default_near(robot: Robot) -> float:
        """Twice the robot's reach, and twice :data:`GRASP_MARGIN` [m]: two tasks
        farther apart than that cannot both be within reach of one base pose."""
        return 2.0 * (robot_reach(robot) + GRASP_MARGIN)

    def links(self, k: int) -> frozenset[int]:
        """The windows before ``k`` that share an object or a relation with it, or work near it."""
        return self._links[k]

    def conflicts(self, k: int, start: WorldState) -> set[int]:
        """The windows before ``k`` that can change the outcome of its tree from ``start``:
        its links, and the windows of the tasks that left objects in the hands."""
        held = {self.window_of[h.task] for h in start.holdings if h.task in self.window_of}
        return set(self._links[k]) | {j for j in held if j < k}


def _object_groups(problem: Problem) -> dict[str, frozenset[str]]:
    """Each object's group: the objects linked to it by resting on one another."""
    group = {o.name: {o.name} for o in problem.objects}
    for o in problem.objects:
        if o.rests_on is not None and o.rests_on in group:
            merged = group[o.name] | group[o.rests_on]
            for name in merged:
                group[name] = merged
    return {name: frozenset(g) for name, g in group.items()}


def _places(problem: Problem, task: TaskSpec) -> np.ndarray:
    """Where a task works, as floor points (x, y) [m], shape (n, 2): its object's
    first pose, its pre, post and key-frame poses, its base goals."""
    poses = (problem.object(task.object).pose, *task.pre, *task.post, *task.keyframes)
    points = [p.position[:2] for p in poses] + [b[:2] for b in task.base_post]
    return np.asarray(points, dtype=float).reshape(-1, 2)


def _closest(a: np.ndarray, b: np.ndarray) -> float:
    """The least distance [m] between a point of ``a`` and one of ``b``."""
    if not len(a) or not len(b):
        return float("inf")
    return float(np.min(np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1)))
