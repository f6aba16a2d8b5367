"""Collision checking resolution: the interpolated configurations are never farther apart than the settings allow."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bmmplan.robot.agents import ARMS
from bmmplan.robot.robot import Robot
from bmmplan.validation import ValidationSettings
from bmmplan.validation.collisions import fine_configurations
from bmmplan.validation.plan_file import PlanFile, read_solution


@pytest.fixture(scope="module")
def plan(solution_path: Path) -> PlanFile:
    """The fresh plan, read."""
    return read_solution(solution_path)


def test_fine_configurations_keep_every_sample(plan: PlanFile, robot: Robot) -> None:
    """Every sample of the file is among the checked configurations, in time order."""
    times, qs = fine_configurations(robot, plan.times, plan.positions, ValidationSettings())
    assert np.all(np.diff(times) > 0)
    k = np.searchsorted(times, plan.times)
    np.testing.assert_allclose(times[k], plan.times, atol=1e-12)
    np.testing.assert_allclose(qs[k], plan.positions, atol=1e-12)


@pytest.mark.parametrize("step", [0.01, 0.004])
def test_steps_respect_joint_and_end_effector_limits(plan: PlanFile, robot: Robot, step: float) -> None:
    """Consecutive checked configurations differ by at most `step` rad per joint and `step` m of hand or base travel."""
    settings = ValidationSettings(max_ee_step=step, max_joint_step=step)
    _, qs = fine_configurations(robot, plan.times, plan.positions, settings)
    assert np.abs(np.diff(qs, axis=0)).max() <= step * (1 + 1e-9)
    hands = np.array([[robot.ee_pose(q, arm).translation for arm in ARMS] for q in qs])
    assert np.linalg.norm(np.diff(hands, axis=0), axis=2).max() <= step * (1 + 1e-6)
    assert np.linalg.norm(np.diff(qs[:, :2], axis=0), axis=1).max() <= step * (1 + 1e-9)


def test_a_jump_is_checked_at_the_step_cap(robot: Robot) -> None:
    """A 3 rad jump in one interval is split into at most max_steps steps."""
    times = np.array([0.0, 0.01])
    qs = np.vstack([robot.home, robot.home])
    qs[1, 5] += 3.0
    settings = ValidationSettings(max_steps=50)
    t, fine = fine_configurations(robot, times, qs, settings)
    assert len(t) == 51 and fine.shape == (51, robot.nq)
