"""Collision checking over coal, through pinocchio's geometry model.

A :class:`CollisionChecker` is built for one robot, one scene and a tuple of
attached (grasped) objects. It is immutable in spirit: changing what is held or
where things are means building a new checker (cheap: about a millisecond).
"""

from __future__ import annotations

import copy
import functools
import logging
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import combinations

import coal
import numpy as np
import pinocchio as pin

from bmmplan.geometry import FloatArray
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Attachment, Scene

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class Clearance:
    """The closest pair of bodies and their distance [m] (negative: penetration)."""

    distance: float
    body_a: str
    body_b: str


_ROBOT_GEOMETRY: dict[tuple[str, bool], pin.GeometryModel] = {}


def robot_geometry(robot: Robot, exact: bool = True) -> pin.GeometryModel:
    """The robot's collision geometry from its URDF (loaded once per model hash).

    Args:
        robot: the robot.
        exact: True: the URDF's meshes as they are; False: each mesh replaced by its
            convex hull (computed once), which contains it and is checked many times
            faster. Primitives (boxes, cylinders, spheres) are the same in both, and
            so are the geometry objects' order and names.
    """
    key = (robot.model_hash, exact)
    if key not in _ROBOT_GEOMETRY:
        if exact:
            _ROBOT_GEOMETRY[key] = pin.buildGeomFromUrdfString(robot.model, robot.urdf.xml, pin.COLLISION)
        else:
            hulls = pin.GeometryModel(robot_geometry(robot, True))
            for obj in hulls.geometryObjects:
                if isinstance(obj.geometry, coal.BVHModelBase):
                    obj.geometry.buildConvexHull(True, "Qt")
                    obj.geometry = obj.geometry.convex
            _ROBOT_GEOMETRY[key] = hulls
    return _ROBOT_GEOMETRY[key]


_SELF_PAIRS: dict[str, tuple[tuple[int, int], ...]] = {}


def _self_pairs(robot: Robot) -> tuple[tuple[int, int], ...]:
    """The robot's own body pairs that are checked, by geometry index: every pair of
    bodies on different joints, less the robot's disabled pairs (worked out once per model)."""
    key = robot.model_hash
    if key not in _SELF_PAIRS:
        model, gm = robot.model, robot_geometry(robot)
        name = [model.frames[g.parentFrame].name for g in gm.geometryObjects]
        joint_of = [g.parentJoint for g in gm.geometryObjects]
        disabled = {frozenset(p) for p in robot.disabled_pairs}
        _SELF_PAIRS[key] = tuple(
            (i, j)
            for i, j in combinations(range(gm.ngeoms), 2)
            if joint_of[i] != joint_of[j] and frozenset((name[i], name[j])) not in disabled
        )
    return _SELF_PAIRS[key]


_GAPS: dict[tuple[str, float], tuple[pin.GeometryModel, pin.GeometryData]] = {}


def _gap_pairs(robot: Robot, self_padding: float) -> tuple[pin.GeometryModel, pin.GeometryData]:
    """The robot's own pairs between links of different agents (one arm and the other,
    an arm and the base), with ``self_padding`` [m] as their margin: checked apart,
    after the broad phase's exact verdict. Built once per model and margin and shared
    by every checker (the data is scratch space: use the checkers one at a time)."""
    key = (robot.model_hash, self_padding)
    if key not in _GAPS:
        model, gm = robot.model, robot_geometry(robot, exact=False)
        by_q = {i: agent for agent in Agent for i in robot.indices(agent)}
        agent_of = [by_q.get(model.joints[g.parentJoint].idx_q) for g in gm.geometryObjects]
        gap = gm.copy()
        for i, j in _self_pairs(robot):
            a, b = agent_of[i], agent_of[j]
            if a is not None and b is not None and a != b:
                gap.addCollisionPair(pin.CollisionPair(i, j))
        _GAPS[key] = (gap, _margined(gap, self_padding))
    return _GAPS[key]


NAIVE_BROAD_PHASE_MAX = 100
"""Up to this many bodies, the broad phase tests every pair of bounding boxes."""


def _broad_phase(model: pin.Model, gm: pin.GeometryModel, data: pin.GeometryData) -> object:
    """A broad phase that skips far pairs before coal's narrow phase, with the same
    verdicts as testing every pair (which is 2-5x slower).

    Testing every pair of bounding boxes beats coal's AABB tree, which is refitted
    on every check, up to the scenes here: 8 against 19 us per check with 28 bodies,
    17 against 30 us with 73 (a 64-task wall). Past :data:`NAIVE_BROAD_PHASE_MAX`
    bodies the tree's n log n wins.
    """
    if gm.ngeoms <= NAIVE_BROAD_PHASE_MAX:
        return pin.BroadPhaseManager_NaiveCollisionManager(model, gm, data)
    return pin.BroadPhaseManager_DynamicAABBTreeCollisionManager(model, gm, data)


