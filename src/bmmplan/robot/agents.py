"""Agents (left arm, right arm, base) and the six agent sets in DOF order."""

from __future__ import annotations

import enum
from dataclasses import dataclass


class Agent(enum.Enum):
    """One of the robot's three agents."""

    LEFT = "left"
    RIGHT = "right"
    BASE = "base"

    @property
    def is_arm(self) -> bool:
        """True for the two manipulators."""
        return self is not Agent.BASE

    def other_arm(self) -> Agent:
        """The opposite arm.

        Raises:
            ValueError: for the base, which has no opposite.
        """
        if self is Agent.LEFT:
            return Agent.RIGHT
        if self is Agent.RIGHT:
            return Agent.LEFT
        raise ValueError("the base has no opposite arm")


ARMS: tuple[Agent, Agent] = (Agent.LEFT, Agent.RIGHT)

# The fixed expansion order of the paper: increasing number of DOF.
AGENT_SET_ORDER: tuple[frozenset[Agent], ...] = (
    frozenset({Agent.LEFT}),
    frozenset({Agent.RIGHT}),
    frozenset({Agent.LEFT, Agent.BASE}),
    frozenset({Agent.RIGHT, Agent.BASE}),
    frozenset({Agent.LEFT, Agent.RIGHT}),
    frozenset({Agent.LEFT, Agent.RIGHT, Agent.BASE}),
)


def agent_set_name(agents: frozenset[Agent]) -> str:
    """Canonical name such as ``left+base`` (order: left, right, base)."""
    return "+".join(a.value for a in (Agent.LEFT, Agent.RIGHT, Agent.BASE) if a in agents)


@dataclass(frozen=True)
class AgentSet:
    """A set of agents with the robot's joint indices they move.

    Attributes:
        agents: the agents in the set.
        indices: positions in the full configuration vector, ascending.
        rank: position in the fixed DOF order (0 = ``left`` ... 5 = ``left+right+base``).
    """

    agents: frozenset[Agent]
    indices: tuple[int, ...]
    rank: int

    @property
    def name(self) -> str:
        """Canonical name, e.g. ``right+base``."""
        return agent_set_name(self.agents)

    @property
    def dof(self) -> int:
        """Number of joints the set moves."""
        return len(self.indices)

    @property
    def arms(self) -> tuple[Agent, ...]:
        """The arms in the set, left first."""
        return tuple(a for a in ARMS if a in self.agents)

    @property
    def has_base(self) -> bool:
        """True when the base moves with the set."""
        return Agent.BASE in self.agents

    def __contains__(self, agent: object) -> bool:
        return agent in self.agents

    def __str__(self) -> str:
        return self.name


def parse_agent_set(name: str) -> frozenset[Agent]:
    """Parse ``left+base`` (any order of the parts) into a set of agents.

    Raises:
        ValueError: naming the unknown part and the valid agents.
    """
    parts = [p.strip() for p in name.split("+") if p.strip()]
    known = {a.value: a for a in Agent}
    out = set()
    for p in parts:
        if p not in known:
            raise ValueError(f"unknown agent {p!r}; known agents: left, right, base")
        out.add(known[p])
    agents = frozenset(out)
    if agents not in AGENT_SET_ORDER:
        valid = ", ".join(agent_set_name(s) for s in AGENT_SET_ORDER)
        raise ValueError(f"{name!r} is not an agent set; valid sets: {valid}")
    return agents
