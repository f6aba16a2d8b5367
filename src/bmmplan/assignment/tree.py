"""The assignment tree of one temporal window (the paper's layer-1 tree t(i,1)).

Nodes are expanded depth first; a node's children are the window's ready tasks
times the six agent sets in the fixed DOF order, so lower-DOF assignments are
tried first (the branch-guiding heuristic). Each child is pruned at birth by
the task-constraint rules; its spatial check runs when the search first reaches
it, so siblings after the first feasible one cost nothing unless the search
backs up to them. Where the DOF order leaves a choice between the arms alone
(``left`` or ``right`` for one task), both are checked when the search
reaches them (closed-form IK: cheap) and the one whose key frames the robot
reaches sooner (:func:`~bmmplan.robot.travel.keyframe_time` from where it
stands, kept as every checked node's ``travel_s``) goes first. Between
``left+base`` and ``right+base`` the order stays: checking both costs two
numerical IK solves (on rod_from_box 2-3x the CPU time to the first plan, for
no faster plan), and the base placement within each check already prefers
the quick ones (:class:`~bmmplan.robot.base_placement.MapSeeds`). A pruned
node keeps its reason. Without task
rules (an ablation) a node that breaks one is kept at birth and pruned after
its spatial check instead; a node whose motion failed is never returned again,
nor is anything below it.
"""

from __future__ import annotations

import enum
import heapq
import logging
import time
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from bmmplan.assignment.heuristics import task_rule
from bmmplan.assignment.node import Node, NodeStatus, PruneReason, Rule
from bmmplan.assignment.spatial import SpatialChecker, symbolic_grips
from bmmplan.errors import BmmplanError
from bmmplan.problem.model import Problem
from bmmplan.problem.windows import Window
from bmmplan.robot.agents import AgentSet
from bmmplan.robot.robot import Robot
from bmmplan.robot.travel import keyframe_time
from bmmplan.world.keyframes import GripChoice, KeyFrames
from bmmplan.world.state import WorldState
from bmmplan.world.transition import advance

logger = logging.getLogger(__name__)


class BranchStatus(enum.Enum):
    """Outcome of asking a tree for its next branch."""

    FOUND = "found"
    EXHAUSTED = "exhausted"
    TIMEOUT = "timeout"


@dataclass(frozen=True)
class BranchResult:
    """The next complete branch of a window, or why there is none."""

    status: BranchStatus
    leaf: Node | None = None

    @property
    def nodes(self) -> tuple[Node, ...]:
        """The branch's nodes, first task first."""
        return self.leaf.branch() if self.leaf is not None else ()

    @property
    def end_state(self) -> WorldState | None:
        """The world after the branch's last task."""
        return self.leaf.state if self.leaf is not None else None


@dataclass
class TreeStats:
    """Counts of one tree's work."""

    generated: int = 0
    expanded: int = 0
    branches: int = 0
    pruned: Counter[str] = field(default_factory=Counter)