def _margined(
    gm: pin.GeometryModel, padding: float, wider: Sequence[int] = (), extra: float = 0.0
) -> pin.GeometryData:
    """Geometry data whose pairs count as colliding within ``padding`` [m], the pairs
    ``wider`` (by index) within ``padding + extra``."""
    data = pin.GeometryData(gm)
    if padding != 0.0:  # coal's default margin is 0: no need to set it pair by pair
        for req in data.collisionRequests:
            req.security_margin = padding
    for k in wider:
        data.collisionRequests[k].security_margin = padding + extra
    return data


_REACH: dict[str, float] = {}
_CLEAR_CACHE = 64  # keeping_clear's margins kept per checker


def robot_reach(robot: Robot) -> float:
    """An upper bound on how far [m] any of the robot's collision geometry can be
    from the base's vertical axis, in any configuration of the arms.

    A body is bounded by its joint chain's offsets from the base (a revolute joint
    turns about its origin and moves nothing farther from it), its offset on its
    joint and a sphere that encloses its shape. Offsets fixed to the base count
    horizontally: the base turns about its vertical axis only.
    """
    key = robot.model_hash
    if key not in _REACH:
        _REACH[key] = max(
            (
                _joint_reach(robot, g.parentJoint, *_sphere(g.placement, g.geometry))
                for g in robot_geometry(robot).geometryObjects
            ),
            default=0.0,
        )
    return _REACH[key]


def held_reach(robot: Robot, attachment: Attachment) -> float:
    """An upper bound on how far [m] a held object can be from the base's vertical axis."""
    model = robot.model
    frame = model.frames[model.getFrameId(robot.ee_frames[attachment.arm])]
    placement = frame.placement * attachment.ee_to_object.to_se3()
    return _joint_reach(robot, frame.parentJoint, *_sphere(placement, attachment.shape.to_coal()))


def _sphere(placement: pin.SE3, geometry: coal.CollisionGeometry) -> tuple[FloatArray, float]:
    """The centre (in the frame ``placement`` is given in) and radius of a sphere
    that encloses ``geometry`` placed there."""
    geometry.computeLocalAABB()
    centre = placement.act(np.asarray(geometry.aabb_center, dtype=float))
    return np.asarray(centre, dtype=float), float(geometry.aabb_radius)


def _joint_reach(robot: Robot, joint: int, centre: FloatArray, radius: float) -> float:
    """The horizontal distance from the base's axis that bounds a sphere (``centre``
    in ``joint``'s frame, ``radius``) carried by ``joint``."""
    model = robot.model
    base = robot.indices(Agent.BASE)
    chain = []  # the joints from ``joint`` up to the base, base joints left out
    j = joint
    while j > 0 and model.joints[j].idx_q not in base:
        chain.append(j)
        j = model.parents[j]
    if not chain:
        return float(np.linalg.norm(centre[:2])) + radius
    mount = float(np.linalg.norm(model.jointPlacements[chain[-1]].translation[:2]))
    arm = sum(float(np.linalg.norm(model.jointPlacements[k].translation)) for k in chain[:-1])
    return mount + arm + float(np.linalg.norm(centre)) + radius


