"""The contact rules: who may touch what in each segment, and where resting objects are."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from bmmplan.geometry import pose_distance
from bmmplan.problem.model import Problem
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.validation import validate
from bmmplan.validation.contacts import ContactPhase, contact_phases
from bmmplan.validation.plan_file import parse_solution
from bmmplan.validation.timeline import Timeline

Data = dict[str, Any]


def phases_of(
    data: Data, problem: Problem, robot: Robot
) -> tuple[Timeline, dict[tuple[str, str], ContactPhase]]:
    """The timeline and the contact phases keyed by (task, kind)."""
    timeline = Timeline(parse_solution(data), problem, robot)
    phases = contact_phases(timeline)
    return timeline, {
        (timeline.segments[p.segment].task, timeline.segments[p.segment].kind): p for p in phases
    }


def drop_held(data: Data, task: str, kind: str, name: str) -> None:
    """Let go of an object for one segment (it is released at its start and grasped again after)."""
    seg = next(s for s in data["segments"] if s["task"] == task and s["kind"] == kind)
    seg["held"] = [h for h in seg["held"] if h["object"] != name]


def test_one_phase_per_segment(fresh: Callable[[], Data], problem: Problem, robot: Robot) -> None:
    """Each segment is a phase: its held objects are attachments, every other object rests as an obstacle."""
    data = fresh()
    timeline = Timeline(parse_solution(data), problem, robot)
    phases = contact_phases(timeline)
    assert [p.segment for p in phases] == list(range(len(data["segments"])))
    for p, seg in zip(phases, data["segments"], strict=True):
        held = {h["object"] for h in seg["held"]}
        assert {a.name for a in p.attachments} == held
        assert {o.name for o in p.resting} == {o.name for o in problem.objects} - held
        assert problem.scene.allowed_contacts <= p.allowed


def test_approach_lets_the_closing_gripper_touch(
    fresh: Callable[[], Data], problem: Problem, robot: Robot
) -> None:
    """In pick_tool's approach the right gripper links may touch the drill; in its carry that pair is not listed."""
    _, phases = phases_of(fresh(), problem, robot)
    pairs = {frozenset(("drill", link)) for link in robot.gripper_links[Agent.RIGHT]}
    assert pairs <= phases[("pick_tool", "approach")].allowed
    assert not pairs & phases[("pick_tool", "carry")].allowed
    assert not pairs & phases[("pick_part", "approach")].allowed


def test_release_allowance_lasts_to_the_end_of_the_next_task_of_that_arm(
    fresh: Callable[[], Data], problem: Problem, robot: Robot
) -> None:
    """The board let go by the left arm during pick_tool's carry may touch the left gripper there, not later."""
    data = fresh()
    drop_held(data, "pick_tool", "carry", "board")
    timeline, phases = phases_of(data, problem, robot)
    left = {frozenset(("board", link)) for link in robot.gripper_links[Agent.LEFT]}
    assert left <= phases[("pick_tool", "carry")].allowed
    assert not left & phases[("hold_part", "carry")].allowed
    resting = next(o for o in phases[("pick_tool", "carry")].resting if o.name == "board")
    carry = next(s for s in timeline.segments if s.task == "pick_tool" and s.kind == "carry")
    held = next(h for h in timeline.segments[carry.index - 1].held if h.object == "board")
    dp, dr = pose_distance(resting.pose, timeline.held_pose(held, timeline.q_at(carry.start)))
    assert dp < 1e-9 and dr < 1e-9


def test_release_allowance_ends_when_the_arm_grips_its_next_object(
    fresh: Callable[[], Data], problem: Problem, robot: Robot
) -> None:
    """The drill let go by the right arm in hold_part's carry: allowed there, not in attach_part's carry that grips it."""
    data = fresh()
    drop_held(data, "hold_part", "carry", "drill")
    _, phases = phases_of(data, problem, robot)
    right = {frozenset(("drill", link)) for link in robot.gripper_links[Agent.RIGHT]}
    assert right <= phases[("hold_part", "carry")].allowed
    assert not right & phases[("attach_part", "carry")].allowed


def test_object_left_behind_is_picked_up_where_it_rests(
    fresh: Callable[[], Data], problem: Problem, robot: Robot
) -> None:
    """The drill let go while hold_part moves the base is later picked up far from where it rests: a teleport."""
    data = fresh()
    drop_held(data, "hold_part", "carry", "drill")
    report = validate(data, problem, robot=robot)
    attach = next(s for s in data["segments"] if s["task"] == "attach_part" and s["kind"] == "carry")
    jumps = report.by_check("teleport")
    assert [v.details["object"] for v in jumps] == ["drill"]
    assert jumps[0].time == attach["start"] and jumps[0].details["position_error"] > 0.1
    assert len(report.by_check("events")) == 2
