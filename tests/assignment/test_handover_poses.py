"""Where a hand-over may happen: the task's post poses, else poses sampled in front of the robot."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin

from bmmplan.assignment.spatial import SpatialSettings
from bmmplan.geometry import Pose
from bmmplan.problem.loading import load_problem
from bmmplan.robot.agents import ARMS, Agent
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_path
from bmmplan.search_setup import SearchSettings, build_components


def test_sampled_poses_lie_ahead_of_the_mounts_turned_about_the_vertical(robot: Robot) -> None:
    """Without post poses: 3 distances x 3 heights x 8 turns, ahead of the arms' mounts whichever way
    the base faces, each the held orientation turned about z, then the same tipped by +90 and -90
    degrees about the base's forward axis; with post poses: exactly those."""
    problem = load_problem(scenario_path("handover_tool"))
    parts = build_components(
        problem, robot, SearchSettings(seed=0, spatial=SpatialSettings(use_capability_map=False))
    )
    task = problem.network.task("pass_tool")
    held = Pose.from_xyz_rpy(0.3, 0.7, 0.9, 0.3, 0.0, 0.2)
    for yaw in (0.0, 2.5):
        q = robot.put(np.asarray(parts.start.q), Agent.BASE, np.array([1.0, -2.0, yaw]))
        poses = list(parts.spatial.handover.poses(task, q, held))
        assert len(poses) == 3 * 72
        mounts = [robot.mount_pose(q, arm).translation for arm in ARMS]
        middle = 0.5 * (mounts[0] + mounts[1])
        ahead = np.array([np.cos(yaw), np.sin(yaw)])
        axis = np.array([np.cos(yaw), np.sin(yaw), 0.0])
        for k, p in enumerate(poses):
            d = np.asarray(p.position) - middle
            assert 0.4 - 1e-9 <= float(d[:2] @ ahead) <= 0.6 + 1e-9
            assert abs(float(d[0] * ahead[1] - d[1] * ahead[0])) < 1e-9  # straight ahead
            assert abs(float(d[2])) <= 0.15 + 1e-9
            tilt = (0.0, np.pi / 2, -np.pi / 2)[k // 72]
            tip = pin.AngleAxis(tilt, axis).toRotationMatrix()
            turn = tip.T @ p.rotation() @ held.rotation().T  # after the tip, a rotation about z only
            assert np.allclose(turn[:, 2], [0.0, 0.0, 1.0], atol=1e-9)
            assert np.allclose(p.position, poses[k % 72].position)  # the tipped poses at the same places
    given = dataclasses.replace(task, post=(held,))
    assert list(parts.spatial.handover.poses(given, q, held)) == [held]
