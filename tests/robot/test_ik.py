"""Closed-form and numerical IK: exactness, limits, locked joints, stages, failures as results."""

from __future__ import annotations

import logging

import numpy as np
import pinocchio as pin
import pytest

from bmmplan.geometry import Pose
from bmmplan.robot import ik as ik_module
from bmmplan.robot.agents import Agent
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import ArmIK, IKInputError, IKSettings, IKStage, IKStatus, NumericalIK, pose_errors
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Box, Obstacle, Scene, Sphere


def random_arm_targets(robot: Robot, arm: Agent, n: int, seed: int) -> list[tuple[np.ndarray, pin.SE3]]:
    """Configurations and the end-effector poses they reach (so every target is reachable)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        q = robot.random_configuration(rng, (-1.0, 1.0))
        out.append((q, robot.ee_pose(q, arm)))
    return out


@pytest.mark.parametrize("arm", [Agent.LEFT, Agent.RIGHT])
def test_closed_form_solutions_reach_the_pose_exactly(robot: Robot, arm: Agent) -> None:
    """FK of every closed-form solution equals the target to 1e-9, within joint limits."""
    solver = ArmIK(robot, arm, free_samples=16)
    assert solver.closed_form and solver.free_joint == 2
    counted = 0
    for q, target in random_arm_targets(robot, arm, 60, seed=1):
        sols = solver.solve_all(q, target)
        for sol in sols:
            reached = robot.put(q, arm, sol)
            assert robot.within_limits(reached, tol=0.0)
            pos, rot = pose_errors(robot.ee_pose(reached, arm), target)
            assert pos < 1e-9 and rot < 1e-9
        counted += len(sols)
    assert counted > 2000


def test_closed_form_moves_only_the_arm_and_picks_the_nearest(robot: Robot) -> None:
    """ArmIK.solve changes only the arm's joints and returns the solution nearest to the seed."""
    solver = ArmIK(robot, Agent.LEFT, free_samples=8)
    idx = list(robot.indices(Agent.LEFT))
    for q, target in random_arm_targets(robot, Agent.LEFT, 10, seed=2):
        seed = robot.put(q, Agent.LEFT, robot.take(q, Agent.LEFT) + 0.05)
        res = solver.solve(seed, target)
        if not res.ok:
            continue
        others = [i for i in range(robot.nq) if i not in idx]
        assert np.array_equal(res.q[others], seed[others])
        assert res.stage is IKStage.CLOSED_FORM
        dists = np.linalg.norm(solver.solve_all(seed, target) - seed[idx], axis=1)
        assert np.linalg.norm(res.q[idx] - seed[idx]) == pytest.approx(dists.min())


def test_closed_form_unreachable_is_a_result(robot: Robot) -> None:
    """A pose 3 m from the shoulder gives UNREACHABLE with no solutions, not an exception."""
    solver = ArmIK(robot, Agent.RIGHT, free_samples=4)
    far = Pose.from_xyz_rpy(3.0, 0.0, 1.0).to_se3()
    assert solver.solve_all(robot.home, far).shape == (0, 7)
    res = solver.solve(robot.home, far)
    assert res.status is IKStatus.UNREACHABLE and not res.ok
    assert np.array_equal(res.q, robot.home)


def test_closed_form_with_checker_returns_a_free_configuration(robot: Robot) -> None:
    """With a checker, the closed-form answer is collision-free."""
    checker = CollisionChecker(robot)
    solver = ArmIK(robot, Agent.RIGHT, free_samples=8)
    successes = 0
    for q, _ in random_arm_targets(robot, Agent.RIGHT, 8, seed=3):
        at_home = robot.put(robot.home, Agent.RIGHT, robot.take(q, Agent.RIGHT))
        res = solver.solve(robot.home, robot.ee_pose(at_home, Agent.RIGHT), checker)
        if res.ok:
            successes += 1
            assert checker.is_valid(res.q)
        else:
            assert res.status in (IKStatus.IN_COLLISION, IKStatus.UNREACHABLE)
    assert successes >= 4


