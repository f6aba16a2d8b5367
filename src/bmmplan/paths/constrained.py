"""Constrained motion: the held object follows its key frames.

Three kinds of constraint share one follower:

* a straight line (drill into a wall, pull a rod out of a box): the object moves
  from pose A to pose B, position linearly and orientation by slerp;
* hold still: the object stays put in the world while the base follows a given
  path (a closed chain: the holding arm or arms compensate);
* a two-arm carry: both end effectors keep their poses relative to the object.

The follower is successive refinement: the object's path is discretised, each
step is solved by numerical IK warm-started from the previous configuration
(:meth:`NumericalIK.refine`), and a step is halved where the solve fails, where a
joint would jump more than ``max_joint_step``, or where the end effector strays
more than ``path_tolerance`` from its target between two solutions. Every
accepted step is checked for collision along its straight joint-space segment.
When a step cannot be made small enough, the result says at which fraction of
the path and at which object pose it failed, with the part that was followed.
"""

from __future__ import annotations

import enum
import functools
import itertools
import logging
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
import pinocchio as pin

from bmmplan.errors import BmmplanError
from bmmplan.geometry import FloatArray, Pose, interpolate, pose_distance
from bmmplan.paths.result import MotionResult, MotionStatus, invalid_step
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import NumericalIK
from bmmplan.robot.robot import Robot

logger = logging.getLogger(__name__)

BaseXYYaw = tuple[float, float, float]
T = TypeVar("T")


class ConstraintKind(enum.Enum):
    """What the object's path is."""

    LINE = "line"
    HOLD_STILL = "hold_still"
    CARRY = "carry"
    KEY_FRAMES = "key_frames"  # any sequence of object poses


@dataclass(frozen=True)
class ConstrainedRequest:
    """Where the object goes and how it is held.

    Attributes:
        kind: the kind of constraint (names the planner in results).
        key_frames: the object's world poses; between two key frames the position
            moves linearly and the orientation by slerp.
        grips: for each holding arm, its end-effector pose in the object frame.
        base_key_frames: the base's (x [m], y [m], yaw [rad]) path, for a hold
            still or a planned carry (the base is then prescribed, not solved for);
            as many as ``key_frames`` (a planned carry) means the two pass through
            their key frames together.
    """

    kind: ConstraintKind
    key_frames: tuple[Pose, ...]
    grips: tuple[tuple[Agent, Pose], ...]
    base_key_frames: tuple[BaseXYYaw, ...] = ()

    @staticmethod
    def line(start: Pose, end: Pose, grips: Mapping[Agent, Pose]) -> ConstrainedRequest:
        """The object moves along the straight line from ``start`` to ``end`` (world poses)."""
        return ConstrainedRequest(ConstraintKind.LINE, (start, end), _grips(grips))

    @staticmethod
    def hold_still(
        pose: Pose, grips: Mapping[Agent, Pose], base_start: Sequence[float], base_goal: Sequence[float]
    ) -> ConstrainedRequest:
        """The object stays at ``pose`` while the base moves in a straight line in (x, y, yaw),
        turning the shortest way round (the yaw of ``base_goal`` whole turns from its own)."""
        start, goal = _xyyaw(base_start), _xyyaw(base_goal)
        turn = goal[2] - start[2]
        goal = (goal[0], goal[1], start[2] + math.remainder(turn, 2.0 * math.pi))
        frames = (start, goal)
        return ConstrainedRequest(ConstraintKind.HOLD_STILL, (pose,), _grips(grips), frames)

    @staticmethod
    def carry(key_frames: Sequence[Pose], grips: Mapping[Agent, Pose]) -> ConstrainedRequest:
        """Both arms carry the object through ``key_frames`` (world poses)."""
        if len(grips) != 2:
            raise BmmplanError(f"a two-arm carry needs a grip for each arm (left, right), got {len(grips)}")
        return ConstrainedRequest(ConstraintKind.CARRY, tuple(key_frames), _grips(grips))

    def object_pose(self, s: float) -> Pose:
        """The object's world pose at the path parameter ``s`` in [0, 1]."""
        return _along(self.key_frames, self._object_edges, s, interpolate)

    def base_at(self, s: float) -> FloatArray:
        """The prescribed base (x, y, yaw) at ``s``, shape (3,) (only with base key frames)."""
        frames = self._base_frames
        return np.asarray(_along(frames, self._base_edges, s, lambda a, b, u: a + u * (b - a)), dtype=float)

    # The follower asks for poses a few hundred times per path: the segments' sizes
    # are worked out once (a frozen dataclass keeps its cached values in its __dict__).

    @functools.cached_property
    def _object_edges(self) -> FloatArray:
        if self._paired:  # object and base key frames in step: one parameter for both
            return self._base_edges
        return _edges(_pose_weights(self.key_frames))

    @property
    def _paired(self) -> bool:
        return len(self.key_frames) > 1 and len(self.key_frames) == len(self.base_key_frames)

    @functools.cached_property
    def _grips_se3(self) -> tuple[tuple[Agent, pin.SE3], ...]:
        return tuple((arm, grip.to_se3()) for arm, grip in self.grips)

    @functools.cached_property
    def _base_frames(self) -> list[FloatArray]:
        return [np.asarray(b, dtype=float) for b in self.base_key_frames]

    @functools.cached_property
    def _base_edges(self) -> FloatArray:
        frames = self._base_frames
        weights = [
            float(np.linalg.norm(b[:2] - a[:2]) + 0.5 * abs(b[2] - a[2]))
            for a, b in itertools.pairwise(frames)
        ]
        if self._paired:
            weights = [w + o for w, o in zip(weights, _pose_weights(self.key_frames), strict=True)]
        return _edges(weights)

    def targets(self, s: float) -> dict[Agent, pin.SE3]:
        """Each holding arm's end-effector world pose at ``s``."""
        obj = self.object_pose(s).to_se3()
        return {arm: obj * grip for arm, grip in self._grips_se3}

    def extent(self) -> tuple[float, float]:
        """Distance travelled [m] and angle turned [rad], object and base together."""
        lin = ang = 0.0
        for a, b in itertools.pairwise(self.key_frames):
            dp, dr = pose_distance(a, b)
            lin, ang = lin + dp, ang + dr
        for c, d in itertools.pairwise(self.base_key_frames):
            lin += math.hypot(d[0] - c[0], d[1] - c[1])
            ang += abs(d[2] - c[2])
        return lin, ang


