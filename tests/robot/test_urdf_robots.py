"""Robots as shipped: planar, floating or no base joint, continuous joints, mesh URIs."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from bmmplan.errors import RobotError
from bmmplan.motion.p2p import P2PSettings, plan_p2p
from bmmplan.robot.agents import Agent
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import ArmIK
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Scene
from bmmplan.robot.urdf import PACKAGE_PATH_VARIABLE

Variant = Callable[..., Path]


def _same_kinematics(a: Robot, b: Robot) -> None:
    """Same end-effector poses for the same base and arm values (random configurations)."""
    rng = np.random.default_rng(1)
    for _ in range(20):
        qa = a.random_configuration(rng)
        qb = b.join({agent: a.take(qa, agent) for agent in Agent})
        for arm in (Agent.LEFT, Agent.RIGHT):
            assert np.allclose(a.ee_pose(qa, arm).homogeneous, b.ee_pose(qb, arm).homogeneous, atol=1e-9)


@pytest.mark.parametrize("base", ["planar", "floating", "none"])
def test_planar_floating_or_no_base_joint_moves_like_three_joints(
    robot: Robot, variant: Variant, base: str
) -> None:
    """The base joint becomes mobile_x, mobile_y, mobile_yaw, with the same kinematics as bmm17's."""
    rob = Robot.load(variant(base=base))
    assert rob.base_joints == ("mobile_x", "mobile_y", "mobile_yaw")
    assert [rob.joint_names[i] for i in rob.indices(Agent.BASE)] == list(rob.base_joints)
    assert rob.nq == robot.nq
    lim = rob.limits()
    assert lim["mobile_x"].upper == pytest.approx(100.0)
    assert lim["mobile_yaw"].lower == pytest.approx(-math.pi)
    assert rob.wrapping[rob.index_of("mobile_yaw")]
    _same_kinematics(robot, rob)


def test_continuous_joints_turn_a_full_circle(robot: Robot, variant: Variant) -> None:
    """A continuous joint is a full turn [-pi, pi] (no stop), keeps its velocity limit and its IK."""
    rob = Robot.load(variant(continuous=("left_joint_7", "right_joint_7")))
    i = rob.index_of("left_joint_7")
    assert rob.wrapping[i] and not rob.wrapping[rob.index_of("left_joint_6")]
    assert (rob.lower[i], rob.upper[i]) == (pytest.approx(-math.pi), pytest.approx(math.pi))
    assert rob.velocity_limit[i] == pytest.approx(robot.velocity_limit[robot.index_of("left_joint_7")])
    _same_kinematics(robot, rob)
    ik = ArmIK(rob, Agent.LEFT)
    q = rob.put(rob.home, Agent.LEFT, [0.3, 0.5, 0.1, -1.2, 0.2, 0.8, 3.0])
    assert len(ik.solve_all(rob.home, rob.ee_pose(q, Agent.LEFT))) > 0


@pytest.mark.parametrize("form", ["package_dirs", "env", "relative", "file"])
def test_mesh_uris_are_found(
    tmp_path: Path, variant: Variant, monkeypatch: pytest.MonkeyPatch, form: str
) -> None:
    """package:// (the agents file's package_dirs or ROS_PACKAGE_PATH), file:// and relative meshes load."""
    uri = {
        "package_dirs": "package://demo_meshes/meshes/tetra.stl",
        "env": "package://demo_meshes/meshes/tetra.stl",
        "relative": "pkgs/demo_meshes/meshes/tetra.stl",
        "file": f"file://{tmp_path}/pkgs/demo_meshes/meshes/tetra.stl",
    }[form]
    path = variant(mesh_uri=uri)
    if form == "package_dirs":
        path.write_text(path.read_text() + "package_dirs: [pkgs]\n")
    if form == "env":
        monkeypatch.setenv(PACKAGE_PATH_VARIABLE, str(tmp_path / "pkgs"))
    rob = Robot.load(path)
    assert rob.urdf.meshes == ((tmp_path / "pkgs/demo_meshes/meshes/tetra.stl").resolve(),)
    assert CollisionChecker(rob).is_valid(rob.home)


@pytest.mark.parametrize(
    ("uri", "cause"),
    [
        ("package://nowhere/meshes/tetra.stl", "no package 'nowhere'"),
        ("meshes/missing.stl", "no file"),
    ],
)
def test_missing_mesh_names_the_link_and_the_uri(variant: Variant, uri: str, cause: str) -> None:
    """A mesh that cannot be found is a RobotError naming the URDF, the link, the URI and why."""
    with pytest.raises(RobotError, match=cause) as info:
        Robot.load(variant(mesh_uri=uri))
    assert info.value.source.endswith("robot.urdf")
    assert "link 'torso' collision[1]" in info.value.field
    assert uri in str(info.value)


def test_a_continuous_arm_joint_turns_the_short_way(variant: Variant) -> None:
    """A URDF continuous joint (left_joint_7 of a bmm17 variant) from 3.0 to -3.0 turns 0.28 rad."""
    rob = Robot.load(variant(continuous=("left_joint_7", "right_joint_7")))
    j = rob.index_of("left_joint_7")
    q0, q1 = rob.home.copy(), rob.home.copy()
    q0[j], q1[j] = 3.0, -3.0
    res = plan_p2p(
        rob,
        CollisionChecker(rob, Scene()),
        q0,
        q1,
        rob.agent_set_by_name("left"),
        P2PSettings(time_per_agent=2.0),
    )
    assert res.ok, res.message
    assert float(np.abs(np.diff(res.path[:, j])).sum()) == pytest.approx(2 * math.pi - 6.0)
