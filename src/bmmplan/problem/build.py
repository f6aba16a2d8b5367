"""From the file layout to the model: a validated file becomes a :class:`Problem`.

:func:`build` checks what the schema alone cannot: names that refer to each
other (objects, tasks, contact pairs), unique names, paths that must exist, task
fields that depend on each other, and the task network
(:func:`bmmplan.problem.network.check_network`). :func:`bmmplan.problem.loading.dump`
is the inverse.
"""

from __future__ import annotations

import dataclasses
import difflib
import logging
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TypeVar

import numpy as np
import pinocchio as pin

from bmmplan.errors import ProblemError, RobotError
from bmmplan.geometry import FloatArray, Pose, parse_pose
from bmmplan.problem.meshes import checked_mesh, mesh_roots
from bmmplan.problem.model import (
    Approach,
    Grasp,
    MotionKind,
    ObjectSpec,
    Problem,
    Relation,
    RelationKind,
    Start,
    TaskNetwork,
    TaskSpec,
)
from bmmplan.problem.network import check_network, same_pose
from bmmplan.problem.placement import check_above_floor, check_grasps, poses_on
from bmmplan.problem.schema import (
    ApproachSpec,
    ConcurrenceSpec,
    ImmediacySpec,
    MeshSpec,
    ObjectFileSpec,
    ProblemFile,
    RelationSpec,
    ShapeSpec,
    TaskFileSpec,
)
from bmmplan.robot.agents import ARMS, Agent
from bmmplan.robot.robot import BUILTIN_ROBOTS, Robot
from bmmplan.robot.scene import Box, Cylinder, Obstacle, Scene, Shape, Sphere

log = logging.getLogger(__name__)
_T = TypeVar("_T")


def build(
    spec: ProblemFile, source: str = "", base_dir: Path | None = None, mesh_dirs: Sequence[str | Path] = ()
) -> Problem:
    """The problem a validated file describes.

    Args:
        spec: the validated file.
        source: the file's name, for messages and the default problem name.
        base_dir: where relative paths (robot, meshes) start; default: the current directory.
        mesh_dirs: more folders meshes may lie in (relative to the current
            directory), besides ``base_dir`` and the file's ``mesh_dirs``.

    Raises:
        ProblemError: a name is unknown or repeated, a path does not exist or
            leaves the allowed folders, a mesh is unusable, an object or grasp
            is misplaced, or the tasks or task network contradict themselves.
    """
    context = _Context(source, base_dir if base_dir is not None else Path.cwd())
    roots = mesh_roots(context.base_dir, spec.mesh_dirs, mesh_dirs, context.error)
    return dataclasses.replace(context, mesh_roots=roots).build(spec)


