"""A URDF made ready for the planner: base joints, continuous joints and mesh paths.

The planner wants every joint to be one coordinate. A URDF as shipped may have a
``planar`` or ``floating`` base joint, no base joint at all, ``continuous``
joints, and meshes named by ``package://`` or ``file://`` URIs or by paths
relative to the URDF. :func:`prepare_urdf` rewrites the XML so that

- the base is three joints ``<name>_x``, ``<name>_y`` (prismatic) and
  ``<name>_yaw`` (a full turn), replacing a planar or floating joint, or added
  at the root when the URDF has none;
- a ``continuous`` joint becomes a revolute joint over one full turn
  [-pi, pi] (every position of the joint, no stop; :attr:`PreparedUrdf.wrapping`
  names them);
- every mesh ``filename`` is an absolute path, found in the package
  directories (:func:`package_search_path`).
"""

from __future__ import annotations

import math
import os
import site
import sys
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import unquote, urlparse

from bmmplan.errors import RobotError

PACKAGE_PATH_VARIABLE = "ROS_PACKAGE_PATH"
"""Directories holding ROS packages (or packages themselves), ``:``-separated."""
PREFIX_PATH_VARIABLE = "AMENT_PREFIX_PATH"
"""Install prefixes whose ``share/<package>`` folders are packages, ``:``-separated."""

_XYZ = ("x", "y", "yaw")


@dataclass(frozen=True)
class BaseRewrite:
    """How the base appears in the URDF.

    Attributes:
        joint: the URDF joint to replace (a planar or floating one), or the name
            of the joint to add at the root.
        virtual: True when the joint is added (the URDF has no base joint).
        position_limit: half range of x and y [m] about the origin.
        velocity: velocity limits of x, y [m/s] and yaw [rad/s].
    """

    joint: str
    virtual: bool
    position_limit: float
    velocity: tuple[float, float, float]

    @property
    def joints(self) -> tuple[str, str, str]:
        """The three joints that replace it."""
        return (f"{self.joint}_x", f"{self.joint}_y", f"{self.joint}_yaw")


@dataclass(frozen=True)
class PreparedUrdf:
    """The rewritten URDF.

    Attributes:
        path: the URDF file.
        xml: the URDF text pinocchio reads (meshes as absolute paths).
        wrapping: joints that turn without stop (continuous in the URDF, and the
            yaw of a rewritten base).
        meshes: every mesh file the URDF names, resolved.
    """

    path: Path
    xml: str
    wrapping: tuple[str, ...]
    meshes: tuple[Path, ...]


@dataclass(frozen=True)
class NewFrame:
    """A link added to the URDF, fixed to ``parent`` at ``xyz`` [m], ``rpy`` [rad]."""

    name: str
    parent: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]


def package_search_path(extra: Sequence[Path] = ()) -> tuple[Path, ...]:
    """Where ``package://NAME`` is looked for, in order.

    ``extra`` (the agents file's ``package_dirs``), then every entry of
    ``ROS_PACKAGE_PATH``, then ``share/`` of every prefix in
    ``AMENT_PREFIX_PATH``, of this Python environment and of its ``cmeel.prefix``
    folders (where robot descriptions installed from PyPI, such as
    ``example-robot-data``, live).
    """
    dirs = list(extra)
    dirs += [Path(p) for p in os.environ.get(PACKAGE_PATH_VARIABLE, "").split(os.pathsep) if p]
    prefixes = [Path(p) for p in os.environ.get(PREFIX_PATH_VARIABLE, "").split(os.pathsep) if p]
    prefixes.append(Path(sys.prefix))
    prefixes += [Path(p) / "cmeel.prefix" for p in site.getsitepackages()]
    dirs += [p / "share" for p in prefixes]
    seen: dict[Path, None] = {}
    for d in dirs:
        seen.setdefault(d, None)
    return tuple(seen)


def find_package(name: str, dirs: Sequence[Path]) -> Path | None:
    """The folder of package ``name``: ``DIR/NAME``, or ``DIR`` itself when it is called ``NAME``."""
    for d in dirs:
        if (d / name).is_dir():
            return d / name
        if d.name == name and d.is_dir():
            return d
    return None


