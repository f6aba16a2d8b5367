"""Violations planted in a real plan are each caught, by the right check."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from bmmplan.geometry import Pose
from bmmplan.problem.model import MotionKind, Problem, Relation, RelationKind, TaskNetwork
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Obstacle, Sphere
from bmmplan.validation import ValidationReport, ValidationSettings, validate
from bmmplan.validation.plan_file import parse_solution
from bmmplan.validation.timeline import Timeline

Data = dict[str, Any]


def sample_at(data: Data, t: float) -> int:
    """Index of the first sample at or after ``t`` [s]."""
    return next(i for i, s in enumerate(data["trajectory"]["times"]) if s >= t - 1e-9)


def segment(data: Data, task: str, kind: str) -> dict[str, Any]:
    """The segment of a task of one kind."""
    return next(s for s in data["segments"] if s["task"] == task and s["kind"] == kind)


def scheduled(data: Data, task: str) -> dict[str, Any]:
    """A task's schedule entry."""
    return next(r for r in data["schedule"] if r["task"] == task)


def with_task(problem: Problem, name: str, **changes: Any) -> Problem:
    """The problem with one task changed."""
    tasks = tuple(dataclasses.replace(t, **changes) if t.name == name else t for t in problem.network.tasks)
    return dataclasses.replace(problem, network=TaskNetwork(tasks, problem.network.relations))


@pytest.fixture
def check(
    problem: Problem, robot: Robot, no_collisions: ValidationSettings
) -> Callable[..., ValidationReport]:
    """Validate edited data (collisions only when asked)."""

    def run(data: Data, prob: Problem | None = None, collisions: bool = False) -> ValidationReport:
        settings = ValidationSettings() if collisions else no_collisions
        return validate(data, prob or problem, settings, robot=robot)

    return run


def test_joint_over_its_limit(
    fresh: Callable[[], Data], check: Callable[..., ValidationReport], robot: Robot
) -> None:
    """A sample with left_joint_4 past its upper limit is a position-limit violation naming the joint."""
    data = fresh()
    j = data["joint_names"].index("left_joint_4")
    i = sample_at(data, 5.0)
    data["trajectory"]["positions"][i][j] = float(robot.upper[j]) + 0.05
    found = check(data).by_check("position-limit")
    assert len(found) == 1 and found[0].details["joint"] == "left_joint_4"
    assert found[0].time == pytest.approx(data["trajectory"]["times"][i])


def test_velocity_spike(
    fresh: Callable[[], Data], check: Callable[..., ValidationReport], robot: Robot
) -> None:
    """Velocities 3x the limit at two samples are two velocity-limit violations, each at its time;
    the base's x and y are limited in its own frame, from the positions: a file velocity of 3
    m/s there, where the positions say otherwise, is a consistency violation."""
    data = fresh()
    a, b, c = sample_at(data, 2.0), sample_at(data, 12.0), sample_at(data, 3.0)
    for i, name in ((a, "left_joint_1"), (b, "right_joint_2"), (c, "base_x")):
        j = data["joint_names"].index(name)
        data["trajectory"]["velocities"][i][j] = 3 * float(robot.velocity_limit[j])
    report = check(data)
    assert sorted(v.details["joint"] for v in report.by_check("velocity-limit")) == [
        "left_joint_1",
        "right_joint_2",
    ]
    assert "base_x" in {v.details["joint"] for v in report.by_check("consistency")}


def test_acceleration_spike(fresh: Callable[[], Data], check: Callable[..., ValidationReport]) -> None:
    """An acceleration of 50 /s^2 is an acceleration-limit violation."""
    data = fresh()
    data["trajectory"]["accelerations"][sample_at(data, 4.0)][5] = 50.0
    assert len(check(data).by_check("acceleration-limit")) == 1


def test_position_jump(fresh: Callable[[], Data], check: Callable[..., ValidationReport]) -> None:
    """A sample moved 0.2 rad off its neighbours is a jump the velocity limit cannot allow."""
    data = fresh()
    i = sample_at(data, 7.0)
    data["trajectory"]["positions"][i][12] += 0.2
    found = check(data).by_check("jump")
    assert found and all(v.details["joint"] == data["joint_names"][12] for v in found)


