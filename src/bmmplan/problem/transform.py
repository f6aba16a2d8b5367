"""A whole problem moved by a rigid transform of the floor: a rotation about z and a translation.

Everything that is placed in the world frame moves together: the obstacles, the
objects, every pre, post and key-frame pose, every ``base_post`` and the robot's
start base pose. Grasps, shapes and arm joints are relative and stay as they are.
A planner that makes no assumption about where the world's origin is solves the
moved problem as it solves the original (the invariance tests).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from bmmplan.geometry import Pose
from bmmplan.problem.model import ObjectSpec, Problem, Start, TaskSpec
from bmmplan.robot.scene import Obstacle, Scene


@dataclass(frozen=True)
class FloorTransform:
    """A rotation by ``yaw`` [rad] about the world's z axis, then a shift by (``dx``, ``dy``) [m]."""

    yaw: float = 0.0
    dx: float = 0.0
    dy: float = 0.0

    @property
    def pose(self) -> Pose:
        """The transform as a world pose."""
        return Pose.from_xyz_rpy(self.dx, self.dy, 0.0, 0.0, 0.0, self.yaw)

    def apply(self, pose: Pose) -> Pose:
        """``pose`` moved by the transform."""
        return self.pose * pose

    def apply_base(self, base: tuple[float, float, float]) -> tuple[float, float, float]:
        """A base pose (x [m], y [m], yaw [rad]) moved by the transform, yaw in [-pi, pi]."""
        x, y, yaw = base
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        turned = math.remainder(yaw + self.yaw, 2.0 * math.pi)
        return (c * x - s * y + self.dx, s * x + c * y + self.dy, turned)


def moved_problem(problem: Problem, transform: FloorTransform) -> Problem:
    """``problem`` with everything in the world frame moved by ``transform``."""
    scene = Scene(
        tuple(Obstacle(o.name, o.shape, transform.apply(o.pose)) for o in problem.scene.obstacles),
        problem.scene.allowed_contacts,
    )
    objects = tuple(_moved_object(o, transform) for o in problem.objects)
    tasks = tuple(_moved_task(t, transform) for t in problem.network.tasks)
    start = Start(transform.apply_base(problem.start.base), problem.start.left, problem.start.right)
    network = dataclasses.replace(problem.network, tasks=tasks)
    return dataclasses.replace(problem, start=start, scene=scene, objects=objects, network=network)


def _moved_object(obj: ObjectSpec, transform: FloorTransform) -> ObjectSpec:
    return dataclasses.replace(obj, pose=transform.apply(obj.pose))


def _moved_task(task: TaskSpec, transform: FloorTransform) -> TaskSpec:
    return dataclasses.replace(
        task,
        pre=tuple(transform.apply(p) for p in task.pre),
        post=tuple(transform.apply(p) for p in task.post),
        keyframes=tuple(transform.apply(p) for p in task.keyframes),
        base_post=tuple(transform.apply_base(b) for b in task.base_post),
    )
