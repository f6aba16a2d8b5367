"""The bmm17 model: kinematics against the DH table, limits, agents, bad descriptions."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from bmmplan.errors import RobotError
from bmmplan.robot.agents import AGENT_SET_ORDER, Agent, parse_agent_set
from bmmplan.robot.robot import Robot

ALPHA = [-math.pi / 2, math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, math.pi / 2, 0.0]
D = [0.34, 0.0, 0.40, 0.0, 0.40, 0.0, 0.126]


def dh_flange(theta: np.ndarray) -> np.ndarray:
    """Standard DH product Rz(theta) Tz(d) Tx(a) Rx(alpha) for the iiwa 7 R800."""
    out = np.eye(4)
    for t, d, al in zip(theta, D, ALPHA, strict=True):
        ct, st, ca, sa = math.cos(t), math.sin(t), math.cos(al), math.sin(al)
        out = out @ np.array(
            [[ct, -st * ca, st * sa, 0], [st, ct * ca, -ct * sa, 0], [0, sa, ca, d], [0, 0, 0, 1]]
        )
    return out


@pytest.mark.parametrize("arm", [Agent.LEFT, Agent.RIGHT])
def test_arm_fk_matches_dh_table(robot: Robot, arm: Agent) -> None:
    """The flange pose relative to the arm mount equals the DH product to 1e-9."""
    rng = np.random.default_rng(7)
    for _ in range(200):
        q = robot.random_configuration(rng)
        mount = robot.mount_pose(q, arm)
        flange = robot.frame_pose(q, f"{arm.value}_gripper")
        rel = (mount.inverse() * flange).homogeneous
        assert np.allclose(rel, dh_flange(robot.take(q, arm)), atol=1e-9)


def test_ee_is_on_the_flange_axis(robot: Robot) -> None:
    """The grasp point sits 0.08 m along the flange z axis, same orientation."""
    q = robot.home
    flange = robot.frame_pose(q, "left_gripper")
    ee = robot.ee_pose(q, Agent.LEFT)
    assert np.allclose(flange.inverse().act(ee.translation), [0, 0, 0.08], atol=1e-12)
    assert np.allclose(flange.rotation, ee.rotation, atol=1e-12)


def test_limits_as_stated(robot: Robot) -> None:
    """Position and velocity limits follow the iiwa 7 R800 data sheet; base limits are the documented defaults."""
    pos = [170, 120, 170, 120, 170, 120, 175]
    vel = [98, 98, 100, 130, 140, 180, 180]
    lim = robot.limits()
    for side in ("left", "right"):
        for k in range(7):
            jl = lim[f"{side}_joint_{k + 1}"]
            assert jl.upper == pytest.approx(math.radians(pos[k]))
            assert jl.lower == pytest.approx(-math.radians(pos[k]))
            assert jl.velocity == pytest.approx(math.radians(vel[k]))
            assert jl.acceleration == pytest.approx(4.0)
    assert lim["base_x"].velocity == pytest.approx(1.0)
    assert lim["base_yaw"].velocity == pytest.approx(1.0)
    assert lim["base_x"].acceleration == pytest.approx(0.5)


def test_agent_sets_in_dof_order(robot: Robot) -> None:
    """The six agent sets come in the fixed order with 7, 7, 10, 10, 14, 17 DOF."""
    assert [s.name for s in robot.agent_sets] == [
        "left",
        "right",
        "left+base",
        "right+base",
        "left+right",
        "left+right+base",
    ]
    assert [s.dof for s in robot.agent_sets] == [7, 7, 10, 10, 14, 17]
    assert [s.agents for s in robot.agent_sets] == list(AGENT_SET_ORDER)
    full = robot.agent_set_by_name("left+right+base")
    assert full.indices == tuple(range(17))


def test_take_put_round_trip(robot: Robot) -> None:
    """Taking an agent set's joints and putting them back gives the same vector; others stay."""
    rng = np.random.default_rng(3)
    q = robot.random_configuration(rng)
    s = robot.agent_set_by_name("right+base")
    piece = robot.take(q, s)
    assert piece.shape == (10,)
    q2 = robot.put(robot.home, s, piece)
    assert np.allclose(robot.take(q2, s), piece)
    assert np.allclose(robot.take(q2, Agent.LEFT), robot.take(robot.home, Agent.LEFT))
    assert np.allclose(robot.join(robot.split(q)), q)


def test_jacobian_matches_finite_differences(robot: Robot) -> None:
    """The end-effector Jacobian's linear part equals a finite difference of FK."""
    rng = np.random.default_rng(5)
    q = robot.random_configuration(rng)
    jac = robot.ee_jacobian(q, Agent.RIGHT)
    eps = 1e-6
    for i in range(robot.nq):
        dq = np.zeros(robot.nq)
        dq[i] = eps
        fd = (
            robot.ee_pose(q + dq, Agent.RIGHT).translation - robot.ee_pose(q - dq, Agent.RIGHT).translation
        ) / (2 * eps)
        assert np.allclose(jac[:3, i], fd, atol=1e-6)


def test_parse_agent_set() -> None:
    """Agent-set names parse in any order; unknown names list the valid ones."""
    assert parse_agent_set("base+left") == frozenset({Agent.LEFT, Agent.BASE})
    with pytest.raises(ValueError, match="known agents"):
        parse_agent_set("left+torso")
    with pytest.raises(ValueError, match="valid sets"):
        parse_agent_set("base")


def _copy_robot(tmp_path: Path, robot: Robot) -> Path:
    data = robot.urdf_path.parent
    for f in data.iterdir():
        shutil.copy(f, tmp_path / f.name)
    return tmp_path / "bmm17.yaml"


def test_unknown_joint_is_named(tmp_path: Path, robot: Robot) -> None:
    """An agents YAML naming a joint the URDF lacks raises RobotError with the field path."""
    path = _copy_robot(tmp_path, robot)
    path.write_text(path.read_text().replace("left_joint_3, left_joint_4", "left_joint_3, left_elbow"))
    with pytest.raises(RobotError, match=r"left\.joints\[3\].*unknown joint 'left_elbow'") as info:
        Robot.load(path)
    assert info.value.field == "left.joints[3]"


def test_missing_frame_is_named(tmp_path: Path, robot: Robot) -> None:
    """An end-effector frame that does not exist raises RobotError naming right.ee_frame."""
    path = _copy_robot(tmp_path, robot)
    path.write_text(path.read_text().replace("ee_frame: right_ee", "ee_frame: right_tcp"))
    with pytest.raises(RobotError, match="right_tcp") as info:
        Robot.load(path)
    assert info.value.field == "right.ee_frame"


def test_missing_field_is_named(tmp_path: Path, robot: Robot) -> None:
    """A description without an arm's ee_frame is rejected with that field's path."""
    path = _copy_robot(tmp_path, robot)
    path.write_text(path.read_text().replace("  ee_frame: left_ee\n", ""))
    with pytest.raises(RobotError) as info:
        Robot.load(path)
    assert info.value.field == "left.ee_frame"


def test_unknown_builtin_lists_alternatives() -> None:
    """Asking for an unknown built-in robot lists the built-in names."""
    with pytest.raises(RobotError, match="bmm17"):
        Robot.builtin("pr2")