def test_velocities_that_do_not_match_positions(
    fresh: Callable[[], Data], check: Callable[..., ValidationReport]
) -> None:
    """Velocities written as zero while the robot moves disagree with the positions: a consistency violation."""
    data = fresh()
    seg = segment(data, "pick_tool", "approach")
    a, b = sample_at(data, seg["start"]), sample_at(data, seg["end"])
    for i in range(a, b + 1):
        data["trajectory"]["velocities"][i] = [0.0] * len(data["joint_names"])
    report = check(data)
    assert report.by_check("consistency")
    assert all(seg["start"] - 1e-9 <= v.time <= seg["end"] for v in report.by_check("consistency"))
    assert not report.by_check("velocity-limit")


def test_positions_clipped_at_a_bound_while_the_velocities_go_on(
    fresh: Callable[[], Data], check: Callable[..., ValidationReport]
) -> None:
    """A joint's positions clipped just below where it turns, its velocities left as they were (the timing
    bug behind two rejected plans), is a consistency violation, not a limit or a jump one."""
    data = fresh()
    q = np.array(data["trajectory"]["positions"])
    v = np.array(data["trajectory"]["velocities"])
    turns = (v[:-1] > 0.0) & (v[1:] <= 0.0)  # a joint that rises and turns back down
    turns[:4], turns[-4:] = False, False
    m, j = max(zip(*np.nonzero(turns), strict=True), key=lambda mj: v[mj[0] - 3, mj[1]])
    bound = q[m - 3, j]
    inside = np.arange(q.shape[0])
    above = (q[:, j] > bound) & (np.abs(inside - m) < 50)
    assert above.sum() >= 5
    for k in np.flatnonzero(above):
        data["trajectory"]["positions"][k][j] = float(bound)
    report = check(data)
    found = report.by_check("consistency")
    assert found and {v.details["joint"] for v in found} == {data["joint_names"][j]}
    assert not report.by_check("position-limit") and not report.by_check("jump")


def test_base_in_the_wall(fresh: Callable[[], Data], check: Callable[..., ValidationReport]) -> None:
    """The base moved into the wall at one sample collides with it."""
    data = fresh()
    hold = segment(data, "hold_part", "carry")
    i = sample_at(data, hold["end"]) - 1
    data["trajectory"]["positions"][i][1] = 2.0
    found = check(data, collisions=True).by_check("collision")
    assert any("wall" in v.details["bodies"] for v in found)


def test_obstacle_on_the_path(
    fresh: Callable[[], Data], check: Callable[..., ValidationReport], problem: Problem, robot: Robot
) -> None:
    """A ball added to the problem where the board passes mid-carry collides with the board."""
    data = fresh()
    hold = segment(data, "hold_part", "carry")
    t_mid = 0.5 * (hold["start"] + hold["end"])
    where = Timeline(parse_solution(data), problem, robot).object_pose("board", t_mid)
    ball = Obstacle("ball", Sphere(0.03), Pose(where.position))
    blocked = dataclasses.replace(problem, scene=problem.scene.with_obstacles(ball))
    found = check(data, blocked, collisions=True).by_check("collision")
    assert any(set(v.details["bodies"]) == {"ball", "board"} for v in found)
    assert all(
        v.time <= t_mid + 1e-6 <= v.details["end_time"] + 1.0 for v in found if "board" in v.details["bodies"]
    )


def test_broken_precedence(
    fresh: Callable[[], Data], check: Callable[..., ValidationReport], problem: Problem
) -> None:
    """With pick_part before pick_tool required, swapping their times in the schedule breaks precedence."""
    net = problem.network
    ordered = dataclasses.replace(
        problem,
        network=TaskNetwork(
            net.tasks, (*net.relations, Relation(RelationKind.PRECEDENCE, "pick_part", "pick_tool"))
        ),
    )
    data = fresh()
    assert check(data, ordered).valid
    a, b = scheduled(data, "pick_part"), scheduled(data, "pick_tool")
    (a["start"], a["end"]), (b["start"], b["end"]) = (b["start"], b["end"]), (a["start"], a["end"])
    found = check(data, ordered).by_check("precedence")
    assert len(found) == 1 and found[0].details == {"first": "pick_part", "second": "pick_tool"}


def test_broken_concurrence(fresh: Callable[[], Data], check: Callable[..., ValidationReport]) -> None:
    """An embedded task that ends after its container breaks concurrence."""
    data = fresh()
    scheduled(data, "attach_part")["end"] = scheduled(data, "hold_part")["end"] + 1.0
    found = check(data).by_check("concurrence")
    assert len(found) == 1 and "after its container hold_part" in found[0].message


