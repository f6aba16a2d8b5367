"""Assignment trees on the Fig. 1/2 problem: spatial pruning, concurrence, immediacy."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from bmmplan.assignment.node import Node, NodeStatus, Rule
from bmmplan.assignment.spatial import SpatialSettings
from bmmplan.assignment.tree import AssignmentTree, BranchStatus
from bmmplan.problem.model import Problem, TaskSpec
from bmmplan.problem.windows import temporal_windows
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.robot import Robot
from bmmplan.search_setup import Components, SearchSettings, build_components
from bmmplan.world.keyframes import KeyFrames
from bmmplan.world.state import WorldState

SPATIAL = {Rule.CAPABILITY_MAP, Rule.IK, Rule.COLLISION, Rule.CONSTRAINED}


Trees = tuple[AssignmentTree, list[AssignmentTree]]


@pytest.fixture(scope="module")
def trees(board: Problem, robot: Robot) -> Trees:
    """Window 1's tree and window 2's trees after its first three branches, built once for
    the tests that only read them (each built its own, 7-30 s apiece), from components of
    their own: with seed 1, window 2's trees have complete branches (3 leaves; seed 0 and 2
    have none, seed 3 two), so that the tests on them have branches to check."""
    settings = SearchSettings(seed=1, spatial=SpatialSettings(use_capability_map=False))
    return _trees(board, robot, build_components(board, robot, settings))


def _trees(board: Problem, robot: Robot, parts: Components) -> Trees:
    """Window 1's tree with its first branch, and window 2's trees after each of window 1's branches."""
    w1, w2 = temporal_windows(board.network)
    first = AssignmentTree(board, robot, w1, parts.start, parts.spatial)
    seconds = []
    while True:
        res = first.next_branch()
        if res.status is not BranchStatus.FOUND:
            break
        assert res.end_state is not None
        tree = AssignmentTree(board, robot, w2, res.end_state, parts.spatial)
        while tree.next_branch().status is BranchStatus.FOUND:
            pass
        seconds.append(tree)
        if len(seconds) == 3:
            break
    return first, seconds


def test_root_has_a_child_per_task_and_agent_set(trees: Trees, robot: Robot) -> None:
    """Window 1 has two ready tasks: the root gets 2 x 6 = 12 children, as in the paper."""
    first, _ = trees
    assert len(first.root.children) == 12
    assert [c.agent_set.name for c in first.root.children[:6] if c.agent_set] == [
        s.name for s in robot.agent_sets
    ]


def test_far_from_the_table_every_set_without_base_is_pruned_spatially(
    board: Problem, robot: Robot, parts: Components
) -> None:
    """The robot starts 2 m away: each arm-only child of the root is pruned by the spatial check."""
    w1 = temporal_windows(board.network)[0]
    first = AssignmentTree(board, robot, w1, parts.start, parts.spatial)
    while first.next_branch().status is BranchStatus.FOUND:  # exhausted: every node was reached
        pass
    for child in first.root.children:
        assert child.agent_set is not None
        if not child.agent_set.has_base:
            assert child.status is NodeStatus.PRUNED
            assert child.reason is not None
            if child.agent_set.name != "left+right":  # that one goes by the count rule first
                assert child.reason.rule in SPATIAL, child.reason
    assert any(
        c.status is not NodeStatus.PRUNED for c in first.root.children if c.agent_set and c.agent_set.has_base
    )


def test_attach_arm_is_never_the_hold_arm(trees: Trees, robot: Robot) -> None:
    """In every complete branch of window 2, AttachPart's arms and HoldPart's arms are disjoint."""
    _, seconds = trees
    leaves = [n for t in seconds for n in t.nodes if n.status is NodeStatus.LEAF]
    assert leaves, "window 2 should have a complete branch"
    for leaf in leaves:
        sets = {n.task: n.agent_set for n in leaf.branch()}
        hold, attach = sets["hold_part"], sets["attach_part"]
        assert hold is not None and attach is not None
        assert not set(hold.arms) & set(attach.arms)


def test_immediacy_carries_pick_part_arm_into_hold_part(trees: Trees, robot: Robot) -> None:
    """HoldPart's agent set contains the arm that picked the part, in every branch."""
    _, seconds = trees
    for tree in seconds:
        pick = tree.start.assignment("pick_part")
        assert pick is not None
        for leaf in (n for n in tree.nodes if n.status is NodeStatus.LEAF):
            hold = next(n for n in leaf.branch() if n.task == "hold_part")
            assert hold.agent_set is not None
            assert set(pick.grip_arms) <= hold.agent_set.agents


def test_every_pruned_node_keeps_its_reason(trees: Trees, robot: Robot) -> None:
    """Pruned nodes carry a rule and details; surviving ones carry key frames."""
    first, seconds = trees
    for tree in [first, *seconds]:
        for node in tree.nodes[1:]:
            if node.status is NodeStatus.PRUNED:
                assert node.reason is not None and node.reason.detail
                assert node.keyframes is None
            elif node.status in (NodeStatus.EXPANDED, NodeStatus.LEAF):
                assert node.keyframes is not None
                assert robot.within_limits(node.keyframes.q_post)