@dataclass(frozen=True)
class _Context:
    """What building a problem needs besides the validated spec: where it came from."""

    source: str
    base_dir: Path
    mesh_roots: tuple[Path, ...] = ()

    def error(self, field: str, message: str, expected: str = "") -> ProblemError:
        return ProblemError(message, source=self.source, field=field, expected=expected)

    def build(self, spec: ProblemFile) -> Problem:
        bodies = self.unique_bodies(spec)
        obstacles = tuple(
            Obstacle(o.name, self.shape(o.shape, f"scene.obstacles[{i}].shape"), to_pose(o.pose))
            for i, o in enumerate(spec.scene.obstacles)
        )
        objects = tuple(
            self.object(o, f"objects[{i}]", spec.defaults.approach) for i, o in enumerate(spec.objects)
        )
        self.supports(objects)
        tasks = tuple(self.task(t, f"tasks[{i}]", objects, obstacles) for i, t in enumerate(spec.tasks))
        network = TaskNetwork(tasks, tuple(relation(r) for r in spec.relations))
        check_network(network, source=self.source)
        contacts = frozenset(
            self.contact(pair, f"allowed_contacts[{i}]", bodies)
            for i, pair in enumerate(spec.allowed_contacts)
        )
        start = Start(
            tuple(spec.start.base),  # type: ignore[arg-type]
            tuple(spec.start.left) if spec.start.left is not None else None,
            tuple(spec.start.right) if spec.start.right is not None else None,
        )
        name = spec.name or (Path(self.source).stem if self.source else "problem")
        problem = Problem(
            name,
            self.robot(spec.robot),
            start,
            Scene(obstacles, contacts),
            objects,
            network,
            spec.description,
            self.source,
            spec.defaults.lift,
        )
        log.info("loaded problem %r: %d tasks, %d relations", name, len(tasks), len(network.relations))
        return problem

    def unique_bodies(self, spec: ProblemFile) -> tuple[str, ...]:
        """Obstacle and object names, which share one namespace (contacts name both)."""
        seen: dict[str, str] = {}
        named = [(o.name, f"scene.obstacles[{i}]") for i, o in enumerate(spec.scene.obstacles)]
        named += [(o.name, f"objects[{i}]") for i, o in enumerate(spec.objects)]
        for name, field in named:
            if name in seen:
                raise self.error(
                    f"{field}.name",
                    f"duplicate name {name!r}; already used by {seen[name]}",
                    "a name no obstacle or object has",
                )
            seen[name] = field
        return tuple(seen)

    def robot(self, value: str) -> str:
        if value in BUILTIN_ROBOTS:
            return value
        expected = "a built-in robot name or the path of an agents YAML file (.yaml or .yml)"
        if Path(value).suffix.lower() not in (".yaml", ".yml"):
            if "/" not in value and "\\" not in value:
                raise self.error(
                    "robot",
                    f"unknown built-in robot {value!r}; built-in robots: {', '.join(BUILTIN_ROBOTS)}",
                    expected,
                )
            raise self.error(
                "robot",
                f"{value!r} is a path but not of an agents YAML file: the name must end in .yaml or .yml",
                expected,
            )
        return self.file(value, "robot", "agents file")

    def file(self, value: str, field: str, what: str) -> str:
        """The absolute path of an existing file named relative to the problem file."""
        expected = f"an existing {what}, relative to the problem file"
        try:
            path = (self.base_dir / value).resolve()
            found = path.is_file()
        except (OSError, ValueError) as exc:  # a name too long, a NUL character
            raise self.error(field, f"not a usable file name: {exc}", expected) from None
        if not found:
            raise self.error(field, f"{what} not found: {path}", expected)
        return str(path)

    def shape(self, spec: ShapeSpec, field: str) -> Shape:
        if isinstance(spec, MeshSpec):
            scale = (spec.scale[0], spec.scale[1], spec.scale[2])
            return checked_mesh(spec.path, scale, self.base_dir, self.mesh_roots, f"{field}.path", self.error)
        if spec.type == "box":
            return Box((spec.size[0], spec.size[1], spec.size[2]))
        if spec.type == "cylinder":
            return Cylinder(spec.radius, spec.length)
        return Sphere(spec.radius)

    def object(self, spec: ObjectFileSpec, field: str, default: ApproachSpec) -> ObjectSpec:
        seen: dict[str, int] = {}
        for j, g in enumerate(spec.grasps):
            if g.name in seen:
                raise self.error(
                    f"{field}.grasps[{j}].name",
                    f"duplicate grasp name {g.name!r}; already used by {field}.grasps[{seen[g.name]}]",
                    "a grasp name unique within its object",
                )
            seen[g.name] = j
        grasps = tuple(
            Grasp(g.name, to_pose(g.pose), Agent(g.arm) if g.arm else None, approach(g.approach or default))
            for g in spec.grasps
        )
        shape = self.shape(spec.shape, f"{field}.shape")
        obj = ObjectSpec(spec.name, shape, to_pose(spec.pose), grasps, spec.rests_on)
        check_grasps(obj, field, self.error)
        check_above_floor(obj, obj.pose, f"{field}.pose", self.error)
        return obj

    def supports(self, objects: tuple[ObjectSpec, ...]) -> None:
        """Every ``rests_on`` names another object, and no object rests on itself through others."""
        names = [o.name for o in objects]
        for i, obj in enumerate(objects):
            if obj.rests_on is None:
                continue
            if obj.rests_on == obj.name or obj.rests_on not in names:
                known = ", ".join(n for n in names if n != obj.name) or "none"
                raise self.error(
                    f"objects[{i}].rests_on",
                    f"unknown object {obj.rests_on!r}; other objects: {known}",
                    "another object's name",
                )
            chain: list[str] = [obj.name]
            below: str | None = obj.rests_on
            while below is not None:
                if below in chain:
                    raise self.error(
                        f"objects[{i}].rests_on",
                        f"objects rest on each other in a circle: {' -> '.join([*chain, below])}",
                        "objects resting on others without a circle",
                    )
                chain.append(below)
                below = objects[names.index(below)].rests_on

    def task(
        self, spec: TaskFileSpec, field: str, objects: tuple[ObjectSpec, ...], obstacles: tuple[Obstacle, ...]
    ) -> TaskSpec:
        known = {o.name: o for o in objects}
        if spec.object not in known:
            names = ", ".join(known) or "none (add an 'objects' list)"
            raise self.error(
                f"{field}.object", f"unknown object {spec.object!r}; known objects: {names}", "an object name"
            )
        obj, motion = known[spec.object], MotionKind(spec.motion)
        count = self.agent_count(spec, field, motion)
        if spec.post is None and spec.post_on is None and motion is not MotionKind.HANDOVER:
            raise self.error(f"{field}.post", "required key is missing", "a list of poses")
        if count == 2 and not _two_arm_grasps(obj):
            raise self.error(
                f"{field}.agents.count",
                f"the task needs two arms but object {obj.name!r} has no pair of grasps, one for each arm",
                "a grasp the left arm may use and another the right arm may use",
            )
        if (motion is MotionKind.KEYFRAMES) != bool(spec.keyframes):
            what = (
                "motion: keyframes needs at least one key frame"
                if spec.keyframes == []
                else f"key frames are only for motion: keyframes, not {spec.motion}"
            )
            raise self.error(f"{field}.keyframes", what, "key frames exactly when motion is keyframes")
        if spec.base_post and motion not in (MotionKind.STILL, MotionKind.FREE):
            raise self.error(
                f"{field}.base_post",
                f"base_post is only for motion: still or free, not {spec.motion}",
                "no base_post, or motion: still or free",
            )
        pre = _distinct(to_pose(p) for p in spec.pre)
        on: tuple[Pose, ...] = ()
        if spec.post_on is not None:
            if motion is not MotionKind.FREE:
                raise self.error(
                    f"{field}.post_on",
                    f"post_on is only for motion: free, not {spec.motion}",
                    "no post_on, or motion: free",
                )
            on = poses_on(spec.post_on, f"{field}.post_on", obj, obstacles, self.error)
        post = _distinct([*(to_pose(p) for p in spec.post or ()), *on])
        keyframes = tuple(to_pose(p) for p in spec.keyframes)
        for key, poses in (("pre", pre), ("post", post), ("keyframes", keyframes)):
            for k, pose in enumerate(poses):
                check_above_floor(obj, pose, f"{field}.{key}[{k}]", self.error)
        if motion is MotionKind.STILL and pre and not _same_set(pre, post):
            raise self.error(
                f"{field}.post",
                "a still task must end where it starts, but its pre and post poses differ",
                "the same poses in pre and post (or no pre)",
            )
        return TaskSpec(
            spec.name,
            spec.object,
            post,
            pre,
            spec.agents.type,
            count,
            motion,
            keyframes,
            _distinct((b[0], b[1], b[2]) for b in spec.base_post),
            spec.hold,
        )

    def agent_count(self, spec: TaskFileSpec, field: str, motion: MotionKind) -> int:
        """The task's number of arms: a hand-over takes two (its default), any other the file's."""
        if motion is not MotionKind.HANDOVER:
            return spec.agents.count
        if "agents" in spec.model_fields_set and spec.agents.count != 2:
            raise self.error(
                f"{field}.agents.count",
                "a hand-over passes the object from one arm to the other: it needs both arms",
                "agents.count: 2 (the default of motion: handover), or no agents key",
            )
        return 2

    def contact(self, pair: list[str], field: str, bodies: tuple[str, ...]) -> frozenset[str]:
        a, b = pair
        if a == b:
            raise self.error(field, f"a body cannot touch itself ({a!r} twice)", "two different names")
        if a not in bodies and b not in bodies:
            raise self.error(
                field,
                f"neither {a!r} nor {b!r} is an obstacle or object; known: {', '.join(bodies) or 'none'}",
                "at least one obstacle or object name (the other may be a robot link)",
            )
        return frozenset(pair)