class CollisionChecker:
    """Self, world and attached-object collision for one robot in one scene."""

    def __init__(
        self,
        robot: Robot,
        scene: Scene | None = None,
        attachments: tuple[Attachment, ...] = (),
        *,
        padding: float = 0.0,
        self_padding: float = 0.0,
        exact: bool = False,
    ) -> None:
        """Build the checker.

        Args:
            robot: the robot.
            scene: static obstacles (default: none).
            attachments: objects held by the arms.
            padding: safety margin [m]; bodies closer than this count as colliding.
            self_padding: the margin between links of two different agents (one
                arm and the other, an arm and the base), where larger than
                ``padding`` [m]; IK goals keep the arms this far apart.
            exact: check the robot's meshes as they are (the validator); by default
                their convex hulls (the planner: conservative, and much faster).
        """
        self.robot = robot
        self.scene = scene or Scene()
        self.attachments = attachments
        self.padding = padding
        self.self_padding = max(padding, self_padding)
        model = robot.model
        gm = robot_geometry(robot, exact).copy()
        self._body: list[str] = [model.frames[g.parentFrame].name for g in gm.geometryObjects]
        self._robot_count = len(self._body)
        for obs in self.scene.obstacles:
            gm.addGeometryObject(
                pin.GeometryObject(f"obstacle:{obs.name}", 0, 0, obs.pose.to_se3(), obs.shape.to_coal())
            )
            self._body.append(obs.name)
        for att in attachments:
            frame_id = model.getFrameId(robot.ee_frames[att.arm])
            frame = model.frames[frame_id]
            placement = frame.placement * att.ee_to_object.to_se3()
            gm.addGeometryObject(
                pin.GeometryObject(
                    f"held:{att.name}", frame.parentJoint, frame_id, placement, att.shape.to_coal()
                )
            )
            self._body.append(att.name)
        self.geometry = gm
        self._add_pairs()
        self._broad_data = _margined(gm, padding)
        self._broad = _broad_phase(model, gm, self._broad_data)
        self._data = model.createData()
        self._gap: tuple[pin.GeometryModel, pin.GeometryData] | None = None
        if self.self_padding > padding:
            self._gap = _gap_pairs(robot, self.self_padding)
        self.checks = 0
        # keeping_clear's probes (by clearance) and margins (by clearance and exempt pairs)
        self._probes: dict[float, tuple[list[int], pin.GeometryData]] = {}
        self._clear: dict[tuple[float, frozenset[int]], tuple[pin.GeometryData, object]] = {}

    @functools.cached_property
    def geometry_data(self) -> pin.GeometryData:
        """Data for every pair, for the exact queries (pairs, distances): built when first asked for."""
        return _margined(self.geometry, self.padding)

    def keeping_clear(self, clearance: float, ends: Sequence[FloatArray] = ()) -> CollisionChecker:
        """This checker, but a robot link or held object must also stay ``clearance`` [m]
        (beyond the padding) from every obstacle, and a held object as far from every
        robot link and other held object it is checked against (the other arm, the
        holding arm's wrist), except where a pair is that close at one of ``ends``
        already (a gripper at its grasp, a part on its table).

        For planning: a path kept clear of obstacles by a few millimetres at its
        checked configurations does not graze them between those checks either;
        nor does a held object, whose far end sweeps farther between two checks
        than the gripper holding it, graze the other arm.
        Shares this checker's geometry, and with every other checker derived for the
        same exempt pairs its margins and broad phase (use them one at a time);
        counts its own checks.
        """
        other = self._derived()
        gm = self.geometry
        if clearance not in self._probes:
            # every pair with an obstacle or a held object (they come after the robot's links)
            first = self._robot_count
            world = [k for k, p in enumerate(gm.collisionPairs) if p.first >= first or p.second >= first]
            self._probes[clearance] = (world, _margined(gm, self.padding, world, clearance))
        world, probe = self._probes[clearance]
        near_ends: set[int] = set()
        for q in ends:
            pin.computeCollisions(self.robot.model, self._data, gm, probe, np.asarray(q, dtype=float), False)
            near_ends |= {k for k in world if probe.collisionResults[k].isCollision()}
        key = (clearance, frozenset(near_ends))
        if key not in self._clear:  # the margins and broad phase, built once per set of exempt pairs
            if len(self._clear) >= _CLEAR_CACHE:
                self._clear.clear()
            margins = _margined(gm, self.padding, [k for k in world if k not in near_ends], clearance)
            self._clear[key] = (margins, _broad_phase(self.robot.model, gm, margins))
        other._broad_data, other._broad = self._clear[key]
        return other

    def with_self_padding(self, self_padding: float) -> CollisionChecker:
        """This checker, with ``self_padding`` [m] between links of different agents
        where larger than the padding: the same verdicts as a checker built with it.
        Shares this checker's geometry and broad phase; counts its own checks."""
        other = self._derived()
        other.self_padding = max(self.padding, self_padding)
        other._gap = _gap_pairs(self.robot, other.self_padding) if other.self_padding > self.padding else None
        return other

    def _derived(self) -> CollisionChecker:
        """A shallow copy with kinematics data and a check count of its own."""
        other = copy.copy(self)
        other._data = self.robot.model.createData()
        other.checks = 0
        return other

    def _add_pairs(self) -> None:
        robot, gm = self.robot, self.geometry
        n_robot = self._robot_count
        n_obs = len(self.scene.obstacles)
        allowed = self.scene.allowed_contacts
        for i, j in _self_pairs(robot):
            if frozenset((self._body[i], self._body[j])) not in allowed:
                gm.addCollisionPair(pin.CollisionPair(i, j))
        for i in range(n_robot):
            for k in range(n_obs):
                if frozenset((self._body[i], self._body[n_robot + k])) not in allowed:
                    gm.addCollisionPair(pin.CollisionPair(i, n_robot + k))
        first_held = n_robot + n_obs
        for h, att in enumerate(self.attachments):
            gi = first_held + h
            grip = {link for arm in att.holding_arms() for link in robot.gripper_links[arm]}
            for i in range(n_robot):
                if self._body[i] not in grip and frozenset((att.name, self._body[i])) not in allowed:
                    gm.addCollisionPair(pin.CollisionPair(i, gi))
            for k in range(n_obs):
                if frozenset((att.name, self._body[n_robot + k])) not in allowed:
                    gm.addCollisionPair(pin.CollisionPair(n_robot + k, gi))
            for h2 in range(h + 1, len(self.attachments)):
                if frozenset((att.name, self.attachments[h2].name)) not in allowed:
                    gm.addCollisionPair(pin.CollisionPair(gi, first_held + h2))

    @property
    def pair_count(self) -> int:
        """Number of body pairs checked per configuration."""
        return len(self.geometry.collisionPairs)

    def is_valid(self, q: FloatArray) -> bool:
        """True when ``q`` has no self, world or attached-object collision."""
        self.checks += 1
        qa = np.asarray(q, dtype=float)
        # the broad phase honours the padding (it inflates each body's box by its
        # pairs' margins): with 0, 1 and 3 cm it agreed with the exhaustive check on
        # 3,000 of 3,000 configurations of the long_part and box_assembly scenes
        hit = pin.computeCollisions(self.robot.model, self._data, self._broad, qa, True)
        if hit or self._gap is None:
            return not hit
        return not pin.computeCollisions(self.robot.model, self._data, *self._gap, qa, True)

    def are_valid(self, qs: FloatArray) -> np.ndarray:
        """:meth:`is_valid` over many configurations, shape (n, nq) -> (n,) bools."""
        return np.array([self.is_valid(q) for q in np.atleast_2d(qs)], dtype=bool)

    def colliding_pairs(self, q: FloatArray) -> list[tuple[str, str]]:
        """Every pair of bodies in collision at ``q``, by name."""
        pin.computeCollisions(
            self.robot.model, self._data, self.geometry, self.geometry_data, np.asarray(q, dtype=float), False
        )
        out = []
        for k, res in enumerate(self.geometry_data.collisionResults):
            if res.isCollision():
                p = self.geometry.collisionPairs[k]
                out.append((self._body[p.first], self._body[p.second]))
        if self._gap is not None:
            gap, data = self._gap
            pin.computeCollisions(self.robot.model, self._data, gap, data, np.asarray(q, dtype=float), False)
            for k, res in enumerate(data.collisionResults):
                p = gap.collisionPairs[k]
                pair = (self._body[p.first], self._body[p.second])
                if res.isCollision() and pair not in out:
                    out.append(pair)
        return out

    def pair_distance(self, q: FloatArray, a: str, b: str) -> float:
        """The signed distance [m] between two named bodies at ``q``: negative when they
        overlap (the penetration depth, for convex shapes; 0 for overlapping meshes);
        ``inf`` when the checker does not check that pair."""
        qa = np.asarray(q, dtype=float)
        pin.updateGeometryPlacements(self.robot.model, self._data, self.geometry, self.geometry_data, qa)
        best = float("inf")
        for k, p in enumerate(self.geometry.collisionPairs):
            if {self._body[p.first], self._body[p.second]} == {a, b}:
                pin.computeDistance(self.geometry, self.geometry_data, k)
                best = min(best, float(self.geometry_data.distanceResults[k].min_distance))
        return best

    def clearance(self, q: FloatArray) -> Clearance:
        """The closest pair of bodies at ``q`` and their distance [m]."""
        k = pin.computeDistances(
            self.robot.model, self._data, self.geometry, self.geometry_data, np.asarray(q, dtype=float)
        )
        if not self.geometry.collisionPairs:
            return Clearance(float("inf"), "", "")
        p = self.geometry.collisionPairs[k]
        return Clearance(
            float(self.geometry_data.distanceResults[k].min_distance),
            self._body[p.first],
            self._body[p.second],
        )

    def body_names(self) -> list[str]:
        """Names of every body the checker knows: robot links, obstacles, held objects."""
        return list(dict.fromkeys(self._body))
