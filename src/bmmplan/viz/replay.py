"""``replay.html``: the whole plan as a self-contained meshcat animation.

The page shows the robot (its URDF visual geometry, placed by forward
kinematics at every frame), the scene's obstacles and the objects, which move
with the carrying gripper while held. meshcat's viewer script is inlined by
``Visualizer.static_html()``, so the page opens offline: it makes no network
request. The meshcat server that builds the page is a local subprocess, closed
before this module returns (see :mod:`bmmplan.viz.meshcat_server`).
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass
from html import escape
from pathlib import Path
from typing import Any

import meshcat
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from meshcat.animation import Animation

from bmmplan.errors import BmmplanError
from bmmplan.geometry import FloatArray
from bmmplan.problem.model import Problem
from bmmplan.robot.robot import Robot
from bmmplan.solution import atomic_write
from bmmplan.viz.frames import configurations, frame_times, object_poses
from bmmplan.viz.meshcat_server import local_visualizer
from bmmplan.viz.shapes import Drawable, RobotBody, material, path_name, robot_bodies, shape_drawable

logger = logging.getLogger(__name__)

OBSTACLE_COLOUR = (0.80, 0.72, 0.60, 0.75)
OBJECT_COLOURS = (
    (0.16, 0.50, 0.90, 1.0),
    (0.85, 0.15, 0.15, 1.0),
    (0.15, 0.70, 0.30, 1.0),
    (0.95, 0.78, 0.10, 1.0),
    (0.60, 0.30, 0.80, 1.0),
    (0.10, 0.75, 0.80, 1.0),
)
CAMERA_DIRECTION = np.array([-0.45, -1.0, 0.6])
"""From the scene's centre towards the camera (world frame), before scaling."""


@dataclass(frozen=True)
class ReplaySettings:
    """How the replay samples the plan.

    Attributes:
        fps: frames per second of plan time.
        max_frames: at most this many frames; a long plan is sampled more sparsely.
        loop: replay over and over (otherwise once).
    """

    fps: float = 15.0
    max_frames: int = 1200
    loop: bool = True


def replay_html(
    data: Mapping[str, Any], problem: Problem, robot: Robot, settings: ReplaySettings | None = None
) -> str:
    """The replay page of a solved plan, as a string.

    Args:
        data: the solution (a plan with ``trajectory``, ``segments`` and ``events``).
        problem: its problem (scene and objects).
        robot: its robot.
        settings: sampling; defaults to ``ReplaySettings()``.

    Raises:
        BmmplanError: the solution has no plan, its joints are not the robot's, or
            the meshcat server cannot start.
    """
    settings = settings or ReplaySettings()
    if "cost_s" not in data:
        raise BmmplanError("the solution has no plan to replay")
    frames = frame_times(float(data["cost_s"]), settings.fps, settings.max_frames)
    qs = configurations(data, robot, frames.times)
    geom_model, bodies = robot_bodies(robot)
    tracks = {
        f"robot/{b.name}": poses
        for b, poses in zip(bodies, _placements(robot, geom_model, bodies, qs), strict=True)
    }
    objects = object_poses(data, problem, robot, frames.times, qs)
    tracks |= {f"objects/{path_name(n)}": p for n, p in objects.items()}
    centre, extent = _framing(tracks)
    with local_visualizer() as vis:
        root = vis["bmmplan"]
        # the viewer orbits about the world origin: move the scene's centre there, the floor grid along
        root.set_transform(_translation(-centre[0], -centre[1], -centre[2]))
        vis["/Grid"].set_transform(_translation(0.0, 0.0, -centre[2]))
        root["world_axes"].set_object(mg.triad(0.5))
        vis["/Axes"].set_property("visible", False)
        _draw_scene(root, problem, bodies)
        anim = Animation(default_framerate=frames.fps)
        for path, poses in tracks.items():
            root[path].set_transform(poses[0])
        for k in range(len(frames.times)):
            with anim.at_frame(root, k) as frame:
                for path, poses in tracks.items():
                    frame[path].set_transform(poses[k])
        vis.set_animation(anim, play=True, repetitions=1000 if settings.loop else 1)
        camera = CAMERA_DIRECTION / np.linalg.norm(CAMERA_DIRECTION) * max(1.5, 0.7 * extent + 0.6)
        # the camera's node is y-up: world (x, y, z) is (x, z, -y) there
        vis["/Cameras/default/rotated/<object>"].set_property(
            "position", [float(camera[0]), float(camera[2]), float(-camera[1])]
        )
        page = vis.static_html()
    logger.info("replay: %d frames at %.1f fps, %d bodies", len(frames.times), frames.fps, len(tracks))
    return _with_caption(page, data, frames.fps)


