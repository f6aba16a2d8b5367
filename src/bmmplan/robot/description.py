"""The agents description: which URDF joints make up the base and each arm.

The format is documented in ``docs/robot-format.md``. Loading validates the YAML
with pydantic and raises :class:`~bmmplan.errors.RobotError` naming the file and
the field path.
"""

from __future__ import annotations

import difflib
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from bmmplan.errors import RobotError
from bmmplan.reading import MESH_LIMIT, PROBLEM_LIMIT, parse_yaml, read_text, size_limit


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class BaseSpec(_Strict):
    """The mobile base: three URDF joints x [m], y [m], yaw [rad], or one planar joint.

    ``joints`` names three URDF joints (a translation along x, one along y, a
    rotation about z); ``joint`` names one URDF ``planar`` or ``floating`` joint,
    or with ``virtual`` the planar joint added at the URDF's root. A planar
    joint becomes ``<joint>_x``, ``<joint>_y``, ``<joint>_yaw`` with
    ``position_limit`` and ``velocity_limits``.
    """

    type: Literal["holonomic"] = "holonomic"
    joints: tuple[str, str, str] | None = None
    joint: str | None = None
    virtual: bool = False
    position_limit: float = Field(100.0, gt=0)
    velocity_limits: tuple[float, float, float] = Field((1.0, 1.0, 1.0))

    @model_validator(mode="after")
    def _one_form(self) -> BaseSpec:
        if (self.joints is None) == (self.joint is None):
            raise ValueError(
                "give either 'joints' (three URDF joints: x, y, yaw) or 'joint' "
                "(a URDF planar or floating joint, or with 'virtual: true' one added at the root)"
            )
        if self.virtual and self.joint is None:
            raise ValueError("'virtual: true' needs 'joint': the name of the planar joint to add")
        if any(v <= 0 for v in self.velocity_limits):
            raise ValueError("velocity limits must be positive")
        return self


class FrameSpec(_Strict):
    """A frame added to the URDF, fixed to a link: e.g. a grasp frame whose z axis
    points out of a gripper that approaches along another axis."""

    name: str
    parent: str
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


class ArmSpec(_Strict):
    """One arm: its joints from shoulder to wrist and its frames."""

    joints: tuple[str, ...] = Field(min_length=1)
    ee_frame: str | FrameSpec
    mount_frame: str
    gripper_links: tuple[str, ...] = ()

    @property
    def ee_name(self) -> str:
        """The end-effector frame's name (a URDF frame, or the one added)."""
        return self.ee_frame if isinstance(self.ee_frame, str) else self.ee_frame.name


class AgentsSpec(_Strict):
    """The whole agents description."""

    name: str
    urdf: str
    base: BaseSpec
    left: ArmSpec
    right: ArmSpec
    acceleration_limits: dict[str, float] = Field(default_factory=lambda: {"default": 4.0})
    home: dict[str, float] = Field(default_factory=dict)
    disabled_collisions: str | None = None
    package_dirs: tuple[str, ...] = ()

    def hash_text(self) -> str:
        """The description as JSON for the model hash; fields at their defaults that older
        descriptions lacked are left out, so that a robot's cached maps stay valid."""
        base = {"joint", "virtual", "position_limit", "velocity_limits"} if self.base.joint is None else set()
        exclude: dict[str, Any] = {"base": base} if base else {}
        if not self.package_dirs:
            exclude["package_dirs"] = True
        return self.model_dump_json(exclude=exclude)


def _field_path(loc: tuple[int | str, ...]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _read_yaml(path: Path, expected: str) -> Any:
    """A robot file's YAML data, read with the bounds and the strict loader of :mod:`bmmplan.reading`."""
    text = read_text(path, expected=expected, limit=size_limit(PROBLEM_LIMIT), error=RobotError)
    return parse_yaml(text, str(path), RobotError)


def load_agents_spec(path: Path) -> AgentsSpec:
    """Read and validate an agents YAML file.

    Raises:
        RobotError: the file is missing, not a regular file, too large, not
            YAML, or a field is wrong.
    """
    raw = _read_yaml(path, "an agents description (.yaml or .yml)")
    if not isinstance(raw, dict):
        raise RobotError("expected a mapping at the top level", source=str(path))
    try:
        return AgentsSpec.model_validate(raw)
    except ValidationError as exc:
        errors = sorted(exc.errors(), key=lambda e: e["type"] != "extra_forbidden")
        err = errors[0]
        loc = tuple(err["loc"])
        message = str(err["msg"]).removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            missing = [
                str(e["loc"][-1])
                for e in errors
                if e["type"] == "missing" and tuple(e["loc"][:-1]) == loc[:-1]
            ]
            message = _unknown_key(loc, missing)
        raise RobotError(message, source=str(path), field=_field_path(loc)) from None


def _unknown_key(loc: tuple[int | str, ...], missing: list[str]) -> str:
    """'unknown key' with the known keys of that place and the closest one (a missing
    required key of the same place first: ``ee_link`` for a missing ``ee_frame``)."""
    model: type[BaseModel] = AgentsSpec
    for part in loc[:-1]:
        if isinstance(part, str) and part in model.model_fields:
            annotation = model.model_fields[part].annotation
            if isinstance(annotation, type) and issubclass(annotation, BaseModel):
                model = annotation
    known = list(model.model_fields)
    close = difflib.get_close_matches(str(loc[-1]), missing, n=1, cutoff=0.3)
    close = close or difflib.get_close_matches(str(loc[-1]), known, n=1, cutoff=0.5)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    return f"unknown key {loc[-1]!r}{hint} (known keys: {', '.join(known)})"


def load_disabled_pairs(path: Path) -> list[tuple[str, str]]:
    """Read a disabled-collision file: ``pairs: [[link_a, link_b], ...]``, or an SRDF.

    An SRDF (``.srdf``) gives its ``<disable_collisions link1= link2=>`` entries.

    Raises:
        RobotError: the file is missing or malformed.
    """
    if path.suffix.lower() == ".srdf":
        return _srdf_pairs(path)
    raw = _read_yaml(path, "a disabled-collision file (.yaml)")
    pairs = raw.get("pairs") if isinstance(raw, dict) else None
    if not isinstance(pairs, list) or not all(
        isinstance(p, list) and len(p) == 2 and all(isinstance(n, str) for n in p) for p in pairs
    ):
        raise RobotError("expected 'pairs: [[link, link], ...]'", source=str(path), field="pairs")
    return [(a, b) for a, b in pairs]


def _srdf_pairs(path: Path) -> list[tuple[str, str]]:
    text = read_text(path, expected="an SRDF file", limit=size_limit(MESH_LIMIT), error=RobotError)
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise RobotError(f"not valid XML: {exc}", source=str(path)) from None
    pairs = []
    for k, entry in enumerate(root.iter("disable_collisions")):
        a, b = entry.get("link1"), entry.get("link2")
        if not a or not b:
            raise RobotError(
                "a disable_collisions entry needs link1 and link2",
                source=str(path),
                field=f"disable_collisions[{k}]",
            )
        pairs.append((a, b))
    return pairs