def approach(spec: ApproachSpec) -> Approach:
    """A grasp's approach, its direction normalised."""
    d = np.asarray(spec.direction, dtype=float)
    d = d / np.linalg.norm(d)
    return Approach((float(d[0]), float(d[1]), float(d[2])), spec.distance)


def to_pose(values: list[float]) -> Pose:
    """A schema-checked pose list as a :class:`Pose` (a quaternion already of unit norm is kept exactly)."""
    norm = math.sqrt(sum(v * v for v in values[3:])) if len(values) == 7 else 1.0
    return parse_pose(values, normalize=abs(norm - 1.0) > 1e-12)


def relation(spec: RelationSpec) -> Relation:
    """A file relation as a model :class:`Relation`."""
    if isinstance(spec, ImmediacySpec):
        return Relation(RelationKind.IMMEDIACY, spec.from_, spec.to)
    if isinstance(spec, ConcurrenceSpec):
        return Relation(RelationKind.CONCURRENCE, spec.container, spec.embedded)
    return Relation(RelationKind.PRECEDENCE, spec.before, spec.after)


def _distinct(items: Iterable[_T]) -> tuple[_T, ...]:
    """The items in order, each repeat left out (a pose set holds each pose once)."""
    return tuple(dict.fromkeys(items))


def _two_arm_grasps(obj: ObjectSpec) -> bool:
    left, right = obj.grasps_for(Agent.LEFT), obj.grasps_for(Agent.RIGHT)
    return any(a != b for a in left for b in right)


