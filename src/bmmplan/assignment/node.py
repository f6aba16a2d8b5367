"""Nodes of an assignment tree: a task given to an agent set, with its key frames."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

from bmmplan.geometry import Pose
from bmmplan.robot.agents import AgentSet
from bmmplan.world.keyframes import GripChoice, KeyFrames
from bmmplan.world.state import WorldState


class NodeStatus(enum.Enum):
    """Where a node stands in the search."""

    OPEN = "open"  # generated, waiting in the queue; its spatial check runs when it is reached
    EXPANDED = "expanded"  # its children were generated
    PRUNED = "pruned"  # a rule or the spatial check removed it
    LEAF = "leaf"  # it completes a branch of its window
    FAILED = "failed"  # it completed a branch whose motion failed


class Rule(enum.Enum):
    """Why a node was pruned."""

    TYPE_COUNT = "type/count"  # the agent set cannot carry out a task of this kind
    GRASP = "grasp"  # no grasp of the object for that arm, or the arm is busy
    PRE_CONDITION = "pre-condition"  # the object is not at any of the task's pre poses
    CONCURRENCE = "concurrence"  # a container and its embedded task share an arm
    IMMEDIACY = "immediacy"  # the hand-over arm is not in the set
    HOLD_STILL = "hold-still"  # the base would move an object that must stay put
    CAPABILITY_MAP = "capability-map"  # the arm cannot reach the pose from here
    IK = "ik"  # no IK solution within the joint limits
    COLLISION = "collision"  # IK solutions exist but all collide
    CONSTRAINED = "constrained"  # the object's prescribed path cannot be followed
    HANDLING = "pick/place"  # a straight approach, lift, place or retreat cannot be followed
    MOTION = "motion"  # the motion planner failed on the branch


@dataclass(frozen=True)
class PruneReason:
    """A pruned node's reason: the rule, and the pose or pair at fault."""

    rule: Rule
    detail: str
    pose: Pose | None = None
    pair: tuple[str, str] | None = None

    def __str__(self) -> str:
        return f"{self.rule.value}: {self.detail}"


@dataclass(eq=False)
class Node:
    """One node of an assignment tree (the tree owns and updates it).

    The virtual root has no task; a leaf node is the last task of a branch.
    ``travel_s`` is the estimated time [s] to pass its key frames from where the
    robot is (:func:`~bmmplan.robot.travel.keyframe_time`), once they are found.
    """

    id: int
    task: str | None
    agent_set: AgentSet | None
    parent: Node | None
    state: WorldState
    depth: int = 0
    status: NodeStatus = NodeStatus.OPEN
    reason: PruneReason | None = None
    keyframes: KeyFrames | None = None
    grips: GripChoice | None = None
    children: list[Node] = field(default_factory=list)
    travel_s: float | None = None

    @property
    def label(self) -> str:
        """``task(agent set)``, or ``root``."""
        if self.task is None or self.agent_set is None:
            return "root"
        return f"{self.task}({self.agent_set.name})"

    def branch(self) -> tuple[Node, ...]:
        """The nodes from the root's first child down to this node."""
        out: list[Node] = []
        node: Node | None = self
        while node is not None and node.task is not None:
            out.append(node)
            node = node.parent
        return tuple(reversed(out))
