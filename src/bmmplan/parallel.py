"""Parallel execution: a sequential plan compacted so that independent tasks overlap.

The search lays every segment end to end. :func:`compact` takes that layout
and moves each task's block of segments (its motion, unchanged) as early as it
can, task by task in the sequential order:

- no earlier than the previous task starts (starts keep the sequential order);
- after every earlier task it *conflicts* with: one that shares an agent (an
  embedded task also occupies its container's agents, which hold its object
  still), one that a relation links to it (precedence, immediacy, concurrence),
  one whose object is the same as its own or rests on it (or it on that), and
  every earlier task when either of the two moves the base: a base motion moves
  the whole robot, so a task with the base overlaps nothing;
- at a start where its motion, timed, clears the other arm and what the
  overlapping tasks hold or have moved: every configuration of the overlap,
  every :data:`CHECK_DT` seconds, is checked for contact between this task's arm
  links and objects and the other arm's links and the overlapping tasks' objects.
  A start that collides is put off to the next instant an overlapping task
  ends; at the latest the task starts when every earlier task has ended, where
  the world is the one it was planned in.

Each agent's joints follow its own tasks' segments and hold still in between,
so every trajectory stays continuous and every grasp and release happens at a
segment boundary of its arm, at rest. See docs/solution-format.md ("Parallel
execution") for why the motion is checked one task against the others' timed
motion rather than planned jointly.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from bmmplan.paths.result import Trajectory
from bmmplan.plan import Plan, TimedSegment, records_of
from bmmplan.problem.model import Problem
from bmmplan.robot.agents import ARMS, Agent
from bmmplan.robot.checker_cache import CheckerCache
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Attachment, Obstacle, Scene
from bmmplan.world.state import WorldState

logger = logging.getLogger(__name__)

CHECK_DT = 0.005
"""Time step [s] between the configurations of an overlap that are collision-checked."""


@dataclass(frozen=True, eq=False)
class Block:
    """One task's segments, contiguous in the sequential plan.

    Attributes:
        task: the task.
        agents: its agent set's agents (those whose joints its segments drive).
        occupies: ``agents`` plus, for an embedded task, its containers' agents.
        objects: its object and every object that rests on it or it on, at any time.
        segments: its segments, as laid out sequentially.
    """

    task: str
    agents: frozenset[Agent]
    occupies: frozenset[Agent]
    objects: frozenset[str]
    segments: tuple[TimedSegment, ...]

    @property
    def start(self) -> float:
        """Its sequential start [s]."""
        return self.segments[0].start

    @property
    def duration(self) -> float:
        """Its length [s]."""
        return self.segments[-1].end - self.segments[0].start

    def segment_at(self, local: float) -> TimedSegment:
        """The segment running ``local`` seconds after the block starts."""
        t = self.start + local
        for seg in self.segments:
            if t <= seg.end:
                return seg
        return self.segments[-1]


def blocks_of(plan: Plan, problem: Problem) -> list[Block] | None:
    """The plan's tasks as blocks, in sequential order; ``None`` when a task's
    segments are not contiguous (then the plan stays sequential)."""
    runs: list[list[TimedSegment]] = []
    for seg in plan.segments:
        if runs and runs[-1][0].segment.task == seg.segment.task:
            runs[-1].append(seg)
        else:
            runs.append([seg])
    if len({r[0].segment.task for r in runs}) != len(runs):
        return None
    agents = {r.task: frozenset(Agent(a) for a in r.agents.split("+")) for r in plan.schedule}
    groups = _object_groups(plan, problem)
    out = []
    for run in runs:
        task = run[0].segment.task
        occupies = agents[task].union(*(agents[c] for c in _containers(problem, task) if c in agents))
        objects = groups[problem.network.task(task).object]
        out.append(Block(task, agents[task], occupies, objects, tuple(run)))
    return out


def _containers(problem: Problem, task: str) -> tuple[str, ...]:
    return tuple(
        r.first for r in problem.network.relations if r.kind.value == "concurrence" and r.second == task
    )


def _object_groups(plan: Plan, problem: Problem) -> dict[str, frozenset[str]]:
    """Each object's group: the objects linked to it by resting on one another, at any time."""
    pairs = {(o.name, o.rests_on) for o in problem.objects if o.rests_on is not None}
    for seg in plan.segments:
        pairs.update(seg.segment.state.supports)
    group = {o.name: {o.name} for o in problem.objects}
    for a, b in pairs:
        merged = group[a] | group[b]
        for name in merged:
            group[name] = merged
    return {name: frozenset(g) for name, g in group.items()}


