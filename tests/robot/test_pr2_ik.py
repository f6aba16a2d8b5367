"""Closed-form IK for an arm whose exact answers EAIK flags as least-squares (the PR2's)."""

from __future__ import annotations

import numpy as np
import pytest

from bmmplan.robot.agents import Agent
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import EXACT_TOLERANCE, ArmIK, IKStage, IKStatus
from bmmplan.robot.robot import Robot


@pytest.mark.parametrize("arm", [Agent.LEFT, Agent.RIGHT])
def test_pr2_arm_solves_its_own_home_pose_in_closed_form(pr2: Robot, arm: Agent) -> None:
    """The arm is solved in closed form; every answer meets the pose and lies within limits."""
    ik = ArmIK(pr2, arm)
    assert ik.closed_form
    target = pr2.ee_pose(pr2.home, arm)
    sols = ik.solve_all(pr2.home, target)
    assert len(sols) > 0
    for sol in sols:
        q = pr2.put(pr2.home, arm, sol)
        assert pr2.within_limits(q)
        diff = pr2.ee_pose(q, arm).actInv(target)
        assert np.linalg.norm(diff.translation) < 10 * EXACT_TOLERANCE
    result = ik.solve(pr2.home, target)
    assert result.status is IKStatus.SUCCESS and result.stage is IKStage.CLOSED_FORM


def test_pr2_batched_reachability_agrees_with_single_solves(pr2: Robot) -> None:
    """reachable_in_mount says True exactly where solve_in_mount finds an answer."""
    ik = ArmIK(pr2, Agent.LEFT)
    rng = np.random.default_rng(3)
    poses = []
    for _ in range(12):
        q = pr2.random_configuration(rng)
        poses.append(ik.to_mount(q, pr2.ee_pose(q, Agent.LEFT)))
    poses.append(ik.to_mount(pr2.home, pr2.ee_pose(pr2.home, Agent.LEFT)))
    poses[0][:3, 3] += 5.0  # out of reach
    batch = ik.reachable_in_mount(np.array(poses))
    single = [len(ik.solve_in_mount(p)) > 0 for p in poses]
    assert list(batch) == single
    assert not batch[0] and batch[-1]


def test_pr2_hulls_are_conservative(pr2: Robot) -> None:
    """The planner's checker (convex hulls) calls every configuration the exact meshes find
    colliding colliding too; the hulls are convex shapes, the exact geometry meshes."""
    hulls, exact = CollisionChecker(pr2), CollisionChecker(pr2, exact=True)
    assert any(type(g.geometry).__name__.startswith("Convex") for g in hulls.geometry.geometryObjects)
    assert not any(type(g.geometry).__name__.startswith("Convex") for g in exact.geometry.geometryObjects)
    rng = np.random.default_rng(5)
    exact_hits = 0
    for _ in range(100):
        q = pr2.random_configuration(rng)
        if not exact.is_valid(q):
            exact_hits += 1
            assert not hulls.is_valid(q)
    assert exact_hits > 0
    assert hulls.is_valid(pr2.home) and exact.is_valid(pr2.home)
