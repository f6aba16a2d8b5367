"""How long joints need to move, under the robot's velocity and acceleration limits.

One joint that must cover a distance ``d`` with speed at most ``v`` and
acceleration at most ``a`` needs at least:

- from rest to rest, :func:`rest_to_rest`: the trapezoid (or, short of full
  speed, the triangle) profile, ``d / v + v / a`` when ``d >= v^2 / a``, else
  ``2 sqrt(d / a)``;
- from rest to any speed, or from any speed to rest, :func:`rest_to_moving`:
  half of that profile's ramps, ``d / v + v / (2 a)`` when ``d >= v^2 / (2 a)``,
  else ``sqrt(2 d / a)``;
- between any two speeds: ``d / v``.

Joints that turn without stop (a continuous joint, a yaw over a full turn) take
the shorter way round. The base's x and y have their limits in the base's own
frame (:mod:`bmmplan.robot.body_limits`): :func:`travel_time` times the base's
straight line under them, and :func:`passing_time` bounds the base by its
speed in the world, which they cap (a diagonal drive is no faster than one
along an axis, nor the other way round). These times are the search's estimate of how quick a
configuration is to reach (:func:`travel_time`, :func:`keyframe_time`) and the
pieces of the plan's lower bound (:func:`passing_time`, see
:mod:`bmmplan.motion.bound`).
"""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np

from bmmplan.geometry import FloatArray
from bmmplan.robot.agents import Agent
from bmmplan.robot.body_limits import BodyLimits, straight_rates, world_limits
from bmmplan.robot.robot import Robot

__all__ = [
    "displacement",
    "keyframe_time",
    "passing_time",
    "rest_to_moving",
    "rest_to_rest",
    "travel_time",
    "travel_times",
    "turning_joints",
]

_TURN = 2.0 * math.pi


def turning_joints(robot: Robot) -> np.ndarray:
    """Which configuration entries turn without stop, shape (nq,) bools: the URDF's
    continuous joints and revolute joints whose range spans a full turn."""
    return _turning(robot).copy()


@functools.lru_cache(maxsize=8)
def _turning(robot: Robot) -> np.ndarray:
    revolute = np.zeros(robot.nq, dtype=bool)
    for joint in robot.model.joints[1:]:
        revolute[joint.idx_q] = joint.shortname().startswith("JointModelR")
    full_turn = revolute & (robot.upper - robot.lower >= _TURN - 1e-9)
    return np.asarray(robot.wrapping, dtype=bool) | full_turn


def displacement(robot: Robot, q_from: FloatArray, q_to: FloatArray) -> FloatArray:
    """``q_to - q_from`` per joint, the shorter way round on joints that turn without stop, shape (nq,)."""
    d = np.asarray(q_to, dtype=float) - np.asarray(q_from, dtype=float)
    turning = _turning(robot)
    d[turning] = (d[turning] + math.pi) % _TURN - math.pi
    return d


def rest_to_rest(distance: FloatArray, v_max: FloatArray, a_max: FloatArray) -> FloatArray:
    """Least time [s] to cover ``distance`` (>= 0, per joint) from rest to rest, elementwise."""
    d, v, a = np.abs(np.asarray(distance, dtype=float)), np.asarray(v_max), np.asarray(a_max)
    return np.where(d >= v * v / a, d / v + v / a, 2.0 * np.sqrt(d / a))


def rest_to_moving(distance: FloatArray, v_max: FloatArray, a_max: FloatArray) -> FloatArray:
    """Least time [s] to cover ``distance`` from rest, ending at any speed (or the reverse), elementwise."""
    d, v, a = np.abs(np.asarray(distance, dtype=float)), np.asarray(v_max), np.asarray(a_max)
    return np.where(d >= v * v / (2.0 * a), d / v + v / (2.0 * a), np.sqrt(2.0 * d / a))


def travel_time(robot: Robot, q_from: FloatArray, q_to: FloatArray) -> float:
    """Least time [s] to move from ``q_from`` to ``q_to``, both at rest: the slowest joint's
    rest-to-rest time (every joint may move at once, each under its own limits), the
    base's x and y together along their straight line under its body-frame limits."""
    return float(travel_times(robot, q_from, np.asarray(q_to, dtype=float)[None, :])[0])


def travel_times(robot: Robot, q_from: FloatArray, candidates: FloatArray) -> FloatArray:
    """:func:`travel_time` from ``q_from`` (nq,) to each of ``candidates`` (k, nq), shape (k,) [s]."""
    cands = np.atleast_2d(np.asarray(candidates, dtype=float))
    d = cands - np.asarray(q_from, dtype=float)[None, :]
    turning = _turning(robot)
    d[:, turning] = (d[:, turning] + math.pi) % _TURN - math.pi
    times = rest_to_rest(d, robot.velocity_limit[None, :], robot.acceleration_limit[None, :])
    x, y, _ = robot.indices(Agent.BASE)
    times[:, [x, y]] = 0.0
    drives = np.flatnonzero(np.hypot(d[:, x], d[:, y]) > 1e-12)
    if drives.size:
        starts = np.repeat(np.asarray(q_from, dtype=float)[None, :], drives.size, axis=0)
        none = np.full(drives.size, np.inf)
        v, a = straight_rates(BodyLimits.of(robot), starts, starts + d[drives], none, none)
        times[drives, x] = rest_to_rest(np.ones(drives.size), v, a)
    return np.asarray(np.max(times, axis=1, initial=0.0), dtype=float)


