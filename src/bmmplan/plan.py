"""A plan (the paper's Θ): assignments, schedule and the robot's timed trajectory."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bmmplan.assignment.node import Node
from bmmplan.geometry import FloatArray
from bmmplan.motion.window import Segment, WindowPlan
from bmmplan.paths.result import Trajectory, hold
from bmmplan.problem.model import Problem
from bmmplan.world.state import WorldState


@dataclass(frozen=True)
class TaskRecord:
    """When a task ran and who did it.

    Attributes:
        task: the task's name.
        window: its temporal window (0-based).
        agents: the agent set's name.
        grip_arms: the arms that held its object, carrying arm first.
        start: when its first motion starts [s].
        end: when it ends [s]: its last motion's end, or for a container the end
            of its last embedded task, when it lets go.
    """

    task: str
    window: int
    agents: str
    grip_arms: tuple[str, ...]
    start: float
    end: float

    @property
    def duration(self) -> float:
        """end - start [s]."""
        return self.end - self.start


@dataclass(frozen=True, eq=False)
class TimedSegment:
    """A segment placed on the plan's time line."""

    segment: Segment
    start: float
    window: int

    @property
    def end(self) -> float:
        """When the segment ends [s]."""
        return self.start + self.segment.trajectory.duration


@dataclass(frozen=True, eq=False)
class Plan:
    """A complete plan: what each task was given, when it ran, how the robot moves."""

    schedule: tuple[TaskRecord, ...]
    segments: tuple[TimedSegment, ...]
    trajectory: Trajectory
    final_state: WorldState

    @property
    def cost(self) -> float:
        """Trajectory execution time [s]: the quantity the search minimises."""
        return self.trajectory.duration

    def assignment(self) -> dict[str, str]:
        """Task name -> agent set name."""
        return {r.task: r.agents for r in self.schedule}

    @staticmethod
    def build(
        problem: Problem,
        branches: list[tuple[Node, ...]],
        windows: list[WindowPlan],
        q_start: FloatArray,
        turns: np.ndarray | None = None,
    ) -> Plan:
        """Lay the windows' segments end to end and derive the schedule.

        Args:
            problem: the problem (relations, for container tasks' ends).
            branches: each window's branch, in window order.
            windows: each window's motion, in window order.
            q_start: the robot's start configuration, shape (nq,).
            turns: which joints turn without stop, shape (nq,) bools: a segment
                that starts whole turns from where the previous one ended (a motion
                planned the shortest way round ends at an equivalent of its goal)
                is shifted by those turns, so that the trajectory is continuous.
        """
        placed: list[TimedSegment] = []
        t = 0.0
        for w, wp in enumerate(windows):
            for seg in wp.segments:
                placed.append(TimedSegment(seg, t, w))
                t += seg.trajectory.duration
        parts = [p.segment.trajectory for p in placed]
        trajectory = _join(parts, turns) if placed else hold(q_start, 0.0)
        records: dict[str, TaskRecord] = {}
        for w, nodes in enumerate(branches):
            for node in nodes:
                assert node.task is not None and node.agent_set is not None
                mine = [p for p in placed if p.segment.task == node.task]
                start = mine[0].start if mine else 0.0
                end = mine[-1].end if mine else start
                grips = tuple(a.value for a, _ in node.keyframes.grips) if node.keyframes else ()
                records[node.task] = TaskRecord(node.task, w, node.agent_set.name, grips, start, end)
        for name in list(records):
            embedded = problem.network.embedded_in(name)
            if embedded and problem.network.task(name).hold:
                r = records[name]
                end = max([r.end] + [records[e].end for e in embedded if e in records])
                records[name] = TaskRecord(r.task, r.window, r.agents, r.grip_arms, r.start, end)
        order = sorted(records.values(), key=lambda r: (r.start, r.window))
        return Plan(tuple(order), tuple(placed), trajectory, windows[-1].end_state)


def _join(parts: list[Trajectory], turns: np.ndarray | None) -> Trajectory:
    """Concatenate trajectories that meet at rest (up to whole turns on ``turns``), in one pass."""
    times: list[FloatArray] = [parts[0].times]
    pos, vel, acc = [parts[0].positions], [parts[0].velocities], [parts[0].accelerations]
    t_end = float(parts[0].times[-1])
    for part in parts[1:]:
        if part.times.shape[0] < 2:
            continue
        times.append(part.times[1:] - part.times[0] + t_end)
        shift = np.zeros(part.positions.shape[1])
        if turns is not None:
            gap = part.positions[0] - pos[-1][-1]
            shift = np.where(turns, -2.0 * np.pi * np.round(gap / (2.0 * np.pi)), 0.0)
        pos.append(part.positions[1:] + shift)
        vel.append(part.velocities[1:])
        acc.append(part.accelerations[1:])
        t_end = float(times[-1][-1])
    return Trajectory(np.concatenate(times), np.vstack(pos), np.vstack(vel), np.vstack(acc))