def _same_set(a: tuple[Pose, ...], b: tuple[Pose, ...]) -> bool:
    return all(any(same_pose(p, q) for q in b) for p in a) and all(any(same_pose(p, q) for q in a) for p in b)


def check_against_robot(problem: Problem, robot: Robot) -> None:
    """Check what only the loaded robot can tell: the start's joints, the base poses
    (``start.base``, every ``base_post``) against the base's joint limits, and the robot links in contacts.

    Loading a problem does not load its robot; call this once both are loaded.

    Raises:
        ProblemError: a start arm has the wrong number of joints, a start or
            base_post value is outside its joint's limits, or a contact names no
            obstacle, object or link.
    """
    err = _Context(problem.source, Path.cwd()).error
    limits = robot.limits()
    base = robot.indices(Agent.BASE)
    given = [("start.base", base, problem.start.base)]
    given += [(f"start.{a.value}", robot.indices(a), getattr(problem.start, a.value)) for a in ARMS]
    given += [
        (f"tasks[{i}].base_post[{k}]", base, goal)
        for i, task in enumerate(problem.network.tasks)
        for k, goal in enumerate(task.base_post)
    ]
    for field, indices, values in given:
        if values is None:
            continue
        names = [robot.joint_names[i] for i in indices]
        if len(values) != len(names):
            raise err(
                field,
                f"robot {robot.name} has {len(names)} joints here ({', '.join(names)}), got {len(values)} values",
                f"{len(names)} numbers",
            )
        for k, (name, value) in enumerate(zip(names, values, strict=True)):
            lim = limits[name]
            if not lim.wraps and not lim.lower <= value <= lim.upper:
                raise err(
                    f"{field}[{k}]",
                    f"joint {name} = {value:.6g} is outside its limits [{lim.lower:.6g}, {lim.upper:.6g}]",
                    "a value within the joint limits",
                )
    bodies = {o.name for o in problem.scene.obstacles} | {o.name for o in problem.objects}
    links = {f.name for f in robot.model.frames if f.type == pin.FrameType.BODY}
    for pair in sorted(sorted(p) for p in problem.scene.allowed_contacts):
        for name in pair:
            if name not in bodies and name not in links:
                close = difflib.get_close_matches(name, sorted(bodies | links), n=1)
                hint = f"did you mean {close[0]!r}? " if close else ""
                raise err(
                    "allowed_contacts",
                    f"{name!r} (in the pair {pair[0]}, {pair[1]}) is no obstacle, object or link of robot {robot.name}; {hint}obstacles and objects: {', '.join(sorted(bodies))}",
                    "obstacle, object or robot link names",
                )


def problem_robot(problem: Problem) -> Robot:
    """The problem's robot: a built-in name, or the agents file ``robot`` names.

    Raises:
        RobotError: the robot cannot be loaded; the message names the problem
            file and the robot file it looked for.
    """
    try:
        if Path(problem.robot).suffix.lower() in (".yaml", ".yml"):
            return Robot.load(problem.robot)
        return Robot.builtin(problem.robot)
    except RobotError as exc:
        raise RobotError(
            f"cannot load robot {problem.robot}: {exc}", source=problem.source, field="robot"
        ) from None


def start_configuration(problem: Problem, robot: Robot) -> FloatArray:
    """The robot's full start configuration, shape (nq,): home, with the start's base and arms.

    Raises:
        ProblemError: the start does not fit the robot (see :func:`check_against_robot`).
    """
    check_against_robot(problem, robot)
    pieces = {Agent.BASE: np.asarray(problem.start.base, dtype=float)}
    for arm in ARMS:
        joints = getattr(problem.start, arm.value)
        if joints is not None:
            pieces[arm] = np.asarray(joints, dtype=float)
    return robot.join(pieces)