def test_keyframes_reach_the_grasps(trees: Trees, robot: Robot) -> None:
    """Each surviving node's key frames put the gripping end effector on the object's grasp at pre and post."""
    first, _ = trees
    for node in first.nodes[1:]:
        kf = node.keyframes
        if kf is None:
            continue
        for arm, grasp in kf.grips:
            for q, pose in ((kf.q_pre, kf.pre_pose), (kf.q_post, kf.post_pose)):
                want = (pose * grasp.object_to_ee).to_se3()
                got = robot.ee_pose(q, arm)
                assert (got.translation - want.translation).__abs__().max() < 1e-4


def test_spatial_checks_wait_until_the_search_reaches_a_node(
    board: Problem, robot: Robot, parts: Components
) -> None:
    """Up to the first branch, only the nodes on the way, the siblings before them and their ties
    (the same task with as many DOF) were checked."""
    w1 = temporal_windows(board.network)[0]
    tree = AssignmentTree(board, robot, w1, parts.start, parts.spatial)
    res = tree.next_branch()
    assert res.status is BranchStatus.FOUND and res.leaf is not None
    branch = res.leaf.branch()
    on_branch = set(map(id, branch))
    for node in tree.nodes[1:]:
        assert node.parent is not None and node.agent_set is not None
        later = node.parent.children.index(node) > max(
            (i for i, c in enumerate(node.parent.children) if id(c) in on_branch), default=-1
        )
        tie = any(_tied(node, b) for b in branch)
        if later and not tie and node.status is NodeStatus.OPEN:
            assert node.keyframes is None  # not reached: its check has not run
    unchecked = [n for n in tree.nodes if n.status is NodeStatus.OPEN and n.keyframes is None]
    assert unchecked, "siblings after the first feasible child wait unchecked"
    for node in res.leaf.branch():
        assert node.keyframes is not None


def _tied(a: Node, b: Node) -> bool:
    """Siblings for one task whose agent sets have as many DOF: the DOF order leaves a choice."""
    assert a.agent_set is not None and b.agent_set is not None
    return a is not b and a.parent is b.parent and a.task == b.task and a.agent_set.dof == b.agent_set.dof


class _ReachAnywhere:
    """A spatial check that finds key frames for any arm: the arm's first joint turned by
    ``turns[arm]`` [rad], everything else where it is."""

    def __init__(self, problem: Problem, robot: Robot, turns: dict[Agent, float]) -> None:
        self.problem, self.robot, self.turns = problem, robot, turns
        self.checked: list[str] = []

    def check(
        self, task: TaskSpec, agent_set: AgentSet, state: WorldState, deadline: float
    ) -> SimpleNamespace:
        assert state.q is not None
        self.checked.append(agent_set.name)
        arm = agent_set.arms[0]
        q = state.q.copy()
        q[self.robot.indices(arm)[0]] += self.turns[arm]
        grasp = self.problem.object(task.object).grasps_for(arm)[0]
        pose = state.pose(task.object)
        kf = KeyFrames(state.q, q, q, ((arm, grasp),), (arm,), pose, task.post[0])
        return SimpleNamespace(timed_out=False, keyframes=kf, reason=None)

    def let_go(
        self, task: TaskSpec, state: WorldState, kf: KeyFrames, after: WorldState, deadline: float = 0.0
    ) -> tuple[KeyFrames, WorldState]:
        return kf, after


def test_where_the_dof_order_leaves_a_choice_the_quicker_key_frames_go_first(
    board: Problem, robot: Robot, parts: Components
) -> None:
    """Between the arms alone for one task, both are checked and the one whose key frames the robot
    reaches sooner comes first (here the right arm, 0.2 rad away against the left's 1.5 rad); the
    DOF order still comes before it: nothing with the base is checked on the way."""
    w1 = temporal_windows(board.network)[0]
    for turns, first in (
        ({Agent.LEFT: 1.5, Agent.RIGHT: 0.2}, "right"),
        ({Agent.LEFT: 0.2, Agent.RIGHT: 1.5}, "left"),
    ):
        stub = _ReachAnywhere(board, robot, turns)
        tree = AssignmentTree(board, robot, w1, parts.start, stub)  # type: ignore[arg-type]
        res = tree.next_branch()
        assert res.status is BranchStatus.FOUND and res.leaf is not None
        top = res.leaf.branch()[0]
        assert top.agent_set is not None and top.agent_set.name == first
        other = next(n for n in tree.nodes[1:] if _tied(n, top))
        assert top.travel_s is not None and other.travel_s is not None and top.travel_s < other.travel_s
        assert stub.checked[:2] == ["left", "right"] and not any("base" in name for name in stub.checked)
