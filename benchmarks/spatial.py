"""Benchmark of the spatial checks: closed-form and numerical IK, base placement, capability maps.

Prints one JSON object with ``--json``, else a short table. Times are medians;
these machines are shared and noisy.

    python benchmarks/spatial.py [--json] [--poses 10000] [--targets 300]

The capability map is built fresh (default settings) into a temporary cache
directory, so ``capmap_build_s`` is a real build. Ground truth for the map is
closed-form IK with 32 samples of the free joint, on poses whose positions are
uniform in the ball the arm can reach about its shoulder and whose orientations
are uniform: both reachable and unreachable poses.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import statistics
import tempfile
import time
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from bmmplan.robot.agents import Agent
from bmmplan.robot.base_placement import MapSeeds
from bmmplan.robot.capability import CapabilityMap, load_or_build
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import ArmIK, IKSettings, NumericalIK, arm_chain
from bmmplan.robot.robot import Robot
from bmmplan.robot.seeds import RandomSeeds, SeedSource

ARM = Agent.RIGHT


def median_us(fn: Callable[[], object], repeats: int = 5) -> float:
    """Median over ``repeats`` calls of ``fn`` [us]."""
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t) * 1e6)
    return statistics.median(times)


def closed_form(robot: Robot, rng: np.random.Generator, n: int) -> dict[str, float]:
    """Per pose and free-joint sample: the whole solve (limits, exactness check) and EAIK alone [us]."""
    solver = ArmIK(robot, ARM, free_samples=16)
    chain = arm_chain(robot, ARM, robot.model.createData())
    assert chain is not None
    idx = list(robot.indices(ARM))
    poses = chain.matrices(rng.uniform(robot.lower[idx], robot.upper[idx], (n, len(idx))))
    whole, raw = [], []
    bot = solver.solvers[0]  # one EAIK solver, for the bare library time
    for pose in poses:
        t = time.perf_counter()
        solver.solve_in_mount(pose)
        whole.append((time.perf_counter() - t) * 1e6 / solver.free_samples)
        t = time.perf_counter()
        bot.IK(pose)
        raw.append((time.perf_counter() - t) * 1e6)
    return {"ik_closed_form_us": statistics.median(whole), "ik_closed_form_eaik_us": statistics.median(raw)}


def reachable_targets(
    robot: Robot, checker: CollisionChecker, rng: np.random.Generator, n: int
) -> list[pin.SE3]:
    """Right-hand poses of random collision-free configurations, base within 2 m of the origin."""
    out: list[pin.SE3] = []
    while len(out) < n:
        q = robot.random_configuration(rng, (-2.0, 2.0))
        if checker.is_valid(q):
            out.append(robot.ee_pose(q, ARM))
    return out


def numeric(
    robot: Robot, checker: CollisionChecker, targets: list[pin.SE3], seeder: SeedSource | None
) -> dict[str, object]:
    """Three-stage right+base IK from home: success, median time, stages."""
    solver = NumericalIK(robot, IKSettings(seed=1), seeder=seeder)
    agents = robot.agent_set_by_name("right+base")
    times: list[float] = []
    stages: dict[str, int] = {}
    ok = 0
    for target in targets:
        res = solver.solve(robot.home, agents, {ARM: target}, checker)
        times.append(res.time_s * 1e3)
        ok += res.ok
        stages[res.stage.value] = stages.get(res.stage.value, 0) + 1
    return {"median_ms": statistics.median(times), "success": ok / len(targets), "stages": stages}


def seed_quality(
    robot: Robot, checker: CollisionChecker, targets: list[pin.SE3], seeder: SeedSource, per_target: int = 8
) -> dict[str, float]:
    """Seeds alone (no start configuration): fraction of local solves from a seed that end
    collision-free on the target, and the median time to make one seed and solve from it."""
    solver = NumericalIK(robot, IKSettings(seed=2))
    agents = robot.agent_set_by_name("right+base")
    rng = np.random.default_rng(3)
    good, total, times = 0, 0, []
    for target in targets:
        t = time.perf_counter()
        seeds = seeder.seeds(robot.home, agents, {ARM: target}, rng, per_target)
        for seed in seeds:
            local = solver.local.solve(seed, agents, {ARM: target})
            good += local.converged and checker.is_valid(local.q)
            total += 1
        times.append((time.perf_counter() - t) * 1e3 / per_target)
    return {"seed_success": good / total, "ms_per_seed": statistics.median(times)}


def random_poses(cap: CapabilityMap, rng: np.random.Generator, n: int) -> np.ndarray:
    """Poses (n, 4, 4) in the mount frame: positions uniform in the grid's ball, orientations uniform."""
    grid = cap.grid
    centre = grid.origin + 0.5 * grid.voxel * np.array(grid.shape)
    radius = 0.5 * grid.voxel * grid.shape[0]
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    positions = centre + u * (radius * rng.uniform(0.0, 1.0, n) ** (1.0 / 3.0))[:, None]
    quats = rng.normal(size=(n, 4))
    quats /= np.linalg.norm(quats, axis=1)[:, None]
    poses = np.zeros((n, 4, 4))
    poses[:, :3, :3] = [pin.Quaternion(*qq).toRotationMatrix() for qq in quats]
    poses[:, :3, 3] = positions
    poses[:, 3, 3] = 1.0
    return poses