def resolve_uri(uri: str, base_dir: Path, dirs: Sequence[Path]) -> Path | None:
    """The file a URDF names: ``package://``, ``file://`` or a path (relative to ``base_dir``)."""
    if uri.startswith("package://"):
        name, _, rest = uri[len("package://") :].partition("/")
        root = find_package(name, dirs)
        return root / rest if root is not None else None
    if uri.startswith("file://"):
        return Path(unquote(urlparse(uri).path))
    return base_dir / uri


def prepare_urdf(
    path: Path,
    base: BaseRewrite | None,
    package_dirs: Sequence[Path] = (),
    frames: Sequence[tuple[str, NewFrame]] = (),
    *,
    source: str = "",
) -> PreparedUrdf:
    """Read a URDF and rewrite it for the planner (see the module docstring).

    Args:
        path: the URDF file.
        base: the base joint to replace or add; None when the base is three URDF joints.
        package_dirs: package directories searched first.
        frames: (agents-file field, frame) for frames to add.
        source: the agents file, for error messages.

    Raises:
        RobotError: the file is unreadable or not URDF, the base joint is missing
            or of a kind that cannot move in x, y, yaw, or a mesh cannot be found.
    """
    try:
        root = ET.fromstring(path.read_text())
    except OSError as exc:
        raise RobotError(f"cannot read URDF: {exc.strerror}", source=str(path)) from None
    except ET.ParseError as exc:
        raise RobotError(f"not valid XML: {exc}", source=str(path)) from None
    if root.tag != "robot":
        raise RobotError(f"expected a <robot> element at the top, found <{root.tag}>", source=str(path))
    wrapping = [j.get("name", "") for j in root.findall("joint") if j.get("type") == "continuous"]
    for joint in root.findall("joint"):
        if joint.get("type") == "continuous":
            _full_turn(joint)
    if base is not None:
        _rewrite_base(root, base, str(path), source)
        wrapping.append(base.joints[2])
    for field, frame in frames:
        _add_frame(root, frame, field, source)
    meshes = _resolve_meshes(root, path, package_search_path(package_dirs))
    return PreparedUrdf(path, ET.tostring(root, encoding="unicode"), tuple(wrapping), meshes)


def _full_turn(joint: ET.Element) -> None:
    joint.set("type", "revolute")
    limit = joint.find("limit")
    if limit is None:
        limit = ET.SubElement(joint, "limit", {"effort": "0", "velocity": "0"})
    limit.set("lower", repr(-math.pi))
    limit.set("upper", repr(math.pi))


def _rewrite_base(root: ET.Element, base: BaseRewrite, urdf: str, source: str) -> None:
    joints = {j.get("name"): j for j in root.findall("joint")}
    if base.virtual:
        if base.joint in joints:
            raise RobotError(
                f"the URDF already has a joint {base.joint!r}; name it without 'virtual: true', "
                "or pick a new name for the joint added at the root",
                source=source,
                field="base.joint",
            )
        children = {j.find("child").get("link") for j in joints.values() if j.find("child") is not None}  # type: ignore[union-attr]
        roots = [link.get("name", "") for link in root.findall("link") if link.get("name") not in children]
        if len(roots) != 1:
            raise RobotError(f"expected one root link, found {roots}", source=urdf)
        parent, child, origin = f"{base.joint}_world", roots[0], None
        ET.SubElement(root, "link", {"name": parent})
    else:
        old = joints.get(base.joint)
        if old is None:
            known = ", ".join(str(n) for n, j in joints.items() if j.get("type") in ("planar", "floating"))
            raise RobotError(
                f"no joint {base.joint!r} in the URDF; planar and floating joints: {known or 'none'}",
                source=source,
                field="base.joint",
            )
        kind = old.get("type")
        if kind not in ("planar", "floating"):
            raise RobotError(
                f"joint {base.joint!r} is {kind}: 'base.joint' names a planar or floating joint "
                "(moving in x, y and yaw); give three joints as 'base.joints' instead",
                source=source,
                field="base.joint",
            )
        axis = old.find("axis")
        if kind == "planar" and axis is not None and _floats(axis.get("xyz", "0 0 1"))[:2] != [0.0, 0.0]:
            raise RobotError(
                f"planar joint {base.joint!r} has normal {axis.get('xyz')}: the base must move "
                "in the x-y plane (normal 0 0 1)",
                source=source,
                field="base.joint",
            )
        parent = old.find("parent").get("link", "")  # type: ignore[union-attr]
        child = old.find("child").get("link", "")  # type: ignore[union-attr]
        origin = old.find("origin")
        root.remove(old)
    _add_base_chain(root, base, parent, child, origin)


