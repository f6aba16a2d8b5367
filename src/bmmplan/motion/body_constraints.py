"""TOPP-RA constraints for the base's limits in its own frame (:mod:`bmmplan.robot.body_limits`).

Along a path ``q(s)`` the base's own velocity is ``w(s) s'`` with
``w = R(psi)^T q'_xy``: ``|w_i| s' <= v_i`` bounds ``s'^2`` at each grid point
(:class:`BodyVelocityConstraint`, exact at every ``s``). Its own acceleration is
``w s'' + (R^T q''_xy + psi' J w) s'^2``, linear in ``(s'', s'^2)``: TOPP-RA's
canonical linear form, discretised by interpolation as its joint acceleration
constraint is (:class:`BodyAccelerationConstraint`). Both evaluate the path at
every grid point at once (TOPP-RA's general second-order constraint calls a
Python function per grid point).

This module imports TOPP-RA, which imports matplotlib: import it lazily.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from toppra.constraint import DiscretizationType
from toppra.constraint.linear_constraint import LinearConstraint, canlinear_colloc_to_interpolate

from bmmplan.geometry import FloatArray
from bmmplan.robot.body_limits import BodyLimits

__all__ = ["BodyAccelerationConstraint", "BodyVelocityConstraint"]

_FREE = 1e16  # TOPP-RA's own bound on s'^2 where no joint limits it


def _frame(limits: BodyLimits, path: Any, gridpoints: FloatArray) -> tuple[FloatArray, ...]:
    """``w`` (the base's own velocity per unit s'), shape (N + 1, 2), the rotated second
    derivative ``R^T q''_xy`` and the yaw's derivative ``psi'`` at the grid points."""
    x, y, yaw = limits.columns
    q = np.atleast_2d(path(gridpoints))
    dq = np.atleast_2d(path(gridpoints, 1))
    ddq = np.atleast_2d(path(gridpoints, 2))
    c, s = np.cos(q[:, yaw]), np.sin(q[:, yaw])
    w = np.column_stack([c * dq[:, x] + s * dq[:, y], -s * dq[:, x] + c * dq[:, y]])
    curve = np.column_stack([c * ddq[:, x] + s * ddq[:, y], -s * ddq[:, x] + c * ddq[:, y]])
    return w, curve, dq[:, yaw]


class BodyVelocityConstraint(LinearConstraint):
    """``|w_i(s)| s' <= v_i`` for the base's own x and y: a bound on ``s'^2`` per grid point."""

    def __init__(self, limits: BodyLimits, dof: int) -> None:
        """The constraint for ``limits`` on a path of ``dof`` entries."""
        super().__init__()
        self.limits, self.dof = limits, dof
        self._format_string = f"    Base velocity limit (own frame): {limits.velocity}\n"

    def compute_constraint_params(
        self, path: Any, gridpoints: FloatArray, *args: Any, **kwargs: Any
    ) -> tuple[Any, ...]:
        """TOPP-RA's parameters: only ``xbound``, shape (N + 1, 2)."""
        w, _, _ = _frame(self.limits, path, gridpoints)
        with np.errstate(divide="ignore"):
            upper = np.min(self.limits.velocity[None, :] ** 2 / w**2, axis=1)
        xbound = np.column_stack([np.zeros_like(upper), np.minimum(upper, _FREE)])
        return None, None, None, None, None, None, xbound


class BodyAccelerationConstraint(LinearConstraint):
    """``|w s'' + (R^T q''_xy + psi' J w) s'^2| <= a`` for the base's own x and y."""

    def __init__(self, limits: BodyLimits, dof: int) -> None:
        """The constraint for ``limits`` on a path of ``dof`` entries."""
        super().__init__()
        self.limits, self.dof = limits, dof
        self.discretization_type = DiscretizationType.Interpolation
        self.identical = True
        self._format_string = f"    Base acceleration limit (own frame): {limits.acceleration}\n"

    def compute_constraint_params(
        self, path: Any, gridpoints: FloatArray, *args: Any, **kwargs: Any
    ) -> tuple[Any, ...]:
        """TOPP-RA's parameters ``a, b, c, F, g`` in the interpolation scheme."""
        w, curve, turn = _frame(self.limits, path, gridpoints)
        a = w
        b = curve + turn[:, None] * np.column_stack([w[:, 1], -w[:, 0]])
        f = np.vstack([np.eye(2), -np.eye(2)])
        g = np.concatenate([self.limits.acceleration, self.limits.acceleration])
        return canlinear_colloc_to_interpolate(
            a, b, np.zeros_like(a), f, g, None, None, gridpoints, identical=True
        )
