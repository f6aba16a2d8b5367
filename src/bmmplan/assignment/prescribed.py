"""Prescribed paths and base goals of a node's carry.

A task whose object follows a prescribed path (a straight line, held still while
the base moves, key frames) has that path as a
:class:`~bmmplan.paths.constrained.ConstrainedRequest` per candidate post pose; a
free task with ``base_post`` has its end solved with the base at each goal.
"""

from __future__ import annotations

import numpy as np

from bmmplan.geometry import FloatArray, Pose
from bmmplan.paths.constrained import ConstrainedRequest, ConstraintKind
from bmmplan.problem.model import Grasp, MotionKind, TaskSpec
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.robot import Robot


def requests(
    robot: Robot,
    task: TaskSpec,
    pre: Pose,
    grips: tuple[tuple[Agent, Grasp], ...],
    q_pre: FloatArray,
) -> list[tuple[Pose, ConstrainedRequest | None]]:
    """The object's prescribed path to each candidate post pose (a line, held still, key
    frames; a free two-arm carry is :mod:`bmmplan.assignment.carry`'s)."""
    hold = {arm: g.object_to_ee for arm, g in grips}
    if task.motion is MotionKind.STILL:
        here = tuple(float(v) for v in robot.take(q_pre, Agent.BASE))
        if not task.base_post:
            return [(pre, None)]
        return [(pre, ConstrainedRequest.hold_still(pre, hold, here, goal)) for goal in task.base_post]
    out: list[tuple[Pose, ConstrainedRequest | None]] = []
    for post in task.post:
        if task.motion is MotionKind.LINEAR:
            out.append((post, ConstrainedRequest.line(pre, post, hold)))
        elif task.motion is MotionKind.KEYFRAMES:
            frames = (*task.keyframes, post)
            kind = ConstraintKind.CARRY if len(hold) == 2 else ConstraintKind.KEY_FRAMES
            out.append(
                (
                    post,
                    ConstrainedRequest(kind, frames, tuple(sorted(hold.items(), key=lambda i: i[0].value))),
                )
            )
    return out


def base_goals(
    robot: Robot, task: TaskSpec, agent_set: AgentSet, q: FloatArray
) -> list[tuple[FloatArray, AgentSet]]:
    """Where the IK of a free task's end starts and which joints it moves.

    Without ``base_post``: from ``q``, over the whole set. With it: the base is
    put at each goal in turn and only the arms are solved; a set without the
    base qualifies only when the base already stands at a goal.
    """
    if not task.base_post:
        return [(q, agent_set)]
    here = robot.take(q, Agent.BASE)
    if not agent_set.has_base:
        at_goal = any(np.allclose(here, goal, atol=1e-6) for goal in task.base_post)
        return [(q, agent_set)] if at_goal else []
    arms = robot.agent_set(agent_set.agents - {Agent.BASE})
    return [(robot.put(q, Agent.BASE, np.array(goal)), arms) for goal in task.base_post]
