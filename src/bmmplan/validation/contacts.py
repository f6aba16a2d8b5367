"""The contact rules of docs/solution-format.md, as one :class:`ContactPhase` per segment.

Within a segment nothing changes about who holds what (grasps and releases happen
where segments meet), so a segment is a phase: its held objects ride on their
carrying arms and the others rest where the
:class:`~bmmplan.validation.timeline.Timeline` says. Contact is real only where
a hand closes on an object or lets go of it, so these bodies may touch:

- always: the robot's disabled self-collision pairs and the problem's
  ``allowed_contacts`` (robot links included), and a held object with the
  gripper links of the arms holding it;
- in an ``approach`` segment: the task's object and the gripper links of each arm
  that takes hold of it at its next grasp, where that arm's end effector is
  within ``contact_zone`` of its position at that grasp;
- in a ``retreat`` segment: an object and the gripper links of each arm that let
  go of it where this run of retreats began, where that arm's end effector is
  within ``contact_zone`` of its position at the release;
- in a ``lift`` segment: an object grasped where the segment starts and each body
  it rested on (touched, within ``support_tolerance``, at its resting pose), where
  the object is within ``contact_zone`` of that pose; in a ``place`` segment, the
  same for the pose the object is let go at when the segment ends.

Written from that page, not from the planner's code.
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np

from bmmplan.geometry import FloatArray, Pose
from bmmplan.robot.agents import Agent
from bmmplan.robot.scene import Attachment, Obstacle, Scene
from bmmplan.validation.plan_file import SegmentRecord
from bmmplan.validation.timeline import Timeline, Transition

Pair = frozenset[str]


@dataclass(frozen=True)
class NearContact:
    """Pairs that may touch only while a frame is near a reference point.

    Attributes:
        pairs: the pairs of body names.
        arm: whose end effector is measured, or ``None`` to measure ``object``.
        object: the held object whose position is measured (when ``arm`` is ``None``).
        reference: the point [m] to be within the contact zone of, shape (3,).
    """

    pairs: frozenset[Pair]
    arm: Agent | None
    object: str | None
    reference: FloatArray


@dataclass(frozen=True)
class ContactPhase:
    """The world of one segment, for collision checking.

    Attributes:
        segment: the segment's index.
        start: its start [s].
        end: its end [s].
        attachments: the held objects, each on its carrying arm.
        resting: the objects not held, as obstacles at their resting poses.
        scene: the problem's obstacles plus ``resting``, with the problem's allowed contacts.
        allowed: every pair of body names that may always touch in this phase.
        near: pairs that may touch only near a grasp, a release or a resting pose.
    """

    segment: int
    start: float
    end: float
    attachments: tuple[Attachment, ...]
    resting: tuple[Obstacle, ...]
    scene: Scene
    allowed: frozenset[Pair]
    near: tuple[NearContact, ...]


def contact_phases(timeline: Timeline, support_tolerance: float) -> list[ContactPhase]:
    """One phase per segment of the plan, in order."""
    problem, robot = timeline.problem, timeline.robot
    shapes = {o.name: o.shape for o in problem.objects}
    phases = []
    for seg in timeline.segments:
        attachments = tuple(
            Attachment(h.object, shapes[h.object], h.arm, h.ee_to_object, h.holders) for h in seg.held
        )
        held = {h.object for h in seg.held}
        resting = tuple(
            Obstacle(name, shapes[name], pose)
            for name, pose in timeline.rest[seg.index].items()
            if name not in held
        )
        scene = Scene(problem.scene.obstacles + resting, problem.scene.allowed_contacts)
        gripping = {
            frozenset((h.object, link))
            for h in seg.held
            for arm in h.holders
            for link in robot.gripper_links[arm]
        }
        allowed = problem.scene.allowed_contacts | frozenset(gripping)
        near = _near_contacts(timeline, seg, scene, support_tolerance)
        phases.append(ContactPhase(seg.index, seg.start, seg.end, attachments, resting, scene, allowed, near))
    return phases


def _near_contacts(
    timeline: Timeline, seg: SegmentRecord, scene: Scene, tolerance: float
) -> tuple[NearContact, ...]:
    if seg.kind == "approach":
        return _approach(timeline, seg)
    if seg.kind == "retreat":
        return _retreat(timeline, seg)
    if seg.kind == "lift":
        grasps = [t for t in timeline.transitions if t.kind == "grasp" and t.segment == seg.index]
        return tuple(_support(timeline, scene, t.object, seg, seg.start, tolerance) for t in grasps)
    if seg.kind == "place":
        nxt = seg.index + 1
        releases = [t for t in timeline.transitions if t.kind == "release" and t.segment == nxt]
        return tuple(_support(timeline, scene, t.object, seg, seg.end, tolerance) for t in releases)
    return ()


def _grippers(timeline: Timeline, name: str, arm: Agent) -> frozenset[Pair]:
    return frozenset(frozenset((name, link)) for link in timeline.robot.gripper_links[arm])


def _ee_at(timeline: Timeline, arm: Agent, t: float) -> FloatArray:
    return np.asarray(timeline.ee_poses(timeline.q_at(t))[arm].translation, dtype=float)


def _approach(timeline: Timeline, seg: SegmentRecord) -> tuple[NearContact, ...]:
    """The arms closing on the task's object at its next grasp, near where they grasp it."""
    name = timeline.problem.network.task(seg.task).object
    nxt: Transition | None = next(
        (t for t in timeline.transitions if t.kind == "grasp" and t.object == name and t.segment > seg.index),
        None,
    )
    if nxt is None:
        return ()
    closing = nxt.arms - timeline.holders_at(name, seg.index)
    return tuple(
        NearContact(_grippers(timeline, name, arm), arm, None, _ee_at(timeline, arm, nxt.time))
        for arm in closing
    )


