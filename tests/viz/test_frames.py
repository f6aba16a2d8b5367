"""Robot configurations and object poses along the plan, read from the solution."""

from __future__ import annotations

import numpy as np
import pytest

from bmmplan.errors import BmmplanError
from bmmplan.geometry import parse_pose
from bmmplan.viz.frames import configurations, frame_times, object_poses

from .conftest import Solved


def test_frame_times_span_the_plan_at_the_asked_rate() -> None:
    """Frames start at 0, end at the plan's end and are 1/fps apart."""
    frames = frame_times(10.05, 15.0, 1000)
    assert frames.times[0] == 0.0 and frames.times[-1] == pytest.approx(10.05)
    assert np.allclose(np.diff(frames.times[:-1]), 1 / 15)
    assert frames.fps == 15.0


def test_frame_times_cap_long_plans() -> None:
    """A long plan gets at most max_frames frames, still from 0 to its end."""
    frames = frame_times(3600.0, 20.0, 500)
    assert len(frames.times) == 500 and frames.times[-1] == pytest.approx(3600.0)
    assert frames.fps < 20.0


def test_frame_times_reject_a_bad_rate() -> None:
    """A non-positive frame rate is an error."""
    with pytest.raises(BmmplanError):
        frame_times(1.0, 0.0, 10)


def test_configurations_reproduce_the_samples(solved: Solved) -> None:
    """At the trajectory's own sample times the configurations are its samples."""
    traj = solved.data["trajectory"]
    times = np.asarray(traj["times"][::50])
    qs = configurations(solved.data, solved.robot, times)
    assert np.allclose(qs, np.asarray(traj["positions"][::50]))


def test_configurations_reject_another_robots_joints(solved: Solved) -> None:
    """A solution whose joints are not the robot's is an error naming them."""
    data = dict(solved.data, joint_names=["x", *solved.data["joint_names"][1:]])
    with pytest.raises(BmmplanError, match="base_x"):
        configurations(data, solved.robot, np.zeros(1))


def _poses(solved: Solved, times: np.ndarray) -> dict[str, np.ndarray]:
    qs = configurations(solved.data, solved.robot, times)
    return object_poses(solved.data, solved.problem, solved.robot, times, qs)


def _close(matrix: np.ndarray, pose: list[float], tol: float = 1e-4) -> bool:
    return bool(np.allclose(matrix, parse_pose(pose).matrix(), atol=tol))


def test_objects_start_at_their_initial_poses(solved: Solved) -> None:
    """At time 0 every object is at its initial pose."""
    poses = _poses(solved, np.zeros(1))
    for name, both in solved.data["objects"].items():
        assert _close(poses[name][0], both["initial"])


def test_objects_end_at_their_final_poses(solved: Solved) -> None:
    """At the plan's end every object is at its final pose."""
    poses = _poses(solved, np.array([solved.data["cost_s"]]))
    for name, both in solved.data["objects"].items():
        assert _close(poses[name][0], both["final"], tol=1e-3)


def test_held_objects_meet_the_gripper_at_each_event(solved: Solved) -> None:
    """Just after a grasp and just before a release the object is at the event's pose."""
    for event in solved.data["events"]:
        t = event["time"] + (1e-6 if event["type"] == "grasp" else -1e-6)
        pose = _poses(solved, np.array([t]))[event["object"]][0]
        assert _close(pose, event["pose"], tol=2e-3), event


def test_objects_rest_while_not_held(solved: Solved) -> None:
    """Before its first grasp an object does not move."""
    for name in solved.data["objects"]:
        first = min(e["time"] for e in solved.data["events"] if e["object"] == name)
        poses = _poses(solved, np.linspace(0.0, first - 1e-6, 20))[name]
        assert np.allclose(poses, poses[0])
