"""The compacted plan's trajectory and, at each segment's start, its whole world."""

from __future__ import annotations

import numpy as np

from bmmplan.parallel.blocks import Placed, state_after
from bmmplan.paths.result import Trajectory
from bmmplan.problem.model import Problem
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.world.state import WorldState


def world_at(problem: Problem, placed: list[Placed], t: float) -> WorldState:
    """The whole world from instant ``t`` until the next segment starts.

    The latest block (in the sequential order) that has started knows the effects
    of every block before it, but it imagines those it overlaps as finished; each
    block still running knows its own objects. So the world is the latest
    block's, with each running block's objects (held or resting) taken from it.
    """
    started = [p for p in placed if p.start <= t + 1e-9]
    latest = started[-1]
    world = state_after(latest, t)
    for p in started[:-1]:
        if p.end <= t + 1e-9:
            continue
        mine, group = state_after(p, t), p.block.objects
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