def write_replay(
    data: Mapping[str, Any],
    problem: Problem,
    robot: Robot,
    path: Path,
    settings: ReplaySettings | None = None,
) -> Path:
    """Write ``replay.html`` atomically; returns ``path``.

    Raises:
        BmmplanError: as :func:`replay_html`.
    """
    page = replay_html(data, problem, robot, settings)
    with atomic_write(path) as f:
        f.write(page)
    logger.info("wrote %s", path)
    return path


def _draw_scene(root: meshcat.Visualizer, problem: Problem, bodies: list[RobotBody]) -> None:
    """Obstacles at their poses; the objects' and robot bodies' shapes under their animated nodes."""
    for obstacle in problem.scene.obstacles:
        node = root["scene"][path_name(obstacle.name)]
        node.set_transform(obstacle.pose.matrix())
        _put(node, shape_drawable(obstacle.shape), OBSTACLE_COLOUR, obstacle.name)
    for i, obj in enumerate(problem.objects):
        _put(
            root["objects"][path_name(obj.name)],
            shape_drawable(obj.shape),
            OBJECT_COLOURS[i % len(OBJECT_COLOURS)],
            obj.name,
        )
    for body in bodies:
        _put(root["robot"][body.name], body.drawable, body.colour, body.name)


def _put(
    node: meshcat.Visualizer, drawable: Drawable | None, colour: tuple[float, float, float, float], name: str
) -> None:
    if drawable is None:
        logger.warning("replay: %s has a shape meshcat cannot draw; left out", name)
        return
    shape = node["shape"]
    shape.set_object(drawable.geometry, material(colour))
    shape.set_transform(drawable.intrinsic)


def _placements(
    robot: Robot, geom_model: pin.GeometryModel, bodies: list[RobotBody], qs: FloatArray
) -> list[FloatArray]:
    """Each body's world pose at each configuration: shape (k, 4, 4) per body."""
    data = robot.model.createData()
    geom_data = pin.GeometryData(geom_model)
    out = [np.empty((len(qs), 4, 4)) for _ in bodies]
    for k, q in enumerate(qs):
        pin.forwardKinematics(robot.model, data, q)
        pin.updateGeometryPlacements(robot.model, data, geom_model, geom_data)
        for b, poses in zip(bodies, out, strict=True):
            poses[k] = geom_data.oMg[b.index].homogeneous
    return out


def _framing(tracks: Mapping[str, FloatArray]) -> tuple[FloatArray, float]:
    """Centre (x, y, z) [m] and largest side [m] of the box that every moving body passes through."""
    points = np.concatenate([poses[:, :3, 3] for poses in tracks.values()]) if tracks else np.zeros((1, 3))
    low, high = points.min(axis=0), points.max(axis=0)
    centre = (low + high) / 2
    centre[2] = max(0.0, centre[2])
    return centre, float(np.max(high - low))


def _translation(x: float, y: float, z: float) -> FloatArray:
    matrix = np.eye(4)
    matrix[:3, 3] = (x, y, z)
    return matrix


def _with_caption(page: str, data: Mapping[str, Any], fps: float) -> str:
    """The page with a small caption: scenario, plan time, how to pause or scrub."""
    name = escape(str(data.get("problem", {}).get("name", "")))
    caption = (
        "<div style='position:absolute;left:10px;bottom:10px;max-width:70%;z-index:10;font:14px sans-serif;color:#fff;"
        "background:rgba(0,0,0,0.45);padding:6px 10px;border-radius:4px'>"
        f"<b>{name}</b>: plan execution time {float(data['cost_s']):.2f} s, replayed at {fps:.3g} frames/s."
        " Drag to orbit, scroll to zoom; Open Controls, Animations to pause or scrub.</div>"
    )
    return page.replace("<body>", "<body>" + caption, 1)