def _related(problem: Problem, a: str, b: str) -> bool:
    return any({r.first, r.second} == {a, b} for r in problem.network.relations)


def conflicts(problem: Problem, a: Block, b: Block) -> bool:
    """True when ``b`` may not overlap ``a`` (see the module docstring)."""
    return bool(
        a.occupies & b.occupies
        or Agent.BASE in a.agents | b.agents
        or a.objects & b.objects
        or _related(problem, a.task, b.task)
    )


@dataclass(frozen=True, eq=False)
class Placed:
    """A block at its new start [s]."""

    block: Block
    start: float

    @property
    def end(self) -> float:
        """Its new end [s]."""
        return self.start + self.block.duration


class _Composer:
    """The full configuration at any instant of a partly placed schedule."""

    def __init__(self, robot: Robot, q_start: np.ndarray) -> None:
        self.robot = robot
        self.q_start = np.asarray(q_start, dtype=float)
        self.lanes: dict[Agent, list[Placed]] = {a: [] for a in Agent}

    def add(self, placed: Placed) -> None:
        for agent in placed.block.agents:
            self.lanes[agent].append(placed)

    def at(self, t: float) -> np.ndarray:
        """Configuration at ``t`` [s], shape (nq,)."""
        q = self.q_start.copy()
        for agent, lane in self.lanes.items():
            idx = list(self.robot.indices(agent))
            last = next((p for p in reversed(lane) if p.start <= t + 1e-12), None)
            if last is None:
                continue
            local = min(t - last.start, last.block.duration)
            seg = last.block.segment_at(local)
            q[idx] = seg.segment.trajectory.sample(last.block.start + local - seg.start)[idx]
        return q


def compact(plan: Plan, problem: Problem, robot: Robot, checkers: CheckerCache, q_start: np.ndarray) -> Plan:
    """The plan with independent tasks overlapping (module docstring); ``plan`` itself
    when its tasks cannot be cut into blocks."""
    blocks = blocks_of(plan, problem)
    if blocks is None or len(blocks) < 2:
        return plan
    clearance = _Clearance(problem, robot, checkers)
    composer = _Composer(robot, q_start)
    placed: list[Placed] = []
    for block in blocks:
        start = _earliest(problem, block, placed, composer, clearance)
        placed.append(Placed(block, start))
        composer.add(placed[-1])
    if all(abs(p.start - p.block.start) <= 1e-9 for p in placed):
        return plan
    shifted = [
        TimedSegment(s.segment, p.start + s.start - p.block.start, s.window)
        for p in placed
        for s in p.block.segments
    ]
    shifted.sort(key=lambda s: (s.start, s.window))
    segments = [TimedSegment(s.segment, s.start, s.window, _world(problem, placed, s.start)) for s in shifted]
    trajectory = compose(robot, placed, q_start)
    records = records_of(problem, plan.schedule, segments)
    logger.info(
        "parallel execution: %.2f s (sequential %.2f s, %d collision checks)",
        trajectory.duration,
        plan.cost,
        clearance.checks,
    )
    return Plan(records, tuple(segments), trajectory, plan.final_state, plan.cost)


