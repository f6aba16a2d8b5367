"""The plan at chosen instants: robot configurations and object poses, from a solution's data.

Everything here reads the solution dict (``docs/solution-format.md``), never the
planner's internals, so the views show what the file says.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from bmmplan.errors import BmmplanError
from bmmplan.geometry import FloatArray, parse_pose
from bmmplan.problem.model import Problem
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot


@dataclass(frozen=True)
class FrameTimes:
    """Evenly spaced instants of plan time.

    Attributes:
        times: the instants [s], shape (k,), from 0 to the plan's end.
        fps: frames per second of plan time (lower than asked when the frame cap bites).
    """

    times: FloatArray
    fps: float


def frame_times(duration: float, fps: float, max_frames: int) -> FrameTimes:
    """Instants ``k / fps`` from 0 to ``duration``, at most ``max_frames`` of them.

    Args:
        duration: the plan's execution time [s].
        fps: wanted frames per second of plan time.
        max_frames: the cap; a long plan gets a lower rate.

    Raises:
        BmmplanError: a non-positive rate or a cap under two frames.
    """
    if fps <= 0 or max_frames < 2:
        raise BmmplanError(
            f"frame rate must be positive and the frame cap at least 2, got {fps}, {max_frames}"
        )
    if duration <= 0:
        return FrameTimes(np.zeros(1), fps)
    rate = min(fps, (max_frames - 1) / duration)
    count = min(max_frames, math.ceil(duration * rate - 1e-9) + 1)
    times = np.minimum(np.arange(count) / rate, duration)
    return FrameTimes(times, rate)


def configurations(data: Mapping[str, Any], robot: Robot, times: FloatArray) -> FloatArray:
    """The robot's configuration at each instant, linearly interpolated between samples.

    Args:
        data: the solution (with ``joint_names`` and ``trajectory``).
        robot: the robot the solution is for.
        times: instants [s], shape (k,).

    Returns:
        Configurations in the robot's joint order, shape (k, nq).

    Raises:
        BmmplanError: the solution has no trajectory, or its joints are not the robot's.
    """
    if "trajectory" not in data:
        raise BmmplanError("the solution has no trajectory (no plan was found)")
    names = list(data["joint_names"])
    missing = [n for n in robot.joint_names if n not in names]
    if missing:
        raise BmmplanError(
            f"the solution lacks joints {missing} of robot {robot.name!r}; its joints: {', '.join(names)}"
        )
    samples = np.asarray(data["trajectory"]["times"], dtype=float)
    positions = np.asarray(data["trajectory"]["positions"], dtype=float)
    columns = [names.index(n) for n in robot.joint_names]
    out = np.empty((len(times), robot.nq))
    for j, c in enumerate(columns):
        out[:, j] = np.interp(times, samples, positions[:, c])
    return out


def object_poses(
    data: Mapping[str, Any], problem: Problem, robot: Robot, times: FloatArray, qs: FloatArray
) -> dict[str, FloatArray]:
    """Every object's world pose at each instant.

    While the segment started last holds an object (a segment's ``held`` list is
    the world until the next segment starts, both arms' objects where tasks run
    in parallel), its pose is the carrying arm's end-effector pose times
    ``ee_to_object``; otherwise it rests at the pose of its latest
    grasp or release event, or at its initial pose.

    Args:
        data: the solution (with ``segments`` and ``events``).
        problem: the problem (objects and their initial poses).
        robot: the robot, for the end-effector poses.
        times: instants [s], shape (k,).
        qs: the robot's configurations at those instants, shape (k, nq).

    Returns:
        Object name to 4x4 world poses, shape (k, 4, 4).
    """
    segments: Sequence[Mapping[str, Any]] = data.get("segments", [])
    starts = [float(s["start"]) for s in segments]
    out = {o.name: np.empty((len(times), 4, 4)) for o in problem.objects}
    rest = _Resting(data, problem)
    for k, t in enumerate(times):
        held: dict[str, Mapping[str, Any]] = {}
        if segments:
            seg = segments[max(0, bisect.bisect_right(starts, float(t)) - 1)]
            held = {h["object"]: h for h in seg["held"]}
        for name, poses in out.items():
            if name in held:
                ee = robot.ee_pose(qs[k], Agent(held[name]["arm"]))
                poses[k] = (ee * parse_pose(held[name]["ee_to_object"]).to_se3()).homogeneous
            else:
                poses[k] = rest.at(name, float(t))
    return out


class _Resting:
    """Where each object rests at a given time: its latest event's pose, or its initial pose."""

    def __init__(self, data: Mapping[str, Any], problem: Problem) -> None:
        initial = {o.name: o.pose.matrix() for o in problem.objects}
        for name, poses in data.get("objects", {}).items():
            if name in initial:
                initial[name] = parse_pose(poses["initial"]).matrix()
        self._initial = initial
        self._events: dict[str, tuple[list[float], list[FloatArray]]] = {}
        for e in sorted(data.get("events", []), key=lambda e: float(e["time"])):
            times, poses = self._events.setdefault(e["object"], ([], []))
            times.append(float(e["time"]))
            poses.append(parse_pose(e["pose"]).matrix())

    def at(self, name: str, t: float) -> FloatArray:
        """The resting pose of ``name`` at time ``t`` [s], a 4x4 matrix."""
        times, poses = self._events.get(name, ([], []))
        i = bisect.bisect_right(times, t)
        return poses[i - 1] if i > 0 else self._initial[name]
