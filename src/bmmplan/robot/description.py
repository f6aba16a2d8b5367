"""The agents description: which URDF joints make up the base and each arm.

The format is documented in ``docs/robot-format.md``. Loading validates the YAML
with pydantic and raises :class:`~bmmplan.errors.RobotError` naming the file and
the field path.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from bmmplan.errors import RobotError


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class BaseSpec(_Strict):
    """The mobile base: three joints x [m], y [m], yaw [rad]."""

    type: Literal["holonomic"] = "holonomic"
    joints: tuple[str, str, str]


class ArmSpec(_Strict):
    """One arm: its joints from shoulder to wrist and its frames."""

    joints: tuple[str, ...] = Field(min_length=1)
    ee_frame: str
    mount_frame: str
    gripper_links: tuple[str, ...] = ()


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


def _field_path(loc: tuple[int | str, ...]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def load_agents_spec(path: Path) -> AgentsSpec:
    """Read and validate an agents YAML file.

    Raises:
        RobotError: the file is missing, not YAML, or a field is wrong.
    """
    try:
        raw = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise RobotError(f"cannot read agents description: {exc.strerror}", source=str(path)) from None
    except yaml.YAMLError as exc:
        raise RobotError(f"not valid YAML: {exc}", source=str(path)) from None
    if not isinstance(raw, dict):
        raise RobotError("expected a mapping at the top level", source=str(path))
    try:
        return AgentsSpec.model_validate(raw)
    except ValidationError as exc:
        err = exc.errors()[0]
        raise RobotError(f"{err['msg']}", source=str(path), field=_field_path(tuple(err["loc"]))) from None


def load_disabled_pairs(path: Path) -> list[tuple[str, str]]:
    """Read a disabled-collision file: ``pairs: [[link_a, link_b], ...]``.

    Raises:
        RobotError: the file is missing or malformed.
    """
    try:
        raw = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise RobotError(f"cannot read disabled collision pairs: {exc}", source=str(path)) from None
    pairs = raw.get("pairs") if isinstance(raw, dict) else None
    if not isinstance(pairs, list) or not all(
        isinstance(p, list) and len(p) == 2 and all(isinstance(n, str) for n in p) for p in pairs
    ):
        raise RobotError("expected 'pairs: [[link, link], ...]'", source=str(path), field="pairs")
    return [(a, b) for a, b in pairs]
