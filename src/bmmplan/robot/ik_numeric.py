"""The numerical IK machinery: result types, settings, a Levenberg-Marquardt solver, a collision term.

:class:`LocalSolver` runs Levenberg-Marquardt on pinocchio frame Jacobians: the
residual of each end-effector target is ``log6(oMf^-1 * target)`` (6 numbers,
local frame), the unknowns are the agent set's joints only (every other joint is
left exactly as it was), and each step is projected back into the joint limits
(joints that turn without stop, ``Robot.wrapping``, take any angle). :class:`CollisionResidual`
adds a hinge on coal distances for the collision-aware stage. The front ends
(:class:`~bmmplan.robot.ik.NumericalIK`, :class:`~bmmplan.robot.ik.ArmIK`) live in
:mod:`bmmplan.robot.ik`.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import coal
import numpy as np
import pinocchio as pin

from bmmplan.errors import BmmplanError
from bmmplan.geometry import FloatArray
from bmmplan.robot.agents import ARMS, Agent, AgentSet
from bmmplan.robot.robot import Robot

if TYPE_CHECKING:
    from bmmplan.robot.collision import CollisionChecker


class IKInputError(BmmplanError):
    """An IK request names no target, or a target no joint of the agent set can move."""


class IKStatus(enum.Enum):
    """Outcome of an IK request."""

    SUCCESS = "success"
    UNREACHABLE = "unreachable"  # no solution within tolerance and limits
    IN_COLLISION = "in_collision"  # solutions exist, but every one collides


class IKStage(enum.Enum):
    """Which stage produced the answer."""

    CLOSED_FORM = "closed_form"
    SEEDS = "seeds"  # a collision-free local solve from one of the seeds (or refine's seed)
    COLLISION_AWARE = "collision_aware"
    NONE = "none"


@dataclass(frozen=True)
class IKResult:
    """The answer to an IK request.

    Attributes:
        status: success or why not.
        q: full configuration, shape (nq,); the best found even on failure.
        stage: the stage that succeeded (``NONE`` on failure).
        position_error: worst position error over the targets [m].
        rotation_error: worst rotation error over the targets [rad].
        iterations: solver iterations, all seeds and stages together.
        time_s: wall time of the request [s].
        colliding_pair: for ``IN_COLLISION``, the two bodies in contact at ``q``.
        seeds_tried: local solves started.
    """

    status: IKStatus
    q: FloatArray
    stage: IKStage
    position_error: float
    rotation_error: float
    iterations: int
    time_s: float
    colliding_pair: tuple[str, str] | None = None
    seeds_tried: int = 0

    @property
    def ok(self) -> bool:
        """True on success."""
        return self.status is IKStatus.SUCCESS


@dataclass(frozen=True)
class IKSettings:
    """Settings of the numerical solver.

    Attributes:
        position_tolerance: converged when every target is this close [m].
        rotation_tolerance: ... and this close in rotation [rad].
        max_iterations: iterations per local solve.
        damping: constant part of the Levenberg-Marquardt damping.
        error_damping: damping added per unit of squared residual (large far away).
        max_step: largest joint step per iteration (norm, [rad] or [m]).
        seeds: local solves in the first stage, the start configuration included.
        collision_weight: weight of the collision residual against the pose residual.
        collision_activation: pairs closer than the checker's padding plus this [m] enter the cost.
        collision_iterations: iterations of the collision-aware solve.
        refine_iterations: iterations of one :meth:`NumericalIK.refine` step (a warm
            start a small step away: over the built-in scenarios, the steps that
            converged took at most 25; a step of a path that cannot be followed ran
            to ``max_iterations``, up to nine times per failed path).
        refine_base_weight: in :meth:`NumericalIK.refine` (following a path), a base
            step costs this much more than an arm step, so the arms absorb small
            motions and the base moves when they must.
        base_radius: random base seeds fall within this distance of the target [m].
        seed: seed of the solver's random generator.
    """

    position_tolerance: float = 1e-5
    rotation_tolerance: float = 1e-4
    max_iterations: int = 60
    damping: float = 1e-6
    error_damping: float = 0.05
    max_step: float = 0.6
    seeds: int = 8
    collision_weight: float = 2.0
    collision_activation: float = 0.03
    collision_iterations: int = 120
    refine_iterations: int = 30
    refine_base_weight: float = 1.0
    base_radius: float = 1.0
    seed: int = 0


@dataclass(frozen=True)
class LocalSolve:
    """One local solve: where it ended and how well."""

    q: FloatArray
    converged: bool
    position_error: float
    rotation_error: float
    iterations: int


class LocalSolver:
    """Levenberg-Marquardt over an agent set's joints towards end-effector targets.

    Owns a private pinocchio data, so it never disturbs the robot's.
    """

    def __init__(self, robot: Robot, settings: IKSettings) -> None:
        """A solver for ``robot`` with the tolerances and damping of ``settings``."""
        self.robot = robot
        self.settings = settings
        self._model = robot.model
        self._data = robot.model.createData()
        self._frame = {arm: robot.model.getFrameId(robot.ee_frames[arm]) for arm in ARMS}
        self._wraps = robot.wrapping  # turns without stop: any angle, the step keeps it near the seed

    def solve(
        self,
        q_seed: FloatArray,
        agents: AgentSet,
        targets: Mapping[Agent, pin.SE3],
        extra: ExtraResidual | None = None,
        max_iterations: int | None = None,
        base_weight: float = 1.0,
    ) -> LocalSolve:
        """Levenberg-Marquardt from ``q_seed`` over the agent set's joints.

        Args:
            q_seed: full start configuration, shape (nq,).
            agents: the joints that may move.
            targets: world pose per end effector.
            extra: optional additional residual (the collision cost), evaluated at each iterate.
            max_iterations: overrides the settings.
            base_weight: how much dearer a base step is than an arm step (> 1: the
                arms take up the motion first; redundancy resolved in that metric).

        Returns:
            The end point; ``converged`` means every target is within tolerance and,
            with ``extra``, that the term reports itself satisfied there.
        """
        s = self.settings
        idx = np.asarray(agents.indices)
        q = self._project(np.array(q_seed, dtype=float), idx)
        r, jac, pos, rot, ok = self._residual(q, idx, targets, extra)
        cost = float(r @ r)
        lam = s.damping
        limit = s.max_iterations if max_iterations is None else max_iterations
        scale = np.ones(len(idx))
        if base_weight != 1.0:
            base = set(self.robot.indices(Agent.BASE))
            scale[[k for k, j in enumerate(idx) if int(j) in base]] = 1.0 / math.sqrt(base_weight)
        it = 0
        while it < limit:
            if ok and pos <= s.position_tolerance and rot <= s.rotation_tolerance:
                return LocalSolve(q, True, pos, rot, it)
            it += 1
            scaled = jac * scale
            hessian = scaled.T @ scaled
            hessian[np.diag_indices_from(hessian)] += lam + s.error_damping * cost
            step = -scale * np.linalg.solve(hessian, scaled.T @ r)
            norm = float(np.linalg.norm(step))
            if norm > s.max_step:
                step *= s.max_step / norm
            q_new = q.copy()
            q_new[idx] += step
            q_new = self._project(q_new, idx)
            r_new, jac_new, pos_new, rot_new, ok_new = self._residual(q_new, idx, targets, extra)
            cost_new = float(r_new @ r_new)
            if cost_new < cost:
                q, r, jac, pos, rot, ok, cost = q_new, r_new, jac_new, pos_new, rot_new, ok_new, cost_new
                lam = max(lam * 0.3, s.damping)
            else:
                lam *= 10.0
                if lam > 1e6:
                    break
        done = ok and pos <= s.position_tolerance and rot <= s.rotation_tolerance
        return LocalSolve(q, done, pos, rot, it)

    def _residual(
        self, q: FloatArray, idx: np.ndarray, targets: Mapping[Agent, pin.SE3], extra: ExtraResidual | None
    ) -> tuple[FloatArray, FloatArray, float, float, bool]:
        """Stacked residual (6 per target, then ``extra``), its Jacobian over ``idx``, worst errors, extra's verdict."""
        model, data = self._model, self._data
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        rows, jacs = [], []
        pos = rot = 0.0
        for arm, target in targets.items():
            fid = self._frame[arm]
            i_m_d = data.oMf[fid].actInv(target)
            err = pin.log6(i_m_d).vector
            jac = pin.getFrameJacobian(model, data, fid, pin.LOCAL)[:, idx]
            rows.append(err)
            jacs.append(-pin.Jlog6(i_m_d.inverse()) @ jac)
            pos = max(pos, float(np.linalg.norm(i_m_d.translation)))
            rot = max(rot, float(np.linalg.norm(err[3:])))
        ok = True
        if extra is not None:
            r_extra, j_extra, ok = extra.evaluate(q, idx, data)
            rows.append(r_extra)
            jacs.append(j_extra)
        return np.concatenate(rows), np.vstack(jacs), pos, rot, ok

    def _project(self, q: FloatArray, idx: np.ndarray) -> FloatArray:
        lo, hi = self.robot.lower[idx], self.robot.upper[idx]
        sub = q[idx]
        wraps = self._wraps[idx]
        sub = np.where(wraps, sub, np.clip(sub, lo, hi))
        q[idx] = sub
        return q