@dataclass(frozen=True)
class ConstrainedSettings:
    """Settings of the constrained-motion follower.

    Attributes:
        step: initial distance between solved object (and base) poses [m].
        rotation_step: initial angle between solved poses [rad].
        max_joint_step: largest change of any joint between two solutions [rad, m].
        path_tolerance: largest end-effector error allowed halfway between two
            solutions, on the straight joint-space segment [m].
        max_halvings: how often a step may be halved before the path is given up.
        resolution: collision-checking step along each segment [rad, m].
        step_tolerance: an IK step whose end effector stops this close to its target
            [m] (ten times this in [rad]) is accepted even when the solver's own,
            tighter tolerance is not met.
        start_tolerance: how far the start's end effectors may be from their
            targets at s = 0 [m]; the rotation tolerance is ten times this in [rad].
        time_per_agent: wall-clock limit per moving agent [s]: a safety net (the
            steps are bounded by the path's length and ``max_halvings``), far above
            what a path takes, so that a busy machine does not change the outcome.
    """

    step: float = 0.02
    rotation_step: float = 0.1
    max_joint_step: float = 0.1
    path_tolerance: float = 5e-4
    max_halvings: int = 6
    resolution: float = 0.02
    step_tolerance: float = 1e-4
    start_tolerance: float = 1e-3
    time_per_agent: float = 10.0


def plan_constrained(
    robot: Robot,
    checker: CollisionChecker,
    ik: NumericalIK,
    q_start: FloatArray,
    agents: AgentSet,
    request: ConstrainedRequest,
    settings: ConstrainedSettings | None = None,
) -> MotionResult:
    """Follow the object's path with the agent set's joints.

    The holding arms (and the base, when it moves and is not prescribed) are
    solved for; every other joint keeps its value in ``q_start``.

    Args:
        robot: the robot.
        checker: collision checker, with the held object attached.
        ik: the numerical IK solver.
        q_start: start configuration, shape (nq,); it must hold the object as
            gripped at the first key frame (and stand at the base path's start).
        agents: the moving agent set.
        request: the object's path and grips.
        settings: follower settings (default: :class:`ConstrainedSettings`).

    Returns:
        The result; on success ``path`` (m, nq) starts at ``q_start`` and its
        waypoints are IK solutions along the object's path. On failure
        ``failed_fraction`` and ``failed_pose`` say where, ``path`` what was followed.

    Raises:
        BmmplanError: a gripping arm is not in ``agents``, a base path without the
            base in ``agents``, or a base path that does not start at the start's base.
    """
    cfg = settings or ConstrainedSettings()
    follower = _Follower(robot, checker, ik, np.asarray(q_start, dtype=float), agents, request, cfg)
    return follower.run()


