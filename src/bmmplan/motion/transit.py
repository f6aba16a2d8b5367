"""One point-to-point query of the motion layer: the checker cropped to the base's box,
the lifted-ends retry (:mod:`bmmplan.motion.lifted`), and a wider box when the budget
runs out with the base moving.

The planner samples the base within ``P2PSettings.base_margin`` of the start and goal
(:mod:`bmmplan.motion.base_frame`). Where a wall stands between two work areas, the
way round its end can lie outside that box, and then no budget finds it: a query with
the base that spends its budget without a path is planned again in boxes
``wider_margins`` [m] around its ends, each with its own budget and the obstacles
within reach of that box.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from bmmplan.geometry import FloatArray
from bmmplan.motion.base_frame import base_box
from bmmplan.motion.lifted import LiftedEnds, plan_p2p_or_lifted
from bmmplan.motion.p2p import P2PSettings
from bmmplan.paths.result import MotionResult, MotionStatus
from bmmplan.robot.agents import AgentSet
from bmmplan.robot.checker_cache import CheckerCache
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import NumericalIK
from bmmplan.robot.robot import Robot


@dataclass(frozen=True)
class TransitSettings:
    """How a point-to-point query is posed.

    Attributes:
        p2p: the planner's settings (its ``base_margin`` is the first box's).
        again: the lifted-ends retry.
        wider_margins: base margins [m] of the further tries, widest last (empty: none).
        self_clearance: distance [m] kept between different agents' links where the ends keep it.
    """

    p2p: P2PSettings
    again: LiftedEnds
    wider_margins: tuple[float, ...] = ()
    self_clearance: float = 0.0


@dataclass(frozen=True)
class Transit:
    """A query's outcome.

    Attributes:
        result: the planner's result (the last try's when every try failed).
        checker: the checker the path was planned in (to time and check it in the same world;
            the cache of checkers owns it: a caller keeps the margin, not the checker).
        lifted: the path is the lifted-ends retry's.
        margin: the base margin of the box the result came from [m].
        cut: the search's deadline cut a try short (the result must not be cached).
    """

    result: MotionResult
    checker: CollisionChecker
    lifted: bool
    margin: float
    cut: bool


def plan_transit(
    robot: Robot,
    ik: NumericalIK,
    checkers: CheckerCache,
    checker: CollisionChecker,
    q_start: FloatArray,
    q_goal: FloatArray,
    agents: AgentSet,
    settings: TransitSettings,
    seed: int,
    deadline: float,
) -> Transit:
    """Plan from ``q_start`` to ``q_goal`` moving ``agents``, in boxes ever wider while
    the budget runs out with the base moving, never past ``deadline`` (``time.perf_counter()``)."""
    margins = [settings.p2p.base_margin]
    if agents.has_base:
        margins += [m for m in settings.wider_margins if m > settings.p2p.base_margin]
    out: Transit | None = None
    for k, margin in enumerate(margins):
        near = cropped(robot, checkers, checker, q_start, q_goal, agents, margin, settings)
        p2p, cut = _within(settings.p2p, deadline, len(agents.agents))
        p2p = dataclasses.replace(p2p, base_margin=margin)
        result, lifted = plan_p2p_or_lifted(
            robot, ik, near, q_start, q_goal, agents, p2p, seed + 7 * k, settings.again, deadline
        )
        spent = out.result if out is not None else None
        if spent is not None:  # the time and checks of every try
            result = dataclasses.replace(
                result,
                time_s=result.time_s + spent.time_s,
                collision_checks=result.collision_checks + spent.collision_checks,
            )
        out = Transit(result, near, lifted, margin, cut and result.status is MotionStatus.TIMEOUT)
        if result.status is not MotionStatus.TIMEOUT or out.cut:
            break
    assert out is not None
    return out


def _within(p2p: P2PSettings, deadline: float, n_agents: int) -> tuple[P2PSettings, bool]:
    """The settings with the time limit cut to what is left before ``deadline``, and
    whether it was cut."""
    left = deadline - time.perf_counter()
    if left >= p2p.time_per_agent * n_agents:
        return p2p, False
    return dataclasses.replace(p2p, time_per_agent=max(left, 1e-3) / n_agents), True


def cropped(
    robot: Robot,
    checkers: CheckerCache,
    checker: CollisionChecker,
    q_start: FloatArray,
    q_goal: FloatArray,
    agents: AgentSet,
    margin: float,
    settings: TransitSettings,
) -> CollisionChecker:
    """``checker`` with only the obstacles within reach of the base's box ``margin`` [m] round
    the ends (from ``checkers``, which owns it), the agents kept ``settings.self_clearance``
    apart where the ends are."""
    near = checkers.near(checker, *base_box(robot, q_start, q_goal, agents, margin))
    if settings.self_clearance > 0.0:
        apart = checkers.strict(near, settings.self_clearance)
        if apart.is_valid(np.asarray(q_start)) and apart.is_valid(np.asarray(q_goal)):
            near = apart
    return near
