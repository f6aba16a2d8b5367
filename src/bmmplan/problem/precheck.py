"""Checks of a problem against its robot before the search: causes a search would hide.

A search that cannot succeed ends in a report of every node it pruned, which
names the symptom (``no IK solution``, ``no free arm has a grasp``) but not the
cause. These checks name the cause, before any search:

- ``grasp-collision``: a grasp puts the gripper inside an obstacle (a support, a
  wall) at one of the task's object poses (its ``pre`` poses, its object's
  initial pose when it is the object's first task and has none, and its ``post``
  poses). One such grasp is a warning; when every grasp collides at every pose of
  one end, the task cannot be done.
- ``object-collision``: a ``pre`` or ``post`` pose puts the object itself inside an
  obstacle (more than 1 mm: resting on a support is fine); fatal when every pose of
  one end does.
- ``out-of-reach``: every grasp at every pose of one end of a task puts the
  gripper higher or lower than any arm reaches, with the base anywhere (a bound:
  the arm's links laid end to end from its shoulder).
- ``concurrence``: a container task and a task embedded in it each need an arm of
  their own, but only one arm has grasps of their objects (or one object has none).

Each finding is a :class:`Finding`; :func:`precheck` returns them all, the
fatal ones first.
"""

from __future__ import annotations

import dataclasses
import itertools
import logging
from dataclasses import dataclass, field
from typing import Any

import coal
import numpy as np
import pinocchio as pin

from bmmplan.geometry import Pose
from bmmplan.problem.model import ObjectSpec, Problem, RelationKind, TaskSpec
from bmmplan.robot.agents import ARMS, Agent
from bmmplan.robot.collision import robot_geometry
from bmmplan.robot.robot import Robot

logger = logging.getLogger(__name__)

#: Deeper than this [m] a gripper inside an obstacle counts (touching does not).
PENETRATION = 0.001


@dataclass(frozen=True)
class Finding:
    """One problem found before the search.

    Attributes:
        check: ``object-collision``, ``grasp-collision``, ``out-of-reach`` or ``concurrence``.
        task: the task it is about.
        message: what is wrong, for a person to read.
        fatal: the task (so the problem) cannot be done.
        details: the data behind the message (grasp, pose, pair, depth, distance).
    """

    check: str
    task: str
    message: str
    fatal: bool = False
    details: dict[str, Any] = field(default_factory=dict)

    def __str__(self) -> str:
        return f"{self.task}: {self.message}"


@dataclass(frozen=True)
class _End:
    """The object poses at one end of a task, named for messages."""

    name: str
    poses: tuple[Pose, ...]


def precheck(problem: Problem, robot: Robot) -> tuple[Finding, ...]:
    """Every finding of the module docstring, fatal ones first."""
    grippers = _Grippers(robot)
    out: list[Finding] = []
    first_task: dict[str, str] = {}
    for task in problem.network.tasks:
        first_task.setdefault(task.object, task.name)
    for task in problem.network.tasks:
        obj = problem.object(task.object)
        initial = (obj.pose,) if not task.pre and first_task[obj.name] == task.name else ()
        for end in (_End("pre", task.pre or initial), _End("post", task.post)):
            if end.poses:
                out += _object_findings(problem, task, obj, end)
                out += _grasp_findings(problem, task, obj, end, grippers)
    out += _concurrence_findings(problem)
    for f in out:
        logger.log(logging.WARNING if f.fatal else logging.INFO, "pre-check: %s", f)
    return tuple(sorted(out, key=lambda f: not f.fatal))


def _object_findings(problem: Problem, task: TaskSpec, obj: ObjectSpec, end: _End) -> list[Finding]:
    """Poses of ``end`` that put the object itself inside an obstacle; fatal when all do."""
    geom = obj.shape.to_coal()
    out = []
    for k, pose in enumerate(end.poses):
        se3 = pose.to_se3()
        hit = deepest_obstacle(obj.name, geom, coal.Transform3s(se3.rotation, se3.translation), problem)
        if hit is not None:
            message = f"its {end.name} pose {k} ({_xyz(pose)}) puts {obj.name} {1000 * hit[1]:.0f} mm inside {hit[0]}"
            details = {"end": end.name, "pose": k, "pair": [obj.name, hit[0]], "depth": hit[1]}
            out.append(Finding("object-collision", task.name, message, details=details))
    if out and len(out) == len(end.poses):
        return [dataclasses.replace(f, fatal=True) for f in out]
    return out