def test_object_let_go_between_immediate_tasks(
    fresh: Callable[[], Data], check: Callable[..., ValidationReport]
) -> None:
    """The board resting between pick_part and hold_part (immediacy) is caught, with the teleport it implies."""
    data = fresh()
    end, start = scheduled(data, "pick_part")["end"], scheduled(data, "hold_part")["start"]
    for s in data["segments"]:
        if s["start"] >= end - 1e-9 and s["end"] <= start + 1e-9:
            s["held"] = [h for h in s["held"] if h["object"] != "board"]
    counts = check(data).counts()
    assert counts.get("immediacy", 0) >= 1
    assert counts.get("teleport", 0) >= 1


def test_hand_over_arm_missing_from_next_task(
    fresh: Callable[[], Data], check: Callable[..., ValidationReport]
) -> None:
    """hold_part scheduled without the arm that holds the board at pick_part's end breaks immediacy."""
    data = fresh()
    scheduled(data, "hold_part")["agents"] = "right+base"
    found = check(data).by_check("immediacy")
    assert any("does not contain" in v.message for v in found)


def test_grasp_event_pose_teleports(
    fresh: Callable[[], Data], check: Callable[..., ValidationReport]
) -> None:
    """A grasp event putting the board 5 cm from where it rests is a teleport."""
    data = fresh()
    event = next(e for e in data["events"] if e["type"] == "grasp" and e["object"] == "board")
    event["pose"][0] += 0.05
    found = check(data).by_check("teleport")
    assert len(found) == 1 and found[0].details["object"] == "board"
    assert found[0].details["position_error"] == pytest.approx(0.05, abs=1e-3)


def test_final_pose_teleports(fresh: Callable[[], Data], check: Callable[..., ValidationReport]) -> None:
    """An object's final pose in the file that is not where it ends is a teleport."""
    data = fresh()
    data["objects"]["drill"]["final"][2] += 0.1
    found = check(data).by_check("teleport")
    assert len(found) == 1 and found[0].details["object"] == "drill"


def test_object_jumps_in_the_hand(fresh: Callable[[], Data], check: Callable[..., ValidationReport]) -> None:
    """A different ee_to_object from hold_part on makes the held board jump (teleport) and miss its post pose."""
    data = fresh()
    start = segment(data, "hold_part", "carry")["start"]
    for s in data["segments"]:
        for h in s["held"]:
            if s["start"] >= start - 1e-9 and h["object"] == "board":
                h["ee_to_object"][0] += 0.03
    report = check(data)
    jumps = report.by_check("teleport")
    assert [v.time for v in jumps if "segment" in v.details] == [pytest.approx(start)]
    assert [v.details["task"] for v in report.by_check("post-pose")] == ["hold_part"]


def test_object_not_at_its_post_pose(
    fresh: Callable[[], Data], check: Callable[..., ValidationReport], problem: Problem
) -> None:
    """hold_part's post pose moved 2 cm away from where the plan leaves the board is a post-pose violation."""
    post = problem.network.task("hold_part").post[0].translated(0.02, 0.0, 0.0)
    found = check(fresh(), with_task(problem, "hold_part", post=(post,))).by_check("post-pose")
    assert len(found) == 1 and found[0].details["task"] == "hold_part"
    assert found[0].details["position_error"] == pytest.approx(0.02, abs=1e-3)


def test_still_task_that_moves(
    fresh: Callable[[], Data], check: Callable[..., ValidationReport], problem: Problem
) -> None:
    """A task declared still whose object travels is a still violation."""
    found = check(fresh(), with_task(problem, "hold_part", motion=MotionKind.STILL)).by_check("still")
    assert len(found) == 1 and found[0].details["object"] == "board"


def test_pre_pose(
    fresh: Callable[[], Data], check: Callable[..., ValidationReport], problem: Problem
) -> None:
    """A pre pose where the board starts is kept; one 5 cm away is a pre-pose violation."""
    board = problem.object("board").pose
    assert not check(fresh(), with_task(problem, "pick_part", pre=(board,))).by_check("pre-pose")
    away = (board.translated(0.0, 0.05, 0.0),)
    assert len(check(fresh(), with_task(problem, "pick_part", pre=away)).by_check("pre-pose")) == 1


