"""Nodes of an assignment tree: a task given to an agent set, with its key frames."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

from bmmplan.assignment.handling import StraightMove
from bmmplan.assignment.state import WorldState
from bmmplan.geometry import FloatArray, Pose
from bmmplan.problem.model import Grasp
from bmmplan.robot.agents import Agent, AgentSet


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


@dataclass(frozen=True, eq=False)
class KeyFrames:
    """The configurations the spatial check found for a node.

    Attributes:
        q_start: the configuration when the task starts, shape (nq,).
        q_pre: grasp configuration at the object's pre pose (``q_start`` when the
            object is already held by the right arms).
        q_post: configuration at the object's post pose.
        grips: (arm, grasp) of every arm holding the object during the task,
            carrying arm first.
        approach: arms that must move to the object and close on it first.
        pre_pose: the object's world pose at the start.
        post_pose: the object's world pose at the end.
        path: for constrained tasks, the joint path to ``q_post``, shape (m, nq),
            found by following the object's prescribed path; it starts at
            ``q_via`` when there is one, else at ``q_pre``.
        q_via: for key-frame tasks, the configuration at the first key frame,
            reached point to point from ``q_pre`` before the straight lines.
        approach_agents: the agents moving during the approach, when fewer than
            the node's set (arms reaching for an object others already hold).
        q_pregrasp: where the free motion to the object ends: every approaching
            arm at its pre-grasp (``None`` when nothing approaches).
        approaches: the straight moves onto the grasps, in order, ending at ``q_pre``.
        lift: the straight lift of the object off its support, from ``q_pre``.
        place: the straight descent onto the support, ending at ``q_post``.
        retreats: the straight moves back from what the task let go of, from
            ``q_post`` (set once the world after the task is known).
    """

    q_start: FloatArray
    q_pre: FloatArray
    q_post: FloatArray
    grips: tuple[tuple[Agent, Grasp], ...]
    approach: tuple[Agent, ...]
    pre_pose: Pose
    post_pose: Pose
    path: FloatArray | None = None
    q_via: FloatArray | None = None
    approach_agents: AgentSet | None = None
    q_pregrasp: FloatArray | None = None
    approaches: tuple[StraightMove, ...] = ()
    lift: StraightMove | None = None
    place: StraightMove | None = None
    retreats: tuple[StraightMove, ...] = ()

    @property
    def q_carry_start(self) -> FloatArray:
        """Where the object's carry starts: after the lift, else at the grasp, shape (nq,)."""
        return self.lift.end if self.lift is not None else self.q_pre

    @property
    def q_carry_end(self) -> FloatArray:
        """Where the carry ends: above the place, else at the post key frame, shape (nq,)."""
        return self.place.start if self.place is not None else self.q_post

    @property
    def q_end(self) -> FloatArray:
        """The configuration when the task is over: after the retreats, shape (nq,)."""
        return self.retreats[-1].end if self.retreats else self.q_post


@dataclass(eq=False)
class Node:
    """One node of an assignment tree (the tree owns and updates it).

    The virtual root has no task; a leaf node is the last task of a branch.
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
    children: list[Node] = field(default_factory=list)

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
