"""The lower bound on a plan's execution time: a case worked by hand, and the bound against real plans."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pytest

from bmmplan.errors import BmmplanError
from bmmplan.motion.bound import lower_bound
from bmmplan.motion.segments import Segment, SegmentKind
from bmmplan.motion.timing import time_parameterize
from bmmplan.problem.loading import load_problem
from bmmplan.problem.model import Problem, Relation, RelationKind, TaskNetwork
from bmmplan.robot.robot import Robot
from bmmplan.robot.travel import rest_to_rest
from bmmplan.scenarios import scenario_path
from bmmplan.world.state import WorldState


@dataclass(frozen=True)
class Placed:
    """A segment and its start [s]."""

    segment: Segment
    start: float


@pytest.fixture(scope="module")
def two_picks() -> Problem:
    """pick_part and pick_tool of attach_board, unrelated."""
    board = load_problem(scenario_path("attach_board"))
    tasks = (board.network.task("pick_part"), board.network.task("pick_tool"))
    return replace(board, network=TaskNetwork(tasks, ()))


def _move(robot: Robot, task: str, kind: SegmentKind, q0: np.ndarray, joint: str, to: float) -> Segment:
    """A straight move of one joint, timed."""
    q1 = q0.copy()
    q1[robot.joint_names.index(joint)] = to
    traj = time_parameterize(robot, np.vstack([q0, q1])).trajectory
    return Segment(task, kind, "left", "straight", traj, WorldState(q1, ()))


def _plan(robot: Robot) -> list[Placed]:
    """pick_part: the left arm's joint 1 +1.0 rad, then +0.2 rad onto the grasp; pick_tool: the
    right arm's joint 1 +1.0 rad; laid end to end."""
    q0 = robot.home.copy()
    j_left, j_right = (
        q0[robot.joint_names.index("left_joint_1")],
        q0[robot.joint_names.index("right_joint_1")],
    )
    s1 = _move(robot, "pick_part", SegmentKind.TRANSIT, q0, "left_joint_1", j_left + 1.0)
    s2 = _move(
        robot, "pick_part", SegmentKind.APPROACH, s1.trajectory.positions[-1], "left_joint_1", j_left + 1.2
    )
    s3 = _move(
        robot, "pick_tool", SegmentKind.TRANSIT, s2.trajectory.positions[-1], "right_joint_1", j_right + 1.0
    )
    t1, t2 = s1.trajectory.duration, s2.trajectory.duration
    return [Placed(s1, 0.0), Placed(s2, t1), Placed(s3, t1 + t2)]


def test_hand_computed_bound(robot: Robot, two_picks: Problem) -> None:
    """Unrelated, the two picks could run at once: the bound is the longer arm's own motion, the left's
    1.2 rad from rest to rest (it passes 1.0 rad without stopping). With pick_part before pick_tool,
    the two add up: trapezoid(1.2) + trapezoid(1.0)."""
    placed = _plan(robot)
    j = robot.joint_names.index("left_joint_1")
    v, a = robot.velocity_limit[j], robot.acceleration_limit[j]
    q0 = placed[0].segment.trajectory.positions[0]
    apart = lower_bound(robot, two_picks.network, placed, q0)
    assert apart.value == pytest.approx(float(rest_to_rest(1.2, v, a)))
    assert apart.agents["base"] == 0.0
    ordered_net = TaskNetwork(
        two_picks.network.tasks, (Relation(RelationKind.PRECEDENCE, "pick_part", "pick_tool"),)
    )
    ordered = lower_bound(robot, ordered_net, placed, q0)
    assert ordered.value == pytest.approx(float(rest_to_rest(1.2, v, a) + rest_to_rest(1.0, v, a)))
    assert ordered.critical_tasks == ("pick_part", "pick_tool")
    execution = sum(p.segment.trajectory.duration for p in placed)
    assert ordered.value < execution  # the plan stops at 1.0 rad on the way; the bound need not
    assert ordered.ratio(execution) == pytest.approx(execution / ordered.value)


def test_the_bound_does_not_depend_on_the_schedule(robot: Robot, two_picks: Problem) -> None:
    """The same segments laid out at once (the arms in parallel) have the same bound: it reads only
    the key frames and each agent's order of them."""
    placed = _plan(robot)
    q0 = placed[0].segment.trajectory.positions[0]
    parallel = [placed[0], placed[1], Placed(placed[2].segment, 0.0)]
    assert lower_bound(robot, two_picks.network, parallel, q0).value == pytest.approx(
        lower_bound(robot, two_picks.network, placed, q0).value
    )


def test_relations_the_segments_contradict_are_an_error(robot: Robot, two_picks: Problem) -> None:
    """pick_tool before pick_part, while the left arm's segments put pick_part's first: a cycle, an error."""
    placed = _plan(robot)
    shared = replace(placed[2].segment, task="pick_part")
    first = replace(placed[0].segment, task="pick_tool")
    net = TaskNetwork(two_picks.network.tasks, (Relation(RelationKind.PRECEDENCE, "pick_tool", "pick_part"),))
    q0 = placed[0].segment.trajectory.positions[0]
    # the left arm meets pick_tool's key frames, then pick_part's: consistent with the relation
    lower_bound(robot, net, [Placed(first, 0.0), placed[1], Placed(shared, 5.0)], q0)
    inverted = [Placed(first, 5.0), Placed(replace(placed[1].segment, task="pick_part"), 0.0)]
    with pytest.raises(BmmplanError, match="contradict"):
        lower_bound(robot, net, inverted, q0)
