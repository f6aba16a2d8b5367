"""How a task changes the world: the state while it carries its object, and after it."""

from __future__ import annotations

import numpy as np

from bmmplan.geometry import FloatArray, Pose
from bmmplan.problem.model import Grasp, MotionKind, Problem, TaskSpec
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.robot import Robot
from bmmplan.world.state import Assignment, Holding, WorldState

_STILL_HAND = 1e-9  # a hand that moved less [m, rad] moved nothing it holds


def advance(
    problem: Problem,
    state: WorldState,
    task: TaskSpec,
    agent_set: AgentSet,
    grips: tuple[tuple[Agent, Grasp], ...],
    post_pose: Pose,
    q_post: FloatArray | None,
    *,
    robot: Robot,
) -> WorldState:
    """The world after ``task`` ran with ``agent_set`` and the given grips.

    The object ends at ``post_pose``. Every other object in a hand moves with that
    hand, from the robot at the task's start (``state.q``) to its end (``q_post``):
    a task that moves the base while an arm holds an object for its next task
    (immediacy) carries that object along. A hand-over's grips are the giving arm's, then
    the receiving arm's: only the receiving arm holds it after. It stays in the hand when an immediacy
    relation hands it to a next task, or while the task contains embedded tasks
    not yet done (it is then held still); otherwise it is released. Finishing a
    task may also end the hold of a container whose embedded tasks are now all
    done.
    """
    net = problem.network
    state = _follow_hands(robot, state, task.object, q_post)
    if task.motion is MotionKind.HANDOVER:  # the giving arm (first) lets go: the other keeps it
        grips = grips[1:]
    assignments = (*state.assignments, Assignment(task.name, agent_set, tuple(a for a, _ in grips)))
    done = frozenset(a.task for a in assignments)
    holdings = [h for h in state.holdings if h.object != task.object]
    holdings.append(
        Holding(task.object, grips, task.name, still=bool(net.embedded_in(task.name)) and task.hold)
    )
    kept: list[Holding] = []
    for h in holdings:
        holder = net.task(h.task)
        busy = holder.hold and not all(e in done for e in net.embedded_in(h.task))
        if busy:
            kept.append(h)
        elif net.immediate_successor(h.task) is not None and net.immediate_successor(h.task) not in done:
            kept.append(Holding(h.object, h.grips, h.task, still=False))
    out = state.lifted(task.object).evolve(q=q_post, holdings=tuple(kept), assignments=assignments)
    shift = post_pose * state.pose(task.object).inverse()  # what rests on the object comes along
    for name in out.riders(task.object):
        out = out.with_pose(name, shift * out.pose(name))
    return out.with_pose(task.object, post_pose)


def _follow_hands(robot: Robot, state: WorldState, busy: str, q: FloatArray | None) -> WorldState:
    """``state`` with every held object but ``busy`` (and what rests on it) where its
    carrying arm's hand is at ``q``; unchanged when a configuration is not known."""
    if q is None or state.q is None:
        return state
    for h in state.holdings:
        if h.object == busy:
            continue
        arm = h.grips[0][0]
        before, after = robot.ee_pose(state.q, arm), robot.ee_pose(q, arm)
        moved = after * before.inverse()
        if (
            np.linalg.norm(moved.translation) < _STILL_HAND
            and np.linalg.norm(moved.rotation - np.eye(3)) < _STILL_HAND
        ):
            continue
        shift = Pose.from_se3(moved)
        for name in (h.object, *state.riders(h.object)):
            state = state.with_pose(name, shift * state.pose(name))
    return state


def holding_state(
    problem: Problem, state: WorldState, task: TaskSpec, grips: tuple[tuple[Agent, Grasp], ...]
) -> WorldState:
    """The state while the task carries its object: the object in the hand."""
    others = tuple(h for h in state.holdings if h.object != task.object)
    holdings = (*others, Holding(task.object, grips, task.name))
    return state.lifted(task.object).evolve(holdings=holdings)