def _earliest(
    problem: Problem, block: Block, placed: list[Placed], composer: _Composer, clear: _Clearance
) -> float:
    """The block's start: the earliest allowed one at which it clears the others."""
    safe = max((p.end for p in placed), default=0.0)
    if Agent.BASE in block.agents:
        return safe
    lo = max(
        [placed[-1].start if placed else 0.0] + [p.end for p in placed if conflicts(problem, p.block, block)]
    )
    for start in sorted({lo} | {p.end for p in placed if lo < p.end < safe}):
        if start >= safe - 1e-9:
            break
        if clear.clears(block, start, [p for p in placed if p.end > start + 1e-9], composer):
            return start
    return safe


class _Clearance:
    """Checks a block shifted in time against the motion of the blocks it overlaps."""

    def __init__(self, problem: Problem, robot: Robot, checkers: CheckerCache) -> None:
        self.problem = problem
        self.robot = robot
        self.checkers = checkers
        self.checks = 0
        self._memo: dict[tuple[tuple[int, frozenset[str]], ...], CollisionChecker] = {}
        model = robot.model
        by_q = {i: agent for agent in Agent for i in robot.indices(agent)}
        self.link_agent: dict[str, Agent] = {}
        for frame in model.frames:
            joint = int(frame.parentJoint)
            if joint > 0 and model.joints[joint].idx_q in by_q:
                self.link_agent[frame.name] = by_q[model.joints[joint].idx_q]

    def clears(self, block: Block, start: float, others: list[Placed], composer: _Composer) -> bool:
        """True when ``block`` started at ``start`` touches none of ``others``' arms and objects."""
        if not others:
            return True
        times = np.arange(start, start + block.duration, CHECK_DT)
        times = np.append(times, start + block.duration)
        mine_arms = set(block.agents & set(ARMS))
        for t in times:
            local = float(t - start)
            seg = block.segment_at(local)
            q = composer.at(float(t))
            idx = [i for a in block.agents for i in self.robot.indices(a)]
            q[idx] = seg.segment.trajectory.sample(block.start + local - seg.start)[idx]
            running = [p for p in others if p.start <= t <= p.end + 1e-9]
            world = [(block.objects, seg.segment.state)] + [
                (p.block.objects, _state_at(p, float(t))) for p in running
            ]
            if not self._free(q, world, mine_arms, block.objects):
                logger.debug("parallel: %s collides at %.3f s when started at %.3f s", block.task, t, start)
                return False
        return True

    def _free(
        self,
        q: np.ndarray,
        world: list[tuple[frozenset[str], WorldState]],
        mine_arms: set[Agent],
        mine_objects: frozenset[str],
    ) -> bool:
        key = tuple((id(state), objects) for objects, state in world)
        known = {name for objects, _ in world for name in objects}
        if key not in self._memo:
            self._memo[key] = self._checker(world)
        checker = self._memo[key]
        self.checks += 1
        if checker.is_valid(q):
            return True
        for a, b in checker.colliding_pairs(q):
            sides = {
                self._side(a, mine_arms, mine_objects, known),
                self._side(b, mine_arms, mine_objects, known),
            }
            if sides == {True, False}:
                return False
        return True

    def _checker(self, world: list[tuple[frozenset[str], WorldState]]) -> CollisionChecker:
        """A checker of the world's objects alone: resting ones as obstacles, held ones attached."""
        obstacles: list[Obstacle] = []
        attachments: list[Attachment] = []
        for objects, state in world:
            carried = {a.name: a for a in state.attachments(self.problem)}
            for name in sorted(objects):
                if name in carried:
                    attachments.append(carried[name])
                else:
                    obstacles.append(Obstacle(name, self.problem.object(name).shape, state.pose(name)))
        return self.checkers.get(Scene(tuple(obstacles)), tuple(attachments))

    def _side(self, body: str, arms: set[Agent], objects: frozenset[str], known: set[str]) -> bool | None:
        """True for this block's arm links and objects, False for the other arm's and the
        overlapping blocks' objects, ``None`` for the base and anything else."""
        agent = self.link_agent.get(body)
        if agent is not None:
            return None if agent is Agent.BASE else agent in arms
        if body in objects:
            return True
        return False if body in known else None


