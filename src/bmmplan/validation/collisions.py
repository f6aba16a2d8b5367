"""No collision along the trajectory, at fine resolution, under the contact rules.

Between two samples the robot is taken to move on the straight line in joint
space; configurations are interpolated on it so that, between two checked
configurations, no revolute joint turns more than ``max_joint_step`` (0.01 rad),
no prismatic joint slides more than ``max_ee_step``, and neither end effector
nor the base moves more than ``max_ee_step`` (1 cm, measured as the straight
distance between the two checked positions, refined until it holds). Every
configuration is checked in the world of its segment
(:mod:`bmmplan.validation.contacts`); a configuration where two segments meet
is checked in both. A pair of bodies in contact over consecutive checked
configurations is one violation.
"""

from __future__ import annotations

import time
from collections import defaultdict

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from bmmplan.geometry import FloatArray
from bmmplan.robot.agents import ARMS, Agent
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.robot import Robot
from bmmplan.validation.contacts import contact_phases, near_allows
from bmmplan.validation.report import FamilyResult, ValidationSettings, Violation
from bmmplan.validation.timeline import Timeline

CHECKS = ("collision",)
_MAX_REFINEMENTS = 8


def check_collisions(timeline: Timeline, settings: ValidationSettings) -> FamilyResult:
    """Collision-check the interpolated trajectory, segment by segment."""
    t0 = time.perf_counter()
    if not settings.check_collisions:
        return FamilyResult("collisions", (), (), elapsed_s=time.perf_counter() - t0)
    times, qs = fine_configurations(timeline.robot, timeline.plan.times, timeline.plan.positions, settings)
    checkers: dict[tuple[object, ...], CollisionChecker] = {}
    hits: dict[tuple[str, str], list[tuple[int, int]]] = defaultdict(list)
    depth: dict[tuple[str, str, int], float] = {}  # signed distance per pair and configuration [m]
    count = 0
    for phase in contact_phases(timeline, settings.support_tolerance):
        key = (phase.attachments, phase.scene.obstacles, phase.scene.allowed_contacts)
        if key not in checkers:
            checkers[key] = CollisionChecker(timeline.robot, phase.scene, phase.attachments, exact=True)
        checker = checkers[key]
        lo = int(np.searchsorted(times, phase.start - settings.time_tolerance, side="left"))
        hi = int(np.searchsorted(times, phase.end + settings.time_tolerance, side="right"))
        for n in range(lo, hi):
            count += 1
            if checker.is_valid(qs[n]):
                continue
            for a, b in checker.colliding_pairs(qs[n]):
                pair = frozenset((a, b))
                if pair in phase.allowed or near_allows(phase, pair, qs[n], timeline, settings.contact_zone):
                    continue
                name = (min(a, b), max(a, b))
                hits[name].append((n, phase.segment))
                depth[(*name, n)] = checker.pair_distance(qs[n], a, b)
    out = _violations(hits, depth, times, timeline)
    return FamilyResult(
        "collisions", CHECKS, tuple(out), configurations=count, elapsed_s=time.perf_counter() - t0
    )


def _violations(
    hits: dict[tuple[str, str], list[tuple[int, int]]],
    depth: dict[tuple[str, str, int], float],
    times: FloatArray,
    timeline: Timeline,
) -> list[Violation]:
    """One violation per pair of bodies and run of consecutive colliding configurations."""
    out = []
    for (a, b), found in hits.items():
        found = sorted(set(found))
        start = 0
        for k in range(1, len(found) + 1):
            if k < len(found) and found[k][0] - found[k - 1][0] <= 1:
                continue
            run = found[start:k]
            start = k
            first, last = run[0][0], run[-1][0]
            segments = sorted({s for _, s in run})
            seg = timeline.segments[segments[0]]
            t_first, t_last = float(times[first]), float(times[last])
            worst = min((depth[(a, b, n)] for n, _ in run), default=0.0)
            out.append(
                Violation(
                    "collision",
                    t_first,
                    f"{a} and {b} collide during segment {seg.index} ({seg.task} {seg.kind}), "
                    f"{t_first:.3f}-{t_last:.3f} s, over {last - first + 1} checked configuration(s), "
                    f"signed distance {1000 * worst:.1f} mm",
                    {
                        "bodies": [a, b],
                        "segments": segments,
                        "task": seg.task,
                        "kind": seg.kind,
                        "end_time": t_last,
                        "configurations": last - first + 1,
                        "signed_distance": worst,
                    },
                )
            )
    return out


