"""Base placement from inverse capability maps, and the IK seeds built on it."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from bmmplan.geometry import Pose
from bmmplan.robot.agents import ARMS, Agent
from bmmplan.robot.base_placement import MapSeeds, base_candidates
from bmmplan.robot.capability import CapabilityMap, CapabilitySettings
from bmmplan.robot.ik import ArmIK, IKSettings, NumericalIK
from bmmplan.robot.robot import Robot
from bmmplan.robot.seeds import RandomSeeds, SeedSource

SETTINGS = CapabilitySettings(voxel=0.08, directions=60, samples=2_000_000, turns=48, threshold=0.5, seed=5)


@pytest.fixture(scope="module")
def maps(robot: Robot) -> dict[Agent, CapabilityMap]:
    """Coarse maps of both arms (built once; both arms share the same chain)."""
    right = CapabilityMap.build(robot, Agent.RIGHT, SETTINGS)
    left = CapabilityMap(robot, Agent.LEFT, SETTINGS, right.grid, right.bins, right.score)
    return {Agent.LEFT: left, Agent.RIGHT: right}


def world_targets(robot: Robot, n: int, seed: int) -> list[tuple[np.ndarray, dict[Agent, pin.SE3]]]:
    """Random configurations (base within 2 m) and both hands' poses there."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        q = robot.random_configuration(rng, (-2.0, 2.0))
        out.append((q, {arm: robot.ee_pose(q, arm) for arm in ARMS}))
    return out


def test_candidates_put_the_target_in_reach(robot: Robot, maps: dict[Agent, CapabilityMap]) -> None:
    """Most best candidates put a reachable target in a reachable cell; every yaw is in [-pi, pi]."""
    rng = np.random.default_rng(21)
    hits, total = 0, 0
    for _, targets in world_targets(robot, 30, seed=21):
        bases = base_candidates(robot, maps, {Agent.RIGHT: targets[Agent.RIGHT]}, rng, 6)
        assert bases.shape == (6, 3)
        assert np.all(np.abs(bases[:, 2]) <= math.pi + 1e-12)
        q = robot.put(robot.home, Agent.BASE, bases[0])
        hits += bool(maps[Agent.RIGHT].query_world(q, [targets[Agent.RIGHT]])[0][0])
        total += 1
    assert hits / total >= 0.9


def test_candidates_for_two_hands(robot: Robot, maps: dict[Agent, CapabilityMap]) -> None:
    """For a pair of hand poses from one configuration, the best candidate usually suits both arms."""
    rng = np.random.default_rng(22)
    both = 0
    cases = world_targets(robot, 20, seed=22)
    for _, targets in cases:
        q = robot.put(robot.home, Agent.BASE, base_candidates(robot, maps, targets, rng, 8)[0])
        both += all(bool(maps[arm].query_world(q, [targets[arm]])[0][0]) for arm in ARMS)
    assert both / len(cases) >= 0.7


def test_unreachable_target_still_gives_n_candidates(robot: Robot, maps: dict[Agent, CapabilityMap]) -> None:
    """A target 5 m up has no map cell: random bases near it fill the answer."""
    rng = np.random.default_rng(23)
    bases = base_candidates(robot, maps, {Agent.LEFT: Pose((1.0, 2.0, 5.0)).to_se3()}, rng, 5)
    assert bases.shape == (5, 3)
    assert np.all(np.hypot(bases[:, 0] - 1.0, bases[:, 1] - 2.0) <= 1.0 + 1e-9)


def test_map_seeds_are_better_than_random_seeds(robot: Robot, maps: dict[Agent, CapabilityMap]) -> None:
    """Local solves from map seeds reach right+base targets more often than from random seeds."""
    agents = robot.agent_set_by_name("right+base")
    solver = NumericalIK(robot, IKSettings(max_iterations=40))
    seeders: dict[str, SeedSource] = {
        "map": MapSeeds(robot, maps, {Agent.RIGHT: ArmIK(robot, Agent.RIGHT, free_samples=6)}),
        "random": RandomSeeds(robot),
    }
    rate = {}
    for name, seeder in seeders.items():
        rng = np.random.default_rng(24)
        ok = total = 0
        for _, targets in world_targets(robot, 12, seed=24):
            goal = {Agent.RIGHT: targets[Agent.RIGHT]}
            seeds = seeder.seeds(robot.home, agents, goal, rng, 4)
            locked = [i for i in range(robot.nq) if i not in agents.indices]
            assert np.array_equal(seeds[:, locked], np.tile(robot.home[locked], (4, 1)))
            ok += sum(solver.local.solve(s, agents, goal).converged for s in seeds)
            total += len(seeds)
        rate[name] = ok / total
    assert rate["map"] >= 0.85 and rate["map"] >= rate["random"]


def test_map_seeds_without_the_base_fall_back_to_random(
    robot: Robot, maps: dict[Agent, CapabilityMap]
) -> None:
    """For a set without the base, map seeds leave the base where it is."""
    seeder = MapSeeds(robot, maps)
    agents = robot.agent_set_by_name("left")
    seeds = seeder.seeds(
        robot.home, agents, {Agent.LEFT: robot.ee_pose(robot.home, Agent.LEFT)}, np.random.default_rng(25), 3
    )
    base = list(robot.indices(Agent.BASE))
    assert np.array_equal(seeds[:, base], np.tile(robot.home[base], (3, 1)))


def test_numerical_ik_with_map_seeds_solves_far_targets(
    robot: Robot, maps: dict[Agent, CapabilityMap]
) -> None:
    """With map seeds, right+base IK reaches targets 3-4 m from the start."""
    seeder = MapSeeds(robot, maps, {Agent.RIGHT: ArmIK(robot, Agent.RIGHT, free_samples=6)})
    solver = NumericalIK(robot, IKSettings(seeds=4, seed=26), seeder=seeder)
    agents = robot.agent_set_by_name("right+base")
    rng = np.random.default_rng(26)
    ok = 0
    for _ in range(10):
        q = robot.random_configuration(rng, (-1.0, 1.0))
        angle, dist = rng.uniform(-math.pi, math.pi), rng.uniform(3.0, 4.0)
        q = robot.put(q, Agent.BASE, np.array([dist * math.cos(angle), dist * math.sin(angle), angle]))
        ok += solver.solve(robot.home, agents, {Agent.RIGHT: robot.ee_pose(q, Agent.RIGHT)}).ok
    assert ok >= 9