def _add_base_chain(
    root: ET.Element, base: BaseRewrite, parent: str, child: str, origin: ET.Element | None
) -> None:
    links = [parent, f"{base.joints[0]}_link", f"{base.joints[1]}_link", child]
    axes = ("1 0 0", "0 1 0", "0 0 1")
    for k, name in enumerate(base.joints):
        if k < 2:
            ET.SubElement(root, "link", {"name": links[k + 1]})
        joint = ET.SubElement(root, "joint", {"name": name, "type": "prismatic" if k < 2 else "revolute"})
        if k == 0 and origin is not None:
            joint.append(origin)
        ET.SubElement(joint, "parent", {"link": links[k]})
        ET.SubElement(joint, "child", {"link": links[k + 1]})
        ET.SubElement(joint, "axis", {"xyz": axes[k]})
        lim = base.position_limit if k < 2 else math.pi
        ET.SubElement(
            joint,
            "limit",
            {"lower": repr(-lim), "upper": repr(lim), "velocity": repr(base.velocity[k]), "effort": "0"},
        )


def _add_frame(root: ET.Element, frame: NewFrame, field: str, source: str) -> None:
    links = [link.get("name", "") for link in root.findall("link")]
    if frame.name in links or frame.name in {j.get("name") for j in root.findall("joint")}:
        raise RobotError(f"the URDF already has a frame {frame.name!r}", source=source, field=f"{field}.name")
    if frame.parent not in links:
        raise RobotError(f"no link {frame.parent!r} in the URDF", source=source, field=f"{field}.parent")
    ET.SubElement(root, "link", {"name": frame.name})
    joint = ET.SubElement(root, "joint", {"name": f"{frame.name}_joint", "type": "fixed"})
    xyz, rpy = (" ".join(repr(float(v)) for v in vec) for vec in (frame.xyz, frame.rpy))
    ET.SubElement(joint, "origin", {"xyz": xyz, "rpy": rpy})
    ET.SubElement(joint, "parent", {"link": frame.parent})
    ET.SubElement(joint, "child", {"link": frame.name})


def _floats(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split()]
    except ValueError:
        return []


def _resolve_meshes(root: ET.Element, path: Path, dirs: Sequence[Path]) -> tuple[Path, ...]:
    found: list[Path] = []
    for link in root.findall("link"):
        for kind in ("visual", "collision"):
            for k, element in enumerate(link.findall(kind)):
                mesh = element.find("geometry/mesh")
                if mesh is None:
                    continue
                uri = mesh.get("filename", "")
                file = resolve_uri(uri, path.parent, dirs)
                if file is None or not file.is_file():
                    why = (
                        f"no package {uri[10:].split('/')[0]!r} in {', '.join(map(str, dirs))}"
                        if file is None
                        else f"no file {file}"
                    )
                    raise RobotError(
                        f"mesh {uri!r} not found ({why}); give the folder that holds the package "
                        f"in the agents file's 'package_dirs' or in {PACKAGE_PATH_VARIABLE}",
                        source=str(path),
                        field=f"link {link.get('name')!r} {kind}[{k}]",
                    )
                mesh.set("filename", str(file.resolve()))
                found.append(file.resolve())
    return tuple(dict.fromkeys(found))