def revolute_mask(robot: Robot) -> np.ndarray:
    """Which configuration entries are revolute joints, shape (nq,) bools."""
    mask = np.zeros(robot.nq, dtype=bool)
    for joint in robot.model.joints[1:]:
        mask[joint.idx_q] = joint.shortname().startswith("JointModelR")
    return mask


def check_request(agents: AgentSet, targets: Mapping[Agent, pin.SE3]) -> None:
    """Reject requests no solver can answer.

    Raises:
        IKInputError: no target, a target on the base, or a target the set cannot move.
    """
    if not targets:
        raise IKInputError("an IK request needs at least one end-effector target (left or right)")
    for arm in targets:
        if not arm.is_arm:
            raise IKInputError(f"target for {arm.value!r}: only the arms (left, right) have end effectors")
        if arm not in agents and not agents.has_base:
            raise IKInputError(
                f"agent set {agents.name!r} cannot move the {arm.value} end effector; "
                f"use a set that contains {arm.value!r} or 'base'"
            )


class ExtraResidual(Protocol):
    """An additional least-squares term for :meth:`LocalSolver.solve`."""

    def evaluate(self, q: FloatArray, idx: np.ndarray, data: pin.Data) -> tuple[FloatArray, FloatArray, bool]:
        """Residual (m,), its Jacobian (m, len(idx)) and whether the term is satisfied at ``q``.

        ``data`` holds the joint placements and joint Jacobians at ``q``.
        """
        ...


