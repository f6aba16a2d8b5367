"""Where every object is at every instant, rebuilt from the file alone.

The validator's own reading of the plan: an object held is at its carrying
arm's end-effector pose (forward kinematics of the file's trajectory) times
``ee_to_object``; an object not held rests where it was last let go (the hand's
pose at that release), or at the problem's initial pose.

Segments may overlap in time (parallel execution). A segment's ``held`` list
says what the robot holds from the segment's start until the next segment (in
start order) starts: that stretch is *epoch* ``i``. In a sequential plan an
epoch is its segment. The world changes only where segments start: grasps and
releases are where the lists of consecutive segments differ; the file's
``events`` are checked against them, not trusted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from bmmplan.geometry import FloatArray, Pose
from bmmplan.problem.model import Problem
from bmmplan.robot.agents import ARMS, Agent
from bmmplan.robot.robot import Robot
from bmmplan.validation.plan_file import Held, PlanFile, SegmentRecord


@dataclass(frozen=True)
class Transition:
    """A change of who holds an object, between two segments.

    Attributes:
        time: when [s] (the start of ``segment``).
        kind: ``grasp`` or ``release``.
        object: the object.
        arms: the arms that take hold, or that let go.
        segment: the segment that starts with it.
    """

    time: float
    kind: str
    object: str
    arms: frozenset[Agent]
    segment: int


def row_at(times: FloatArray, values: FloatArray, t: float) -> FloatArray:
    """Rows of ``values`` (shape (k, n)) at time ``t``, linear between samples ``times`` (k,)."""
    k = int(np.searchsorted(times, t))
    if k <= 0:
        return np.array(values[0], dtype=float)
    if k >= len(times):
        return np.array(values[-1], dtype=float)
    t0, t1 = float(times[k - 1]), float(times[k])
    s = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
    return np.asarray((1.0 - s) * values[k - 1] + s * values[k], dtype=float)


class Timeline:
    """Robot configurations and object poses along a plan."""

    def __init__(self, plan: PlanFile, problem: Problem, robot: Robot) -> None:
        """Rebuild the plan's object states.

        Args:
            plan: the plan as read from its file (its names checked against the problem).
            problem: the problem (objects' shapes and initial poses).
            robot: the robot (forward kinematics).
        """
        self.plan = plan
        self.problem = problem
        self.robot = robot
        self._model = robot.model
        self._data = robot.model.createData()
        self._ee_ids = {arm: int(robot.model.getFrameId(robot.ee_frames[arm])) for arm in ARMS}
        self.initial: dict[str, Pose] = {o.name: o.pose for o in problem.objects}
        self.rest: list[dict[str, Pose]] = []
        self.held: list[dict[str, Held]] = []
        self.transitions: list[Transition] = []
        self._rebuild()
        self.final: dict[str, Pose] = self._final()

    @property
    def segments(self) -> tuple[SegmentRecord, ...]:
        """The plan's segments."""
        return self.plan.segments

    @property
    def end_time(self) -> float:
        """The last sample's time [s]."""
        return float(self.plan.times[-1])

    # ------------------------------------------------------------------ kinematics
    def q_at(self, t: float) -> FloatArray:
        """The configuration at time ``t`` [s], linear between samples, shape (nq,)."""
        return row_at(self.plan.times, self.plan.positions, t)

    def ee_poses(self, q: FloatArray) -> dict[Agent, pin.SE3]:
        """World poses of both end effectors at ``q``."""
        pin.framesForwardKinematics(self._model, self._data, np.asarray(q, dtype=float))
        return {arm: self._data.oMf[fid].copy() for arm, fid in self._ee_ids.items()}

    def held_pose(self, held: Held, q: FloatArray) -> Pose:
        """World pose of a held object at configuration ``q``."""
        return Pose.from_se3(self.ee_poses(q)[held.arm] * held.ee_to_object.to_se3())

    # ------------------------------------------------------------------ objects
    def lane_next(self, segment: int) -> int | None:
        """The next segment of the same task, if any."""
        task = self.segments[segment].task
        return next((s.index for s in self.segments[segment + 1 :] if s.task == task), None)

    def lane_previous(self, segment: int) -> int | None:
        """The previous segment of the same task, if any."""
        task = self.segments[segment].task
        return next((s.index for s in reversed(self.segments[:segment]) if s.task == task), None)

    def segment_at(self, t: float) -> int:
        """The epoch at ``t``: the last segment that starts before ``t`` (0 up to the first start)."""
        i = 0
        for seg in self.segments:
            if seg.start < t:
                i = seg.index
        return i

    def held_in(self, epoch: int, name: str) -> Held | None:
        """How an object is held in an epoch, if it is."""
        return self.held[epoch].get(name)

    def object_pose(self, name: str, t: float) -> Pose:
        """An object's world pose at time ``t`` [s]."""
        if t > self.last_end:
            return self.final[name]
        i = self.segment_at(t)
        held = self.held_in(i, name)
        if held is not None:
            return self.held_pose(held, self.q_at(t))
        return self.rest[i][name]

    def holders_at(self, name: str, segment: int) -> frozenset[Agent]:
        """The arms holding an object in an epoch (empty when it rests)."""
        held = self.held_in(segment, name)
        return held.holders if held is not None else frozenset()

    @property
    def last_end(self) -> float:
        """When the last segment ends [s]."""
        return max(s.end for s in self.segments)

    def _rebuild(self) -> None:
        rest = dict(self.initial)
        names = list(self.initial)
        for seg in self.segments:
            prev = self.segments[seg.index - 1] if seg.index > 0 else None
            for name in names:
                before = self.holders_at(name, prev.index) if prev is not None else frozenset()
                now = seg.holding(name)
                if before == (now.holders if now is not None else frozenset()):
                    continue
                if before:
                    assert prev is not None
                    held = prev.holding(name)
                    assert held is not None
                    rest[name] = self.held_pose(held, self.q_at(seg.start))
                    self.transitions.append(Transition(seg.start, "release", name, before, seg.index))
                if now is not None:
                    self.transitions.append(Transition(seg.start, "grasp", name, now.holders, seg.index))
            self.held.append({h.object: h for h in seg.held})
            self.rest.append(dict(rest))

    def _final(self) -> dict[str, Pose]:
        q_end = self.q_at(self.last_end)
        out = dict(self.rest[-1])
        for held in self.held[-1].values():
            out[held.object] = self.held_pose(held, q_end)
        return out
