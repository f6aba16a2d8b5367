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
        problem: Problem, branches: list[tuple[Node, ...]], windows: list[WindowPlan], q_start: FloatArray
    ) -> Plan:
        """Lay the windows' segments end to end and derive the schedule.

        Args:
            problem: the problem (relations, for container tasks' ends).
            branches: each window's branch, in window order.
            windows: each window's motion, in window order.
            q_start: the robot's start configuration, shape (nq,).
        """
        placed: list[TimedSegment] = []
        t = 0.0
        for w, wp in enumerate(windows):
            for seg in wp.segments:
                placed.append(TimedSegment(seg, t, w))
                t += seg.trajectory.duration
        trajectory = _join([p.segment.trajectory for p in placed]) if placed else hold(q_start, 0.0)
        records: dict[str, TaskRecord] = {}
        # the arms that gripped, as the motion layer ran each task (without spatial
        # checks, the motion layer itself chose them)
        gripped = {a.task: a.grip_arms for a in windows[-1].end_state.assignments} if windows else {}
        for w, nodes in enumerate(branches):
            for node in nodes:
                assert node.task is not None and node.agent_set is not None
                mine = [p for p in placed if p.segment.task == node.task]
                start = mine[0].start if mine else 0.0
                end = mine[-1].end if mine else start
                grips = tuple(a.value for a in gripped.get(node.task, ()))
                records[node.task] = TaskRecord(node.task, w, node.agent_set.name, grips, start, end)
        for name in list(records):
            embedded = problem.network.embedded_in(name)
            if embedded and problem.network.task(name).hold:
                r = records[name]
                end = max([r.end] + [records[e].end for e in embedded if e in records])
                records[name] = TaskRecord(r.task, r.window, r.agents, r.grip_arms, r.start, end)
        order = sorted(records.values(), key=lambda r: (r.start, r.window))
        return Plan(tuple(order), tuple(placed), trajectory, windows[-1].end_state)


def _join(parts: list[Trajectory]) -> Trajectory:
    """Concatenate trajectories that meet at rest, in one pass."""
    times: list[FloatArray] = [parts[0].times]
    pos, vel, acc = [parts[0].positions], [parts[0].velocities], [parts[0].accelerations]
    t_end = float(parts[0].times[-1])
    for part in parts[1:]:
        if part.times.shape[0] < 2:
            continue
        times.append(part.times[1:] - part.times[0] + t_end)
        pos.append(part.positions[1:])
        vel.append(part.velocities[1:])
        acc.append(part.accelerations[1:])
        t_end = float(times[-1][-1])
    return Trajectory(np.concatenate(times), np.vstack(pos), np.vstack(vel), np.vstack(acc))
