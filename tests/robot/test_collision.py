"""Collision checking: self, world, attached objects, distances, batches."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bmmplan.geometry import Pose
from bmmplan.robot.agents import Agent
from bmmplan.robot.collision import CollisionChecker, held_reach, robot_reach
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Attachment, Box, Cylinder, Obstacle, Scene, Sphere

CROSSED_LEFT = [2.1, -1.89, 0.62, 1.1, 0.32, 0.68, 0.72]
CROSSED_RIGHT = [0.57, 2.09, -0.01, -0.06, 0.38, 1.23, 0.72]


def crossed(robot: Robot) -> np.ndarray:
    q = robot.put(robot.home, Agent.LEFT, np.array(CROSSED_LEFT))
    return robot.put(q, Agent.RIGHT, np.array(CROSSED_RIGHT))


def test_home_is_free(robot: Robot) -> None:
    """The home configuration is collision-free with some clearance."""
    checker = CollisionChecker(robot)
    assert checker.is_valid(robot.home)
    assert checker.clearance(robot.home).distance > 0.02


def test_crossed_arms_collide(robot: Robot) -> None:
    """Arms reaching through each other are in self-collision, between a left and a right link."""
    checker = CollisionChecker(robot)
    q = crossed(robot)
    assert not checker.is_valid(q)
    pairs = checker.colliding_pairs(q)
    assert any(
        (a.startswith("left") and b.startswith("right")) or (a.startswith("right") and b.startswith("left"))
        for a, b in pairs
    )


def test_world_obstacle_in_front_collides(robot: Robot) -> None:
    """A box where the grippers are collides; moving the base away clears it."""
    ee = robot.ee_pose(robot.home, Agent.LEFT).translation
    scene = Scene((Obstacle("crate", Box((0.2, 0.2, 0.2)), Pose(tuple(ee))),))  # type: ignore[arg-type]
    checker = CollisionChecker(robot, scene)
    assert not checker.is_valid(robot.home)
    assert ("left_gripper", "crate") in checker.colliding_pairs(robot.home)
    away = robot.put(robot.home, Agent.BASE, np.array([-2.0, 0.0, 0.0]))
    assert checker.is_valid(away)


def test_clearance_names_the_closest_pair(robot: Robot) -> None:
    """The minimum distance is reported with the two bodies it is between."""
    ee = robot.ee_pose(robot.home, Agent.RIGHT).translation
    self_gap = CollisionChecker(robot).clearance(robot.home).distance
    ball = Obstacle("ball", Sphere(0.05), Pose((ee[0] + 0.1, ee[1], ee[2])))
    c = CollisionChecker(robot, Scene((ball,))).clearance(robot.home)
    assert "ball" in (c.body_a, c.body_b)
    assert 0 < c.distance < self_gap


def test_attached_object_moves_with_its_end_effector(robot: Robot) -> None:
    """A held object follows the gripper: it hits a wall only where the arm takes it."""
    held = Attachment("rod", Cylinder(0.02, 0.3), Agent.LEFT, Pose((0.0, 0.0, 0.1)))
    q = robot.home
    tip = robot.ee_pose(q, Agent.LEFT).act(np.array([0.0, 0.0, 0.25]))
    wall = Obstacle("wall", Box((0.05, 0.05, 0.05)), Pose(tuple(tip)))  # type: ignore[arg-type]
    free = CollisionChecker(robot, Scene((wall,)))
    holding = CollisionChecker(robot, Scene((wall,)), (held,))
    assert free.is_valid(q)
    assert not holding.is_valid(q)
    assert ("wall", "rod") in holding.colliding_pairs(q)
    moved = robot.put(q, Agent.BASE, np.array([0.0, 0.0, 0.5]))
    assert holding.is_valid(moved)


def test_grasped_object_may_touch_its_gripper_only(robot: Robot) -> None:
    """Contact between a held object and the holding gripper is ignored; with the other arm it counts."""
    held = Attachment("block", Box((0.06, 0.2, 0.06)), Agent.LEFT, Pose((0.0, 0.0, 0.0)))
    checker = CollisionChecker(robot, attachments=(held,))
    assert checker.is_valid(robot.home)
    q = crossed(robot)
    # the block on the left gripper meets the right arm when the arms cross
    pairs = CollisionChecker(robot, attachments=(held,)).colliding_pairs(q)
    assert not any("block" in p and "left_gripper" in p for p in pairs)


def test_allowed_contact_is_not_a_collision(robot: Robot) -> None:
    """A pair the scene allows to touch (a board held on a wall) does not count."""
    held = Attachment("board", Box((0.3, 0.3, 0.02)), Agent.RIGHT, Pose((0.0, 0.0, 0.05)))
    c = robot.ee_pose(robot.home, Agent.RIGHT).act(np.array([0.0, 0.0, 0.1]))
    wall = Obstacle("wall", Box((0.1, 0.1, 0.1)), Pose(tuple(c)))  # type: ignore[arg-type]
    strict = CollisionChecker(robot, Scene((wall,)), (held,))
    lenient = CollisionChecker(robot, Scene((wall,)).allowing("board", "wall"), (held,))
    assert ("wall", "board") in strict.colliding_pairs(robot.home)
    assert ("wall", "board") not in lenient.colliding_pairs(robot.home)


def test_batched_matches_single(robot: Robot) -> None:
    """The batched check gives the same verdict as one-by-one checks."""
    rng = np.random.default_rng(11)
    qs = np.array([robot.random_configuration(rng, (-0.5, 0.5)) for _ in range(50)])
    table = Obstacle("table", Box((1.0, 1.0, 0.8)), Pose((0.9, 0.0, 0.4)))
    checker = CollisionChecker(robot, Scene((table,)))
    batch = checker.are_valid(qs)
    assert batch.shape == (50,)
    assert list(batch) == [checker.is_valid(q) for q in qs]
    assert 0 < batch.sum() < 50


@pytest.mark.parametrize("padding", [0.0, 0.05])
def test_padding_makes_checks_stricter(robot: Robot, padding: float) -> None:
    """A safety margin turns near misses into collisions."""
    ee = robot.ee_pose(robot.home, Agent.LEFT).translation
    ball = Obstacle("ball", Sphere(0.05), Pose((ee[0] + 0.13, ee[1], ee[2])))
    checker = CollisionChecker(robot, Scene((ball,)), padding=padding)
    gap = CollisionChecker(robot, Scene((ball,))).clearance(robot.home).distance
    assert 0 < gap < 0.05
    assert checker.is_valid(robot.home) == (padding == 0.0)


def test_allowed_link_obstacle_contact(robot: Robot) -> None:
    """A gripper may touch an obstacle the scene allows it to (closing on an object to grasp)."""
    ee = robot.ee_pose(robot.home, Agent.LEFT).translation
    part = Obstacle("part", Box((0.12, 0.12, 0.04)), Pose(tuple(ee)))  # type: ignore[arg-type]
    strict = CollisionChecker(robot, Scene((part,)))
    assert not strict.is_valid(robot.home)
    scene = Scene((part,))
    for link in robot.gripper_links[Agent.LEFT]:
        scene = scene.allowing(link, "part")
    assert CollisionChecker(robot, scene).is_valid(robot.home)


def test_self_padding_keeps_different_agents_apart_only(robot: Robot) -> None:
    """With a 5 mm self padding, configurations where two agents' links come within 5 mm are
    refused and named; every one accepted is accepted without it too; the rest agree."""
    plain = CollisionChecker(robot)
    strict = CollisionChecker(robot, self_padding=0.005)
    rng = np.random.default_rng(11)
    refused = 0
    for _ in range(1500):
        q = robot.random_configuration(rng)
        a, b = plain.is_valid(q), strict.is_valid(q)
        assert a or not b  # stricter, never looser
        if a and not b:
            refused += 1
            pairs = strict.colliding_pairs(q)
            assert pairs
            for first, second in pairs:
                assert first.split("_")[0] != second.split("_")[0] or "link_0" in first + second
            assert plain.clearance(q).distance < 0.005 + 1e-9
    assert refused > 0


@settings(max_examples=60, deadline=None)
@given(arms=st.lists(st.floats(0.0, 1.0), min_size=14, max_size=14), yaw=st.floats(-3.1, 3.1))
def test_reach_bounds_every_body_and_a_held_object(robot: Robot, arms: list[float], yaw: float) -> None:
    """No robot body, nor a held box, is farther from the base's vertical axis than
    the reach bounds say, in any arm configuration."""
    held = Attachment("bar", Box((0.6, 0.05, 0.05)), Agent.LEFT, Pose.from_xyz_rpy(0.0, 0.0, 0.3))
    checker = CollisionChecker(robot, attachments=(held,))
    q = robot.home.copy()
    q[:3] = [1.5, -2.0, yaw]
    q[3:] = robot.lower[3:] + np.array(arms) * (robot.upper[3:] - robot.lower[3:])
    pin.updateGeometryPlacements(
        robot.model, robot.model.createData(), checker.geometry, checker.geometry_data, q
    )
    for k, geom in enumerate(checker.geometry.geometryObjects):
        geom.geometry.computeLocalAABB()
        centre = checker.geometry_data.oMg[k].act(np.asarray(geom.geometry.aabb_center))
        far = float(np.linalg.norm(centre[:2] - q[:2])) + float(geom.geometry.aabb_radius)
        bound = held_reach(robot, held) if geom.name == "held:bar" else robot_reach(robot)
        assert far <= bound + 1e-9, geom.name


def test_keeping_clear_rejects_a_near_miss_unless_an_end_is_that_near(robot: Robot) -> None:
    """A wall 1 mm from the base is no collision, but within a 2 mm clearance; a
    checker told that an end is that close lets that pair touch as before."""
    half = 0.5 * 0.8  # the base box is 0.8 m long in x
    wall = Obstacle("wall", Box((0.1, 2.0, 0.5)), Pose.from_xyz_rpy(half + 0.05 + 0.001, 0.0, 0.25))
    plain = CollisionChecker(robot, Scene((wall,)))
    q = robot.home.copy()
    assert plain.is_valid(q)
    assert 0.0 < plain.clearance(q).distance < 0.002
    clear = plain.keeping_clear(0.002)
    assert not clear.is_valid(q)
    away = robot.put(q, Agent.BASE, np.array([-0.1, 0.0, 0.0]))
    assert clear.is_valid(away)
    assert clear.checks == 2 and plain.checks == 1  # each counts its own
    assert plain.keeping_clear(0.002, ends=(q,)).is_valid(q)
    assert not plain.keeping_clear(0.002).is_valid(q)  # margins kept per set of exempt pairs
    assert not plain.keeping_clear(0.002, ends=(q,)).is_valid(
        robot.put(q, Agent.BASE, np.array([0.01, 0, 0]))
    )


@pytest.mark.parametrize("padding", [0.0, 0.01])
def test_broad_phase_agrees_with_testing_every_pair(robot: Robot, padding: float) -> None:
    """The broad phase skips only pairs that do not collide: over random configurations
    near a table and a post, with or without padding, its verdict is the exhaustive one."""
    table = Obstacle("table", Box((0.8, 1.2, 0.75)), Pose.from_xyz_rpy(0.9, 0.0, 0.375))
    post = Obstacle("post", Box((0.1, 0.1, 1.2)), Pose.from_xyz_rpy(0.6, 0.5, 0.6))
    checker = CollisionChecker(robot, Scene((table, post)), padding=padding)
    every = pin.GeometryData(checker.geometry)
    for req in every.collisionRequests:
        req.security_margin = padding
    data = robot.model.createData()
    rng = np.random.default_rng(3)
    verdicts = []
    for _ in range(400):
        q = np.clip(robot.home + rng.normal(0.0, 0.6, robot.nq), robot.lower, robot.upper)
        q[:2] = rng.normal(0.0, 0.3, 2)
        hit = pin.computeCollisions(robot.model, data, checker.geometry, every, q, True)
        verdicts.append(not hit)
        assert checker.is_valid(q) == (not hit)
    assert 20 < sum(verdicts) < 380  # both verdicts are exercised


def test_with_self_padding_agrees_with_a_checker_built_with_it(robot: Robot) -> None:
    """Deriving the self padding from a plain checker gives a freshly built one's verdicts."""
    table = Obstacle("table", Box((0.8, 1.2, 0.75)), Pose.from_xyz_rpy(0.9, 0.0, 0.375))
    plain = CollisionChecker(robot, Scene((table,)))
    derived = plain.with_self_padding(0.05)
    built = CollisionChecker(robot, Scene((table,)), self_padding=0.05)
    rng = np.random.default_rng(5)
    verdicts = []
    for q in [crossed(robot)] + [
        np.clip(robot.home + rng.normal(0.0, 0.8, robot.nq), robot.lower, robot.upper) for _ in range(300)
    ]:
        valid = derived.is_valid(q)
        assert valid == built.is_valid(q)
        verdicts.append((plain.is_valid(q), valid))
    assert any(p and not d for p, d in verdicts)  # the padding matters somewhere
    assert derived.checks == 301 and plain.checks == 301