def keyframe_time(robot: Robot, configurations: FloatArray) -> float:
    """Estimated time [s] to pass through ``configurations`` (m, nq) in order, at rest at
    each, as the motion layer times a plan (its segments meet at rest): the sum of
    :func:`travel_time` over consecutive pairs, straight in joint space."""
    qs = np.asarray(configurations, dtype=float)
    return sum((travel_time(robot, a, b) for a, b in itertools.pairwise(qs)), 0.0)


def passing_time(
    robot: Robot, configurations: FloatArray, indices: tuple[int, ...], rest_first: bool, rest_last: bool
) -> float:
    """A lower bound [s] on the time to pass through ``configurations`` (m, nq) in order,
    moving only the joints ``indices``, at rest at the first (``rest_first``) and the last
    (``rest_last``) where asked, at any speed elsewhere.

    Per joint: where the joint's waypoints turn back (up then down), its motion has an
    extreme at least as far out, where it stops; so between turns it covers at least
    the waypoints' run, from rest to rest (:func:`rest_to_rest`; the first and last
    runs from or to rest only where asked). A joint that turns without stop has no
    fixed direction: the bound is the shorter way round, leg by leg, at top speed
    between the legs' ends, and no less than the whole way from the first to the last
    waypoint. The base's x and y move under their world limits (those their
    body-frame limits imply, :func:`~bmmplan.robot.body_limits.world_limits`), and
    together cover at least the waypoints' straight distances at the base's speed,
    which its body-frame limits cap at ``hypot(v_x, v_y)``, changing at most at
    ``hypot(a_x, a_y)``. Every joint passes the waypoints at the same instants, so
    the slowest joint's bound holds for all.
    """
    qs = np.asarray(configurations, dtype=float)
    if qs.shape[0] < 2 or not indices:
        return 0.0
    turning = _turning(robot)
    vel, acc = world_limits(robot)
    best = 0.0
    columns = np.diff(qs[:, list(indices)], axis=0).T.tolist()
    for j, legs in zip(indices, columns, strict=True):
        v, a = float(vel[j]), float(acc[j])
        if turning[j]:
            t = _turning_joint(legs, v, a, rest_first, rest_last)
        else:
            t = _runs_time(_runs(legs), v, a, rest_first, rest_last)
        best = max(best, t)
    x, y, _ = robot.indices(Agent.BASE)
    if x in indices and y in indices:
        limits = BodyLimits.of(robot)
        speed, rate = math.hypot(*limits.velocity.tolist()), math.hypot(*limits.acceleration.tolist())
        length = float(np.sum(np.hypot(*np.diff(qs[:, [x, y]], axis=0).T)))
        best = max(best, _runs_time([length] if length > 1e-12 else [], speed, rate, rest_first, rest_last))
    return best


def _runs(legs: list[float]) -> list[float]:
    """The legs merged into runs of one direction: the distances between turning points."""
    runs: list[float] = []
    sign = 0.0
    for d in legs:
        if abs(d) <= 1e-12:
            continue
        s = math.copysign(1.0, d)
        if runs and s == sign:
            runs[-1] += abs(d)
        else:
            runs.append(abs(d))
            sign = s
    return runs


def _runs_time(runs: list[float], v: float, a: float, rest_first: bool, rest_last: bool) -> float:
    """Sum of the runs' least times: at rest where a run turns, and at the ends where asked."""
    total = 0.0
    for k, d in enumerate(runs):
        starts_at_rest = k > 0 or rest_first
        ends_at_rest = k < len(runs) - 1 or rest_last
        if starts_at_rest and ends_at_rest:
            total += d / v + v / a if d >= v * v / a else 2.0 * math.sqrt(d / a)
        elif starts_at_rest or ends_at_rest:
            total += _rest_to_moving(d, v, a)
        else:
            total += d / v
    return total


def _turning_joint(legs: list[float], v: float, a: float, rest_first: bool, rest_last: bool) -> float:
    """The bound for a joint that turns without stop: shorter ways round, direction unknown."""
    short = [abs((d + math.pi) % _TURN - math.pi) for d in legs]
    whole = abs((sum(legs) + math.pi) % _TURN - math.pi)
    if len(short) == 1:
        return _runs_time(short, v, a, rest_first, rest_last)
    first = _rest_to_moving(short[0], v, a) if rest_first else short[0] / v
    last = _rest_to_moving(short[-1], v, a) if rest_last else short[-1] / v
    leg_by_leg = first + sum(short[1:-1]) / v + last
    return max(leg_by_leg, _runs_time([whole], v, a, rest_first, rest_last))


def _rest_to_moving(d: float, v: float, a: float) -> float:
    """:func:`rest_to_moving` of one joint, in plain floats."""
    return d / v + v / (2.0 * a) if d >= v * v / (2.0 * a) else math.sqrt(2.0 * d / a)
