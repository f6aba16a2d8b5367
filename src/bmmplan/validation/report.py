"""What a validation produces: violations, the report, and the settings that set its tolerances."""

from __future__ import annotations

import enum
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt


@dataclass(frozen=True)
class ValidationSettings:
    """Tolerances and resolution of :func:`bmmplan.validation.validate`.

    Attributes:
        position_tolerance: slack on joint position limits, on joints that must
            stay locked and on position jumps [rad or m].
        rate_tolerance: relative slack on velocity and acceleration limits
            (0.01: 1 % over the limit is accepted).
        rate_tolerance_abs: absolute slack on velocity [/s] and acceleration [/s^2] limits.
        time_tolerance: slack on every comparison of times [s].
        rest_velocity: largest joint speed that counts as "at rest" where
            segments meet [rad/s or m/s].
        object_position_tolerance: how far an object may be from where it
            should be [m].
        object_rotation_tolerance: the same for its orientation [rad].
        max_ee_step: largest travel of either end effector, or of the base,
            between two collision-checked configurations [m].
        max_joint_step: largest change of any revolute joint between two
            collision-checked configurations [rad] (prismatic joints: [m]).
        max_steps: most configurations interpolated between two samples; an
            interval that would need more is a jump (reported by ``jump``) and is
            checked at this many.
        check_collisions: run the collision family (the slowest).
        contact_zone: how close [m] to a grasp, a release or a resting pose the
            contacts of grasping, letting go, lifting and placing may happen.
        support_tolerance: a resting object supports another it is this close to [m].
    """

    position_tolerance: float = 1e-6
    rate_tolerance: float = 0.01
    rate_tolerance_abs: float = 1e-6
    time_tolerance: float = 1e-6
    rest_velocity: float = 1e-3
    object_position_tolerance: float = 1e-3
    object_rotation_tolerance: float = 0.01
    max_ee_step: float = 0.005
    max_joint_step: float = 0.005
    max_steps: int = 1000
    check_collisions: bool = True
    contact_zone: float = 0.02
    support_tolerance: float = 2e-3


@dataclass(frozen=True)
class Violation:
    """One thing wrong with a plan.

    Attributes:
        check: the check that found it (``position-limit``, ``collision``, ...).
        time: when it happens on the plan's time line [s] (the first instant
            for a violation that lasts).
        message: one line for a person.
        details: the data behind it (joint, bodies, values, limits, tasks).
    """

    check: str
    time: float
    message: str
    details: Mapping[str, Any] = field(default_factory=dict, hash=False)


def runs(mask: npt.NDArray[np.bool_]) -> list[tuple[int, int]]:
    """Index ranges ``(first, last)`` (inclusive) where ``mask`` is True, in order."""
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = np.concatenate(([idx[0]], idx[breaks + 1]))
    ends = np.concatenate((idx[breaks], [idx[-1]]))
    return [(int(a), int(b)) for a, b in zip(starts, ends, strict=True)]


@dataclass(frozen=True)
class FamilyResult:
    """What one family of checks found.

    Attributes:
        family: its name (``limits``, ``continuity``, ``collisions``, ``objects``, ``relations``).
        checks: the checks it ran.
        violations: what they found.
        configurations: configurations collision-checked (0 outside ``collisions``).
        elapsed_s: wall time [s].
    """

    family: str
    checks: tuple[str, ...]
    violations: tuple[Violation, ...]
    configurations: int = 0
    elapsed_s: float = 0.0


class ValidationStatus(enum.Enum):
    """The verdict."""

    VALID = "valid"
    INVALID = "invalid"


@dataclass(frozen=True)
class ValidationReport:
    """The outcome of validating one plan.

    Attributes:
        status: valid when no check found anything.
        violations: every violation, in time order.
        checks: every check that ran.
        families: per-family results (timings, counts).
        samples: trajectory samples in the file.
        configurations_checked: configurations collision-checked (samples
            and the configurations interpolated between them).
        elapsed_s: wall time of the whole validation [s].
        source: the solution file ("" for data given in memory).
        problem: the problem's name.
    """

    status: ValidationStatus
    violations: tuple[Violation, ...]
    checks: tuple[str, ...]
    families: tuple[FamilyResult, ...]
    samples: int
    configurations_checked: int
    elapsed_s: float
    source: str = ""
    problem: str = ""

    @property
    def valid(self) -> bool:
        """True when the plan passed every check."""
        return self.status is ValidationStatus.VALID

    def counts(self) -> dict[str, int]:
        """Number of violations per check."""
        return dict(Counter(v.check for v in self.violations))

    def by_check(self, check: str) -> tuple[Violation, ...]:
        """The violations one check found."""
        return tuple(v for v in self.violations if v.check == check)