def fine_configurations(
    robot: Robot, times: FloatArray, positions: FloatArray, settings: ValidationSettings
) -> tuple[FloatArray, FloatArray]:
    """The samples with configurations interpolated between them at the checking resolution.

    Args:
        robot: the robot (joint types, forward kinematics).
        times: sample times, shape (k,) [s].
        positions: samples, shape (k, nq).
        settings: ``max_joint_step`` [rad] and ``max_ee_step`` [m].

    Returns:
        Times, shape (n,), and configurations, shape (n, nq), the samples included.
    """
    prismatic = np.array([j.shortname().startswith("JointModelP") for j in robot.model.joints[1:]])
    base_xy = [i for i in robot.indices(Agent.BASE) if prismatic[i]]
    step = np.abs(np.diff(positions, axis=0))
    scale = np.where(prismatic, settings.max_ee_step, settings.max_joint_step)
    need = (step / scale).max(axis=1) if positions.shape[0] > 1 else np.zeros(0)
    if base_xy:
        need = np.maximum(need, np.linalg.norm(step[:, base_xy], axis=1) / settings.max_ee_step)
    counts = np.clip(np.ceil(need - 1e-9), 1, settings.max_steps).astype(int)
    for _ in range(_MAX_REFINEMENTS):
        fine_t, fine_q, owner = _interpolate(times, positions, counts)
        travel = _ee_travel(robot, fine_q) / settings.max_ee_step
        worst = np.zeros(len(counts))
        np.maximum.at(worst, owner, travel)
        too_far = worst > 1.0 + 1e-9
        if not too_far.any():
            break
        grown = np.ceil(counts * worst * 1.05).clip(1, settings.max_steps).astype(int)
        too_far &= grown > counts
        if not too_far.any():
            break
        counts[too_far] = grown[too_far]
    return fine_t, fine_q


def _interpolate(
    times: FloatArray, positions: FloatArray, counts: npt.NDArray[np.int_]
) -> tuple[FloatArray, FloatArray, npt.NDArray[np.int_]]:
    """Split interval i into ``counts[i]`` equal steps; also returns each step's interval."""
    owner = np.repeat(np.arange(len(counts)), counts)
    offsets = np.concatenate([np.arange(1, c + 1) / c for c in counts]) if len(counts) else np.zeros(0)
    dq = np.diff(positions, axis=0)
    dt = np.diff(times)
    q = positions[owner] + offsets[:, None] * dq[owner]
    t = times[owner] + offsets * dt[owner]
    return (
        np.concatenate((times[:1], t)),
        np.vstack((positions[:1], q)),
        owner,
    )


def _ee_travel(robot: Robot, qs: FloatArray) -> FloatArray:
    """Largest straight-line travel of an end effector between consecutive configurations [m], shape (n-1,)."""
    model, data = robot.model, robot.model.createData()
    ids = [int(model.getFrameId(robot.ee_frames[arm])) for arm in ARMS]
    points = np.empty((len(ids), qs.shape[0], 3))
    for n, q in enumerate(qs):
        pin.framesForwardKinematics(model, data, q)
        for k, fid in enumerate(ids):
            points[k, n] = data.oMf[fid].translation
    if qs.shape[0] < 2:
        return np.zeros(0)
    return np.asarray(np.linalg.norm(np.diff(points, axis=1), axis=2).max(axis=0), dtype=float)