class _Follower:
    """The state of one successive-refinement run."""

    def __init__(
        self,
        robot: Robot,
        checker: CollisionChecker,
        ik: NumericalIK,
        q_start: FloatArray,
        agents: AgentSet,
        request: ConstrainedRequest,
        cfg: ConstrainedSettings,
    ) -> None:
        self.t0, self.checks0 = time.perf_counter(), checker.checks
        self.robot, self.checker, self.ik, self.request, self.cfg = robot, checker, ik, request, cfg
        self.agents = agents
        self.solve_set = _solve_set(robot, agents, request, q_start)
        self.base_idx = list(robot.indices(Agent.BASE))
        self.path: list[FloatArray] = [q_start.copy()]
        self.ik_calls = 0
        lin, ang = request.extent()
        self.ds0 = 1.0 / max(1, math.ceil(max(lin / cfg.step, ang / cfg.rotation_step)))
        self.deadline = self.t0 + cfg.time_per_agent * len(agents.agents)

    def run(self) -> MotionResult:
        start = self.path[0]
        if not self.robot.within_limits(start):
            return self._result(MotionStatus.INVALID_START, "the start is outside the joint limits")
        if not self.checker.is_valid(start):
            pairs = ", ".join(f"{a}-{b}" for a, b in self.checker.colliding_pairs(start))
            return self._result(
                MotionStatus.INVALID_START, f"the start is in collision: {pairs or 'padding'}"
            )
        err = _errors(self.robot, start, self.request.targets(0.0))
        if err[0] > self.cfg.start_tolerance or err[1] > 10.0 * self.cfg.start_tolerance:
            message = f"the start does not hold the object as gripped at s = 0 (error {err[0]:.4f} m, {err[1]:.4f} rad)"
            return self._result(MotionStatus.CONSTRAINT_FAILED, message, 0.0)
        s, ds = 0.0, self.ds0
        while s < 1.0:
            if time.perf_counter() > self.deadline:
                return self._result(MotionStatus.TIMEOUT, "time limit reached while following the path", s)
            s_next = min(1.0, s + ds)
            q_new, reason = self._step(self.path[-1], s, s_next)
            if q_new is not None:
                self.path.append(q_new)
                s, ds = s_next, min(self.ds0, 2.0 * ds)
                continue
            ds *= 0.5
            if ds < self.ds0 * 0.5**self.cfg.max_halvings:
                status = (
                    MotionStatus.COLLISION
                    if reason.startswith("collision")
                    else MotionStatus.CONSTRAINT_FAILED
                )
                return self._result(status, f"cannot follow the path at s = {s_next:.3f}: {reason}", s_next)
        return self._result(MotionStatus.SUCCESS, "")

    def _step(self, q: FloatArray, s: float, s_next: float) -> tuple[FloatArray | None, str]:
        """One IK step from ``q`` (at ``s``) to ``s_next``: the new configuration, or why not."""
        seed = q.copy()
        if self.request.base_key_frames:
            seed[self.base_idx] = self.request.base_at(s_next)
        result = self.ik.refine(seed, self.solve_set, self.request.targets(s_next))
        self.ik_calls += 1
        # a step that stalls just short of the IK's tolerance is still on the path
        close = (
            result.position_error <= self.cfg.step_tolerance
            and result.rotation_error <= 10 * self.cfg.step_tolerance
        )
        if not (result.ok or close):
            return (
                None,
                f"no IK solution (closest {result.position_error:.2g} m, {result.rotation_error:.2g} rad)",
            )
        q_new = np.asarray(result.q, dtype=float)
        jump = float(np.max(np.abs(q_new - q)))
        if jump > self.cfg.max_joint_step:
            return None, f"a joint would jump {jump:.3f} (more than {self.cfg.max_joint_step})"
        if not self.robot.within_limits(q_new):
            return None, "the IK solution leaves the joint limits"
        mid = _errors(self.robot, 0.5 * (q + q_new), self.request.targets(0.5 * (s + s_next)))
        if mid[0] > self.cfg.path_tolerance or mid[1] > 10.0 * self.cfg.path_tolerance:
            return None, f"the end effector strays {mid[0]:.2g} m between two solutions"
        hit = invalid_step(self.checker, np.array([q, q_new]), self.cfg.resolution)
        if hit is not None:
            pairs = self.checker.colliding_pairs(hit[1])
            return None, "collision: " + (", ".join(f"{a}-{b}" for a, b in pairs) or "padding")
        return q_new, ""

    def _result(self, status: MotionStatus, message: str, fraction: float | None = None) -> MotionResult:
        pose = self.request.object_pose(fraction) if fraction is not None else None
        if status is not MotionStatus.SUCCESS:
            logger.debug("constrained %s failed: %s", self.request.kind.value, message)
        return MotionResult(
            status,
            np.array(self.path),
            time.perf_counter() - self.t0,
            self.checker.checks - self.checks0,
            f"constrained:{self.request.kind.value}",
            self.agents.name,
            message,
            fraction,
            pose,
            self.ik_calls,
        )


