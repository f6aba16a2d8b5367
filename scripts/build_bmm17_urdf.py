"""Write the built-in robot ``bmm17`` as URDF.

The robot is a holonomic base (x, y, yaw) carrying a torso with two KUKA LBR
iiwa 7 R800 arms. The arm kinematics follow the public standard DH table
(d = 0.34, 0, 0.40, 0, 0.40, 0, 0.126 m; alpha = -pi/2, pi/2, pi/2, -pi/2,
-pi/2, pi/2, 0; a = 0). Each URDF link frame of an arm is the DH frame right
after its joint rotation, so the flange pose equals the product of the DH
transforms exactly.

Run ``python scripts/build_bmm17_urdf.py`` to regenerate
``src/bmmplan/robot/data/bmm17.urdf``; the output is deterministic.
"""

from __future__ import annotations

import math
from pathlib import Path

OUT = Path(__file__).resolve().parents[1] / "src" / "bmmplan" / "robot" / "data" / "bmm17.urdf"

HALF_PI = math.pi / 2
DH_ALPHA = (-HALF_PI, HALF_PI, HALF_PI, -HALF_PI, -HALF_PI, HALF_PI, 0.0)
DH_D = (0.34, 0.0, 0.40, 0.0, 0.40, 0.0, 0.126)
LIMIT_DEG = (170, 120, 170, 120, 170, 120, 175)
VELOCITY_DEG = (98, 98, 100, 130, 140, 180, 180)
EFFORT = (176, 176, 110, 110, 110, 40, 40)

# Arm mounting flanges on the torso top (0.9 m above the floor), in the torso
# frame: 0.25 m apart and tilted 45 deg outward, which puts the shoulders
# (joint 2) 1.14 m high and 0.73 m apart.
MOUNT_XYZ = {"left": (0.10, 0.125, 0.50), "right": (0.10, -0.125, 0.50)}
MOUNT_ROLL = {"left": -math.pi / 4, "right": math.pi / 4}

GREY = "0.75 0.75 0.78 1"
ORANGE = "0.95 0.45 0.10 1"
DARK = "0.25 0.25 0.28 1"


def f(x: float) -> str:
    """Format a number with full precision and no negative zero."""
    return repr(0.0 if x == 0 else float(x))


def shape_xml(kind: str, dims: tuple[float, ...]) -> str:
    if kind == "box":
        return f'<box size="{" ".join(f(d) for d in dims)}"/>'
    if kind == "cylinder":
        return f'<cylinder radius="{f(dims[0])}" length="{f(dims[1])}"/>'
    return f'<sphere radius="{f(dims[0])}"/>'


def body(
    kind: str, dims: tuple[float, ...], xyz: tuple[float, ...], rpy: tuple[float, ...], rgba: str
) -> str:
    origin = f'<origin xyz="{" ".join(f(v) for v in xyz)}" rpy="{" ".join(f(v) for v in rpy)}"/>'
    geom = f"<geometry>{shape_xml(kind, dims)}</geometry>"
    return (
        f'    <visual>{origin}{geom}<material name="c{rgba.replace(" ", "_")}">'
        f'<color rgba="{rgba}"/></material></visual>\n'
        f"    <collision>{origin}{geom}</collision>\n"
    )


def link(name: str, bodies: list[str], mass: float = 1.0) -> str:
    inertia = (
        f'    <inertial><mass value="{f(mass)}"/>'
        '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>\n'
    )
    return f'  <link name="{name}">\n{inertia}{"".join(bodies)}  </link>\n'


def joint(
    name: str,
    kind: str,
    parent: str,
    child: str,
    xyz: tuple[float, ...] = (0, 0, 0),
    rpy: tuple[float, ...] = (0, 0, 0),
    axis: tuple[float, ...] = (0, 0, 1),
    limit: tuple[float, float, float, float] | None = None,
) -> str:
    out = f'  <joint name="{name}" type="{kind}">\n'
    out += f'    <parent link="{parent}"/><child link="{child}"/>\n'
    out += f'    <origin xyz="{" ".join(f(v) for v in xyz)}" rpy="{" ".join(f(v) for v in rpy)}"/>\n'
    if kind != "fixed":
        out += f'    <axis xyz="{" ".join(f(v) for v in axis)}"/>\n'
    if limit is not None:
        lo, hi, vel, eff = limit
        out += f'    <limit lower="{f(lo)}" upper="{f(hi)}" velocity="{f(vel)}" effort="{f(eff)}"/>\n'
    return out + "  </joint>\n"