def test_missing_and_extra_events(fresh: Callable[[], Data], check: Callable[..., ValidationReport]) -> None:
    """A grasp event removed, and a release that matches no change of the held lists, are events violations."""
    data = fresh()
    data["events"] = [e for e in data["events"] if not (e["type"] == "grasp" and e["object"] == "drill")]
    extra = {
        "time": 1.0,
        "type": "release",
        "object": "board",
        "arms": ["left"],
        "pose": data["objects"]["board"]["initial"],
    }
    data["events"].insert(0, extra)
    found = check(data).by_check("events")
    assert len(found) == 2


def test_times_out_of_order(fresh: Callable[[], Data], check: Callable[..., ValidationReport]) -> None:
    """Two sample times swapped break time-order."""
    data = fresh()
    times = data["trajectory"]["times"]
    times[100], times[101] = times[101], times[100]
    assert check(data).by_check("time-order")


def test_segments_that_do_not_join(fresh: Callable[[], Data], check: Callable[..., ValidationReport]) -> None:
    """A segment starting 0.1 s after the previous one ends is a segment-join violation."""
    data = fresh()
    data["segments"][2]["start"] += 0.1
    assert check(data).by_check("segment-join")


def test_not_at_rest_between_segments(
    fresh: Callable[[], Data], check: Callable[..., ValidationReport]
) -> None:
    """A joint moving where two segments meet is a rest violation."""
    data = fresh()
    i = sample_at(data, data["segments"][1]["start"])
    data["trajectory"]["velocities"][i][4] = 0.5
    found = check(data).by_check("rest")
    assert len(found) == 1 and found[0].details["joints"] == [data["joint_names"][4]]


def test_locked_joint_moves(fresh: Callable[[], Data], check: Callable[..., ValidationReport]) -> None:
    """The right arm drifting (slowly) during a left+base segment is a locked-joint violation."""
    data = fresh()
    seg = segment(data, "pick_part", "approach")
    j = data["joint_names"].index("right_joint_1")
    a, b = sample_at(data, seg["start"]), sample_at(data, seg["end"])
    for i in range(a, len(data["trajectory"]["times"])):
        data["trajectory"]["positions"][i][j] += 0.01 * min(1.0, (i - a) / (b - a))
    found = check(data).by_check("locked-joint")
    assert len(found) == 1 and found[0].details["joints"] == ["right_joint_1"]
    assert not check(data).by_check("jump")


def test_task_scheduled_twice_or_never(
    fresh: Callable[[], Data], check: Callable[..., ValidationReport]
) -> None:
    """A task listed twice and one left out of the schedule are schedule violations."""
    data = fresh()
    data["schedule"] = [r for r in data["schedule"] if r["task"] != "pick_tool"]
    data["schedule"].append(dict(data["schedule"][0]))
    messages = [v.message for v in check(data).by_check("schedule")]
    assert any("pick_tool is not scheduled" in m for m in messages)
    assert any("is scheduled 2 times" in m for m in messages)


def test_carry_with_the_wrong_arm_count(
    fresh: Callable[[], Data], check: Callable[..., ValidationReport]
) -> None:
    """A one-arm task whose object is held by both arms in its carry is an agents violation."""
    data = fresh()
    held = next(h for h in segment(data, "pick_part", "carry")["held"] if h["object"] == "board")
    held["holders"] = ["left", "right"]
    found = check(data).by_check("agents")
    assert len(found) == 1 and found[0].details["task"] == "pick_part"


def test_base_yaw_shifted_by_whole_turns_is_the_same_plan(
    fresh: Callable[[], Data], check: Callable[..., ValidationReport]
) -> None:
    """The base's yaw turns without stop: a plan whose yaw is written whole turns off
    (past pi, and wrapped back mid-plan) is still valid; half a turn off is a jump."""
    data = fresh()
    j = data["joint_names"].index("base_yaw")
    rows = data["trajectory"]["positions"]
    for i in range(sample_at(data, 3.0), len(rows)):
        rows[i][j] += 2.0 * np.pi
    for i in range(sample_at(data, 9.0), len(rows)):
        rows[i][j] -= 4.0 * np.pi
    assert check(data).valid, [str(v) for v in check(data).violations]
    for i in range(sample_at(data, 6.0), len(rows)):
        rows[i][j] += np.pi
    found = check(data).by_check("jump")
    assert found and found[0].details["joint"] == "base_yaw"
