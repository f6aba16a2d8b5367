"""Parallel execution: a sequential plan compacted so that independent tasks overlap.

The search lays every segment end to end. :func:`compact` takes that layout
and moves each task's block of segments (its motion, unchanged) as early as it
can, task by task in the sequential order:

- no earlier than the previous task starts (starts keep the sequential order);
- after every earlier task it *conflicts* with: one that shares an agent (an
  embedded task also occupies its container's agents, which hold its object
  still), one that a relation links to it (precedence, immediacy, concurrence),
  one whose object is the same as its own or rests on it (or it on that), and
  every earlier task when either of the two moves the base: a base motion moves
  the whole robot, so a task with the base overlaps nothing;
- at a start where its motion, timed, clears the other arm and what the
  overlapping tasks hold or have moved: every configuration of the overlap,
  every :data:`CHECK_DT` seconds, is checked for bodies closer than
  :data:`CLEARANCE` between this task's arm
  links and objects and the other arm's links and the overlapping tasks' objects.
  A start that collides is put off to the next instant an overlapping task
  ends; at the latest the task starts when every earlier task has ended, where
  the world is the one it was planned in.

Each agent's joints follow its own tasks' segments and hold still in between,
so every trajectory stays continuous and every grasp and release happens at a
segment boundary of its arm, at rest. See docs/solution-format.md ("Parallel
execution") for why the motion is checked one task against the others' timed
motion rather than planned jointly.
"""

from __future__ import annotations

import logging

import numpy as np

from bmmplan.parallel.blocks import Block, Placed, blocks_of, conflicts
from bmmplan.parallel.clearance import CHECK_DT, CLEARANCE, Clearance, Composer
from bmmplan.parallel.compose import compose, world_at
from bmmplan.plan import Plan, TimedSegment, records_of
from bmmplan.problem.model import Problem
from bmmplan.robot.agents import Agent
from bmmplan.robot.checker_cache import CheckerCache
from bmmplan.robot.robot import Robot

logger = logging.getLogger(__name__)

__all__ = ["CHECK_DT", "CLEARANCE", "Block", "Placed", "blocks_of", "compact", "compose", "conflicts"]


def compact(plan: Plan, problem: Problem, robot: Robot, q_start: np.ndarray) -> Plan:
    """The plan with independent tasks overlapping (module docstring).

    Args:
        plan: the sequential plan, its segments end to end.
        problem: its problem (relations, objects).
        robot: its robot.
        q_start: the configuration it starts at, shape (nq,).

    Returns:
        The compacted plan, its ``sequential_cost`` the input's cost; ``plan``
        itself when no task can start earlier or its tasks' segments are not
        contiguous.
    """
    blocks = blocks_of(plan, problem)
    if blocks is None or len(blocks) < 2:
        return plan
    clearance = Clearance(problem, robot, CheckerCache(robot, CLEARANCE))
    composer = Composer(robot, q_start)
    placed: list[Placed] = []
    for block in blocks:
        start = _earliest(problem, block, placed, composer, clearance)
        placed.append(Placed(block, start))
        composer.add(placed[-1])
    if all(abs(p.start - p.block.start) <= 1e-9 for p in placed):
        return plan
    shifted = [
        TimedSegment(s.segment, p.start + s.start - p.block.start, s.window)
        for p in placed
        for s in p.block.segments
    ]
    shifted.sort(key=lambda s: (s.start, s.window))
    segments = [
        TimedSegment(s.segment, s.start, s.window, world_at(problem, placed, s.start)) for s in shifted
    ]
    trajectory = compose(robot, placed, q_start)
    records = records_of(problem, plan.schedule, segments)
    logger.info(
        "parallel execution: %.2f s (sequential %.2f s, %d collision checks)",
        trajectory.duration,
        plan.cost,
        clearance.checks,
    )
    return Plan(records, tuple(segments), trajectory, plan.final_state, plan.cost)


def _earliest(
    problem: Problem, block: Block, placed: list[Placed], composer: Composer, clear: Clearance
) -> float:
    """The block's start: the earliest allowed one at which it clears the others."""
    safe = max((p.end for p in placed), default=0.0)
    if Agent.BASE in block.agents:
        return safe
    lo = max(
        [placed[-1].start if placed else 0.0] + [p.end for p in placed if conflicts(problem, p.block, block)]
    )
    for start in sorted({lo} | {p.end for p in placed if lo < p.end < safe}):
        if start >= safe - 1e-9:
            break
        if clear.clears(block, start, [p for p in placed if p.end > start + 1e-9], composer):
            return start
    return safe
