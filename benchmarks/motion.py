"""Benchmark of the motion layer: point-to-point planning, constrained lines, TOPP-RA timing.

Prints one JSON object with ``--json``, else a short table. Medians over seeded
repetitions (these machines are noisy and shared).

    python benchmarks/motion.py [--json] [--runs 7]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np

from bmmplan.geometry import Pose
from bmmplan.motion.p2p import P2PSettings, plan_p2p
from bmmplan.motion.timing import TimingMethod, time_parameterize
from bmmplan.paths.constrained import ConstrainedRequest, plan_constrained
from bmmplan.robot.agents import Agent
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.ik import NumericalIK
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Box, Cylinder, Obstacle, Scene, Sphere


def obstacles() -> Scene:
    """A post between the left gripper's start and goal, a pillar and a ball on the base's way, a shelf."""
    return Scene(
        (
            Obstacle("post", Box((0.1, 0.1, 0.6)), Pose.from_xyz_rpy(0.65, 0.0, 0.8)),
            Obstacle("pillar", Box((0.3, 0.3, 2.0)), Pose.from_xyz_rpy(1.2, 0.1, 1.0)),
            Obstacle("ball", Sphere(0.15), Pose.from_xyz_rpy(1.5, -0.9, 0.9)),
            Obstacle("shelf", Cylinder(0.1, 1.2), Pose.from_xyz_rpy(-1.0, 1.0, 0.6)),
        )
    )


def goals(robot: Robot) -> dict[str, np.ndarray]:
    """One goal per agent set, each past an obstacle on the straight line."""
    out = {}
    q = robot.home.copy()
    q[list(robot.indices(Agent.LEFT))[:2]] = (-0.6, 1.0)
    out["left"] = q
    q = robot.home.copy()
    q[list(robot.indices(Agent.BASE))] = (2.4, 0.2, 0.4)
    q[list(robot.indices(Agent.RIGHT))[:2]] = (-0.2, 1.2)
    out["right+base"] = q
    q = out["right+base"].copy()
    q[list(robot.indices(Agent.LEFT))[:2]] = (0.2, 1.2)
    out["left+right+base"] = q
    return out


def bench_p2p(
    robot: Robot, checker: CollisionChecker, runs: int
) -> tuple[dict[str, object], list[np.ndarray]]:
    """Median planning time, success rate and size per agent set; the paths found."""
    out: dict[str, object] = {}
    paths = []
    for name, goal in goals(robot).items():
        agents = robot.agent_set_by_name(name)
        results = [
            plan_p2p(robot, checker, robot.home, goal, agents, P2PSettings(), np.random.default_rng(seed))
            for seed in range(runs)
        ]
        ok = [r for r in results if r.ok]
        paths += [r.path for r in ok]
        out[f"p2p_{name}_dof"] = agents.dof
        out[f"p2p_{name}_median_s"] = statistics.median(r.time_s for r in results)
        out[f"p2p_{name}_success"] = len(ok) / len(results)
        out[f"p2p_{name}_median_checks"] = statistics.median(r.collision_checks for r in results)
        out[f"p2p_{name}_median_waypoints"] = statistics.median(r.waypoints for r in ok) if ok else 0
    return out, paths


def bench_line(robot: Robot, runs: int) -> tuple[dict[str, object], list[np.ndarray]]:
    """Median time of a 15 cm straight line with the left arm and with left+base."""
    ik = NumericalIK(robot)
    checker = CollisionChecker(robot)
    a = Pose.from_se3(robot.ee_pose(robot.home, Agent.LEFT))
    req = ConstrainedRequest.line(
        a, a.translated(*(0.15 * a.rotation()[:, 2])), {Agent.LEFT: Pose.identity()}
    )
    out: dict[str, object] = {}
    paths = []
    for name in ("left", "left+base"):
        results = [
            plan_constrained(robot, checker, ik, robot.home, robot.agent_set_by_name(name), req)
            for _ in range(runs)
        ]
        paths.append(results[0].path)
        out[f"line_{name}_median_s"] = statistics.median(r.time_s for r in results)
        out[f"line_{name}_ik_calls"] = results[0].ik_calls
        out[f"line_{name}_success"] = sum(r.ok for r in results) / runs
    return out, paths


def bench_timing(robot: Robot, paths: list[np.ndarray]) -> dict[str, object]:
    """Median wall time of the time parameterisation per path, and how often TOPP-RA's profile won."""
    results = [time_parameterize(robot, p) for p in paths]
    t0 = time.perf_counter()
    for p in paths:
        time_parameterize(robot, p)
    return {
        "timing_paths": len(paths),
        "timing_median_s": statistics.median(r.time_s for r in results),
        "timing_mean_s_second_pass": (time.perf_counter() - t0) / max(1, len(paths)),
        "timing_toppra_won": sum(r.method is TimingMethod.TOPPRA for r in results) / max(1, len(results)),
        "trajectory_median_duration_s": statistics.median(r.duration for r in results),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--runs", type=int, default=7)
    args = parser.parse_args()
    robot = Robot.builtin()
    checker = CollisionChecker(robot, obstacles())
    p2p, p2p_paths = bench_p2p(robot, checker, args.runs)
    line, line_paths = bench_line(robot, args.runs)
    result = {**p2p, **line, **bench_timing(robot, p2p_paths + line_paths)}
    if args.json:
        print(json.dumps(result))
    else:
        for k, v in result.items():
            print(f"{k:34s} {v:10.4f}" if isinstance(v, float) else f"{k:34s} {v!s:>10}")


if __name__ == "__main__":
    main()