def _retreat(timeline: Timeline, seg: SegmentRecord) -> tuple[NearContact, ...]:
    """The arms that let go where this run of retreats began, near where they let go."""
    first = seg.index
    while first > 0 and timeline.segments[first - 1].kind == "retreat":
        first -= 1
    out = []
    for t in timeline.transitions:
        if t.kind == "release" and t.segment == first:
            out += [
                NearContact(_grippers(timeline, t.object, arm), arm, None, _ee_at(timeline, arm, t.time))
                for arm in t.arms
            ]
    return tuple(out)


def _support(
    timeline: Timeline, scene: Scene, name: str, seg: SegmentRecord, at: float, tolerance: float
) -> NearContact:
    """The bodies an object touches at its pose at time ``at`` (it is held in ``seg``), near that pose."""
    held = seg.holding(name)
    assert held is not None
    pose = timeline.held_pose(held, timeline.q_at(at))
    shape = next(o.shape for o in timeline.problem.objects if o.name == name)
    touched = touching(Obstacle(name, shape, pose), scene.obstacles, tolerance)
    pairs = frozenset(frozenset((name, body)) for body in touched)
    return NearContact(pairs, None, name, np.asarray(pose.position, dtype=float))


def touching(body: Obstacle, others: tuple[Obstacle, ...], tolerance: float) -> tuple[str, ...]:
    """The names of ``others`` that ``body`` overlaps or comes within ``tolerance`` [m] of."""
    geom, place = body.shape.to_coal(), _transform(body.pose)
    out = []
    for other in others:
        if other.name == body.name:
            continue
        g, at = other.shape.to_coal(), _transform(other.pose)
        if coal.collide(geom, place, g, at, coal.CollisionRequest(), coal.CollisionResult()) or (
            coal.distance(geom, place, g, at, coal.DistanceRequest(), coal.DistanceResult()) <= tolerance
        ):
            out.append(other.name)
    return tuple(out)


def _transform(pose: Pose) -> coal.Transform3s:
    m = pose.to_se3()
    return coal.Transform3s(m.rotation, m.translation)


def near_allows(phase: ContactPhase, pair: Pair, q: FloatArray, timeline: Timeline, zone: float) -> bool:
    """True when one of the phase's near contacts lets ``pair`` touch at ``q``."""
    for near in phase.near:
        if pair not in near.pairs:
            continue
        if near.arm is not None:
            point = np.asarray(timeline.ee_poses(q)[near.arm].translation, dtype=float)
        else:
            held = timeline.segments[phase.segment].holding(str(near.object))
            if held is None:
                continue
            point = np.asarray(timeline.held_pose(held, q).position, dtype=float)
        if float(np.linalg.norm(point - near.reference)) <= zone:
            return True
    return False
