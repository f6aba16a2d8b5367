"""The robot model: a pinocchio model with agents, limits and end-effector frames."""

from __future__ import annotations

import hashlib
import logging
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
import pinocchio as pin

from bmmplan.errors import RobotError
from bmmplan.geometry import FloatArray, Pose
from bmmplan.reading import MESH_LIMIT, regular_file, size_limit
from bmmplan.robot.agents import AGENT_SET_ORDER, ARMS, Agent, AgentSet
from bmmplan.robot.checks import added_frames, base_rewrite, check_agents, check_one_dof
from bmmplan.robot.description import AgentsSpec, load_agents_spec, load_disabled_pairs
from bmmplan.robot.urdf import PreparedUrdf, package_search_path, prepare_urdf, resolve_uri

logger = logging.getLogger(__name__)

BUILTIN_ROBOTS = ("bmm17",)


@dataclass(frozen=True)
class JointLimits:
    """Limits of one joint: position [rad or m], velocity [/s], acceleration [/s^2].

    ``wraps``: the joint turns without stop; ``lower``, ``upper`` are then the
    canonical range of its angle (one full turn), not a limit.
    """

    lower: float
    upper: float
    velocity: float
    acceleration: float
    wraps: bool = False


class Robot:
    """A bi-manual mobile manipulator: a URDF plus an agents description.

    The robot owns its pinocchio model and data. Configurations are full vectors
    of shape (nq,) in the URDF's joint order; per-agent pieces are taken with
    :meth:`take` and put back with :meth:`put`.

    Not thread-safe: the pinocchio data is shared by every call.
    """

    def __init__(self, urdf_path: Path, spec: AgentsSpec, *, source: str = "") -> None:
        """Build the robot.

        Args:
            urdf_path: the URDF file.
            spec: the validated agents description.
            source: the agents file, for error messages.

        Raises:
            RobotError: a named joint or frame is not in the URDF, or a joint is
                not a single-DOF joint.
        """
        base_dir = Path(source).parent if source else urdf_path.parent
        rewrite = base_rewrite(spec)
        self.urdf: PreparedUrdf = prepare_urdf(
            urdf_path, rewrite, [base_dir / d for d in spec.package_dirs], added_frames(spec), source=source
        )
        try:
            self.model: pin.Model = pin.buildModelFromXML(self.urdf.xml)
        except (RuntimeError, ValueError) as exc:
            raise RobotError(f"cannot load URDF: {exc}", source=str(urdf_path)) from None
        self.urdf_path = urdf_path
        self.source = source
        self.spec = spec
        self.name = spec.name
        self.data = self.model.createData()
        self.nq: int = self.model.nq
        check_one_dof(self.model, str(urdf_path))
        self.joint_names: tuple[str, ...] = tuple(self.model.names[1:])
        self.base_joints: tuple[str, str, str] = spec.base.joints or rewrite.joints  # type: ignore[union-attr]
        self._agent_indices: dict[Agent, tuple[int, ...]] = {
            Agent.BASE: self._indices(self.base_joints, "base.joints", source),
            Agent.LEFT: self._indices(spec.left.joints, "left.joints", source),
            Agent.RIGHT: self._indices(spec.right.joints, "right.joints", source),
        }
        check_agents(self.model, spec, self.base_joints, source)
        self.lower: FloatArray = np.array(self.model.lowerPositionLimit, dtype=float)
        self.upper: FloatArray = np.array(self.model.upperPositionLimit, dtype=float)
        self.wrapping: np.ndarray = self._wrapping()
        self.ee_frames: dict[Agent, str] = {Agent.LEFT: spec.left.ee_name, Agent.RIGHT: spec.right.ee_name}
        self.mount_frames: dict[Agent, str] = {
            Agent.LEFT: spec.left.mount_frame,
            Agent.RIGHT: spec.right.mount_frame,
        }
        self._frame_ids: dict[str, int] = {}
        for arm in ARMS:
            side = arm.value
            for key, frame in (("ee_frame", self.ee_frames[arm]), ("mount_frame", self.mount_frames[arm])):
                self._frame_ids[frame] = self._frame_id(frame, f"{side}.{key}", source)
        self.gripper_links: dict[Agent, tuple[str, ...]] = {
            Agent.LEFT: spec.left.gripper_links,
            Agent.RIGHT: spec.right.gripper_links,
        }
        self.velocity_limit: FloatArray = np.array(self.model.velocityLimit, dtype=float)
        self.acceleration_limit: FloatArray = self._accelerations(spec, source)
        self.home: FloatArray = self._home(spec, source)
        self.agent_sets: tuple[AgentSet, ...] = tuple(
            AgentSet(agents, tuple(sorted(i for a in agents for i in self._agent_indices[a])), rank)
            for rank, agents in enumerate(AGENT_SET_ORDER)
        )
        disabled = spec.disabled_collisions
        self.disabled_pairs: tuple[tuple[str, str], ...] = (
            tuple(load_disabled_pairs(self._disabled_file(disabled, base_dir, source))) if disabled else ()
        )
        digest = hashlib.sha256(urdf_path.read_bytes())
        digest.update(spec.hash_text().encode())
        for mesh in self.urdf.meshes:  # their content, not their place: the same robot hashes alike anywhere
            digest.update(mesh.read_bytes())
        self.model_hash: str = digest.hexdigest()[:16]

    # ------------------------------------------------------------------ loading
    @staticmethod
    def load(agents_path: str | Path) -> Robot:
        """Load a robot from an agents YAML file (its ``urdf`` is relative to it).

        Raises:
            RobotError: the description is invalid.
        """
        path = Path(agents_path)
        spec = load_agents_spec(path)
        dirs = package_search_path([path.parent / d for d in spec.package_dirs])
        urdf = resolve_uri(spec.urdf, path.parent, dirs)
        if urdf is None:
            raise RobotError(
                f"URDF file {spec.urdf!r} not found (package directories: {', '.join(map(str, dirs))})",
                source=str(path),
                field="urdf",
            )

        def urdf_error(message: str, source: str = "") -> RobotError:
            return RobotError(f"URDF file {spec.urdf!r}: {message}", source=str(path), field="urdf")

        # missing, not a regular file, too large or a name too long: one clear error
        regular_file(urdf, expected="a URDF file", limit=size_limit(MESH_LIMIT), error=urdf_error)
        return Robot(urdf, spec, source=str(path))

    @staticmethod
    def builtin(name: str = "bmm17") -> Robot:
        """Load a built-in robot by name.

        Raises:
            RobotError: unknown name.
        """
        if name not in BUILTIN_ROBOTS:
            raise RobotError(f"unknown built-in robot {name!r}; built-in robots: {', '.join(BUILTIN_ROBOTS)}")
        data = resources.files("bmmplan.robot") / "data" / f"{name}.yaml"
        with resources.as_file(data) as path:
            return Robot.load(path)

    def _disabled_file(self, name: str, base_dir: Path, source: str) -> Path:
        dirs = package_search_path([base_dir / d for d in self.spec.package_dirs])
        path = resolve_uri(name, base_dir, dirs)
        if path is None or not path.is_file():
            raise RobotError(f"file {name!r} not found", source=source, field="disabled_collisions")
        return path

    def _indices(self, joints: Iterable[str], field: str, source: str) -> tuple[int, ...]:
        out = []
        for k, name in enumerate(joints):
            if not self.model.existJointName(name):
                known = ", ".join(self.model.names[1:])
                raise RobotError(
                    f"unknown joint {name!r}; joints in the URDF: {known}",
                    source=source,
                    field=f"{field}[{k}]",
                )
            out.append(int(self.model.joints[self.model.getJointId(name)].idx_q))
        return tuple(out)

    def _frame_id(self, frame: str, field: str, source: str) -> int:
        if not self.model.existFrame(frame):
            raise RobotError(
                f"unknown frame {frame!r} (not a link or joint of the URDF)", source=source, field=field
            )
        return int(self.model.getFrameId(frame))

    def _wrapping(self) -> np.ndarray:
        """Which joints turn without stop, shape (nq,) bools: the URDF's continuous
        joints, and the base's yaw when its range is a full turn (a mobile base has
        no yaw stop; its [-pi, pi] is the canonical range of the angle, not a limit)."""
        out = np.array([n in self.urdf.wrapping for n in self.joint_names], dtype=bool)
        yaw = self.joint_names.index(self.base_joints[2])
        out[yaw] |= self.upper[yaw] - self.lower[yaw] >= 2.0 * math.pi - 1e-9
        return out

    def _accelerations(self, spec: AgentsSpec, source: str) -> FloatArray:
        table = dict(spec.acceleration_limits)
        default = table.pop("default", 4.0)
        acc = np.full(self.nq, default, dtype=float)
        for name, value in table.items():
            acc[self.index_of(name, f"acceleration_limits.{name}", source)] = value
        if np.any(acc <= 0):
            raise RobotError(
                "acceleration limits must be positive", source=source, field="acceleration_limits"
            )
        return acc

    def _home(self, spec: AgentsSpec, source: str) -> FloatArray:
        home = np.clip(np.zeros(self.nq), self.lower, self.upper)
        for name, value in spec.home.items():
            i = self.index_of(name, f"home.{name}", source)
            if not self.lower[i] <= value <= self.upper[i]:
                raise RobotError(
                    f"home value {value} outside the joint limits [{self.lower[i]}, {self.upper[i]}]",
                    source=source,
                    field=f"home.{name}",
                )
            home[i] = value
        return home

    def index_of(self, joint: str, field: str = "", source: str = "") -> int:
        """Position of a joint in the configuration vector.

        Raises:
            RobotError: unknown joint.
        """
        if joint not in self.joint_names:
            raise RobotError(
                f"unknown joint {joint!r}; joints: {', '.join(self.joint_names)}", source=source, field=field
            )
        return self.joint_names.index(joint)

    # ------------------------------------------------------------------ agents
    def indices(self, agent: Agent) -> tuple[int, ...]:
        """Positions of an agent's joints in the configuration vector."""
        return self._agent_indices[agent]

    def agent_set(self, agents: frozenset[Agent]) -> AgentSet:
        """The :class:`AgentSet` for a set of agents."""
        for s in self.agent_sets:
            if s.agents == agents:
                return s
        raise KeyError(agents)

    def agent_set_by_name(self, name: str) -> AgentSet:
        """The :class:`AgentSet` called ``name`` (e.g. ``left+base``)."""
        for s in self.agent_sets:
            if s.name == name:
                return s
        raise KeyError(name)

    def limits(self) -> dict[str, JointLimits]:
        """Every joint's limits, keyed by joint name."""
        return {
            n: JointLimits(
                float(self.lower[i]),
                float(self.upper[i]),
                float(self.velocity_limit[i]),
                float(self.acceleration_limit[i]),
                bool(self.wrapping[i]),
            )
            for i, n in enumerate(self.joint_names)
        }

    def take(self, q: FloatArray, agents: AgentSet | Agent) -> FloatArray:
        """The piece of ``q`` that belongs to an agent or agent set, shape (dof,)."""
        idx = agents.indices if isinstance(agents, AgentSet) else self._agent_indices[agents]
        return np.asarray(q, dtype=float)[list(idx)]

    def put(self, q: FloatArray, agents: AgentSet | Agent, values: FloatArray) -> FloatArray:
        """A copy of ``q`` with the agent's joints replaced by ``values``."""
        idx = agents.indices if isinstance(agents, AgentSet) else self._agent_indices[agents]
        out = np.array(q, dtype=float)
        out[list(idx)] = values
        return out

    def split(self, q: FloatArray) -> dict[Agent, FloatArray]:
        """The full vector as one piece per agent."""
        return {a: self.take(q, a) for a in Agent}

    def join(self, pieces: Mapping[Agent, FloatArray], q: FloatArray | None = None) -> FloatArray:
        """A full vector from per-agent pieces; missing agents are taken from ``q`` (default: home)."""
        out = np.array(self.home if q is None else q, dtype=float)
        for agent, values in pieces.items():
            out[list(self._agent_indices[agent])] = values
        return out

    def within_limits(self, q: FloatArray, tol: float = 1e-9) -> bool:
        """True when every joint is inside its position limits (a joint that turns
        without stop, :attr:`wrapping`, is within them at any angle)."""
        return not self.outside_limits(q, tol).any()

    def outside_limits(self, q: FloatArray, tol: float = 1e-9) -> np.ndarray:
        """Which joints of ``q`` (nq,) lie outside their position limits, shape (nq,) bools."""
        q = np.asarray(q, dtype=float)
        return ~self.wrapping & ((q < self.lower - tol) | (q > self.upper + tol))

    def nearest_turn(self, q_from: FloatArray, q_to: FloatArray) -> FloatArray:
        """``q_to`` with every joint that turns without stop moved by whole turns to
        within pi of ``q_from``: the goal of the shortest way round, shape (nq,) or (n, nq)."""
        q_to = np.array(q_to, dtype=float)
        delta = np.asarray(q_to - q_from, dtype=float)
        return np.where(self.wrapping, q_to - 2.0 * math.pi * np.round(delta / (2.0 * math.pi)), q_to)

    def difference(self, q_a: FloatArray, q_b: FloatArray) -> FloatArray:
        """``q_b - q_a`` [rad, m], the shortest way round for joints that turn without stop."""
        delta = np.asarray(q_b, dtype=float) - np.asarray(q_a, dtype=float)
        return np.where(self.wrapping, np.mod(delta + math.pi, 2.0 * math.pi) - math.pi, delta)

    def aligned_path(self, path: FloatArray, q_from: FloatArray) -> FloatArray:
        """``path`` (m, nq) shifted by whole turns, on joints that turn without stop, so
        that it starts within pi of ``q_from``; the path itself is unchanged."""
        path = np.asarray(path, dtype=float)
        return path + (self.nearest_turn(q_from, path[0]) - path[0])

    # ------------------------------------------------------------------ kinematics
    def forward(self, q: FloatArray) -> None:
        """Update the frame placements of the robot's data for ``q``."""
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))

    def frame_pose(self, q: FloatArray, frame: str) -> pin.SE3:
        """World pose of any frame."""
        self.forward(q)
        return self.data.oMf[self.model.getFrameId(frame)].copy()

    def ee_pose(self, q: FloatArray, arm: Agent) -> pin.SE3:
        """World pose of an arm's end-effector frame."""
        self.forward(q)
        return self.data.oMf[self._frame_ids[self.ee_frames[arm]]].copy()

    def mount_pose(self, q: FloatArray, arm: Agent) -> pin.SE3:
        """World pose of an arm's mounting frame (the frame its capability map lives in)."""
        self.forward(q)
        return self.data.oMf[self._frame_ids[self.mount_frames[arm]]].copy()

    def ee_jacobian(self, q: FloatArray, arm: Agent) -> FloatArray:
        """Jacobian of the end effector, shape (6, nq), in the frame's LOCAL_WORLD_ALIGNED convention."""
        qa = np.asarray(q, dtype=float)
        pin.computeJointJacobians(self.model, self.data, qa)
        pin.updateFramePlacements(self.model, self.data)
        return np.asarray(
            pin.getFrameJacobian(
                self.model, self.data, self._frame_ids[self.ee_frames[arm]], pin.LOCAL_WORLD_ALIGNED
            )
        )

    def base_pose(self, q: FloatArray) -> Pose:
        """The base as a world pose (x, y on the floor, yaw about z)."""
        x, y, yaw = self.take(q, Agent.BASE)
        return Pose.from_xyz_rpy(float(x), float(y), 0.0, 0.0, 0.0, float(yaw))

    def random_configuration(
        self, rng: np.random.Generator, base_box: tuple[float, float] = (-1.0, 1.0)
    ) -> FloatArray:
        """A uniform sample within limits; the base x, y drawn from ``base_box`` [m]."""
        lo, hi = self.lower.copy(), self.upper.copy()
        bx, by, _ = self._agent_indices[Agent.BASE]
        lo[[bx, by]], hi[[bx, by]] = base_box[0], base_box[1]
        return np.asarray(rng.uniform(lo, hi), dtype=float)