def _grasp_findings(
    problem: Problem, task: TaskSpec, obj: ObjectSpec, end: _End, grippers: _Grippers
) -> list[Finding]:
    """Grasps that collide or are out of reach at ``end``; fatal when no grasp is left."""
    out: list[Finding] = []
    usable = 0
    worst_reach: tuple[float, float, float] | None = None  # (distance, z, limit)
    for k, pose in enumerate(end.poses):
        for grasp in obj.grasps:
            for arm in (grasp.arm,) if grasp.arm else ARMS:
                ee = pose * grasp.object_to_ee
                gap = grippers.out_of_reach(arm, ee)
                if gap is not None:
                    if worst_reach is None or gap[0] < worst_reach[0]:
                        worst_reach = gap
                    continue
                hit = grippers.inside(arm, ee, problem)
                if hit is None:
                    usable += 1
                    continue
                link, body, depth = hit
                where = f"its {end.name} pose {k} ({_xyz(pose)})"
                out.append(
                    Finding(
                        "grasp-collision",
                        task.name,
                        f"grasp {grasp.name} of {obj.name} at {where} puts {link} {1000 * depth:.0f} mm "
                        f"inside {body} ({arm.value} arm)",
                        details={
                            "grasp": grasp.name,
                            "arm": arm.value,
                            "end": end.name,
                            "pose": k,
                            "pair": [link, body],
                            "depth": depth,
                        },
                    )
                )
    if usable:
        return out
    return [_no_grasp_left(task, obj, end, out, worst_reach)]


def _no_grasp_left(
    task: TaskSpec,
    obj: ObjectSpec,
    end: _End,
    collisions: list[Finding],
    reach: tuple[float, float, float] | None,
) -> Finding:
    """The fatal finding when no grasp of ``obj`` is usable at ``end``."""
    where = ", ".join(f"({_xyz(p)})" for p in end.poses[:3]) + (" ..." if len(end.poses) > 3 else "")
    if not obj.grasps:
        return Finding("grasp-collision", task.name, f"{obj.name} has no grasps", fatal=True)
    if collisions and reach is None:
        pairs = "; ".join(f.message for f in collisions[:3])
        message = f"every grasp of {obj.name} at its {end.name} pose(s) {where} collides: {pairs}"
        return Finding(
            "grasp-collision", task.name, message, True, {"collisions": [f.details for f in collisions]}
        )
    assert reach is not None  # no grasp usable and not every one collides: some are out of reach
    dist, z, limit = reach
    side = "above the highest" if z > limit else "below the lowest"
    message = (
        f"its {end.name} pose(s) {where} are out of reach: the nearest grasp puts the gripper at "
        f"z = {z:.2f} m, {dist:.2f} m {side} point any arm reaches ({limit:.2f} m, the base anywhere)"
    )
    if collisions:
        message += f"; the grasps within reach collide: {collisions[0].message}"
    return Finding("out-of-reach", task.name, message, True, {"z": z, "limit": limit, "distance": dist})


def _concurrence_findings(problem: Problem) -> list[Finding]:
    """Concurrences whose two tasks cannot have arms of their own."""
    out: list[Finding] = []
    for k, rel in enumerate(problem.network.relations):
        if rel.kind is not RelationKind.CONCURRENCE:
            continue
        container, embedded = problem.network.task(rel.first), problem.network.task(rel.second)
        arms = [_arms_with_grasps(problem.object(t.object)) for t in (container, embedded)]
        need = container.agent_count + embedded.agent_count  # the loader allows one arm each
        where = f"concurrence {container.name} contains {embedded.name} (relations[{k}])"
        if len(arms[0] | arms[1]) >= need and arms[0] and arms[1]:
            continue
        have = " and ".join(
            f"{t.object} only by {'/'.join(sorted(a.value for a in s)) or 'no arm'}"
            for t, s in zip((container, embedded), arms, strict=True)
        )
        message = f"{where}: they need {need} different arms, but {have} can be grasped"
        out.append(Finding("concurrence", container.name, message, True, {"relation": k}))
    return out


