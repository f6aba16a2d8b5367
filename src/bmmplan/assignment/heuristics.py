"""Task-constraint rules: which agent sets a task may have, before any geometry.

These are the paper's task-constraint heuristics (concurrence, immediacy) plus
the rules implied by the task's type and count, by what the arms already hold,
and by objects that must stay still while the base would move.
"""

from __future__ import annotations

from bmmplan.assignment.node import PruneReason, Rule
from bmmplan.problem.model import Grasp, MotionKind, Problem, TaskSpec
from bmmplan.robot.agents import ARMS, Agent, AgentSet
from bmmplan.world.state import WorldState

# DESIGN: one arm takes left, right, left+base, right+base, or all three agents
# (when the other arm must move too); two arms take left+right or all three.
_L, _R, _B = Agent.LEFT, Agent.RIGHT, Agent.BASE
_ONE_ARM_SETS = frozenset(frozenset(s) for s in ({_L}, {_R}, {_L, _B}, {_R, _B}, {_L, _R, _B}))
_TWO_ARM_SETS = frozenset(frozenset(s) for s in ({_L, _R}, {_L, _R, _B}))


def allowed_by_count(task: TaskSpec, agent_set: AgentSet) -> bool:
    """True when the set fits the task's number of manipulators (sets compared by their agents)."""
    allowed = _TWO_ARM_SETS if task.agent_count == 2 else _ONE_ARM_SETS
    return agent_set.agents in allowed


def grip_candidates(
    problem: Problem, task: TaskSpec, agent_set: AgentSet, state: WorldState
) -> list[tuple[Agent, ...]]:
    """The ways the set's arms can grip the task's object, best first.

    Each candidate lists the gripping arms, carrying arm first. An object
    already held keeps its arms (they must all be in the set); a one-arm task
    whose set has both arms may use either free arm, left first.
    """
    holding = state.holding(task.object)
    held = tuple(a for a, _ in holding.grips) if holding else ()
    if held and not set(held) <= agent_set.agents:
        return []
    obj = problem.object(task.object)

    def can_grip(arm: Agent) -> bool:
        other = state.held_by(arm)
        return (other is None or other.object == task.object) and bool(obj.grasps_for(arm))

    if task.agent_count == 1:
        if held:
            return [held]
        return [(arm,) for arm in agent_set.arms if can_grip(arm)]
    arms = held + tuple(a for a in ARMS if a not in held)
    return [arms] if all(can_grip(a) for a in arms) and set(arms) <= agent_set.agents else []


def task_rule(problem: Problem, task: TaskSpec, agent_set: AgentSet, state: WorldState) -> PruneReason | None:
    """The first task-constraint rule that prunes (task, agent set), or ``None``.

    Args:
        problem: the problem (network and objects).
        task: the task to assign.
        agent_set: the candidate agent set.
        state: the world after the node's parent (assignments so far, grips).
    """
    net = problem.network
    if task.agent_type != "manipulator":
        return PruneReason(Rule.TYPE_COUNT, f"agent type {task.agent_type!r} is not supported")
    if not allowed_by_count(task, agent_set):
        return PruneReason(
            Rule.TYPE_COUNT, f"a task for {task.agent_count} manipulator(s) cannot take {agent_set.name}"
        )
    if task.motion is MotionKind.HANDOVER and agent_set.has_base:
        return PruneReason(Rule.TYPE_COUNT, f"hand-over {task.name} is made by both arms, the base standing")
    if task.motion is MotionKind.STILL and task.base_post and not agent_set.has_base:
        return PruneReason(Rule.TYPE_COUNT, f"{task.name} moves the base while holding {task.object} still")
    pred = net.immediate_predecessor(task.name)
    pred_assignment = state.assignment(pred) if pred else None
    if pred_assignment is not None:
        missing = [a.value for a in pred_assignment.grip_arms if a not in agent_set.agents]
        if missing:
            return PruneReason(
                Rule.IMMEDIACY, f"{pred} hands {task.object} over in the {'+'.join(missing)} arm"
            )
    for container in net.containers_of(task.name):
        c = state.assignment(container)
        if c is not None:
            shared = [a.value for a in agent_set.arms if a in c.agent_set.agents]
            if shared:
                return PruneReason(Rule.CONCURRENCE, f"container {container} uses the {'+'.join(shared)} arm")
    if agent_set.has_base:
        # The holding arm does not compensate during another task's motion.
        for h in state.holdings:
            if h.object == task.object:
                continue
            arms = "+".join(a.value for a in h.arms)
            if h.still:
                return PruneReason(
                    Rule.HOLD_STILL, f"moving the base would move {h.object}, held still by {arms}"
                )
            after = net.immediate_successor(h.task)
            if after is not None and _needs_in_place(net.task(after)):
                return PruneReason(
                    Rule.HOLD_STILL,
                    f"moving the base would move {h.object} (in the {arms} arm), which {after} needs where it is",
                )
    if not grip_candidates(problem, task, agent_set, state):
        return PruneReason(Rule.GRASP, f"no free arm of {agent_set.name} has a grasp of {task.object}")
    return None


def grasp_options(
    problem: Problem, task: TaskSpec, arms: tuple[Agent, ...], state: WorldState
) -> list[tuple[tuple[Agent, Grasp], ...]]:
    """Every combination of grasps for the gripping arms (held arms keep theirs), each
    grasp taken by one arm at most: with two arms, both ways of sharing two grasps
    that either arm may use."""
    holding = state.holding(task.object)
    kept = dict(holding.grips) if holding else {}
    obj = problem.object(task.object)
    combos: list[tuple[tuple[Agent, Grasp], ...]] = [()]
    for arm in arms:
        choices = [kept[arm]] if arm in kept else list(obj.grasps_for(arm))
        combos = [(*c, (arm, g)) for c in combos for g in choices if all(g != h for _, h in c)]
    return combos


def _needs_in_place(task: TaskSpec) -> bool:
    """True when ``task`` must find its object where it is now: it holds it still, or it
    starts from given pre poses (moving it with the base would put it off them)."""
    return task.motion is MotionKind.STILL or bool(task.pre)
