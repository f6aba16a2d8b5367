"""The agents description: which URDF joints make up the base and each arm.

The format is documented in ``docs/robot-format.md``. Loading validates the YAML
with pydantic and raises :class:`~bmmplan.errors.RobotError` naming the file and
the field path.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from bmmplan.errors import RobotError
from bmmplan.reading import PROBLEM_LIMIT, parse_yaml, read_text, size_limit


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
        err = exc.errors()[0]
        raise RobotError(f"{err['msg']}", source=str(path), field=_field_path(tuple(err["loc"]))) from None


def load_disabled_pairs(path: Path) -> list[tuple[str, str]]:
    """Read a disabled-collision file: ``pairs: [[link_a, link_b], ...]``.

    Raises:
        RobotError: the file is missing or malformed.
    """
    raw = _read_yaml(path, "a disabled-collision file (.yaml)")
    pairs = raw.get("pairs") if isinstance(raw, dict) else None
    if not isinstance(pairs, list) or not all(
        isinstance(p, list) and len(p) == 2 and all(isinstance(n, str) for n in p) for p in pairs
    ):
        raise RobotError("expected 'pairs: [[link, link], ...]'", source=str(path), field="pairs")
    return [(a, b) for a, b in pairs]
