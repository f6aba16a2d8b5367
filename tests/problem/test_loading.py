"""Loading problem files: the Fig. 2 example, poses, defaults, paths, JSON, round trip, the robot checks."""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from bmmplan.errors import ProblemError
from bmmplan.geometry import Pose
from bmmplan.problem import (
    MotionKind,
    RelationKind,
    check_against_robot,
    dump,
    load_problem,
    load_problem_text,
    problem_from_dict,
    problem_json_schema,
    start_configuration,
)
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Box, Cylinder, Mesh, Sphere

Raw = dict[str, Any]


def minimal(**extra: Any) -> Raw:
    """The smallest valid problem: one ball and one task, plus ``extra`` keys."""
    raw: Raw = {
        "objects": [
            {"name": "ball", "shape": {"type": "sphere", "radius": 0.05}, "pose": [1, 0, 1, 0, 0, 0]}
            | {"grasps": [{"name": "top", "pose": [0, 0, 0.05, 3.141592653589793, 0, 0]}]}
        ],
        "tasks": [{"name": "lift", "object": "ball", "post": [[1, 0, 1.2, 0, 0, 0]]}],
    }
    return raw | extra


def test_fig2_loads_as_written(fig2_path: Path) -> None:
    """The Fig. 2 example gives its objects, grasps, tasks, relations, contacts and the default start."""
    p = load_problem(fig2_path)
    assert (p.name, p.robot, p.source) == ("fig2_network", "bmm17", str(fig2_path))
    assert p.network.names == ("pick_part", "pick_tool", "hold_part", "attach_part")
    assert [r.kind for r in p.network.relations] == [RelationKind.IMMEDIACY, RelationKind.PRECEDENCE, RelationKind.CONCURRENCE]  # fmt: skip
    assert p.network.immediate_successor("pick_part") == "hold_part"
    assert p.network.embedded_in("hold_part") == ("attach_part",)
    assert p.object("board").shape == Box((0.40, 0.06, 0.03))
    assert p.object("drill").shape == Cylinder(0.035, 0.22)
    assert [g.name for g in p.object("drill").grasps] == ["handle_x", "handle_y"]
    assert [g.name for g in p.object("board").grasps] == ["end_a", "end_b"]
    assert p.network.task("hold_part").pre == p.network.task("pick_part").post  # the YAML anchor
    assert p.network.task("hold_part").hold and not p.network.task("pick_part").hold
    assert p.start.base == (0.0, 0.0, 0.0) and p.start.left is None and p.start.right is None
    assert frozenset(("board", "wall")) in p.scene.allowed_contacts
    assert [o.name for o in p.scene.obstacles] == ["table", "wall"]


def test_fig2_needs_the_base(fig2_path: Path, robot: Robot) -> None:
    """At the start, every Fig. 2 object is beyond the arms' reach (about 1 m from the shoulders)."""
    p = load_problem(fig2_path)
    q = start_configuration(p, robot)
    shoulders = [robot.frame_pose(q, f"{arm.value}_link_2").translation for arm in (Agent.LEFT, Agent.RIGHT)]
    for obj in p.objects:
        assert min(np.linalg.norm(np.subtract(obj.pose.position, s)) for s in shoulders) > 1.2


def test_six_and_seven_number_poses() -> None:
    """6 numbers are x y z roll pitch yaw; 7 are x y z and a quaternion, kept exactly when unit."""
    raw = minimal()
    raw["tasks"][0]["post"] = [[1, 2, 3, 0.1, 0.2, 0.3], [1, 2, 3, 0.0, 0.0, 0.6, 0.8]]
    post = problem_from_dict(raw).network.task("lift").post
    assert post[0] == Pose.from_xyz_rpy(1, 2, 3, 0.1, 0.2, 0.3)
    assert post[1] == Pose((1.0, 2.0, 3.0), (0.0, 0.0, 0.6, 0.8))