def _arms_with_grasps(obj: ObjectSpec) -> frozenset[Agent]:
    return frozenset(arm for arm in ARMS if obj.grasps_for(arm))


def _xyz(pose: Pose) -> str:
    return ", ".join(f"{v:.2f}" for v in pose.position)


class _Grippers:
    """Each arm's gripper geometry in its end-effector frame, and its reach in height."""

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        gm = robot_geometry(robot, exact=False)
        q = robot.home
        data = robot.model.createData()
        pin.forwardKinematics(robot.model, data, q)
        pin.updateFramePlacements(robot.model, data)
        self.parts: dict[Agent, list[tuple[str, coal.CollisionGeometry, pin.SE3]]] = {}
        self.reach: dict[Agent, tuple[float, float]] = {}
        for arm in ARMS:
            ee = robot.ee_pose(q, arm)
            links = set(robot.gripper_links[arm])
            self.parts[arm] = []
            for obj in gm.geometryObjects:
                frame = robot.model.frames[obj.parentFrame]
                if frame.name in links:
                    placement = data.oMi[obj.parentJoint] * obj.placement  # relative to its joint
                    self.parts[arm].append((frame.name, obj.geometry, ee.inverse() * placement))
            self.reach[arm] = _height_reach(robot, arm, q, data)

    def out_of_reach(self, arm: Agent, ee: Pose) -> tuple[float, float, float] | None:
        """(distance [m], z [m], nearest height reached [m]) when ``ee`` is out of ``arm``'s reach."""
        low, high = self.reach[arm]
        z = float(ee.position[2])
        if z > high:
            return z - high, z, high
        if z < low:
            return low - z, z, low
        return None

    def inside(self, arm: Agent, ee: Pose, problem: Problem) -> tuple[str, str, float] | None:
        """(link, obstacle, depth [m]) of the deepest penetration of ``arm``'s gripper at ``ee``."""
        world = ee.to_se3()
        worst: tuple[str, str, float] | None = None
        for link, geom, rel in self.parts[arm]:
            placed = world * rel
            t_link = coal.Transform3s(placed.rotation, placed.translation)
            hit = deepest_obstacle(link, geom, t_link, problem)
            if hit is not None and (worst is None or hit[1] > worst[2]):
                worst = (link, *hit)
        return worst


def deepest_obstacle(
    name: str, geom: coal.CollisionGeometry, placed: coal.Transform3s, problem: Problem
) -> tuple[str, float] | None:
    """(obstacle, depth [m]) of the obstacle that body ``name`` at ``placed`` goes deepest
    into (deeper than :data:`PENETRATION`, an allowed contact aside), else None."""
    worst: tuple[str, float] | None = None
    for obs in problem.scene.obstacles:
        if frozenset((name, obs.name)) in problem.scene.allowed_contacts:
            continue
        o = obs.pose.to_se3()
        t_obs = coal.Transform3s(o.rotation, o.translation)
        res = coal.DistanceResult()
        d = coal.distance(geom, placed, obs.shape.to_coal(), t_obs, coal.DistanceRequest(), res)
        if d < -PENETRATION and (worst is None or -d > worst[1]):
            worst = (obs.name, -d)
    return worst


def _height_reach(robot: Robot, arm: Agent, q: np.ndarray, data: pin.Data) -> tuple[float, float]:
    """The lowest and highest z [m] ``arm``'s end effector could reach: its first joint's
    height -/+ its links laid end to end from there (an upper bound on the reach; the
    base moves in the plane)."""
    joints = [j for j in range(1, robot.model.njoints) if robot.model.joints[j].idx_q in robot.indices(arm)]
    points = [np.asarray(data.oMi[j].translation) for j in joints]
    points.append(np.asarray(robot.ee_pose(q, arm).translation))
    length = float(sum(np.linalg.norm(b - a) for a, b in itertools.pairwise(points)))
    shoulder = float(points[0][2])
    return shoulder - length, shoulder + length
