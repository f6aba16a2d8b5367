"""Inverse kinematics: closed form for one arm (EAIK), numerical over any agent set.

:class:`ArmIK` solves one 7-joint arm in closed form: one joint is fixed at
samples over its range and EAIK solves the remaining 6R chain exactly.
:class:`NumericalIK` follows the paper's strategy for sets with several agents:
a few local solves from different seeds without any collision cost, a collision
check of each result, then one solve with a collision cost.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from eaik.IK_HP import HPRobot

from bmmplan.geometry import FloatArray
from bmmplan.robot.agents import Agent
from bmmplan.robot.chain import ArmChain, arm_chain, pose_errors
from bmmplan.robot.ik_numeric import (
    CollisionResidual,
    IKInputError,
    IKResult,
    IKSettings,
    IKStage,
    IKStatus,
    LocalSolve,
    LocalSolver,
    check_request,
    revolute_mask,
)
from bmmplan.robot.robot import Robot
from bmmplan.robot.seeds import RandomSeeds, SeedSource
from bmmplan.robot.travel import travel_times

if TYPE_CHECKING:
    from bmmplan.robot.agents import AgentSet
    from bmmplan.robot.collision import CollisionChecker

logger = logging.getLogger(__name__)

__all__ = [
    "ArmChain",
    "ArmIK",
    "IKInputError",
    "IKResult",
    "IKSettings",
    "IKStage",
    "IKStatus",
    "NumericalIK",
    "arm_chain",
    "pose_errors",
]


_FALLBACK_LOGGED: set[tuple[str, Agent]] = set()

EXACT_TOLERANCE = 1e-6
"""Largest position [m] and rotation (Frobenius norm) error of an answer kept as exact.
EAIK's own ``is_LS`` flag is not trusted: it marks exact answers of some arms as
least-squares; every answer is checked by forward kinematics instead."""


class ArmIK:
    """Closed-form IK of one arm: a free joint sampled over its range, EAIK for the 6R rest.

    Targets are world poses of the arm's end-effector frame; the mount pose (and so
    the base) is taken from the configuration passed in. Where EAIK finds no
    decomposition for the arm (or the arm is not a plain revolute chain), every
    call goes to :class:`NumericalIK` instead, and that is logged once.
    """

    def __init__(self, robot: Robot, arm: Agent, free_samples: int = 16) -> None:
        """Build the solver.

        Args:
            robot: the robot.
            arm: ``Agent.LEFT`` or ``Agent.RIGHT``.
            free_samples: values of the free joint, spread evenly over its range.

        Raises:
            IKInputError: ``arm`` is the base.
        """
        if not arm.is_arm:
            raise IKInputError("closed-form IK is for an arm (left or right), not the base")
        self.robot = robot
        self.arm = arm
        self.free_samples = free_samples
        self._idx = np.asarray(robot.indices(arm))
        self._lower, self._upper = robot.lower[self._idx], robot.upper[self._idx]
        self._data = robot.model.createData()
        self._mount = robot.model.getFrameId(robot.mount_frames[arm])
        # EAIK answers in (-pi, pi]: joints whose range leaves that interval need whole-turn shifts
        self._shift = revolute_mask(robot)[self._idx] & ((self._lower < -np.pi) | (self._upper > np.pi))
        chain = arm_chain(robot, arm, self._data)
        self.free_joint: int | None = None
        self._solvers: list[HPRobot] = []
        self.free_values: FloatArray = np.zeros(0)
        if chain is not None:
            self._chain = chain
            self._ee_rotation_inv = chain.ee_rotation.T
            self._build(chain.axes, chain.offsets)
        why = "" if self._solvers else "EAIK has no decomposition for it"
        if self._solvers and not self._usable():
            why, self._solvers = "EAIK's answers for it fail the forward-kinematics check", []
        self._fallback: NumericalIK | None = None
        if why:
            key = (robot.model_hash, arm)
            if key not in _FALLBACK_LOGGED:
                _FALLBACK_LOGGED.add(key)
                logger.warning("%s arm: %s; using numerical IK", arm.value, why)
            self._fallback = NumericalIK(robot)

    @property
    def solvers(self) -> tuple[HPRobot, ...]:
        """The EAIK solvers, one per free-joint sample (empty for the numerical fallback)."""
        return tuple(self._solvers)

    @property
    def closed_form(self) -> bool:
        """True when EAIK solves this arm (False: numerical fallback)."""
        return bool(self._solvers)

    def _build(self, axes: FloatArray, offsets: FloatArray) -> None:
        n = len(axes)
        if n == 6:
            bot = HPRobot(axes, offsets)
            if bot.hasKnownDecomposition():
                self._solvers = [bot]
            return
        if n != 7:
            return
        for free in (2, 1, 3, 4, 0, 5, 6):
            if HPRobot(axes, offsets, fixed_axes=[(free, 0.1)]).hasKnownDecomposition():
                self.free_joint = free
                break
        if self.free_joint is None:
            return
        lo, hi = self._lower[self.free_joint], self._upper[self.free_joint]
        count = max(self.free_samples, 1)
        self.free_values = np.linspace(lo, hi, count + 2)[1:-1] if count > 1 else np.array([0.5 * (lo + hi)])
        self._solvers = [
            HPRobot(axes, offsets, fixed_axes=[(self.free_joint, float(v))]) for v in self.free_values
        ]

    def _usable(self, samples: int = 8) -> bool:
        """True when the solvers give back exact answers for poses of known joint angles
        (the free joint at a sampled value): at least all but one of ``samples``."""
        rng = np.random.default_rng(0)
        hits = 0
        for k in range(samples):
            q = rng.uniform(self._lower, self._upper)
            if self.free_joint is not None:
                q[self.free_joint] = self.free_values[k % len(self.free_values)]
            hits += len(self.solve_in_mount(self._chain.matrices(q[None, :])[0])) > 0
        return hits >= samples - 1

    def _exact(self, sols: FloatArray, pose: FloatArray) -> FloatArray:
        """The rows of ``sols`` whose forward kinematics meets ``pose`` (mount frame, 4x4)."""
        if not len(sols):
            return sols
        rot, pos = self._chain.forward(sols)
        pos_err = np.linalg.norm(pos - pose[:3, 3], axis=1)
        rot_err = np.linalg.norm(rot - pose[:3, :3], axis=(1, 2))
        return sols[(pos_err <= EXACT_TOLERANCE) & (rot_err <= EXACT_TOLERANCE)]

    def to_mount(self, q: FloatArray, target: pin.SE3) -> FloatArray:
        """The target in the arm's mount frame at ``q``, as a 4x4 matrix."""
        pin.framesForwardKinematics(self.robot.model, self._data, np.asarray(q, dtype=float))
        return np.asarray(self._data.oMf[self._mount].actInv(target).homogeneous)

    def solve_in_mount(self, pose: FloatArray) -> FloatArray:
        """Every exact solution within limits for an end-effector pose in the mount frame.

        Args:
            pose: 4x4 homogeneous matrix, the end-effector frame in the mount frame.

        Returns:
            Arm joint vectors, shape (k, dof); k = 0 when unreachable.
        """
        goal = np.array(pose, dtype=float)
        goal[:3, :3] = goal[:3, :3] @ self._ee_rotation_inv
        found = [np.asarray(bot.IK(goal).Q, dtype=float).reshape(-1, len(self._idx)) for bot in self._solvers]
        if not found:
            return np.zeros((0, len(self._idx)))
        return self._within_limits(self._exact(np.concatenate(found), np.asarray(pose, dtype=float)))

    def reachable_in_mount(self, poses: FloatArray) -> np.ndarray:
        """For many mount-frame poses (n, 4, 4): True where any exact solution is within limits."""
        targets = np.asarray(poses, dtype=float)
        goals = targets.copy()
        goals[:, :3, :3] = goals[:, :3, :3] @ self._ee_rotation_inv
        found = np.zeros(len(goals), dtype=bool)
        dof = len(self._idx)
        for bot in self._solvers:
            todo = np.flatnonzero(~found)
            if not len(todo):
                break
            answers = [
                np.asarray(sol.Q, dtype=float).reshape(-1, dof)
                for sol in bot.IK_batched(list(goals[todo]), 1)
            ]
            owner = np.repeat(todo, [len(a) for a in answers])
            if not len(owner):
                continue
            sols = np.concatenate(answers)
            rot, pos = self._chain.forward(sols)  # every answer of every pose in one batch
            exact = (np.linalg.norm(pos - targets[owner, :3, 3], axis=1) <= EXACT_TOLERANCE) & (
                np.linalg.norm(rot - targets[owner, :3, :3], axis=(1, 2)) <= EXACT_TOLERANCE
            )
            found[np.unique(owner[exact & self._within_limits_mask(sols)])] = True
        return found

    def _within_limits_mask(self, sols: FloatArray) -> np.ndarray:
        """Which rows are within limits once revolute joints are shifted by whole turns."""
        lo, hi = self._lower, self._upper
        if self._shift.any():
            sols = np.where(self._shift, lo + np.mod(sols - lo, 2.0 * np.pi), sols)
        return np.all((sols >= lo) & (sols <= hi), axis=1)

    def _within_limits(self, sols: FloatArray) -> FloatArray:
        """Revolute joints shifted by whole turns into their range; rows still outside dropped."""
        lo, hi = self._lower, self._upper
        if self._shift.any():
            sols = np.where(self._shift, lo + np.mod(sols - lo, 2.0 * np.pi), sols)
        return sols[np.all((sols >= lo) & (sols <= hi), axis=1)]

    def solve_all(self, q: FloatArray, target: pin.SE3) -> FloatArray:
        """Every solution within limits, shape (k, dof), for a world target; base and mount from ``q``."""
        if self._fallback is not None:
            res = self._fallback.solve(q, self.robot.agent_set(frozenset({self.arm})), {self.arm: target})
            return self.robot.take(res.q, self.arm)[None, :] if res.ok else np.zeros((0, len(self._idx)))
        return self.solve_in_mount(self.to_mount(q, target))

    def solve(self, q: FloatArray, target: pin.SE3, checker: CollisionChecker | None = None) -> IKResult:
        """The solution quickest to reach from ``q`` (collision-free when a checker is given):
        least :func:`~bmmplan.robot.travel.travel_time`, the nearest in joint space on a tie.

        Args:
            q: current full configuration, shape (nq,); only the arm's joints change.
            target: world pose of the arm's end effector.
            checker: collision checker for the whole robot at the candidate.

        Returns:
            ``SUCCESS`` at stage ``CLOSED_FORM``, else ``UNREACHABLE`` or ``IN_COLLISION``
            (``q`` then the input, or the nearest colliding candidate). An arm without a
            closed form answers with :meth:`NumericalIK.solve`'s result and stages.
        """
        t0 = time.perf_counter()
        q0 = np.asarray(q, dtype=float)
        if self._fallback is not None:
            return self._fallback.solve(
                q0, self.robot.agent_set(frozenset({self.arm})), {self.arm: target}, checker
            )
        sols = self.solve_all(q0, target)
        full = np.tile(q0, (len(sols), 1))
        full[:, self._idx] = sols
        # quickest to reach first (the slowest joint's least time), nearest in joint space on a tie
        order = np.lexsort((np.linalg.norm(sols - q0[self._idx], axis=1), travel_times(self.robot, q0, full)))
        candidates = [full[k] for k in order]
        status, chosen = IKStatus.UNREACHABLE, q0
        for cand in candidates:
            if checker is None or checker.is_valid(cand):
                status, chosen = IKStatus.SUCCESS, cand
                break
        pair = None
        if status is not IKStatus.SUCCESS and candidates:
            status, chosen = IKStatus.IN_COLLISION, candidates[0]
            pairs = checker.colliding_pairs(chosen) if checker is not None else []
            pair = pairs[0] if pairs else None
        pos, rot = pose_errors(self.robot.ee_pose(chosen, self.arm), target)
        stage = IKStage.CLOSED_FORM if status is IKStatus.SUCCESS else IKStage.NONE
        return IKResult(
            status, chosen, stage, pos, rot, 0, time.perf_counter() - t0, pair, len(self._solvers)
        )


