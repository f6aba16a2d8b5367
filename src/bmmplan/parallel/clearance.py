"""Whether a block, shifted in time, clears the other arm and the overlapping blocks' objects."""

from __future__ import annotations

import logging

import numpy as np

from bmmplan.parallel.blocks import Block, Placed, state_at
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

CLEARANCE = 0.01
"""Distance [m] the overlapping tasks' bodies keep from each other: the check looks at
instants :data:`CHECK_DT` apart, and the bodies may not graze in between."""


class Composer:
    """The full configuration at any instant of a partly placed schedule."""

    def __init__(self, robot: Robot, q_start: np.ndarray) -> None:
        self.robot = robot
        self.q_start = np.asarray(q_start, dtype=float)
        self.lanes: dict[Agent, list[Placed]] = {a: [] for a in Agent}

    def add(self, placed: Placed) -> None:
        """Make a placed block part of the schedule."""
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


class Clearance:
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

    def clears(self, block: Block, start: float, others: list[Placed], composer: Composer) -> bool:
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
                (p.block.objects, state_at(p, float(t))) for p in running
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
