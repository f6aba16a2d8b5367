"""A two-arm carry that plans: a collision-free path for the held object and the base.

Where the straight two-arm carry runs into something (the base into the cabinet
the object was lifted off, the object through a table), the carry is planned.
OMPL searches the object's position and heading (x, y, z and a turn about the
vertical; its tilt stays as it is at the start) together with, when the base
moves, the base's (x, y, yaw) in the object's heading frame: the base goes where
the object goes, within a few decimetres of where it stands relative to the
object at the start and at the goal (sampled independently, hardly a state would
keep the object within reach). A state is valid when both arms reach their
grips on the object from that base pose — numerical IK over the arms, warm
started from the last state solved, else from the start's and the goal's arms —
with a configuration inside the joint limits that collides with nothing. The
path found (shortened by OMPL's vertex reduction, then cut into steps of
``resolution``, each state turned into a world pose of the base) is then followed by
:func:`~bmmplan.paths.constrained.plan_constrained`, the object and the base
through the path's states together, so that the joint path is continuous and
checked as densely as any followed path.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import ompl.base as ob
import ompl.geometric as og
import ompl.util as ou
import pinocchio as pin

from bmmplan.geometry import FloatArray, Pose
from bmmplan.paths.constrained import (
    ConstrainedRequest,
    ConstrainedSettings,
    ConstraintKind,
    plan_constrained,
)
from bmmplan.paths.ompl_logs import ompl_logging_to
from bmmplan.paths.result import MotionResult, MotionStatus
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import NumericalIK
from bmmplan.robot.robot import Robot

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class CarrySettings:
    """Settings of the planned two-arm carry.

    Attributes:
        time_per_agent: OMPL's wall-clock limit per moving agent [s]: a safety net
            far above what the budget of checks takes, so that a busy machine does
            not change the path.
        checks_per_agent: validity checks per moving agent OMPL may spend (0: no
            budget): a count, the same however busy the machine is.
        resolution: longest step [m, rad] between the states OMPL checks on an edge.
        margin: the object's x, y stay within this of the start and goal [m].
        slack: the base's x, y relative to the object's heading frame stay within this
            of their values at the start and the goal [m] (its yaw within 2.5 times this [rad]).
        rise: the object may go this far above the higher of start and goal [m].
        dip: and this far below the lower [m].
        reach: the largest horizontal distance [m] from the base to the object's centre
            (a state farther out is invalid before any IK).
        tilt_tolerance: the goal's tilt may differ from the start's by this [rad] (the
            IK's own error; the path's last step takes it up).
        follow_time_per_agent: the follower's wall-clock limit per moving agent [s]
            (a safety net: its steps are bounded by the path and its halvings).
    """

    time_per_agent: float = 20.0
    checks_per_agent: int = 1500
    resolution: float = 0.05
    margin: float = 0.6
    slack: float = 0.25
    rise: float = 0.3
    dip: float = 0.1
    reach: float = 1.2
    tilt_tolerance: float = 0.01
    follow_time_per_agent: float = 30.0


def plan_carry(
    robot: Robot,
    checker: CollisionChecker,
    ik: NumericalIK,
    q_start: FloatArray,
    q_goal: FloatArray,
    agents: AgentSet,
    grips: Mapping[Agent, Pose],
    follow: ConstrainedSettings,
    settings: CarrySettings | None = None,
    seed: int = 1,
    deadline: float = math.inf,
) -> MotionResult:
    """Plan and follow a collision-free carry of the object both arms hold from
    ``q_start`` to ``q_goal``.

    Args:
        robot: the robot.
        checker: the collision checker, the object attached.
        ik: the numerical IK solver.
        q_start: where the carry starts, both arms holding the object, shape (nq,).
        q_goal: where it ends (the base's pose in it is the carry's goal), shape (nq,).
        agents: both arms, with or without the base.
        grips: each arm's end-effector pose in the object frame.
        follow: the follower's settings.
        settings: the planner's settings (default: :class:`CarrySettings`).
        seed: OMPL's seed (positive).
        deadline: ``time.perf_counter()`` value neither the search nor the follower runs past.

    Returns:
        The result; on success ``path`` (m, nq) starts at ``q_start`` and ends holding
        the object at its goal pose with the base at ``q_goal``'s.
    """
    cfg = settings or CarrySettings()
    t0 = time.perf_counter()
    space = _CarrySpace(robot, q_start, q_goal, agents, grips, cfg)
    if space.turn is None:
        return _failed(robot, agents, t0, MotionStatus.CONSTRAINT_FAILED, "the goal tilts the object")
    states, message = space.search(checker, ik, seed, deadline)
    if states is None:
        return _failed(robot, agents, t0, MotionStatus.TIMEOUT, message)
    frames = [space.object_pose(s) for s in states]
    frames[0], frames[-1] = space.ends  # exactly as held, the IK's small tilt included
    bases = tuple(space.base(s) for s in states) if agents.has_base else ()
    request = ConstrainedRequest(
        ConstraintKind.CARRY, tuple(frames), tuple(sorted(grips.items(), key=lambda i: i[0].value)), bases
    )
    left = (deadline - time.perf_counter()) / len(agents.agents)
    slow = dataclasses.replace(follow, time_per_agent=max(1e-3, min(cfg.follow_time_per_agent, left)))
    result = plan_constrained(robot, checker, ik, q_start, agents, request, slow)
    return dataclasses.replace(result, time_s=time.perf_counter() - t0, planner="planned:carry")


def _failed(robot: Robot, agents: AgentSet, t0: float, status: MotionStatus, message: str) -> MotionResult:
    return MotionResult(
        status, np.empty((0, robot.nq)), time.perf_counter() - t0, 0, "planned:carry", agents.name, message
    )


class _CarrySpace:
    """The (object, base) space of one carry: its bounds, states and validity."""

    def __init__(
        self,
        robot: Robot,
        q_start: FloatArray,
        q_goal: FloatArray,
        agents: AgentSet,
        grips: Mapping[Agent, Pose],
        cfg: CarrySettings,
    ) -> None:
        self.robot, self.agents, self.cfg = robot, agents, cfg
        self.q_start = np.asarray(q_start, dtype=float)
        self.q_goal = np.asarray(q_goal, dtype=float)
        self.grips = {arm: g.to_se3() for arm, g in grips.items()}
        self.carrier = sorted(self.grips, key=lambda a: a.value)[0]
        start, goal = self.held(self.q_start), self.held(self.q_goal)
        self.ends = (Pose.from_se3(start), Pose.from_se3(goal))
        self.tilt = start.rotation  # the object's orientation at the start, turned about z below
        self.turn = _turn_about_z(start.rotation, goal.rotation, cfg.tilt_tolerance)
        self.base_idx = list(robot.indices(Agent.BASE))
        self.arms = robot.agent_set(frozenset(self.grips))
        self.start = self._vector(start, 0.0, self.q_start)
        self.goal = self._vector(goal, self.turn or 0.0, self.q_goal)
        self.last = self.q_start.copy()

    def held(self, q: FloatArray) -> pin.SE3:
        """The object's world pose in ``q``, from the carrying arm's grip."""
        return self.robot.ee_pose(q, self.carrier) * self.grips[self.carrier].inverse()

    def _vector(self, obj: pin.SE3, turn: float, q: FloatArray) -> FloatArray:
        values = [*obj.translation, turn]
        if self.agents.has_base:
            bx, by, byaw = q[self.base_idx]
            dx, dy = bx - obj.translation[0], by - obj.translation[1]
            c, s = math.cos(turn), math.sin(turn)
            values += [c * dx + s * dy, -s * dx + c * dy, byaw - turn]
        return np.asarray(values, dtype=float)

    def object_pose(self, s: FloatArray) -> Pose:
        """The object's world pose in state ``s``."""
        spin = pin.rpy.rpyToMatrix(0.0, 0.0, float(s[3]))
        return Pose.from_rotation(s[:3], spin @ self.tilt)

    def base(self, s: FloatArray) -> tuple[float, float, float]:
        """The base's (x, y, yaw) in state ``s`` (the start's when the base stands)."""
        if not self.agents.has_base:
            b = self.q_start[self.base_idx]
            return (float(b[0]), float(b[1]), float(b[2]))
        c, s_ = math.cos(float(s[3])), math.sin(float(s[3]))
        rx, ry, ryaw = (float(v) for v in s[4:7])
        return (float(s[0]) + c * rx - s_ * ry, float(s[1]) + s_ * rx + c * ry, ryaw + float(s[3]))

    def bounds(self) -> tuple[FloatArray, FloatArray]:
        """The box of the search, shape (4,) or (7,) each."""
        lo, hi = np.minimum(self.start, self.goal), np.maximum(self.start, self.goal)
        m = self.cfg.margin
        lo[:2], hi[:2] = lo[:2] - m, hi[:2] + m
        lo[2], hi[2] = lo[2] - self.cfg.dip, hi[2] + self.cfg.rise
        lo[3], hi[3] = -math.pi, math.pi
        if self.agents.has_base:
            slack = self.cfg.slack * np.array([1.0, 1.0, 2.5])
            lo[4:7], hi[4:7] = lo[4:7] - slack, hi[4:7] + slack
        return lo, hi

    def configuration(self, s: FloatArray) -> FloatArray | None:
        """Both arms holding the object in state ``s``, or ``None`` (see the module)."""
        obj = self.object_pose(s).to_se3()
        base = np.asarray(self.base(s))
        yaw = self.base_idx[2]
        if not self.robot.lower[yaw] <= base[2] <= self.robot.upper[yaw]:
            return None
        if math.hypot(obj.translation[0] - base[0], obj.translation[1] - base[1]) > self.cfg.reach:
            return None
        targets = {arm: obj * g for arm, g in self.grips.items()}
        for seed in (self.last, self.q_start, self.q_goal):
            q = seed.copy()
            q[self.base_idx] = base
            result = self.ik.refine(q, self.arms, targets)
            if result.ok and result.q is not None:
                solved = np.asarray(result.q, dtype=float)
                if self.robot.within_limits(solved) and self.checker.is_valid(solved):
                    self.last = solved
                    return solved
        return None

    def search(
        self, checker: CollisionChecker, ik: NumericalIK, seed: int, deadline: float
    ) -> tuple[list[FloatArray] | None, str]:
        """OMPL's path of states from start to goal, or why there is none."""
        self.checker, self.ik = checker, ik
        lo, hi = self.bounds()
        n = len(lo)
        limit = self.cfg.time_per_agent * len(self.agents.agents)
        budget = self.cfg.checks_per_agent * len(self.agents.agents)
        calls = [0]

        def valid(state: ob.State) -> bool:
            calls[0] += 1
            return self.configuration(np.array([state[k] for k in range(n)])) is not None

        with ompl_logging_to(logger):
            ou.RNG.setSeed(seed)
            space = ob.RealVectorStateSpace(n)
            bounds = ob.RealVectorBounds(n)
            for k in range(n):
                bounds.setLow(k, float(lo[k]))
                bounds.setHigh(k, float(hi[k]))
            space.setBounds(bounds)
            setup = og.SimpleSetup(space)
            setup.setStateValidityChecker(valid)
            si = setup.getSpaceInformation()
            si.setStateValidityCheckingResolution(min(0.99, self.cfg.resolution / space.getMaximumExtent()))
            setup.setStartAndGoalStates(_state(space, self.start), _state(space, self.goal))
            setup.setPlanner(og.RRTConnect(si))
            t_end = min(time.perf_counter() + limit, deadline)

            def done() -> bool:
                return time.perf_counter() > t_end or (budget > 0 and calls[0] > budget)

            outcome = setup.solve(ob.PlannerTerminationCondition(done))
            if outcome.getStatus() != ob.PlannerStatus.EXACT_SOLUTION:
                return (
                    None,
                    f"no carry path within {limit:.3g} s or {budget} checks ({calls[0]} states checked)",
                )
            path = setup.getSolutionPath()
            og.PathSimplifier(si).reduceVertices(path)
            path.interpolate(max(2, math.ceil(path.length() / self.cfg.resolution)))
            states = [np.array([path.getState(j)[k] for k in range(n)]) for j in range(path.getStateCount())]
        states[0], states[-1] = self.start, self.goal
        return states, ""


def _state(space: ob.StateSpace, values: FloatArray) -> ob.State:
    state = space.allocState()
    for k, v in enumerate(values):
        state[k] = float(v)
    return state


def _turn_about_z(start: FloatArray, goal: FloatArray, tolerance: float) -> float | None:
    """The angle [rad] that turns ``start`` into ``goal`` about the world's vertical,
    or ``None`` when ``goal`` also tilts it (by more than ``tolerance``)."""
    m = goal @ start.T
    if float(np.linalg.norm(m[:, 2] - np.array([0.0, 0.0, 1.0]))) > tolerance:
        return None
    return math.atan2(float(m[1, 0]), float(m[0, 0]))