def test_batched_reachability_matches_single_solves(robot: Robot) -> None:
    """reachable_in_mount agrees with solve_in_mount pose by pose."""
    solver = ArmIK(robot, Agent.LEFT, free_samples=6)
    rng = np.random.default_rng(4)
    poses = []
    for _ in range(20):
        pose = Pose.from_xyz_rpy(*rng.uniform(-1.0, 1.0, 3), *rng.uniform(-3.0, 3.0, 3)).matrix()
        poses.append(pose)
    flags = solver.reachable_in_mount(np.array(poses))
    assert [len(solver.solve_in_mount(p)) > 0 for p in poses] == flags.tolist()


def test_fallback_to_numerical_is_logged_once(
    robot: Robot, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    """An arm without a closed form falls back to numerical IK, logged once, and still solves."""
    monkeypatch.setattr(ik_module, "arm_chain", lambda *args: None)
    monkeypatch.setattr(ik_module, "_FALLBACK_LOGGED", set())
    with caplog.at_level(logging.WARNING, logger="bmmplan.robot.ik"):
        first = ArmIK(robot, Agent.LEFT)
        ArmIK(robot, Agent.LEFT)
    assert not first.closed_form
    assert sum("numerical IK" in rec.message for rec in caplog.records) == 1
    q, target = random_arm_targets(robot, Agent.LEFT, 1, seed=5)[0]
    res = first.solve(robot.put(robot.home, Agent.BASE, robot.take(q, Agent.BASE)), target)
    assert res.ok and res.stage is IKStage.SEEDS
    assert pose_errors(robot.ee_pose(res.q, Agent.LEFT), target)[0] <= 1e-5


def test_numerical_ik_leaves_locked_joints_untouched(robot: Robot) -> None:
    """right+base IK succeeds on reachable targets, within limits, other joints bit-identical."""
    solver = NumericalIK(robot, IKSettings(seed=6))
    agents = robot.agent_set_by_name("right+base")
    locked = [i for i in range(robot.nq) if i not in agents.indices]
    start = robot.home.copy()
    successes = 0
    for _, target in random_arm_targets(robot, Agent.RIGHT, 20, seed=6):
        res = solver.solve(start, agents, {Agent.RIGHT: target})
        assert np.array_equal(res.q[locked], start[locked])
        assert robot.within_limits(res.q)
        if res.ok:
            successes += 1
            pos, rot = pose_errors(robot.ee_pose(res.q, Agent.RIGHT), target)
            assert pos <= 1e-5 and rot <= 1e-4
            assert res.stage is IKStage.SEEDS
    assert successes >= 19


def test_numerical_ik_two_targets_at_once(robot: Robot) -> None:
    """left+right+base reaches a pair of end-effector poses taken from one configuration."""
    solver = NumericalIK(robot, IKSettings(seed=7))
    agents = robot.agent_set_by_name("left+right+base")
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = robot.random_configuration(rng, (-1.0, 1.0))
        targets = {arm: robot.ee_pose(q, arm) for arm in (Agent.LEFT, Agent.RIGHT)}
        res = solver.solve(robot.home, agents, targets)
        assert res.ok
        for arm, target in targets.items():
            assert pose_errors(robot.ee_pose(res.q, arm), target)[0] <= 1e-5


def test_numerical_unreachable_is_a_result(robot: Robot) -> None:
    """A target 5 m above the floor gives UNREACHABLE, not an exception."""
    solver = NumericalIK(robot, IKSettings(seeds=3, max_iterations=30))
    res = solver.solve(
        robot.home, robot.agent_set_by_name("left+base"), {Agent.LEFT: Pose((0.5, 0, 5)).to_se3()}
    )
    assert res.status is IKStatus.UNREACHABLE and res.stage is IKStage.NONE
    assert res.seeds_tried == 3 and res.iterations > 0


def test_refine_from_a_near_seed_is_quick(robot: Robot) -> None:
    """refine converges in a few iterations from a configuration near a solution."""
    solver = NumericalIK(robot)
    agents = robot.agent_set_by_name("left")
    q = robot.home
    target = robot.ee_pose(robot.put(q, Agent.LEFT, robot.take(q, Agent.LEFT) + 0.02), Agent.LEFT)
    res = solver.refine(q, agents, {Agent.LEFT: target})
    assert res.ok and res.stage is IKStage.SEEDS and res.iterations <= 6 and res.seeds_tried == 1


def test_collision_aware_stage_clears_an_obstacle(robot: Robot) -> None:
    """When the first stage only finds a colliding answer, the collision-aware solve finds a free one."""
    solver = NumericalIK(robot, IKSettings(seeds=1))
    agents = robot.agent_set_by_name("right+base")
    target = robot.ee_pose(robot.home, Agent.RIGHT)
    target.translation = target.translation + np.array([0.15, -0.1, 0.1])
    free = solver.solve(robot.home, agents, {Agent.RIGHT: target})
    elbow = robot.frame_pose(free.q, "right_link_4").translation
    checker = CollisionChecker(robot, Scene((Obstacle("post", Sphere(0.06), Pose(tuple(elbow))),)))
    assert not checker.is_valid(free.q)
    res = solver.solve(robot.home, agents, {Agent.RIGHT: target}, checker)
    assert res.ok and res.stage is IKStage.COLLISION_AWARE
    assert checker.is_valid(res.q)


def test_colliding_everywhere_reports_the_pair(robot: Robot) -> None:
    """A target inside an obstacle gives IN_COLLISION naming a colliding pair."""
    target = robot.ee_pose(robot.home, Agent.LEFT)
    checker = CollisionChecker(
        robot, Scene((Obstacle("ball", Sphere(0.12), Pose(tuple(target.translation))),))
    )
    solver = NumericalIK(robot, IKSettings(seeds=2, collision_iterations=20))
    res = solver.solve(robot.home, robot.agent_set_by_name("left"), {Agent.LEFT: target}, checker)
    assert res.status is IKStatus.IN_COLLISION
    assert res.colliding_pair is not None and "ball" in res.colliding_pair


def test_bad_requests_raise(robot: Robot) -> None:
    """No target, or a target the set cannot move, raises IKInputError naming the alternatives."""
    solver = NumericalIK(robot)
    with pytest.raises(IKInputError, match="at least one"):
        solver.solve(robot.home, robot.agent_set_by_name("left"), {})
    with pytest.raises(IKInputError, match="'right' or 'base'"):
        solver.refine(
            robot.home, robot.agent_set_by_name("left"), {Agent.RIGHT: robot.ee_pose(robot.home, Agent.RIGHT)}
        )


class _Scripted:
    """A seed source whose first draw stands the base in the furniture and whose later draws
    hold one seed clear of it."""

    def __init__(self, robot: Robot, clear_base: np.ndarray) -> None:
        self.robot, self.clear_base, self.draws = robot, clear_base, 0

    def seeds(self, q_start, agents, targets, rng, n):  # type: ignore[no-untyped-def]
        self.draws += 1
        out = np.tile(np.asarray(q_start, dtype=float), (n, 1))
        if self.draws > 1:
            out[-1] = self.robot.put(out[-1], Agent.BASE, self.clear_base)
        return out


def test_a_second_round_of_clear_seeds_keeps_the_base_out_of_the_furniture(robot: Robot) -> None:
    """When every first-round solve ends with the base in a low platform, a fresh draw's
    collision-free seed is solved with the base kept where the seed stood: a free answer."""
    platform = Obstacle("platform", Box((3.75, 4.0, 0.3)), Pose((-1.125, 0.0, 0.15)))
    checker = CollisionChecker(robot, Scene((platform,)))
    clear_base = np.array([1.2, 0.0, 0.0])
    seeder = _Scripted(robot, clear_base)
    solver = NumericalIK(robot, IKSettings(seeds=3), seeder=seeder)
    agents = robot.agent_set_by_name("left+base")
    target = robot.ee_pose(robot.put(robot.home, Agent.BASE, clear_base), Agent.LEFT)
    target.translation = target.translation + np.array([0.1, 0.05, -0.05])
    res = solver.solve(robot.home, agents, {Agent.LEFT: target}, checker)
    assert res.ok and res.stage is IKStage.SEEDS
    assert checker.is_valid(res.q)
    assert np.array_equal(robot.take(res.q, Agent.BASE), clear_base)
    assert res.seeds_tried > 3 and seeder.draws == 2