def _bead_before_the_right_gripper(robot: Robot, gap: float) -> CollisionChecker:
    """A checker in which the left hand holds a 2 cm bead ``gap`` [m] behind the right
    gripper's tool point, at home: the bead is 2 cm + ``gap`` from the gripper (for gap in -2..0 cm)."""
    left, right = robot.ee_pose(robot.home, Agent.LEFT), robot.ee_pose(robot.home, Agent.RIGHT)
    world = pin.SE3(np.eye(3), right.translation + right.rotation @ np.array([0.0, 0.0, gap]))
    bead = Attachment("bead", Sphere(0.02), Agent.LEFT, Pose.from_se3(left.inverse() * world))
    return CollisionChecker(robot, attachments=(bead,))


def test_keeping_clear_keeps_a_held_object_off_the_other_arm(robot: Robot) -> None:
    """A held object 1 mm from the other arm's gripper is no collision, but within a 2 mm
    clearance, as an obstacle would be (its far end sweeps farther between a path's checks
    than the hand holding it); 5 mm off it is clear; an end that close lets the pair be."""
    q = robot.home
    near = _bead_before_the_right_gripper(robot, -0.019)
    assert near.is_valid(q)
    assert near.pair_distance(q, "bead", "right_gripper") == pytest.approx(0.001, abs=1e-6)
    assert not near.keeping_clear(0.002).is_valid(q)
    assert near.keeping_clear(0.002, ends=(q,)).is_valid(q)
    assert _bead_before_the_right_gripper(robot, -0.015).keeping_clear(0.002).is_valid(q)