@dataclass(frozen=True)
class _FirstStage:
    valid: LocalSolve | None
    best: LocalSolve
    colliding: LocalSolve | None
    iterations: int
    tried: int


FREE_SEED_DRAWS = 4  # fresh seeds drawn per kept one in the second, collision-free round


class NumericalIK:
    """Numerical IK over an agent set, with one or two end-effector targets."""

    def __init__(
        self, robot: Robot, settings: IKSettings | None = None, *, seeder: SeedSource | None = None
    ) -> None:
        """Build the solver.

        Args:
            robot: the robot.
            settings: solver settings (default: ``IKSettings()``).
            seeder: where first-stage seeds come from (default: :class:`RandomSeeds`);
                :class:`~bmmplan.robot.base_placement.MapSeeds` seeds the base from
                inverse capability maps.
        """
        self.robot = robot
        self.settings = settings or IKSettings()
        self.seeder: SeedSource = seeder or RandomSeeds(robot, self.settings.base_radius)
        self.local = LocalSolver(robot, self.settings)
        self._rng = np.random.default_rng(self.settings.seed)

    def refine(self, q_seed: FloatArray, agents: AgentSet, targets: Mapping[Agent, pin.SE3]) -> IKResult:
        """One local solve from ``q_seed``: no random seeds, no collision check.

        Args:
            q_seed: full configuration to start from, shape (nq,).
            agents: the joints that may move.
            targets: world pose of each end effector to reach.

        Returns:
            ``SUCCESS`` (stage ``SEEDS``) when converged, else ``UNREACHABLE`` with the closest ``q``.

        Raises:
            IKInputError: no target, or a target the agent set cannot move.
        """
        t0 = time.perf_counter()
        check_request(agents, targets)
        weight = self.settings.refine_base_weight
        local = self.local.solve(
            np.asarray(q_seed, dtype=float),
            agents,
            targets,
            max_iterations=self.settings.refine_iterations,
            base_weight=weight,
        )
        if local.converged:
            return _result(IKStatus.SUCCESS, local, IKStage.SEEDS, local.iterations, t0, 1)
        return _result(IKStatus.UNREACHABLE, local, IKStage.NONE, local.iterations, t0, 1)

    def solve(
        self,
        q_start: FloatArray,
        agents: AgentSet,
        targets: Mapping[Agent, pin.SE3],
        checker: CollisionChecker | None = None,
        rng: np.random.Generator | None = None,
    ) -> IKResult:
        """The paper's three-stage IK: seeds, collision check, one collision-aware solve.

        Args:
            q_start: full configuration, shape (nq,); the first seed, and the value of
                every joint outside ``agents``.
            agents: the joints that may move.
            targets: world pose of each end effector to reach.
            checker: collision checker; without one, the first converged local solve wins.
            rng: random generator for the seeds (default: the solver's own, seeded from settings).

        Returns:
            The result; an unreachable or colliding target is a status, not an exception.

        Raises:
            IKInputError: no target, or a target the agent set cannot move.
        """
        t0 = time.perf_counter()
        check_request(agents, targets)
        q0 = np.asarray(q_start, dtype=float)
        first = self._first_stage(q0, agents, targets, checker, rng if rng is not None else self._rng)
        its, tried = first.iterations, first.tried
        if first.valid is not None:
            return _result(IKStatus.SUCCESS, first.valid, IKStage.SEEDS, its, t0, tried)
        if checker is None:
            return _result(IKStatus.UNREACHABLE, first.best, IKStage.NONE, its, t0, tried)
        start = first.colliding or first.best
        term = CollisionResidual(self.robot, checker, self.settings)
        aware = self.local.solve(start.q, agents, targets, term, self.settings.collision_iterations)
        its += aware.iterations
        if not aware.converged:  # the hinge may trade pose accuracy for clearance: polish without it
            aware = self.local.solve(aware.q, agents, targets)
            its += aware.iterations
        if aware.converged and checker.is_valid(aware.q):
            return _result(IKStatus.SUCCESS, aware, IKStage.COLLISION_AWARE, its, t0, tried + 1)
        if first.colliding is None:
            return _result(IKStatus.UNREACHABLE, first.best, IKStage.NONE, its, t0, tried + 1)
        pairs = checker.colliding_pairs(first.colliding.q)
        result = _result(IKStatus.IN_COLLISION, first.colliding, IKStage.NONE, its, t0, tried + 1)
        return replace(result, colliding_pair=pairs[0] if pairs else None)

    def _first_stage(
        self,
        q0: FloatArray,
        agents: AgentSet,
        targets: Mapping[Agent, pin.SE3],
        checker: CollisionChecker | None,
        rng: np.random.Generator,
    ) -> _FirstStage:
        """Local solves from ``q0``, then from the seeder's seeds (drawn only when ``q0`` fails)."""
        n = max(self.settings.seeds, 1)
        seeds: FloatArray = q0[None, :]
        best: LocalSolve | None = None
        colliding: LocalSolve | None = None
        iterations = k = 0
        while k < len(seeds):
            local = self.local.solve(seeds[k], agents, targets)
            iterations += local.iterations
            k += 1
            if best is None or _score(local) < _score(best):
                best = local
            if local.converged:
                if checker is None or checker.is_valid(local.q):
                    return _FirstStage(local, local, colliding, iterations, k)
                colliding = colliding or local
            if k == 1 and n > 1:
                seeds = np.vstack([seeds, self.seeder.seeds(q0, agents, targets, rng, n - 1)])
        assert best is not None
        if checker is not None and n > 1:
            free = self._free_seeds(q0, agents, targets, checker, rng, n)
            # the base stays where the seed put it: the local solve would drag it into the furniture
            arms = self.robot.agent_set(agents.agents - {Agent.BASE}) if agents.has_base else agents
            for seed in free:
                local = self.local.solve(seed, arms, targets)
                iterations += local.iterations
                k += 1
                if _score(local) < _score(best):
                    best = local
                if local.converged and checker.is_valid(local.q):
                    return _FirstStage(local, best, colliding, iterations, k)
        return _FirstStage(None, best, colliding, iterations, k)

    def _free_seeds(
        self,
        q0: FloatArray,
        agents: AgentSet,
        targets: Mapping[Agent, pin.SE3],
        checker: CollisionChecker,
        rng: np.random.Generator,
        n: int,
    ) -> FloatArray:
        """A second round after every first-stage seed failed: of ``FREE_SEED_DRAWS`` times ``n``
        fresh seeds, up to ``n`` that are collision-free themselves.

        Next to furniture the seeds' bases (from the inverse maps, which know reach but
        not the footprint) often stand in it, and a local solve hardly moves the base out
        again: a seed that is free to begin with ends free far more often. Drawn only
        when the first round found nothing, so a solve that succeeds at once costs the same.
        """
        extra = self.seeder.seeds(q0, agents, targets, rng, FREE_SEED_DRAWS * n)
        free = extra[checker.are_valid(extra)]
        return free[:n]


def _score(local: LocalSolve) -> float:
    return local.position_error + 0.2 * local.rotation_error


def _result(
    status: IKStatus, local: LocalSolve, stage: IKStage, iterations: int, t0: float, seeds: int
) -> IKResult:
    return IKResult(
        status,
        local.q,
        stage,
        local.position_error,
        local.rotation_error,
        iterations,
        time.perf_counter() - t0,
        seeds_tried=seeds,
    )
