"""The contact rules: contact only where a hand closes on or lets go of an object.

Faults are planted in a fresh attach_board plan: objects moved into the path of
a straight approach, a retreat turned back into the object it let go of, a new
object in the way of a free motion, a trajectory.csv edited by hand.
"""

from __future__ import annotations

import csv
import dataclasses
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from bmmplan.geometry import Pose
from bmmplan.problem.model import ObjectSpec, Problem
from bmmplan.robot.agents import Agent
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Box
from bmmplan.validation import ValidationReport, validate
from bmmplan.validation.contacts import ContactPhase, contact_phases, near_allows
from bmmplan.validation.plan_file import parse_solution
from bmmplan.validation.timeline import Timeline

Data = dict[str, Any]


def phases_of(data: Data, problem: Problem, robot: Robot) -> tuple[Timeline, list[ContactPhase]]:
    """The timeline and its contact phases."""
    timeline = Timeline(parse_solution(data), problem, robot)
    return timeline, contact_phases(timeline, 2e-3)


def segment(data: Data, task: str, kind: str) -> tuple[int, Data]:
    """The index and record of a task's first segment of a kind."""
    return next((i, s) for i, s in enumerate(data["segments"]) if s["task"] == task and s["kind"] == kind)


def collisions(report: ValidationReport, kind: str | None = None) -> list[Any]:
    """The report's collision violations (in segments of ``kind``)."""
    return [v for v in report.by_check("collision") if kind is None or v.details["kind"] == kind]


def moved(problem: Problem, name: str, offset: np.ndarray) -> Problem:
    """The problem with one object's initial pose moved by ``offset`` [m] (world)."""
    objects = tuple(
        dataclasses.replace(o, pose=o.pose.translated(*offset)) if o.name == name else o
        for o in problem.objects
    )
    return dataclasses.replace(problem, objects=objects)


def approach_geometry(data: Data, problem: Problem, robot: Robot) -> tuple[np.ndarray, float]:
    """pick_tool's approach: its direction in the world (unit) and how far the right
    gripper is from the drill at the grasp [m]."""
    _, seg = segment(data, "pick_tool", "approach")
    timeline = Timeline(parse_solution(data), problem, robot)
    start, end = (
        timeline.ee_poses(timeline.q_at(t))[Agent.RIGHT].translation for t in (seg["start"], seg["end"])
    )
    direction = (end - start) / np.linalg.norm(end - start)
    phase = contact_phases(timeline, 2e-3)[segment(data, "pick_tool", "approach")[0]]
    checker = CollisionChecker(robot, phase.scene, phase.attachments)
    q = timeline.q_at(seg["end"])
    gap = min(checker.pair_distance(q, "drill", link) for link in robot.gripper_links[Agent.RIGHT])
    return direction, gap


def test_one_phase_per_segment(fresh: Callable[[], Data], problem: Problem, robot: Robot) -> None:
    """Each segment is a phase: held objects are attachments, every other object rests as an obstacle."""
    data = fresh()
    _, phases = phases_of(data, problem, robot)
    assert [p.segment for p in phases] == list(range(len(data["segments"])))
    for p, seg in zip(phases, data["segments"], strict=True):
        held = {h["object"] for h in seg["held"]}
        assert {a.name for a in p.attachments} == held
        assert {o.name for o in p.resting} == {o.name for o in problem.objects} - held
        assert problem.scene.allowed_contacts <= p.allowed


def test_gripper_may_touch_only_near_its_grasp(
    fresh: Callable[[], Data], problem: Problem, robot: Robot
) -> None:
    """In pick_tool's approach the right gripper may touch the drill at the grasp, not at the pre-grasp;
    in no segment is that pair always allowed while the drill rests."""
    data = fresh()
    timeline, phases = phases_of(data, problem, robot)
    i, seg = segment(data, "pick_tool", "approach")
    pair = frozenset(("drill", "right_gripper"))
    assert near_allows(phases[i], pair, timeline.q_at(seg["end"]), timeline, 0.02)
    assert not near_allows(phases[i], pair, timeline.q_at(seg["start"]), timeline, 0.02)
    for p in phases:
        if "drill" not in {a.name for a in p.attachments}:
            assert pair not in p.allowed
    transit, _ = segment(data, "pick_tool", "transit")
    assert phases[transit].near == ()


def test_every_segment_kind_is_planned(fresh: Callable[[], Data]) -> None:
    """A pick is transit, approach, lift, carry; the plan ends with the retreats of both arms."""
    kinds = [(s["task"], s["kind"]) for s in fresh()["segments"]]
    for task in ("pick_part", "pick_tool"):
        mine = [k for t, k in kinds if t == task]
        assert mine[:3] == ["transit", "approach", "lift"] and "carry" in mine
    assert [k for _, k in kinds[-2:]] == ["retreat", "retreat"]


