"""Views of a solution a person can look at: ``schedule.png``, ``replay.html``, ``tree.html``.

Imported lazily (nothing in the core imports it), so matplotlib and meshcat load
only when views are written. Every view reads the solution dict of
``docs/solution-format.md``.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bmmplan.problem.model import Problem
from bmmplan.robot.robot import Robot
from bmmplan.viz.replay import ReplaySettings, replay_html, write_replay
from bmmplan.viz.schedule import draw_schedule, write_schedule
from bmmplan.viz.tree import tree_html, write_tree

__all__ = [
    "ReplaySettings",
    "ViewSettings",
    "draw_schedule",
    "replay_html",
    "tree_html",
    "write_replay",
    "write_schedule",
    "write_tree",
    "write_views",
]

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class ViewSettings:
    """Settings of the views (only the replay has any)."""

    replay: ReplaySettings = field(default_factory=ReplaySettings)


def write_views(
    data: Mapping[str, Any],
    problem: Problem,
    robot: Robot,
    out_dir: Path,
    settings: ViewSettings | None = None,
) -> list[Path]:
    """Write the views of a solution into ``out_dir``, each atomically.

    ``tree.html`` is always written; ``schedule.png`` and ``replay.html`` only
    when the solution has a plan.

    Args:
        data: the solution as a dict (``bmmplan.solution.solution_dict``).
        problem: the problem it solves.
        robot: the robot it is for.
        out_dir: the output folder (created if missing).
        settings: defaults to ``ViewSettings()``.

    Returns:
        The paths written.

    Raises:
        BmmplanError: the solution does not fit the robot, or the meshcat server
            cannot start.
    """
    settings = settings or ViewSettings()
    paths = [write_tree(data, out_dir / "tree.html")]
    if "cost_s" in data:
        paths.append(write_schedule(data, out_dir / "schedule.png"))
        paths.append(write_replay(data, problem, robot, out_dir / "replay.html", settings.replay))
    else:
        logger.info("no plan: only tree.html is written")
    return paths