class AssignmentTree:
    """Depth-first search over the task-agent assignments of one window."""

    def __init__(
        self,
        problem: Problem,
        robot: Robot,
        window: Window,
        start: WorldState,
        spatial: SpatialChecker | None,
        restrict: Mapping[str, str] | None = None,
        task_rules: bool = True,
    ) -> None:
        """Build the tree; nothing is expanded yet.

        Args:
            problem: the problem.
            robot: the robot (its agent sets).
            window: the window whose tasks this tree assigns.
            start: the world when the window starts.
            spatial: the spatial check, or ``None`` to prune by task rules only (baseline).
            restrict: task name -> agent-set name, to plan one given assignment (oracle).
            task_rules: prune by the task-constraint rules at birth; ``False``: after
                the spatial check (without one, the search checks them after motion).
        """
        self.problem = problem
        self.robot = robot
        self.window = window
        self.start = start
        self.spatial = spatial
        self.restrict = dict(restrict or {})
        self.task_rules = task_rules
        self.stats = TreeStats()
        self.root = Node(0, None, None, None, start)
        self.nodes: list[Node] = [self.root]
        self._heap: list[tuple[int, int, float, int, Node | _Tie]] = [(0, 0, 0.0, 0, self.root)]
        self._seq = 1

    def next_branch(self, deadline: float = float("inf")) -> BranchResult:
        """Continue the search until the next complete branch, exhaustion or ``deadline``.

        Args:
            deadline: ``time.perf_counter()`` value after which the search stops.
        """
        while self._heap:
            if time.perf_counter() > deadline:
                return BranchResult(BranchStatus.TIMEOUT)
            _, group, _, _, item = heapq.heappop(self._heap)
            if isinstance(item, _Tie):
                self._rank(item, group, deadline)
                continue
            node = item
            if _below_failed(node) or not self._settle(node, deadline, group):
                continue
            if node.depth == len(self.window.tasks):
                node.status = NodeStatus.LEAF
                self.stats.branches += 1
                return BranchResult(BranchStatus.FOUND, node)
            self._expand(node, deadline)
        return BranchResult(BranchStatus.EXHAUSTED)

    def prune_branch(self, leaf: Node, reason: PruneReason) -> None:
        """Mark a branch whose motion failed, so that it is never returned again.

        ``leaf`` may be any node of the branch (the one whose motion failed): no
        branch through it is returned again.
        """
        leaf.status = NodeStatus.FAILED
        leaf.reason = reason
        self.stats.pruned[reason.rule.value] += 1

    def _ready(self, node: Node) -> list[str]:
        """Window tasks not yet assigned whose in-window prerequisites are."""
        done = node.state.done
        net = self.problem.network
        out = []
        for name in self.window.tasks:
            if name in done:
                continue
            before = [t for t in net.must_end_before(name) if t in self.window.tasks]
            containers = [t for t in net.containers_of(name) if t in self.window.tasks]
            if all(t in done for t in before + containers):
                out.append(name)
        return out

    def _expand(self, node: Node, deadline: float) -> None:
        """Generate the children; the two arms alone for one task (``left`` and ``right``, as
        many DOF) go in as one tie, ranked when the search reaches it."""
        node.status = NodeStatus.EXPANDED
        self.stats.expanded += 1
        for name in self._ready(node):
            ties: dict[int, list[Node]] = {}
            for agent_set in self.robot.agent_sets:
                if name in self.restrict and agent_set.name != self.restrict[name]:
                    continue
                child = self._child(node, name, agent_set)
                if child.status is NodeStatus.OPEN:
                    ties.setdefault(agent_set.dof, []).append(child)
                if time.perf_counter() > deadline:
                    break
            for members in ties.values():
                group = self._seq
                if len(members) == 1 or self.spatial is None or _with_base(members[0]):
                    for child in members:
                        self._push(child, node.depth + 1, group)
                else:
                    self._push(_Tie(members), node.depth + 1, group)
            if time.perf_counter() > deadline:
                return

    def _push(self, item: Node | _Tie, depth: int, group: int, cost: float = 0.0) -> None:
        """Queue a node (or a tie): deepest first, then in generation order, then by travel time."""
        heapq.heappush(self._heap, (-depth, group, cost, self._seq, item))
        self._seq += 1

    def _rank(self, tie: _Tie, group: int, deadline: float) -> None:
        """Check every node of a tie and queue those that pass, quickest to reach first:
        where the DOF order leaves a choice, the key frames the robot reaches soonest go first."""
        for node in tie.members:
            if _below_failed(node) or not self._settle(node, deadline, group):
                continue
            self._push(node, node.depth, group, node.travel_s or 0.0)

    def _child(self, parent: Node, name: str, agent_set: AgentSet) -> Node:
        task = self.problem.network.task(name)
        child = Node(len(self.nodes), name, agent_set, parent, parent.state, parent.depth + 1)
        self.nodes.append(child)
        parent.children.append(child)
        self.stats.generated += 1
        reason = task_rule(self.problem, task, agent_set, parent.state) if self.task_rules else None
        if reason is not None:
            self._prune(child, reason)
        elif self.spatial is None:
            self._admit_symbolic(child, symbolic_grips(self.problem, task, agent_set, parent.state))
        return child

    def _settle(self, node: Node, deadline: float, group: int) -> bool:
        """Run a reached node's spatial check, if it has not run; False when it prunes
        (or the deadline cut it short: the node is then left unsettled, and the search ends).

        Without task rules, a node that breaks one fails here, after its check; a
        check that cannot even be posed for such a node (a held-still path that
        moves the base, for a set without it) fails it too.
        """
        if node.task is None or node.keyframes is not None or self.spatial is None:
            return True
        assert node.agent_set is not None and node.parent is not None
        task = self.problem.network.task(node.task)
        broken = None if self.task_rules else task_rule(self.problem, task, node.agent_set, node.parent.state)
        try:
            outcome = self.spatial.check(task, node.agent_set, node.parent.state, deadline)
        except BmmplanError:
            if broken is None:
                raise
            outcome = None
        if outcome is not None and outcome.timed_out:
            self._push(node, node.depth, group)  # reached again if the search goes on
            return False
        if outcome is not None and outcome.keyframes is None:
            self._prune(node, outcome.reason)
            return False
        if broken is not None:
            self._prune(node, found_when_checked(broken, "its spatial check"))
            return False
        assert outcome is not None
        if not self._admit(node, outcome.keyframes, deadline):
            self._push(node, node.depth, group)  # its retreats ran out of time: reached again
            return False
        return node.status is not NodeStatus.PRUNED

    def _prune(self, node: Node, reason: PruneReason | None) -> None:
        node.status = NodeStatus.PRUNED
        node.reason = reason or PruneReason(Rule.GRASP, "no key frames")
        self.stats.pruned[node.reason.rule.value] += 1

    def _admit(self, node: Node, kf: KeyFrames | None, deadline: float) -> bool:
        """Admit a checked node with its retreats, or prune it; False when the
        deadline passed first (the node is left as it was)."""
        if kf is None:
            self._prune(node, None)
            return True
        assert node.task is not None and node.agent_set is not None and node.parent is not None
        task = self.problem.network.task(node.task)
        parent = node.parent.state
        assert self.spatial is not None
        after = advance(
            self.problem, parent, task, node.agent_set, kf.grips, kf.post_pose, kf.q_post, robot=self.robot
        )
        done = self.spatial.let_go(task, parent, kf, after, deadline)
        if done is None:
            return False
        if isinstance(done, PruneReason):
            self._prune(node, done)
            return True
        node.keyframes, node.state = done
        node.travel_s = keyframe_time(self.robot, np.vstack(done[0].configurations()))
        return True

    def _admit_symbolic(self, node: Node, grips: GripChoice | None) -> None:
        """Admit a node of a mode without spatial checks: only who grips what is known."""
        if grips is None:
            self._prune(node, None)
            return
        assert node.task is not None and node.agent_set is not None and node.parent is not None
        task = self.problem.network.task(node.task)
        node.grips = grips
        node.state = advance(
            self.problem,
            node.parent.state,
            task,
            node.agent_set,
            grips.grips,
            grips.post_pose,
            None,
            robot=self.robot,
        )


def _with_base(node: Node) -> bool:
    return node.agent_set is not None and node.agent_set.has_base


@dataclass(frozen=True, eq=False)
class _Tie:
    """Sibling nodes of one task, each arm alone: the order between them is the robot's
    travel time to their key frames, known once they are checked."""

    members: list[Node]


def found_when_checked(reason: PruneReason, check: str) -> PruneReason:
    """A task rule's reason, found by ``check`` rather than when the node was generated."""
    return PruneReason(reason.rule, f"{reason.detail} (found after {check})", reason.pose, reason.pair)


def _below_failed(node: Node) -> bool:
    """True when the node or one above it completed a branch whose motion failed."""
    at: Node | None = node
    while at is not None:
        if at.status is NodeStatus.FAILED:
            return True
        at = at.parent
    return False
