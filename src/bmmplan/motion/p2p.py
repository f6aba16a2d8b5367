"""Point-to-point motion in the subspace of a moving agent set, with OMPL.

The planner searches only the joints of the moving agent set; every other joint
stays at its value in the start configuration. Held objects are part of the
collision checker (as attachments), so they are checked like robot links.

Determinism: OMPL draws its random numbers from one process-wide seed generator
(``ompl.util.RNG.setSeed``). Each OMPL ``RNG`` object (the planner's, every state
sampler's, the path simplifier's) takes its own seed from that generator when it
is constructed. ``RNG.setLocalSeed`` exists in the Python bindings, but only on
``RNG`` objects the caller creates: the planner's and samplers' generators are
private, so there is no per-planner seed. We therefore re-seed the global
generator at the start of every call, from the injected ``numpy.random.Generator``
(or ``P2PSettings.seed``), before the planner and its samplers are built; the same
seed then gives the same path, as long as the planner stops on its budget of
collision checks (``P2PSettings.checks_per_agent``, a count: the same however
busy the machine is) and not on its wall-clock limit, which the motion layer
sets far above the budget's time as a safety net. OMPL logs "Random number generation already started" on each re-seed after
the first; the re-seed takes effect all the same (we drop that message). Not
thread-safe: threads that plan at once share OMPL's generator and log handler.

OMPL's console output is routed to this module's logger for the duration of a call
(Info and Debug as DEBUG, Warning and Error as INFO) and never reaches stderr.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import ompl.base as ob
import ompl.geometric as og
import ompl.util as ou

from bmmplan.errors import BmmplanError
from bmmplan.geometry import FloatArray
from bmmplan.motion.base_frame import BaseFrame, local_box
from bmmplan.paths.ompl_logs import ompl_logging_to
from bmmplan.paths.result import MotionResult, MotionStatus, invalid_step, path_length
from bmmplan.robot.agents import AgentSet
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.robot import Robot

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class P2PSettings:
    """Settings of the point-to-point planner.

    Attributes:
        planner: an OMPL geometric planner's class name (see :func:`planner_names`).
        time_per_agent: wall-clock limit per moving agent [s]; a call moving k
            agents gets ``k * time_per_agent`` (1 : 2 : 3 for 1, 2, 3 agents).
        checks_per_agent: collision checks per moving agent the search may spend
            (0: no such budget). The planner stops at whichever limit comes first;
            a budget in checks gives the same answer however busy the machine is,
            so with one, set ``time_per_agent`` well above the budget's time (a
            safety net that a loaded machine does not reach).
            Roadmap planners that run threads of their own (PRM and kin) get the
            time limit only.
        simplify: shorten the path found: drop the waypoints it can do without,
            then pull it taut with OMPL's rope shortcut (a shortcut path that came
            out longer would be dropped for the raw one).
        smooth_steps: passes of OMPL's collision-checked B-spline corner rounding
            after the shortcuts (0: none); rounder corners time faster.
        resolution: longest joint-space step between the configurations OMPL checks
            on a straight segment, Euclidean over the moving joints [rad, m].
        verify_resolution: the same for the final re-check of the returned path [rad, m].
        base_margin: the base's x, y sampling box extends this far beyond the
            start and goal [m].
        try_direct: first check the straight segment from start to goal and
            return it when it is free.
        clearance: the path keeps this far [m] from every obstacle it is not already
            that close to at its start or goal (a gripper at its grasp), so that it
            does not graze one between two checked configurations (0: touching is fine).
        refine_factor: when the path found collides at ``verify_resolution``
            (a segment grazes an obstacle between two of its checks), the search
            runs once more at ``resolution * refine_factor``, no finer than
            ``verify_resolution``.
        seed: OMPL's seed when no generator is passed (positive).
    """

    planner: str = "RRTConnect"
    time_per_agent: float = 1.0
    checks_per_agent: int = 0
    simplify: bool = True
    smooth_steps: int = 4
    resolution: float = 0.02
    verify_resolution: float = 0.005
    base_margin: float = 1.0
    try_direct: bool = True
    clearance: float = 0.001
    refine_factor: float = 0.25
    seed: int = 1


def planner_names() -> tuple[str, ...]:
    """The OMPL geometric planners the Python bindings expose, by class name."""
    return tuple(
        n for n in dir(og) if isinstance(getattr(og, n), type) and issubclass(getattr(og, n), ob.Planner)
    )


def plan_p2p(
    robot: Robot,
    checker: CollisionChecker,
    q_start: FloatArray,
    q_goal: FloatArray,
    agents: AgentSet,
    settings: P2PSettings | None = None,
    rng: np.random.Generator | None = None,
) -> MotionResult:
    """Plan a collision-free path from ``q_start`` to ``q_goal`` moving only ``agents``.

    Args:
        robot: the robot.
        checker: collision checker of the scene, with any held objects attached.
        q_start: start configuration, shape (nq,).
        q_goal: goal configuration, shape (nq,); equal to ``q_start`` outside ``agents``.
        agents: the moving agent set.
        settings: planner settings (default: :class:`P2PSettings`).
        rng: source of OMPL's seed (default: ``settings.seed``).

    Returns:
        The result; on success ``path`` (m, nq) runs from ``q_start`` to ``q_goal``
        (on joints that turn without stop, to the angle of ``q_goal`` nearest
        ``q_start``: the shortest way round, whole turns away from ``q_goal``) and each straight segment is free at ``settings.verify_resolution``, with the
        clearance kept.

    Raises:
        BmmplanError: the goal moves a joint outside ``agents``, or the planner
            name is unknown.
    """
    cfg = settings or P2PSettings()
    t0 = time.perf_counter()
    start = np.asarray(q_start, dtype=float).copy()
    goal = robot.nearest_turn(start, np.asarray(q_goal, dtype=float))
    _check_locked(robot, start, goal, agents)
    if cfg.clearance > 0.0:
        checker = checker.keeping_clear(cfg.clearance, (start, goal))
    checks0 = checker.checks

    def finish(status: MotionStatus, path: FloatArray, message: str = "", planner: str = "") -> MotionResult:
        return MotionResult(
            status,
            np.asarray(path, dtype=float).reshape(-1, robot.nq),
            time.perf_counter() - t0,
            checker.checks - checks0,
            planner or cfg.planner,
            agents.name,
            message,
        )

    for status, q, what in (
        (MotionStatus.INVALID_START, start, "start"),
        (MotionStatus.INVALID_GOAL, goal, "goal"),
    ):
        problem = _invalid_reason(robot, checker, q)
        if problem:
            return finish(status, np.empty((0, robot.nq)), f"{what} {problem}")
    if cfg.try_direct and invalid_step(checker, np.array([start, goal]), cfg.verify_resolution) is None:
        return finish(MotionStatus.SUCCESS, np.array([start, goal]), planner="direct")
    seed = int(rng.integers(1, 2**31 - 1)) if rng is not None else max(1, cfg.seed)
    status, message, path = _solve(robot, checker, start, goal, agents, cfg, seed)
    fine = max(cfg.verify_resolution, cfg.resolution * cfg.refine_factor)
    if status is MotionStatus.COLLISION and fine < cfg.resolution:
        # a segment grazed an obstacle between two checks: plan again, checking
        # segments as finely as the final check nearly, instead of failing the branch
        logger.debug("p2p path collides between checks; planning again at resolution %.3g", fine)
        n = len(agents.agents)
        left = cfg.time_per_agent * n - (time.perf_counter() - t0)  # within the call's own limit
        finer = dataclasses.replace(cfg, resolution=fine, time_per_agent=max(left, 1e-3) / n)
        status, message, path = _solve(robot, checker, start, goal, agents, finer, seed + 1)
    return finish(status, path, message)


def _check_locked(robot: Robot, start: FloatArray, goal: FloatArray, agents: AgentSet) -> None:
    locked = [i for i in range(robot.nq) if i not in agents.indices]
    moved = [robot.joint_names[i] for i in locked if abs(goal[i] - start[i]) > 1e-9]
    if moved:
        raise BmmplanError(
            f"the goal moves joints outside the agent set {agents.name!r}: {', '.join(moved)}; "
            "plan with an agent set that contains them"
        )


def _invalid_reason(robot: Robot, checker: CollisionChecker, q: FloatArray) -> str:
    """Why ``q`` cannot be a start or goal ("" when it can)."""
    if not robot.within_limits(q):
        out = [robot.joint_names[i] for i in np.flatnonzero(robot.outside_limits(q))]
        return f"outside the joint limits of {', '.join(out)}"
    if not checker.is_valid(q):
        pairs = checker.colliding_pairs(q)
        return "in collision: " + (", ".join(f"{a}-{b}" for a, b in pairs) or "closer than the padding")
    return ""


def _space(
    robot: Robot, start: FloatArray, goal: FloatArray, agents: AgentSet, margin: float, frame: BaseFrame
) -> ob.StateSpace:
    """The moving joints' box in ``frame``: joint limits, the base x, y near the start and goal,
    a joint that turns without stop within half a turn beyond its start and goal."""
    idx = list(agents.indices)
    lo, hi = robot.lower[idx].copy(), robot.upper[idx].copy()
    ends = frame.local(np.array([start[idx], goal[idx]]))
    turns = robot.wrapping[idx]
    lo[turns] = ends.min(axis=0)[turns] - np.pi
    hi[turns] = ends.max(axis=0)[turns] + np.pi
    if frame.base:
        box = local_box(start[idx], goal[idx], margin, frame)
        bx, by, _ = frame.base
        lo[[bx, by]], hi[[bx, by]] = box[0], box[1]
    space = ob.RealVectorStateSpace(len(idx))
    bounds = ob.RealVectorBounds(len(idx))
    for k in range(len(idx)):
        bounds.setLow(k, float(lo[k]))
        bounds.setHigh(k, float(hi[k]))
    space.setBounds(bounds)
    return space


def _state(space: ob.StateSpace, values: FloatArray) -> ob.State:
    state = space.allocState()
    for k, v in enumerate(values):
        state[k] = float(v)
    return state


def _validity(
    robot: Robot, checker: CollisionChecker, q_full: FloatArray, idx: list[int], frame: BaseFrame
) -> Callable[[ob.State], bool]:
    """OMPL's validity callback: the state (in ``frame``) set into ``q_full`` and checked.

    It runs for every state OMPL checks (thousands a query), so it converts in plain
    floats: only the base's x, y and yaw leave the frame, and only the base's x, y
    can leave the joint limits (the box turned into the world may reach past them;
    the space's bounds keep every other joint within its own).
    """
    n, where = len(idx), np.asarray(idx)
    if not frame.base:

        def valid_arms(state: ob.State) -> bool:
            q_full[where] = state[0:n]  # a slice of the state: a list, faster than element by element
            return checker.is_valid(q_full)

        return valid_arms
    bx, by, byaw = frame.base
    ix, iy = idx[bx], idx[by]
    (c, ms), (s, _) = frame.rot
    ox, oy = (float(v) for v in frame.origin)
    lo_x, hi_x, lo_y, hi_y = robot.lower[ix], robot.upper[ix], robot.lower[iy], robot.upper[iy]

    def valid(state: ob.State) -> bool:
        values = state[0:n]
        x, y = values[bx], values[by]
        wx, wy = x * c + y * ms + ox, x * s + y * c + oy
        if not (lo_x <= wx <= hi_x and lo_y <= wy <= hi_y):
            return False  # the base's box in the start's frame may reach past its x, y limits
        values[bx], values[by], values[byaw] = wx, wy, values[byaw] + frame.yaw
        q_full[where] = values
        return checker.is_valid(q_full)

    return valid


def _make_planner(name: str, si: ob.SpaceInformation) -> ob.Planner:
    names = planner_names()
    if name not in names:
        raise BmmplanError(f"unknown OMPL planner {name!r}; available planners: {', '.join(names)}")
    return getattr(og, name)(si)


def _solve(
    robot: Robot,
    checker: CollisionChecker,
    start: FloatArray,
    goal: FloatArray,
    agents: AgentSet,
    cfg: P2PSettings,
    seed: int,
) -> tuple[MotionStatus, str, FloatArray]:
    """Run OMPL; returns the status, a message and the full-configuration path."""
    idx = list(agents.indices)
    limit = cfg.time_per_agent * len(agents.agents)
    with ompl_logging_to(logger):
        ou.RNG.setSeed(seed)
        frame = BaseFrame(robot, start, agents)
        space = _space(robot, start, goal, agents, cfg.base_margin, frame)
        setup = og.SimpleSetup(space)
        setup.setStateValidityChecker(_validity(robot, checker, start.copy(), idx, frame))
        si = setup.getSpaceInformation()
        # OMPL wants a fraction of the extent strictly between 0 and 1
        si.setStateValidityCheckingResolution(min(0.99, cfg.resolution / space.getMaximumExtent()))
        setup.setStartAndGoalStates(
            _state(space, frame.local(start[idx])), _state(space, frame.local(goal[idx]))
        )
        setup.setPlanner(_make_planner(cfg.planner, si))
        budget = 0 if cfg.planner in _THREADED else cfg.checks_per_agent * len(agents.agents)
        outcome = setup.solve(_termination(checker, limit, budget))
        kind = outcome.getStatus()
        if kind != ob.PlannerStatus.EXACT_SOLUTION:
            status, message = _failure(kind, outcome.asString(), limit)
            return status, message, np.empty((0, robot.nq))
        path = setup.getSolutionPath()
        raw = _extract(path, start, idx, frame)
        candidates = [raw]
        if cfg.simplify:
            # drop waypoints, then pull the path taut (the rope shortcut); over the
            # built-in scenarios' queries this took 40% fewer checks than OMPL's full
            # simplification and gave 25% faster motions
            simplifier = og.PathSimplifier(si)
            simplifier.reduceVertices(path)
            simplifier.ropeShortcutPath(path)
            candidates.insert(0, _extract(path, start, idx, frame))
            if cfg.smooth_steps > 0:
                simplifier.smoothBSpline(path, cfg.smooth_steps)
                candidates.insert(0, _extract(path, start, idx, frame))
        # rounded, then shortcut, then raw, none longer than raw: a rounded or shortcut
        # path may graze an obstacle between the planner's checks, then the next is taken
        candidates = [c for c in candidates if path_length(c) <= path_length(raw) + 1e-12]
    # plan_p2p checked the straight segment before calling: it failed
    checked: list[FloatArray] = [np.array([start, goal])] if cfg.try_direct else []
    for path in candidates:
        path[0], path[-1] = start, goal
        if any(c.shape == path.shape and np.array_equal(c, path) for c in checked):
            continue  # the same path as one that failed (nothing left to round)
        checked.append(path)
        if invalid_step(checker, path, cfg.verify_resolution) is None:
            return MotionStatus.SUCCESS, "", path
    return MotionStatus.COLLISION, "the path found collides when re-checked densely", np.empty((0, robot.nq))


def _extract(path: og.PathGeometric, start: FloatArray, idx: list[int], frame: BaseFrame) -> FloatArray:
    """OMPL's path (in ``frame``) as full world configurations, shape (m, nq)."""
    n = len(idx)
    out = np.repeat(start[None, :], path.getStateCount(), axis=0)
    for j in range(path.getStateCount()):
        state = path.getState(j)
        out[j, idx] = frame.world(np.array([state[k] for k in range(n)]))
    return out


# Planners that grow their roadmap in a thread of their own: a Python termination
# condition called from that thread would wait on the interpreter's lock forever.
_THREADED = frozenset({"PRM", "PRMstar", "LazyPRM", "LazyPRMstar", "SPARS", "SPARStwo"})


def _termination(checker: CollisionChecker, limit: float, budget: int) -> ob.PlannerTerminationCondition:
    """Stop after ``limit`` seconds or ``budget`` collision checks (0: time only)."""
    if budget <= 0:
        return ob.timedPlannerTerminationCondition(limit)
    t_end = time.perf_counter() + limit
    checks0 = checker.checks

    def done() -> bool:
        return time.perf_counter() > t_end or (budget > 0 and checker.checks - checks0 > budget)

    return ob.PlannerTerminationCondition(done)


def _failure(kind: object, text: str, limit: float) -> tuple[MotionStatus, str]:
    """Our status for an OMPL planner status other than an exact solution."""
    status = ob.PlannerStatus
    if kind == status.TIMEOUT:
        return (
            MotionStatus.TIMEOUT,
            f"no path within the limit of {limit:.3g} s or its collision-check budget",
        )
    if kind == status.APPROXIMATE_SOLUTION:
        return (
            MotionStatus.TIMEOUT,
            f"only an approximate path within the limit of {limit:.3g} s or its check budget",
        )
    if kind == status.INVALID_START:
        return MotionStatus.INVALID_START, "OMPL rejected the start state"
    if kind == status.INVALID_GOAL:
        return MotionStatus.INVALID_GOAL, "OMPL rejected the goal state"
    return MotionStatus.PLANNER_FAILED, f"OMPL stopped: {text}"