def test_near_unit_quaternion_is_normalised() -> None:
    """A quaternion within 0.01 of unit norm (rounded values) is scaled to unit norm."""
    raw = minimal()
    raw["tasks"][0]["post"] = [[0, 0, 1, 0.0, 0.0, 0.7071, 0.7071]]
    q = problem_from_dict(raw).network.task("lift").post[0].quaternion
    assert math.isclose(math.hypot(*q), 1.0, abs_tol=1e-15)
    assert math.isclose(q[2], q[3])


def test_defaults(write_problem: Callable[..., Path]) -> None:
    """Left-out keys get the documented defaults; the name defaults to the file name."""
    p = load_problem(write_problem(minimal(), "my_problem.yaml"))
    t = p.network.task("lift")
    assert (p.name, p.robot, p.description) == ("my_problem", "bmm17", "")
    assert (t.agent_type, t.agent_count, t.motion, t.pre, t.keyframes, t.base_post, t.hold) == (
        "manipulator", 1, MotionKind.FREE, (), (), (), False,
    )  # fmt: skip
    assert p.scene.obstacles == () and p.scene.allowed_contacts == frozenset()
    assert p.object("ball").grasps[0].arm is None


def test_still_task_with_base_post_and_arm_grasp() -> None:
    """A still task keeps its base goals; a grasp may be restricted to one arm."""
    raw = minimal()
    raw["objects"][0]["grasps"][0]["arm"] = "right"
    raw["tasks"][0] |= {"motion": "still", "pre": [[1, 0, 1.2, 0, 0, 0]], "base_post": [[0.5, 0, 0.1]]}
    p = problem_from_dict(raw)
    assert p.network.task("lift").base_post == ((0.5, 0.0, 0.1),)
    assert p.object("ball").grasps_for(Agent.LEFT) == ()
    assert p.object("ball").grasps[0].arm is Agent.RIGHT


def test_exponent_numbers_are_numbers() -> None:
    """YAML numbers such as 1e-3 (no dot) are read as numbers, not strings."""
    text = yaml.safe_dump(minimal()).replace("radius: 0.05", "radius: 5e-2")
    assert load_problem_text(text).object("ball").shape == Sphere(0.05)


def test_paths_are_relative_to_the_problem_file(tmp_path: Path, write_problem: Callable[..., Path]) -> None:
    """An agents file and a mesh are found next to the problem file and stored as absolute paths."""
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "mine.yaml").write_text("name: mine\n")
    facet = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 50 0 0\nvertex 0 50 0\nendloop\nendfacet\n"
    (tmp_path / "part.stl").write_text(f"solid part\n{facet}endsolid part\n")
    raw = minimal(robot="robots/mine.yaml")
    raw["objects"][0]["shape"] = {"type": "mesh", "path": "part.stl", "scale": [0.001, 0.001, 0.001]}
    p = load_problem(write_problem(raw))
    assert p.robot == str((tmp_path / "robots" / "mine.yaml").resolve())
    assert p.object("ball").shape == Mesh(str((tmp_path / "part.stl").resolve()), (0.001, 0.001, 0.001))


def test_json_reads_like_yaml(fig2_path: Path, tmp_path: Path) -> None:
    """The same problem written as JSON loads to the same Problem."""
    p = load_problem(fig2_path)
    path = tmp_path / "fig2.json"
    path.write_text(json.dumps(dump(p)))
    assert dataclasses.replace(load_problem(path), source=p.source) == p


def test_round_trip(fig2_path: Path) -> None:
    """dump gives plain data that loads back, directly or through YAML text, to an equal Problem."""
    p = load_problem(fig2_path)
    data = dump(p)
    assert json.loads(json.dumps(data)) == data
    assert problem_from_dict(data, p.source) == p
    assert load_problem_text(yaml.safe_dump(data), p.source) == p
    assert dump(problem_from_dict(data, p.source)) == data


