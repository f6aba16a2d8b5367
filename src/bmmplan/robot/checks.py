"""What an agents description must mean for its URDF, checked when the robot loads.

Each check raises :class:`~bmmplan.errors.RobotError` naming the agents file, the
field and the cause: base joints that cannot move the base in x, y and yaw, a
joint named by two agents, gripper links that are not links, an end-effector
frame that is not carried by its arm's joints.
"""

from __future__ import annotations

import difflib

import numpy as np
import pinocchio as pin

from bmmplan.errors import RobotError
from bmmplan.robot.description import AgentsSpec
from bmmplan.robot.urdf import BaseRewrite, NewFrame

_BASE_KINDS = (
    ("P", 0, "a translation along x"),
    ("P", 1, "a translation along y"),
    ("R", 2, "a rotation about z"),
)


def base_rewrite(spec: AgentsSpec) -> BaseRewrite | None:
    """The planar base joint to replace or add, or None when the base is three URDF joints."""
    b = spec.base
    if b.joint is None:
        return None
    return BaseRewrite(b.joint, b.virtual, b.position_limit, b.velocity_limits)


def added_frames(spec: AgentsSpec) -> list[tuple[str, NewFrame]]:
    """The frames the agents file adds to the URDF, with their fields."""
    out = []
    for side, arm in (("left", spec.left), ("right", spec.right)):
        f = arm.ee_frame
        if not isinstance(f, str):
            out.append((f"{side}.ee_frame", NewFrame(f.name, f.parent, f.xyz, f.rpy)))
    return out


def check_one_dof(model: pin.Model, urdf: str) -> None:
    """Every joint left after the rewrite is one coordinate.

    Raises:
        RobotError: a planar, floating, spherical or other multi-coordinate joint that is not the base.
    """
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if joint.nq != 1 or joint.nv != 1:
            raise RobotError(
                f"joint {model.names[j]!r} is a {joint.shortname().removeprefix('JointModel')} joint with "
                f"{joint.nv} degrees of freedom; only the base may have several: name it as 'base.joint' "
                "in the agents file if it is the base (planar or floating)",
                source=urdf,
            )


def _axis(joint: pin.JointModel) -> tuple[str, np.ndarray] | None:
    """('P' or 'R', unit axis in the joint frame), or None for other kinds."""
    name = joint.shortname().removeprefix("JointModel")
    kind = name[0]
    if name in ("PX", "PY", "PZ", "RX", "RY", "RZ"):
        axis = np.zeros(3)
        axis["XYZ".index(name[1])] = 1.0
        return kind, axis
    if name in ("PrismaticUnaligned", "RevoluteUnaligned"):
        return kind, np.asarray(joint.axis, dtype=float)
    return None


def check_base(model: pin.Model, joints: tuple[str, str, str], source: str) -> None:
    """The base joints are a translation along x, one along y and a rotation about z.

    Raises:
        RobotError: naming ``base.joints[k]`` and what that joint is.
    """
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    for k, (name, (kind, column, wanted)) in enumerate(zip(joints, _BASE_KINDS, strict=True)):
        j = model.getJointId(name)
        found = _axis(model.joints[j])
        if found is not None:
            world = data.oMi[j].rotation @ found[1]
            if found[0] == kind and abs(abs(world[column]) - 1.0) < 1e-6:
                continue
            what = "prismatic" if found[0] == "P" else "revolute"
            axis = " ".join(f"{v:g}" for v in np.round(world, 6))
            desc = f"a {what} joint along ({axis}) in the world"
        else:
            desc = f"a {model.joints[j].shortname().removeprefix('JointModel')} joint"
        raise RobotError(
            f"{name!r} is {desc}, expected {wanted}: the base's joints are a translation along x, "
            "one along y and a rotation about z, in that order",
            source=source,
            field=f"base.joints[{k}]",
        )


def check_agents(model: pin.Model, spec: AgentsSpec, base_joints: tuple[str, str, str], source: str) -> None:
    """Every check of this module, in the order a reader would fix them.

    Raises:
        RobotError: the first problem found.
    """
    owner: dict[str, str] = {}
    for agent, joints in (("base", base_joints), ("left", spec.left.joints), ("right", spec.right.joints)):
        for k, name in enumerate(joints):
            if name in owner:
                field = "base.joint" if agent == "base" and spec.base.joint else f"{agent}.joints[{k}]"
                raise RobotError(
                    f"joint {name!r} is named by two agents, {owner[name]} and {agent}; a joint belongs to one",
                    source=source,
                    field=field,
                )
            owner[name] = agent
    check_base(model, base_joints, source)
    for side, arm in (("left", spec.left), ("right", spec.right)):
        links = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
        for k, link in enumerate(arm.gripper_links):
            if link not in links:
                close = difflib.get_close_matches(link, links, n=3)
                hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
                raise RobotError(
                    f"no link {link!r} in the URDF{hint}", source=source, field=f"{side}.gripper_links[{k}]"
                )
        _check_chain(model, side, arm.joints, arm.ee_name, arm.mount_frame, source)


def _check_chain(
    model: pin.Model, side: str, joints: tuple[str, ...], ee: str, mount: str, source: str
) -> None:
    for field, frame in (("ee_frame", ee), ("mount_frame", mount)):
        if not model.existFrame(frame):
            raise RobotError(
                f"unknown frame {frame!r} (not a link or joint of the URDF)",
                source=source,
                field=f"{side}.{field}",
            )
    ids = [model.getJointId(n) for n in joints]
    ee_joint = model.frames[model.getFrameId(ee)].parentJoint
    support = list(model.supports[ee_joint])
    off = [n for n, j in zip(joints, ids, strict=True) if j not in support]
    if off:
        raise RobotError(
            f"end-effector frame {ee!r} is not moved by the arm's joint(s) {', '.join(map(repr, off))}: "
            "it must be a frame after the arm's last joint",
            source=source,
            field=f"{side}.ee_frame",
        )
    if [j for j in support if j in ids] != ids:
        raise RobotError(
            "the arm's joints are not listed in their order from the mount to the end effector "
            f"({', '.join(model.names[j] for j in support if j in ids)})",
            source=source,
            field=f"{side}.joints",
        )
    mount_joint = model.frames[model.getFrameId(mount)].parentJoint
    if mount_joint in ids or mount_joint not in support:
        raise RobotError(
            f"mount frame {mount!r} is not fixed before the arm's first joint {joints[0]!r}",
            source=source,
            field=f"{side}.mount_frame",
        )
