"""Micro-benchmark of the foundation: FK and full-robot collision checks.

Prints one JSON object with ``--json``, else a short table. Medians over
repeated batches (these machines are noisy).

    python benchmarks/foundation.py [--json] [--n 5000]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np

from bmmplan.geometry import Pose
from bmmplan.robot.agents import Agent
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Box, Cylinder, Obstacle, Scene, Sphere


def ten_obstacles(rng: np.random.Generator) -> Scene:
    """Ten obstacles around the robot: tables, shelves, posts, balls."""
    obs = []
    for i in range(10):
        x, y = rng.uniform(-2.5, 2.5, 2)
        z = rng.uniform(0.2, 1.5)
        shape = (Box((0.6, 0.4, 0.3)), Cylinder(0.1, 0.8), Sphere(0.15))[i % 3]
        obs.append(Obstacle(f"obstacle_{i}", shape, Pose.from_xyz_rpy(x, y, z, 0, 0, rng.uniform(-3, 3))))
    return Scene(tuple(obs))


def per_call_us(fn, items, repeats: int = 5) -> float:  # type: ignore[no-untyped-def]
    """Median over ``repeats`` batches of the mean time per call [us]."""
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        for it in items:
            fn(it)
        times.append((time.perf_counter() - t) / len(items) * 1e6)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--n", type=int, default=5000)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    robot = Robot.builtin()
    qs = [robot.random_configuration(rng, (-2.5, 2.5)) for _ in range(args.n)]
    checker = CollisionChecker(robot, ten_obstacles(rng))
    # configurations near home are mostly collision-free: every pair is checked
    free = [robot.home + rng.normal(0, 0.05, robot.nq) for _ in range(args.n)]
    result = {
        "fk_us": per_call_us(robot.forward, qs),
        "ee_pose_us": per_call_us(lambda q: robot.ee_pose(q, Agent.LEFT), qs),
        "collision_check_us": per_call_us(checker.is_valid, qs),
        "collision_check_free_us": per_call_us(checker.is_valid, free),
        "clearance_us": per_call_us(checker.clearance, qs[: args.n // 5]),
        "collision_pairs": checker.pair_count,
        "valid_fraction_random": float(np.mean(checker.are_valid(np.array(qs)))),
    }
    if args.json:
        print(json.dumps(result))
    else:
        for k, v in result.items():
            print(f"{k:28s} {v:10.2f}" if isinstance(v, float) else f"{k:28s} {v:10d}")


if __name__ == "__main__":
    main()
