"""Goal sampling for a planner that has no spatial layer (the baseline).

Without the spatial check's key frames, the motion layer finds its own goals, as
a planner towards an end-effector goal region does: it draws IK goals (one
spatial check per draw, all of its randomness from the search's seeded
generator) until one is free or its budget of draws runs out. The budget is a
count, not a time, so the same seed gives the same goals however busy the
machine is; a wall-clock limit far above the budget's normal time is only a
safety net, and the search's own deadline still cuts the sampling short.
"""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass
from typing import Protocol

from bmmplan.problem.model import TaskSpec
from bmmplan.robot.agents import AgentSet
from bmmplan.robot.ik import NumericalIK
from bmmplan.world.keyframes import KeyFrames
from bmmplan.world.state import WorldState

__all__ = ["GoalOutcome", "GoalSampling", "GoalStatus", "KeyFrameSource", "sample_goal"]


class GoalOutcome(Protocol):
    """One draw of key frames: the key frames, or why there are none."""

    @property
    def keyframes(self) -> KeyFrames | None:
        """The key frames found (``None`` when the draw failed)."""

    @property
    def reason(self) -> object:
        """Why the draw failed (anything with a message as its ``str``), or ``None``."""


class KeyFrameSource(Protocol):
    """What the motion layer asks of whoever finds key frames (the spatial check of
    :mod:`bmmplan.assignment.spatial`), when it finds a node's goals itself: the
    baseline has no spatial layer. The motion layer imports nothing of that layer."""

    @property
    def numeric(self) -> NumericalIK:
        """The numerical IK (the motion layer lifts grippers with it)."""

    def check(self, task: TaskSpec, agent_set: AgentSet, state: WorldState) -> GoalOutcome:
        """Draw the key frames of (task, agent set) from ``state``."""

    def let_go(
        self, task: TaskSpec, before: WorldState, kf: KeyFrames, after: WorldState
    ) -> tuple[KeyFrames, WorldState] | object:
        """The key frames with the retreats of the arms that let go, and the world after
        them; anything else is why they cannot be made (its ``str`` says why)."""


class GoalStatus(enum.Enum):
    """How the goal sampling ended."""

    FOUND = "found"  # a draw gave key frames
    BUDGET = "budget"  # every draw of the budget failed
    TIME = "time"  # the safety net (or the search's deadline) stopped it first


@dataclass(frozen=True)
class GoalSampling:
    """The goal found, or why there is none.

    Attributes:
        status: how the sampling ended.
        keyframes: the key frames of the first draw that gave some (``FOUND`` only).
        draws: spatial checks made (IK goals drawn).
        budget: the draws allowed.
        time_s: wall time of the sampling [s].
        reason: why the last draw failed (empty when found).
    """

    status: GoalStatus
    keyframes: KeyFrames | None
    draws: int
    budget: int
    time_s: float
    reason: str = ""

    @property
    def message(self) -> str:
        """Why no goal was found, for the window's failure."""
        if self.status is GoalStatus.BUDGET:
            return f"no goal found in {self.draws} draws (the planner's budget): {self.reason}"
        return f"no goal found within the planner's time limit ({self.draws} draws): {self.reason}"


def sample_goal(
    spatial: KeyFrameSource,
    task: TaskSpec,
    agent_set: AgentSet,
    state: WorldState,
    draws_per_agent: int,
    time_limit: float,
) -> GoalSampling:
    """Draw key frames for (task, agent set) from ``state`` until a draw succeeds or the budget is spent.

    Args:
        spatial: the spatial check that draws one IK goal per call (its generator
            is the source of every random choice).
        task: the task.
        agent_set: the agents that do it; the budget grows with their number.
        state: the world when the task starts.
        draws_per_agent: draws per moving agent (at least one draw is made).
        time_limit: ``time.perf_counter()`` value after which no new draw starts
            (the safety net; the budget normally ends first).

    Returns:
        The sampling's outcome, with its count of draws.
    """
    t0 = time.perf_counter()
    budget = max(1, draws_per_agent * len(agent_set.agents))
    draws = 0
    while True:
        draws += 1
        outcome = spatial.check(task, agent_set, state)
        if outcome.keyframes is not None:
            return GoalSampling(GoalStatus.FOUND, outcome.keyframes, draws, budget, time.perf_counter() - t0)
        if draws >= budget or time.perf_counter() >= time_limit:
            break
    status = GoalStatus.BUDGET if draws >= budget else GoalStatus.TIME
    reason = str(outcome.reason) if outcome.reason is not None else "no reason given"
    return GoalSampling(status, None, draws, budget, time.perf_counter() - t0, reason)
