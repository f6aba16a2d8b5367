"""A plan (the paper's Θ): assignments, schedule and the robot's timed trajectory."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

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
    """A segment placed on the plan's time line.

    Attributes:
        segment: the segment.
        start: when it starts [s].
        window: its window.
        world: the whole world from its start until the next segment starts, where
            tasks overlap (``None``: the segment's own state, as in a sequential plan).
    """

    segment: Segment
    start: float
    window: int
    world: WorldState | None = None

    @property
    def state(self) -> WorldState:
        """What is held and where objects rest from its start until the next segment starts."""
        return self.world if self.world is not None else self.segment.state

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
    sequential_cost: float | None = None

    @property
    def cost(self) -> float:
        """Trajectory execution time [s]: the quantity the search minimises."""
        return self.trajectory.duration

    @property
    def sequential_time(self) -> float:
        """Execution time of the same motion with every segment end to end [s]."""
        return self.cost if self.sequential_cost is None else self.sequential_cost

    @property
    def parallel(self) -> bool:
        """True when some segments overlap in time (the plan was compacted)."""
        return self.sequential_cost is not None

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
        t, at = 0.0, np.asarray(q_start, dtype=float)
        for w, wp in enumerate(windows):
            for seg in wp.segments:
                seg = _continued(seg, at, turns)
                placed.append(TimedSegment(seg, t, w))
                t += seg.trajectory.duration
                at = seg.trajectory.positions[-1]
        parts = [p.segment.trajectory for p in placed]
        trajectory = _join(parts) if placed else hold(q_start, 0.0)
        assigned = []
        # the arms that gripped, as the motion layer ran each task (without spatial
        # checks, the motion layer itself chose them)
        gripped = {a.task: a.grip_arms for a in windows[-1].end_state.assignments} if windows else {}
        for w, nodes in enumerate(branches):
            for node in nodes:
                assert node.task is not None and node.agent_set is not None
                grips = tuple(a.value for a in gripped.get(node.task, ()))
                assigned.append(TaskRecord(node.task, w, node.agent_set.name, grips, 0.0, 0.0))
        return Plan(records_of(problem, assigned, placed), tuple(placed), trajectory, windows[-1].end_state)


def records_of(
    problem: Problem, assigned: Sequence[TaskRecord], placed: Sequence[TimedSegment]
) -> tuple[TaskRecord, ...]:
    """The schedule: each task's record with the span of its placed segments, in start order.

    A task runs from its first segment's start to its last one's end; a container
    that holds its object ends with its last embedded task.
    """
    records: dict[str, TaskRecord] = {}
    for r in assigned:
        mine = [p for p in placed if p.segment.task == r.task]
        start = mine[0].start if mine else 0.0
        end = max(p.end for p in mine) if mine else start
        records[r.task] = replace(r, start=start, end=end)
    for name in list(records):
        embedded = problem.network.embedded_in(name)
        if embedded and problem.network.task(name).hold:
            r = records[name]
            end = max([r.end] + [records[e].end for e in embedded if e in records])
            records[name] = replace(r, end=end)
    return tuple(sorted(records.values(), key=lambda r: (r.start, r.window)))


def _continued(seg: Segment, at: FloatArray, turns: np.ndarray | None) -> Segment:
    """``seg`` shifted by whole turns on the ``turns`` joints so that it starts at ``at``
    (a motion planned the shortest way round ends at an equivalent of its goal, and
    the next segment starts from the goal itself)."""
    if turns is None or seg.trajectory.positions.shape[0] == 0:
        return seg
    gap = seg.trajectory.positions[0] - at
    shift = np.where(turns, -2.0 * np.pi * np.round(gap / (2.0 * np.pi)), 0.0)
    if not shift.any():
        return seg
    traj = seg.trajectory
    return replace(seg, trajectory=replace(traj, positions=traj.positions + shift))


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