class CollisionResidual:
    """Hinge on coal distances: ``w * (d_act - d)`` for every pair closer than ``d_act``.

    The gradient of a distance comes from its witness points: with the normal
    ``n`` from the first body's point ``p1`` to the second's ``p2``,
    ``dd/dq = n . (J(p2) - J(p1))``.

    Every pair's distance is computed at the first evaluation and every
    :attr:`REFRESH` evaluations after; in between, only the pairs that were then
    within :attr:`WATCH` [m] of the activation distance. On a long wall with many
    tables, all pairs cost milliseconds per evaluation, the few near ones
    microseconds. The caller checks the result exactly.
    """

    REFRESH = 10
    WATCH = 0.15

    def __init__(self, robot: Robot, checker: CollisionChecker, settings: IKSettings) -> None:
        """Cost for ``checker``'s pairs, computed in the checker's own geometry data.

        Every user of that data (this term, the checker's exact checks) updates the
        placements before reading it, so sharing it is safe; a private copy cost
        a few MiB and milliseconds per IK request on a large scene.
        """
        self.robot = robot
        self.checker = checker
        self.weight = settings.collision_weight
        self.padding = checker.padding
        self.activation = checker.padding + settings.collision_activation
        self._geometry = checker.geometry
        self._geometry_data = checker.geometry_data
        self._joint = [g.parentJoint for g in checker.geometry.geometryObjects]
        self._watched: list[int] = []
        self._evaluations = 0

    def _distances(self) -> list[tuple[int, coal.DistanceResult]]:
        """The pairs to weigh, by index, with their distance results (placements updated)."""
        gm, gd = self._geometry, self._geometry_data
        if self._evaluations % self.REFRESH == 0:
            pin.computeDistances(gm, gd)
            horizon = self.activation + self.WATCH
            self._watched = [k for k, r in enumerate(gd.distanceResults) if r.min_distance < horizon]
            out = [(k, gd.distanceResults[k]) for k in self._watched]
        else:
            out = [(k, pin.computeDistance(gm, gd, k)) for k in self._watched]
        self._evaluations += 1
        return out

    def evaluate(self, q: FloatArray, idx: np.ndarray, data: pin.Data) -> tuple[FloatArray, FloatArray, bool]:
        """See :class:`ExtraResidual`; "satisfied" counts the weighed pairs only."""
        model, gm, gd = self.robot.model, self._geometry, self._geometry_data
        pin.updateGeometryPlacements(model, data, gm, gd)
        rows, grads = [], []
        nearest = math.inf
        for k, res in self._distances():
            d = float(res.min_distance)
            nearest = min(nearest, d)
            if d >= self.activation:
                continue
            pair = gm.collisionPairs[k]
            normal = np.asarray(res.normal)
            grad = self._point_jacobian(model, data, self._joint[pair.second], res.getNearestPoint2(), idx)
            grad -= self._point_jacobian(model, data, self._joint[pair.first], res.getNearestPoint1(), idx)
            rows.append(self.weight * (self.activation - d))
            grads.append(-self.weight * (normal @ grad))
        if not rows:
            return np.zeros(0), np.zeros((0, len(idx))), True
        return np.asarray(rows), np.vstack(grads), nearest > self.padding

    @staticmethod
    def _point_jacobian(
        model: pin.Model, data: pin.Data, joint: int, point: FloatArray, idx: np.ndarray
    ) -> FloatArray:
        """Linear-velocity Jacobian (3, len(idx)) of a world point fixed to ``joint``."""
        if joint == 0:
            return np.zeros((3, len(idx)))
        jac = pin.getJointJacobian(model, data, joint, pin.LOCAL_WORLD_ALIGNED)[:, idx]
        r = np.asarray(point) - data.oMi[joint].translation
        return np.asarray(jac[:3] - pin.skew(r) @ jac[3:])