def capability(
    robot: Robot, cap: CapabilityMap, rng: np.random.Generator, n: int, ik_ms: float
) -> dict[str, object]:
    """Build time, query time, agreement with closed-form IK, threshold sweep, speed-up over IK."""
    poses = random_poses(cap, rng, n)
    truth = ArmIK(robot, ARM, free_samples=32).reachable_in_mount(poses)
    batched_us = median_us(lambda: cap.query(poses)) / n
    world = [pin.SE3(p) for p in poses[:200]]
    q = robot.home
    single = []
    for target in world:
        t = time.perf_counter()
        cap.query_world(q, [target])
        single.append((time.perf_counter() - t) * 1e6)
    single_us = statistics.median(single)
    sweep = {}
    for threshold in (0.5, 0.6, 0.65, 0.7, 0.75, 0.8):
        settings = dataclasses.replace(cap.settings, threshold=threshold)
        other = CapabilityMap(robot, ARM, settings, cap.grid, cap.bins, cap.wrist_score)
        flags, _ = other.query(poses)
        sweep[str(threshold)] = _agreement(flags, truth)
    reachable, _ = cap.query(poses)
    idx = list(robot.indices(ARM))
    chain = arm_chain(robot, ARM, robot.model.createData())
    assert chain is not None
    fk = chain.matrices(rng.uniform(robot.lower[idx], robot.upper[idx], (n, len(idx))))
    stats = _agreement(reachable, truth)
    return {
        "capmap_build_s": cap.build_s,
        "capmap_query_us": batched_us,
        "capmap_query_single_us": single_us,
        "capmap_agreement": stats["agreement"],
        "capmap_false_unreachable": stats["false_unreachable"],
        "capmap_false_reachable": stats["false_reachable"],
        "capmap_ik_reachable_fraction": float(truth.mean()),
        "capmap_fk_coverage": float(cap.query(fk)[0].mean()),
        "capmap_threshold": cap.settings.threshold,
        "capmap_threshold_sweep": sweep,
        "capmap_vs_ik_speedup": ik_ms * 1e3 / single_us,
        "capmap_vs_ik_speedup_batched": ik_ms * 1e3 / batched_us,
    }


def _agreement(flags: np.ndarray, truth: np.ndarray) -> dict[str, float]:
    return {
        "agreement": float((flags == truth).mean()),
        "false_unreachable": float((~flags & truth).sum() / max(1, truth.sum())),
        "false_reachable": float((flags & ~truth).sum() / max(1, (~truth).sum())),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--poses", type=int, default=10_000, help="capability-map evaluation poses")
    parser.add_argument("--targets", type=int, default=300, help="numerical IK targets")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    robot = Robot.builtin()
    checker = CollisionChecker(robot)
    result: dict[str, object] = dict(closed_form(robot, rng, 1000))
    targets = reachable_targets(robot, checker, rng, args.targets)
    plain = numeric(robot, checker, targets, None)
    ik_ms = float(plain["median_ms"])  # type: ignore[arg-type]
    result |= {
        "ik_numeric_ms": ik_ms,
        "ik_numeric_success": plain["success"],
        "ik_numeric_stages": plain["stages"],
    }
    with tempfile.TemporaryDirectory() as tmp:  # a fresh build, timed; the other arm shares its key
        os.environ["BMMPLAN_CACHE_DIR"] = tmp
        maps = {arm: load_or_build(robot, arm) for arm in (ARM, Agent.LEFT)}
        del os.environ["BMMPLAN_CACHE_DIR"]
    result |= capability(robot, maps[ARM], rng, args.poses, ik_ms)
    map_seeds = MapSeeds(robot, maps, {arm: ArmIK(robot, arm, free_samples=8) for arm in maps})
    with_map = numeric(robot, checker, targets, map_seeds)
    few = targets[: max(1, len(targets) // 3)]
    result["base_placement"] = {
        "random": {
            **seed_quality(robot, checker, few, RandomSeeds(robot)),
            "solve_ms": ik_ms,
            "solve_success": plain["success"],
        },
        "map": {
            **seed_quality(robot, checker, few, map_seeds),
            "solve_ms": with_map["median_ms"],
            "solve_success": with_map["success"],
        },
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return
    for key, value in result.items():
        print(f"{key:32s} {value}")


if __name__ == "__main__":
    main()