def _solve_set(robot: Robot, agents: AgentSet, request: ConstrainedRequest, q_start: FloatArray) -> AgentSet:
    """The agents IK solves for: the gripping arms, plus the base when it moves and is not prescribed."""
    arms = {arm for arm, _ in request.grips}
    if not arms:
        raise BmmplanError("a constrained motion needs at least one grip (left or right)")
    missing = [a.value for a in arms if a not in agents]
    if missing:
        raise BmmplanError(
            f"agent set {agents.name!r} does not contain the gripping arm(s) {', '.join(missing)}"
        )
    if request.base_key_frames:
        if not agents.has_base:
            raise BmmplanError(f"a base path needs the base in the agent set, got {agents.name!r}")
        here = robot.take(q_start, Agent.BASE)
        if float(np.max(np.abs(here - np.asarray(request.base_key_frames[0])))) > 1e-6:
            raise BmmplanError(
                f"the base path starts at {request.base_key_frames[0]} but the start's base is at {tuple(here)}"
            )
        return robot.agent_set(frozenset(arms))
    return robot.agent_set(frozenset(arms | ({Agent.BASE} if agents.has_base else set())))


def _errors(robot: Robot, q: FloatArray, targets: Mapping[Agent, pin.SE3]) -> tuple[float, float]:
    """Worst position [m] and rotation [rad] error of the end effectors against ``targets``."""
    pos = rot = 0.0
    for arm, target in targets.items():
        ee = robot.ee_pose(q, arm)
        pos = max(pos, float(np.linalg.norm(ee.translation - target.translation)))
        rot = max(rot, float(np.linalg.norm(pin.log3(ee.rotation.T @ target.rotation))))
    return pos, rot


def _grips(grips: Mapping[Agent, Pose]) -> tuple[tuple[Agent, Pose], ...]:
    for arm in grips:
        if not arm.is_arm:
            raise BmmplanError(f"grips are for the arms (left, right), not {arm.value!r}")
    return tuple(sorted(grips.items(), key=lambda item: item[0].value))


def _xyyaw(values: Sequence[float]) -> BaseXYYaw:
    if len(values) != 3:
        raise BmmplanError(f"a base pose is (x, y, yaw), got {len(values)} numbers")
    return (float(values[0]), float(values[1]), float(values[2]))


def _pose_weights(frames: Sequence[Pose]) -> list[float]:
    """Length of each key-frame segment: distance [m] plus 0.2 m per radian turned."""
    out = []
    for a, b in itertools.pairwise(frames):
        dp, dr = pose_distance(a, b)
        out.append(dp + 0.2 * dr)
    return out


def _edges(weights: Sequence[float]) -> FloatArray:
    """Where each segment of a piecewise path starts and ends in [0, 1], segments
    sized by ``weights`` (all alike when they sum to zero), shape (len + 1,)."""
    w = np.asarray(weights, dtype=float)
    w = w if float(np.sum(w)) > 1e-12 else np.ones_like(w)
    return np.concatenate([[0.0], np.cumsum(w) / np.sum(w)])


def _along(frames: Sequence[T], edges: FloatArray, s: float, mix: Callable[[T, T, float], T]) -> T:
    """The point at ``s`` in [0, 1] of a piecewise path whose segments span ``edges`` (see :func:`_edges`)."""
    if len(frames) == 1:
        return frames[0]
    k = int(np.clip(np.searchsorted(edges, s, side="right") - 1, 0, len(frames) - 2))
    u = 0.0 if edges[k + 1] <= edges[k] else (min(max(s, 0.0), 1.0) - edges[k]) / (edges[k + 1] - edges[k])
    return mix(frames[k], frames[k + 1], float(min(max(u, 0.0), 1.0)))