def _state_at(placed: Placed, t: float) -> WorldState:
    return placed.block.segment_at(t - placed.start).segment.state


def _state_after(placed: Placed, t: float) -> WorldState:
    """The block's world from instant ``t`` on: its last segment that has started by ``t``."""
    state = placed.block.segments[0].segment.state
    for seg in placed.block.segments:
        if placed.start + seg.start - placed.block.start <= t + 1e-9:
            state = seg.segment.state
    return state


def _world(problem: Problem, placed: list[Placed], t: float) -> WorldState:
    """The whole world from instant ``t`` until the next segment starts.

    The latest block (in the sequential order) that has started knows the effects
    of every block before it, but it imagines those it overlaps as finished; each
    block still running knows its own objects. So the world is the latest
    block's, with each running block's objects (held or resting) taken from it.
    """
    started = [p for p in placed if p.start <= t + 1e-9]
    latest = started[-1]
    world = _state_after(latest, t)
    for p in started[:-1]:
        if p.end <= t + 1e-9:
            continue
        mine, group = _state_after(p, t), p.block.objects
        world = world.evolve(
            poses=tuple((n, mine.pose(n) if n in group else pose) for n, pose in world.poses),
            holdings=tuple(h for h in world.holdings if h.object not in group)
            + tuple(h for h in mine.holdings if h.object in group),
            supports=tuple(x for x in world.supports if x[0] not in group)
            + tuple(x for x in mine.supports if x[0] in group),
        )
    return world


def compose(robot: Robot, placed: list[Placed], q_start: np.ndarray) -> Trajectory:
    """One trajectory of every joint: each agent follows its blocks' segments and holds still
    in between; sampled at every segment's own sample times (positions and velocities on the
    segments' cubic interpolation, accelerations linear between their samples)."""
    stamps = [np.asarray(q_start, dtype=float)[None, :]]
    times = [np.array([0.0])]
    for p in placed:
        for s in p.block.segments:
            times.append(
                s.segment.trajectory.times - s.segment.trajectory.times[0] + p.start + s.start - p.block.start
            )
    grid = np.unique(np.round(np.concatenate(times), 9))
    nq = robot.nq
    pos = np.repeat(stamps[0], grid.size, axis=0)
    vel = np.zeros((grid.size, nq))
    acc = np.zeros((grid.size, nq))
    for agent in Agent:
        idx = np.asarray(robot.indices(agent), dtype=np.intp)
        lane = [p for p in placed if agent in p.block.agents]
        for p in lane:
            for s in p.block.segments:
                traj = s.segment.trajectory
                t0 = p.start + s.start - p.block.start
                inside = np.flatnonzero((grid >= t0 - 1e-9) & (grid <= t0 + traj.duration + 1e-9))
                local = grid[inside] - t0 + traj.times[0]
                pos[np.ix_(inside, idx)] = traj.sample(local)[:, idx]
                vel[np.ix_(inside, idx)] = traj.sample(local, 1)[:, idx]
                acc[np.ix_(inside, idx)] = _linear(traj.times, traj.accelerations, local)[:, idx]
            after = np.flatnonzero(grid > p.end + 1e-9)
            pos[np.ix_(after, idx)] = p.block.segments[-1].segment.trajectory.end[idx]
            vel[np.ix_(after, idx)] = 0.0
            acc[np.ix_(after, idx)] = 0.0
    return Trajectory(grid, pos, vel, acc)


def _linear(times: np.ndarray, values: np.ndarray, at: np.ndarray) -> np.ndarray:
    return np.stack([np.interp(at, times, values[:, j]) for j in range(values.shape[1])], axis=1)
