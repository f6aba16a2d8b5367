"""Task-constraint rules: type and count, immediacy, concurrence, hold-still, grasps."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bmmplan.assignment.heuristics import allowed_by_count, grasp_options, grip_candidates, task_rule
from bmmplan.assignment.node import Rule
from bmmplan.bench.scaling_mixed import MixedSettings, mixed_problem
from bmmplan.geometry import Pose, pose_distance
from bmmplan.problem.loading import load_problem
from bmmplan.problem.model import Problem, TaskSpec
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_path
from bmmplan.world.state import WorldState
from bmmplan.world.transition import advance


def _after(problem: Problem, robot: Robot, state: WorldState, task: str, agents: str) -> WorldState:
    """The symbolic state after ``task`` with ``agents`` (first grasp of the first free arm)."""
    spec = problem.network.task(task)
    agent_set = robot.agent_set_by_name(agents)
    holding = state.holding(spec.object)
    if holding is not None:
        grips = holding.grips
    else:
        arm = next(a for a in agent_set.arms if problem.object(spec.object).grasps_for(a))
        grips = ((arm, problem.object(spec.object).grasps_for(arm)[0]),)
    return advance(problem, state, spec, agent_set, grips, spec.post[0], None, robot=robot)


def test_count_selects_agent_sets(robot: Robot) -> None:
    """One arm: left, right, arm+base or all three; two arms: left+right or all three."""
    one = TaskSpec("t", "o", post=())
    two = TaskSpec("t", "o", post=(), agent_count=2)
    assert [s.name for s in robot.agent_sets if allowed_by_count(one, s)] == [
        "left",
        "right",
        "left+base",
        "right+base",
        "left+right+base",
    ]
    assert [s.name for s in robot.agent_sets if allowed_by_count(two, s)] == ["left+right", "left+right+base"]


def test_immediacy_carries_the_arm(board: Problem, robot: Robot) -> None:
    """After PickPart with the left arm, HoldPart must contain the left arm."""
    state = _after(board, robot, WorldState.initial(board, None), "pick_part", "left+base")
    hold = board.network.task("hold_part")
    for agents in ("right", "right+base"):
        reason = task_rule(board, hold, robot.agent_set_by_name(agents), state)
        assert reason is not None and reason.rule is Rule.IMMEDIACY
    for agents in ("left", "left+base", "left+right+base"):
        assert task_rule(board, hold, robot.agent_set_by_name(agents), state) is None


def test_concurrence_keeps_the_container_arm_out(board: Problem, robot: Robot) -> None:
    """While HoldPart (left) holds the board, AttachPart may not use the left arm."""
    state = WorldState.initial(board, None)
    state = _after(board, robot, state, "pick_part", "left+base")
    state = _after(board, robot, state, "pick_tool", "right+base")
    state = _after(board, robot, state, "hold_part", "left+base")
    attach = board.network.task("attach_part")
    reason = task_rule(board, attach, robot.agent_set_by_name("left+right+base"), state)
    assert reason is not None and reason.rule is Rule.CONCURRENCE
    assert task_rule(board, attach, robot.agent_set_by_name("right"), state) is None


def test_base_cannot_move_a_part_held_still(board: Problem, robot: Robot) -> None:
    """With the board held on the wall, AttachPart with right+base is pruned by hold-still."""
    state = WorldState.initial(board, None)
    for task, agents in (("pick_part", "left+base"), ("pick_tool", "right+base"), ("hold_part", "left+base")):
        state = _after(board, robot, state, task, agents)
    holding = state.holding("board")
    assert holding is not None and holding.still
    reason = task_rule(board, board.network.task("attach_part"), robot.agent_set_by_name("right+base"), state)
    assert reason is not None and reason.rule is Rule.HOLD_STILL


def test_busy_arm_cannot_grasp(board: Problem, robot: Robot) -> None:
    """An arm holding the board has no hand free for the drill."""
    state = _after(board, robot, WorldState.initial(board, None), "pick_part", "left+base")
    reason = task_rule(board, board.network.task("pick_tool"), robot.agent_set_by_name("left+base"), state)
    assert reason is not None and reason.rule is Rule.GRASP


def test_container_releases_after_its_embedded_task(board: Problem, robot: Robot) -> None:
    """The board stays held through AttachPart and is let go when AttachPart ends."""
    state = WorldState.initial(board, None)
    for task, agents in (("pick_part", "left+base"), ("pick_tool", "right+base"), ("hold_part", "left+base")):
        state = _after(board, robot, state, task, agents)
    assert state.holding("board") is not None
    state = _after(board, robot, state, "attach_part", "right")
    assert state.holding("board") is None and state.holding("drill") is None
    assert not state.holdings  # both let go: the arms retreat (assignment/pick_place.py)


def test_two_arms_share_grasps_both_ways_never_one_grasp(robot: Robot) -> None:
    """With two grasps either arm may use, a two-arm task gets both ways of sharing them, never one twice."""
    problem = load_problem(Path(__file__).parent / "data" / "board_cabinet_to_table.yaml")
    task = problem.network.task("carry_board")
    state = WorldState.initial(problem, None)
    arms = grip_candidates(problem, task, robot.agent_set_by_name("left+right"), state)[0]
    combos = [tuple((a.value, g.name) for a, g in c) for c in grasp_options(problem, task, arms, state)]
    assert sorted(combos) == [
        (("left", "edge_a"), ("right", "edge_b")),
        (("left", "edge_b"), ("right", "edge_a")),
    ]


def test_a_handover_keeps_the_base_still(robot: Robot) -> None:
    """A hand-over takes left+right only: with the base it is pruned by type/count."""
    problem = load_problem(scenario_path("handover_tool"))
    state = _after(problem, robot, WorldState.initial(problem, None), "pick_tool", "left")
    task = problem.network.task("pass_tool")
    assert task_rule(problem, task, robot.agent_set_by_name("left+right"), state) is None
    reason = task_rule(problem, task, robot.agent_set_by_name("left+right+base"), state)
    assert reason is not None and reason.rule is Rule.TYPE_COUNT


def test_an_object_in_a_hand_moves_with_the_base(board: Problem, robot: Robot) -> None:
    """While the left arm holds the board for its next task, a task that moves the base
    carries the board along: its pose follows the hand, not the pose it was left at."""
    picked = _after(board, robot, WorldState.initial(board, None), "pick_part", "left+base")
    start = picked.evolve(q=robot.home.copy())
    q_end = robot.put(start.q, Agent.BASE, robot.take(start.q, Agent.BASE) + np.array([0.7, -0.4, 0.5]))
    tool = board.network.task("pick_tool")
    grips = ((Agent.RIGHT, board.object("drill").grasps_for(Agent.RIGHT)[0]),)
    after = advance(
        board, start, tool, robot.agent_set_by_name("right+base"), grips, tool.post[0], q_end, robot=robot
    )
    hand = robot.ee_pose(q_end, Agent.LEFT) * robot.ee_pose(start.q, Agent.LEFT).inverse()
    expected = Pose.from_se3(hand) * start.pose("board")
    dp, dr = pose_distance(after.pose("board"), expected)
    assert dp < 1e-9 and dr < 1e-9
    assert pose_distance(after.pose("board"), start.pose("board"))[0] > 0.5
    still = advance(
        board, start, tool, robot.agent_set_by_name("right"), grips, tool.post[0], start.q, robot=robot
    )
    assert still.pose("board") == start.pose("board")


def test_the_base_cannot_move_an_object_its_next_task_holds_still_where_it_is(robot: Robot) -> None:
    """Picked for a held-still step, the tool must not be carried off by another task's
    base; once the held-still step is done (the put after it is free), it may."""
    problems = (mixed_problem(MixedSettings(tasks=4, kinds=("shift", "move"), seed=s)) for s in range(20))
    problem = next(p for p in problems if len({t.name.split("_")[1] for t in p.network.tasks}) == 2)
    names = [t.name for t in problem.network.tasks]
    pick, hold = (next(n for n in names if n.endswith(s)) for s in ("_pick", "_hold"))
    move = problem.network.task(next(n for n in names if n.endswith("_move")))
    state = _after(problem, robot, WorldState.initial(problem, None), pick, "left+base")
    reason = task_rule(problem, move, robot.agent_set_by_name("right+base"), state)
    assert reason is not None and reason.rule is Rule.HOLD_STILL and hold in reason.detail
    assert task_rule(problem, move, robot.agent_set_by_name("right"), state) is None
    state = _after(problem, robot, state, hold, "left+base")
    assert task_rule(problem, move, robot.agent_set_by_name("right+base"), state) is None