def test_round_trip_of_every_feature(tmp_path: Path) -> None:
    """Arm grasps, start joints, still/keyframes/linear tasks and meshes survive dump and load."""
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n")
    raw = minimal(start={"base": [1, 2, 0.5], "left": [0.1] * 7})
    raw["objects"][0]["grasps"].append({"name": "side", "pose": [0, 0.05, 0, 0, 0, 0], "arm": "left"})
    raw["scene"] = {"obstacles": [{"name": "m", "shape": {"type": "mesh", "path": "m.obj"}, "pose": [0] * 6}]}
    lift = raw["tasks"][0]
    raw["tasks"] += [
        lift | {"name": "keep", "motion": "still", "pre": lift["post"], "base_post": [[0, 0, 0]]},
        lift
        | {"name": "via", "motion": "keyframes", "keyframes": [[1, 0, 1.1, 0, 0, 0]], "agents": {"count": 2}},
        lift | {"name": "line", "motion": "linear", "pre": [[1, 0, 1, 0, 0, 0]]},
    ]
    p = problem_from_dict(raw, "features.yaml", base_dir=tmp_path)
    assert problem_from_dict(dump(p), p.source) == p


def test_json_schema_describes_the_format() -> None:
    """The JSON Schema names every top-level key, requires tasks and forbids unknown keys."""
    schema = problem_json_schema()
    assert set(schema["properties"]) == {
        "name", "description", "robot", "mesh_dirs", "start", "defaults", "scene", "objects", "tasks",
        "relations",
        "allowed_contacts",
    }  # fmt: skip
    assert schema["required"] == ["tasks"]
    assert schema["additionalProperties"] is False
    assert json.loads(json.dumps(schema)) == schema
    rel = schema["$defs"]["ImmediacySpec"]
    assert set(rel["properties"]) == {"type", "from", "to"}


def test_start_configuration(robot: Robot) -> None:
    """The start configuration is home with the file's base pose and arm joints."""
    p = problem_from_dict(minimal(start={"base": [1.0, -2.0, 0.5], "right": [0.2] * 7}))
    q = start_configuration(p, robot)
    assert np.allclose(robot.take(q, Agent.BASE), [1.0, -2.0, 0.5])
    assert np.allclose(robot.take(q, Agent.RIGHT), 0.2)
    assert np.allclose(robot.take(q, Agent.LEFT), robot.take(robot.home, Agent.LEFT))


@pytest.mark.parametrize(
    ("start", "field", "message"),
    [
        ({"left": [0.0] * 6}, "start.left", r"robot bmm17 has 7 joints here \(left_joint_1,"),
        (
            {"right": [0.0, 3.0, 0, 0, 0, 0, 0]},
            "start.right[1]",
            "joint right_joint_2 = 3 is outside its limits",
        ),
        ({"base": [150.0, 0.0, 0.0]}, "start.base[0]", "joint base_x = 150 is outside its limits"),
    ],
)
def test_start_that_does_not_fit_the_robot(robot: Robot, start: Raw, field: str, message: str) -> None:
    """A start arm of the wrong length or out of its limits is a ProblemError at that field."""
    p = problem_from_dict(minimal(start=start), "start.yaml")
    with pytest.raises(ProblemError, match=message) as info:
        check_against_robot(p, robot)
    assert info.value.field == field


def test_a_start_yaw_past_pi_fits_a_base_that_turns_without_stop(robot: Robot) -> None:
    """The base's yaw has no stop: a start yaw of 4 rad (past pi) is accepted."""
    check_against_robot(problem_from_dict(minimal(start={"base": [0.0, 0.0, 4.0]}), "start.yaml"), robot)


def test_contacts_may_name_robot_links(robot: Robot) -> None:
    """A contact pair may name a robot link; a name that is no link is a ProblemError with a hint."""
    link = robot.gripper_links[Agent.LEFT][0]
    check_against_robot(problem_from_dict(minimal(allowed_contacts=[["ball", link]])), robot)
    p = problem_from_dict(minimal(allowed_contacts=[["ball", link + "x"]]))
    with pytest.raises(ProblemError, match=f"did you mean '{link}'") as info:
        check_against_robot(p, robot)
    assert info.value.field == "allowed_contacts"
