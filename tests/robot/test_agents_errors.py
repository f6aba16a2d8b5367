"""Mistakes in an agents description: each names the file, the field and the cause."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from bmmplan.errors import RobotError
from bmmplan.robot.robot import Robot

Edit = Callable[[Callable[[dict[str, Any]], None]], Path]


def _error(path: Path) -> RobotError:
    with pytest.raises(RobotError) as info:
        Robot.load(path)
    assert info.value.source == str(path)
    return info.value


def test_unknown_key_suggests_the_close_one(edited: Edit) -> None:
    """ee_link for ee_frame: 'unknown key' with the suggestion, not 'Field required'."""

    def change(spec: dict[str, Any]) -> None:
        spec["left"]["ee_link"] = spec["left"].pop("ee_frame")

    err = _error(edited(change))
    assert err.field == "left.ee_link"
    assert "unknown key 'ee_link'; did you mean 'ee_frame'?" in str(err)


def test_unknown_top_level_key(edited: Edit) -> None:
    """A misspelt top-level key is named with its nearest known key."""
    err = _error(edited(lambda spec: spec.update(disabled_colisions="x.yaml")))
    assert err.field == "disabled_colisions" and "did you mean 'disabled_collisions'" in str(err)


def test_torso_as_yaw_is_rejected(edited: Edit) -> None:
    """A prismatic joint named as the base's yaw: the joint, what it is and what is expected."""

    def change(spec: dict[str, Any]) -> None:
        spec["base"]["joints"] = ["base_x", "base_y", "left_joint_1"]
        spec["left"]["joints"] = ["base_yaw", *spec["left"]["joints"][1:]]

    err = _error(edited(change))
    assert err.field == "base.joints[2]"
    assert "expected a rotation about z" in str(err)


def test_swapped_base_translations_are_rejected(edited: Edit) -> None:
    """x and y in the wrong order: base.joints[0] is a translation along y."""
    err = _error(edited(lambda spec: spec["base"].update(joints=["base_y", "base_x", "base_yaw"])))
    assert err.field == "base.joints[0]" and "expected a translation along x" in str(err)


def test_missing_gripper_link_is_named_with_suggestions(edited: Edit) -> None:
    """A misspelt gripper link: the field, the name and the close links."""
    err = _error(edited(lambda spec: spec["right"].update(gripper_links=["right_link_7", "right_griper"])))
    assert err.field == "right.gripper_links[1]"
    assert "'right_griper'" in str(err) and "'right_gripper'" in str(err)


def test_joint_claimed_by_two_agents_is_named(edited: Edit) -> None:
    """The joint and both agents are named."""
    err = _error(edited(lambda spec: spec["right"]["joints"].__setitem__(0, "left_joint_1")))
    assert err.field == "right.joints[0]"
    assert "'left_joint_1' is named by two agents, left and right" in str(err)


def test_ee_frame_off_the_chain(edited: Edit) -> None:
    """An end effector on the other arm: the joints that do not move it are named."""
    err = _error(edited(lambda spec: spec["left"].update(ee_frame="right_ee")))
    assert err.field == "left.ee_frame" and "'left_joint_1'" in str(err)


def test_six_joint_arm_with_ee_past_the_seventh_is_off_the_chain(edited: Edit) -> None:
    """Joints out of order are a chain problem of the arm, named as such."""

    def change(spec: dict[str, Any]) -> None:
        joints = spec["left"]["joints"]
        joints[0], joints[1] = joints[1], joints[0]

    err = _error(edited(change))
    assert err.field == "left.joints" and "not listed in their order" in str(err)


def test_base_joint_that_is_not_planar(variant: Callable[..., Path]) -> None:
    """'base.joint' naming a revolute joint says what it is and what to use instead."""
    spec_path = variant(base="planar")
    spec_path.write_text(spec_path.read_text().replace("joint: mobile", "joint: left_joint_1"))
    err = _error(spec_path)
    assert err.field == "base.joint" and "is revolute" in str(err)


def test_base_needs_one_form(edited: Edit) -> None:
    """Both 'joints' and 'joint' given: one form at a time."""
    err = _error(edited(lambda spec: spec["base"].update(joint="mobile")))
    assert err.field == "base" and "either 'joints'" in str(err)