def arm(side: str) -> str:
    """One iiwa 7 R800 with a parallel gripper, mounted on the torso."""
    out = joint(
        f"{side}_mount",
        "fixed",
        "torso",
        f"{side}_link_0",
        xyz=MOUNT_XYZ[side],
        rpy=(MOUNT_ROLL[side], 0.0, 0.0),
    )
    out += link(f"{side}_link_0", [body("cylinder", (0.07, 0.10), (0, 0, 0.05), (0, 0, 0), GREY)])
    # Geometry per DH link frame: joint spheres at the shoulder, elbow and wrist,
    # cylinders for the segments between them (kept short of the spheres so that
    # joints 2, 4 and 6 reach their limits without self-contact), a thin flange.
    seg = {
        1: [body("cylinder", (0.07, 0.12), (0, 0, 0.16), (0, 0, 0), GREY)],
        2: [body("sphere", (0.09,), (0, 0, 0), (0, 0, 0), ORANGE)],
        3: [body("cylinder", (0.065, 0.18), (0, 0, 0.21), (0, 0, 0), GREY)],
        4: [body("sphere", (0.085,), (0, 0, 0), (0, 0, 0), ORANGE)],
        5: [body("cylinder", (0.06, 0.18), (0, 0, 0.20), (0, 0, 0), GREY)],
        6: [body("sphere", (0.075,), (0, 0, 0), (0, 0, 0), ORANGE)],
        7: [body("cylinder", (0.045, 0.04), (0, 0, 0.106), (0, 0, 0), DARK)],
    }
    parent = f"{side}_link_0"
    fixed_xyz: tuple[float, ...] = (0, 0, 0)
    fixed_rpy: tuple[float, ...] = (0, 0, 0)
    for i in range(7):
        lim = math.radians(LIMIT_DEG[i])
        out += joint(
            f"{side}_joint_{i + 1}",
            "revolute",
            parent,
            f"{side}_link_{i + 1}",
            xyz=fixed_xyz,
            rpy=fixed_rpy,
            limit=(-lim, lim, math.radians(VELOCITY_DEG[i]), EFFORT[i]),
        )
        out += link(f"{side}_link_{i + 1}", seg[i + 1])
        parent = f"{side}_link_{i + 1}"
        fixed_xyz = (0, 0, DH_D[i])
        fixed_rpy = (DH_ALPHA[i], 0, 0)
    out += joint(f"{side}_flange", "fixed", parent, f"{side}_gripper", xyz=fixed_xyz, rpy=fixed_rpy)
    out += link(
        f"{side}_gripper",
        [
            body("box", (0.06, 0.16, 0.04), (0, 0, 0.02), (0, 0, 0), DARK),
            body("box", (0.02, 0.02, 0.06), (0, 0.055, 0.07), (0, 0, 0), DARK),
            body("box", (0.02, 0.02, 0.06), (0, -0.055, 0.07), (0, 0, 0), DARK),
        ],
        mass=0.5,
    )
    out += joint(f"{side}_grasp", "fixed", f"{side}_gripper", f"{side}_ee", xyz=(0, 0, 0.08))
    out += f'  <link name="{side}_ee"/>\n'
    return out


def urdf() -> str:
    out = '<?xml version="1.0"?>\n'
    out += "<!-- bmm17: holonomic base + two KUKA LBR iiwa 7 R800 arms. "
    out += "Generated by scripts/build_bmm17_urdf.py; do not edit by hand. -->\n"
    out += '<robot name="bmm17">\n'
    out += '  <link name="world"/>\n'
    out += joint(
        "base_x", "prismatic", "world", "base_x_link", axis=(1, 0, 0), limit=(-100.0, 100.0, 1.0, 1000.0)
    )
    out += '  <link name="base_x_link"/>\n'
    out += joint(
        "base_y",
        "prismatic",
        "base_x_link",
        "base_y_link",
        axis=(0, 1, 0),
        limit=(-100.0, 100.0, 1.0, 1000.0),
    )
    out += '  <link name="base_y_link"/>\n'
    out += joint(
        "base_yaw",
        "revolute",
        "base_y_link",
        "base_link",
        axis=(0, 0, 1),
        limit=(-math.pi, math.pi, 1.0, 1000.0),
    )
    out += link("base_link", [body("box", (0.8, 0.6, 0.4), (0, 0, 0.2), (0, 0, 0), DARK)], 80.0)
    out += joint("torso_fixed", "fixed", "base_link", "torso", xyz=(0, 0, 0.4))
    out += link("torso", [body("box", (0.30, 0.36, 0.50), (-0.05, 0, 0.25), (0, 0, 0), GREY)], 20.0)
    out += arm("left")
    out += arm("right")
    return out + "</robot>\n"


if __name__ == "__main__":
    OUT.write_text(urdf())
    print(f"wrote {OUT}")