def test_sweep_through_a_resting_object_mid_approach_is_rejected(
    fresh: Callable[[], Data], problem: Problem, robot: Robot
) -> None:
    """The drill moved 4 cm towards the gripper: the straight approach runs into it 4 cm before its grasp."""
    data = fresh()
    direction, gap = approach_geometry(data, problem, robot)
    report = validate(data, moved(problem, "drill", -(gap + 0.04) * direction), robot=robot)
    hits = [v for v in collisions(report, "approach") if "drill" in v.details["bodies"]]
    assert hits, report.violations
    assert hits[0].details["signed_distance"] < -0.01


def test_touching_in_the_last_millimetres_of_the_approach_is_accepted(
    fresh: Callable[[], Data], problem: Problem, robot: Robot
) -> None:
    """The drill moved so that the gripper touches it over the last 3 mm of the approach: no collision."""
    data = fresh()
    direction, gap = approach_geometry(data, problem, robot)
    report = validate(data, moved(problem, "drill", -(gap + 0.003) * direction), robot=robot)
    assert collisions(report) == []
    assert report.by_check("teleport")  # the drill is no longer exactly where the hand takes it


def test_retreat_back_through_the_released_object_is_rejected(
    fresh: Callable[[], Data], problem: Problem, robot: Robot
) -> None:
    """The last retreat mirrored about its start: the gripper pushes into what it let go of."""
    data = fresh()
    seg = data["segments"][-1]
    times = np.array(data["trajectory"]["times"])
    q = np.array(data["trajectory"]["positions"])
    inside = (times >= seg["start"]) & (times <= seg["end"])
    q0 = q[int(np.argmax(inside))]
    q[inside] = q0 - (q[inside] - q0)
    data["trajectory"]["positions"] = q.tolist()
    report = validate(data, problem, robot=robot)
    hits = collisions(report, "retreat")
    assert hits, report.violations
    assert any(v.details["signed_distance"] < -0.01 for v in hits)


def test_arm_grazing_a_resting_object_in_free_motion_is_rejected(
    fresh: Callable[[], Data], problem: Problem, robot: Robot
) -> None:
    """A small crate put where the left arm's fifth link passes mid-transit is hit, in the transit."""
    data = fresh()
    _, seg = segment(data, "pick_part", "transit")
    timeline = Timeline(parse_solution(data), problem, robot)
    q = timeline.q_at(0.5 * (seg["start"] + seg["end"]))
    kin = robot.model.createData()
    pin.framesForwardKinematics(robot.model, kin, q)
    where = kin.oMf[robot.model.getFrameId("left_link_5")].translation
    crate = ObjectSpec("crate", Box((0.04, 0.04, 0.04)), Pose(tuple(float(v) for v in where)), ())
    planted = dataclasses.replace(problem, objects=(*problem.objects, crate))
    data["objects"]["crate"] = {"initial": crate.pose.as_list(), "final": crate.pose.as_list()}
    report = validate(data, planted, robot=robot)
    hits = [v for v in collisions(report, "transit") if "crate" in v.details["bodies"]]
    assert hits, report.violations


def test_trajectory_csv_edited_by_hand_is_caught(solution_path: Path, tmp_path: Path, robot: Robot) -> None:
    """One joint of one row of trajectory.csv changed by a millimetre: the files family says where."""
    folder = tmp_path / "plan"
    folder.mkdir()
    data = json.loads(solution_path.read_text())
    (folder / "solution.json").write_text(json.dumps(data))
    rows = list(csv.reader((solution_path.parent / "trajectory.csv").open()))
    rows[10][2] = f"{float(rows[10][2]) + 1e-3:.9f}"
    with (folder / "trajectory.csv").open("w", newline="") as f:
        csv.writer(f).writerows(rows)
    report = validate(folder / "solution.json", robot=robot)
    found = report.by_check("trajectory-file")
    assert len(found) == 1 and "row 10" in found[0].message and rows[0][2] in found[0].message
    rows[10][2] = f"{float(rows[10][2]) - 1e-3:.9f}"
    with (folder / "trajectory.csv").open("w", newline="") as f:
        csv.writer(f).writerows(rows[:-1])
    assert "rows" in validate(folder / "solution.json", robot=robot).by_check("trajectory-file")[0].message


def test_object_left_behind_is_picked_up_where_it_rests(
    fresh: Callable[[], Data], problem: Problem, robot: Robot
) -> None:
    """The drill let go during hold_part's carry is later picked up far from where it rests: a teleport."""
    data = fresh()
    _, seg = segment(data, "hold_part", "carry")
    seg["held"] = [h for h in seg["held"] if h["object"] != "drill"]
    report = validate(data, problem, robot=robot)
    jumps = report.by_check("teleport")
    assert "drill" in [v.details["object"] for v in jumps]
    assert len(report.by_check("events")) == 2
