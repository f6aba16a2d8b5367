"""The base's velocity and acceleration limits, taken in its own frame.

A holonomic base drives its wheels: its limits hold along its own x and y axes,
whichever way it faces. The robot's limits of the base's x and y joints (for
``bmm17``, ``base_x`` and ``base_y``: the URDF's velocity, the agents file's
``acceleration_limits``) are these body-frame limits. With the base at yaw
``psi``, moving at world velocity ``v = (x', y')`` with acceleration ``a``, its
velocity and acceleration in its own frame are::

    u  = R(psi)^T v
    u' = R(psi)^T a + psi' J R(psi)^T v,    J = [[0, 1], [-1, 0]]

and ``|u_x|``, ``|u'_x|`` are bounded by the x joint's limits, ``|u_y|``, ``|u'_y|``
by the y joint's. Along a path ``q(s)`` with ``w(s) = R(psi(s))^T q'_xy(s)`` these
are ``u = w s'`` and ``u' = w s'' + (R^T q''_xy + psi' J w) s'^2``: a bound on
``s'`` at each ``s`` and a constraint linear in ``(s'', s'^2)``, the forms the
time parameterisation takes.

In the world the base then moves at a speed ``|v| = |u|`` of at most
``hypot(v_x, v_y)``, which changes at most at ``hypot(a_x, a_y)``; each world
axis moves at most at that speed, with an acceleration of at most
``hypot(a_x, a_y) + omega hypot(v_x, v_y)`` (``omega``: the yaw's velocity
limit). :func:`world_limits` gives these per-joint limits, for checks that look
at one world axis at a time (a lower bound, a jump between samples).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from bmmplan.geometry import FloatArray
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot

__all__ = ["BodyLimits", "body_rates", "straight_rates", "world_limits"]

_SPEEDS = np.linspace(1.0, 1.0 / 32.0, 32)  # fractions of the top speed tried along a turning segment


@dataclass(frozen=True)
class BodyLimits:
    """The base's limits in its own frame, and where its joints are in a vector.

    Attributes:
        columns: the base's x, y and yaw entries in the vectors this applies to.
        velocity: the limits of the base's own x and y velocity [m/s], shape (2,).
        acceleration: the same for its acceleration [m/s^2], shape (2,).
        turn_rate: the yaw's velocity limit [rad/s].
    """

    columns: tuple[int, int, int]
    velocity: FloatArray
    acceleration: FloatArray
    turn_rate: float

    @staticmethod
    def of(robot: Robot, velocity_scale: float = 1.0, acceleration_scale: float = 1.0) -> BodyLimits:
        """The robot's base limits (its x and y joints' own), on its full configuration vector."""
        x, y, yaw = robot.indices(Agent.BASE)
        return BodyLimits(
            (x, y, yaw),
            robot.velocity_limit[[x, y]] * velocity_scale,
            robot.acceleration_limit[[x, y]] * acceleration_scale,
            float(robot.velocity_limit[yaw]) * velocity_scale,
        )

    def within(self, entries: npt.ArrayLike) -> BodyLimits:
        """The same limits on vectors of only ``entries`` (indices into the full vector,
        holding the base's three)."""
        where = [int(np.flatnonzero(np.asarray(entries) == c)[0]) for c in self.columns]
        return BodyLimits((where[0], where[1], where[2]), self.velocity, self.acceleration, self.turn_rate)


def body_rates(
    limits: BodyLimits, q: FloatArray, qd: FloatArray, qdd: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """The base's velocity [m/s] and acceleration [m/s^2] in its own frame, each shape (k, 2),
    from positions, velocities and accelerations of shape (k, n)."""
    x, y, yaw = limits.columns
    c, s = np.cos(q[:, yaw]), np.sin(q[:, yaw])
    u = np.column_stack([c * qd[:, x] + s * qd[:, y], -s * qd[:, x] + c * qd[:, y]])
    turn = qd[:, yaw]
    du = np.column_stack(
        [c * qdd[:, x] + s * qdd[:, y] + turn * u[:, 1], -s * qdd[:, x] + c * qdd[:, y] - turn * u[:, 0]]
    )
    return u, du


@functools.lru_cache(maxsize=8)
def world_limits(robot: Robot) -> tuple[FloatArray, FloatArray]:
    """Per-joint velocity and acceleration limits, shape (nq,) each (read-only), that hold
    on every world axis: the robot's own, but for the base's x and y those their
    body-frame limits imply (module docstring)."""
    limits = BodyLimits.of(robot)
    x, y, _ = limits.columns
    vel, acc = robot.velocity_limit.copy(), robot.acceleration_limit.copy()
    speed = math.hypot(*limits.velocity.tolist())
    vel[[x, y]] = speed
    acc[[x, y]] = math.hypot(*limits.acceleration.tolist()) + limits.turn_rate * speed
    vel.flags.writeable = acc.flags.writeable = False
    return vel, acc


def straight_rates(
    limits: BodyLimits, starts: FloatArray, ends: FloatArray, v_max: FloatArray, a_max: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """The peak rate [1/s] and acceleration [1/s^2] of the parameter ``s`` in [0, 1] of
    straight segments (``starts`` to ``ends``, shape (m, n), the yaw turning linearly)
    that the base's body-frame limits allow with the other joints' caps ``v_max``,
    ``a_max`` (shape (m,)), chosen for the least trapezoid time.

    Along a segment the base's own velocity is ``w(psi) s'``, ``|w_x| <= m_x``,
    ``|w_y| <= m_y`` over the yaws it passes, and its acceleration adds
    ``|dpsi| m_y s'^2`` (resp. ``m_x``) to ``m_x |s''|``: a top speed ``V`` leaves an
    acceleration of ``(a_x - |dpsi| m_y V^2) / m_x`` (resp. y). The speeds tried are
    fractions of the highest that leaves any; the fastest trapezoid is kept.
    """
    x, y, yaw = limits.columns
    d = ends - starts
    dist = np.hypot(d[:, x], d[:, y])
    phi0 = starts[:, yaw] - np.arctan2(d[:, y], d[:, x])
    phi1 = phi0 + d[:, yaw]
    mx, my = dist * _max_abs_cos(phi0, phi1), dist * _max_abs_cos(phi0 - 0.5 * np.pi, phi1 - 0.5 * np.pi)
    turn = np.abs(d[:, yaw])
    (vx, vy), (ax, ay) = limits.velocity.tolist(), limits.acceleration.tolist()
    with np.errstate(divide="ignore", invalid="ignore"):
        top = np.minimum(v_max, np.minimum(vx / mx, vy / my))
        top = np.minimum(top, np.sqrt(np.minimum(ax / (turn * my), ay / (turn * mx))))
        speeds = top[:, None] * _SPEEDS[None, :]
        room = np.minimum(
            np.where(mx[:, None] > 0.0, (ax - turn[:, None] * my[:, None] * speeds**2) / mx[:, None], np.inf),
            np.where(my[:, None] > 0.0, (ay - turn[:, None] * mx[:, None] * speeds**2) / my[:, None], np.inf),
        )
        accel = np.minimum(a_max[:, None], room)
        peak = np.minimum(speeds, np.sqrt(accel))  # a triangle: the speed reached
        total = np.where(speeds * speeds <= accel, 1.0 / speeds + speeds / accel, 2.0 / np.sqrt(accel))
    best = np.argmin(np.where(accel > 0.0, total, np.inf), axis=1)
    rows = np.arange(d.shape[0])
    return peak[rows, best], accel[rows, best]


def _max_abs_cos(lo: FloatArray, hi: FloatArray) -> FloatArray:
    """The largest ``|cos|`` over each interval between ``lo`` and ``hi`` [rad]."""
    a, b = np.minimum(lo, hi), np.maximum(lo, hi)
    ends = np.maximum(np.abs(np.cos(a)), np.abs(np.cos(b)))
    crosses = np.floor(b / np.pi) > np.floor(a / np.pi)  # a multiple of pi inside
    return np.where(crosses, 1.0, ends)
