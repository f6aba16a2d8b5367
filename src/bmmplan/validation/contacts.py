"""The contact rules of docs/solution-format.md, as :class:`ContactPhase` records.

Who holds what changes only where segments start (grasps and releases happen
where segments meet), so between two instants where a segment starts or ends
nothing changes: each such interval is a phase. Its held objects ride on their
carrying arms and the others rest where the
:class:`~bmmplan.validation.timeline.Timeline` says; the contacts it allows are
those of every segment running in it (two at once where arms work in parallel;
in a sequential plan a phase is a segment). Contact is real only where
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

import itertools
from dataclasses import dataclass

import coal
import numpy as np

from bmmplan.geometry import FloatArray, Pose
from bmmplan.robot.agents import Agent
from bmmplan.robot.scene import Attachment, Obstacle, Scene
from bmmplan.validation.plan_file import Held, SegmentRecord
from bmmplan.validation.timeline import Timeline, Transition

Pair = frozenset[str]

_SAME = 1e-6
"""Instants [s] closer than this are one boundary between phases."""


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
        segment: the first segment running in it (the epoch's, where none runs).
        start: its start [s].
        end: its end [s].
        attachments: the held objects, each on its carrying arm.
        resting: the objects not held, as obstacles at their resting poses.
        scene: the problem's obstacles plus ``resting``, with the problem's allowed contacts.
        allowed: every pair of body names that may always touch in this phase.
        near: pairs that may touch only near a grasp, a release or a resting pose.
        held: the held objects as the file gives them.
        segments: every segment running in it.
    """

    segment: int
    start: float
    end: float
    attachments: tuple[Attachment, ...]
    resting: tuple[Obstacle, ...]
    scene: Scene
    allowed: frozenset[Pair]
    near: tuple[NearContact, ...]
    held: tuple[Held, ...] = ()
    segments: tuple[int, ...] = ()


def contact_phases(timeline: Timeline, support_tolerance: float) -> list[ContactPhase]:
    """One phase per interval between the instants where segments start or end, in order;
    a segment of zero duration is a phase of its own."""
    near = {seg.index: _near_contacts(timeline, seg, support_tolerance) for seg in timeline.segments}
    bounds: list[float] = []
    for t in sorted({s.start for s in timeline.segments} | {s.end for s in timeline.segments}):
        if not bounds or t > bounds[-1] + _SAME:
            bounds.append(t)
    spans = list(itertools.pairwise(bounds))
    spans += [(s.start, s.end) for s in timeline.segments if s.end <= s.start + _SAME]
    phases = []
    for a, b in sorted(spans):
        running = tuple(s.index for s in timeline.segments if s.start <= a + _SAME and s.end >= b - _SAME)
        epoch = timeline.segment_at(0.5 * (a + b)) if b > a else running[0]
        scene, attachments, resting = _world(timeline, epoch)
        held = tuple(timeline.held[epoch].values())
        gripping = {
            frozenset((h.object, link))
            for h in held
            for arm in h.holders
            for link in timeline.robot.gripper_links[arm]
        }
        allowed = timeline.problem.scene.allowed_contacts | frozenset(gripping)
        nears = tuple(n for i in running for n in near[i])
        first = running[0] if running else epoch
        phases.append(ContactPhase(first, a, b, attachments, resting, scene, allowed, nears, held, running))
    return phases


def _world(timeline: Timeline, epoch: int) -> tuple[Scene, tuple[Attachment, ...], tuple[Obstacle, ...]]:
    """An epoch's world: the scene with the resting objects, the held ones as attachments."""
    problem = timeline.problem
    shapes = {o.name: o.shape for o in problem.objects}
    held = timeline.held[epoch]
    attachments = tuple(
        Attachment(h.object, shapes[h.object], h.arm, h.ee_to_object, h.holders) for h in held.values()
    )
    resting = tuple(
        Obstacle(name, shapes[name], pose) for name, pose in timeline.rest[epoch].items() if name not in held
    )
    return Scene(problem.scene.obstacles + resting, problem.scene.allowed_contacts), attachments, resting


def _near_contacts(timeline: Timeline, seg: SegmentRecord, tolerance: float) -> tuple[NearContact, ...]:
    if seg.kind == "approach":
        return _approach(timeline, seg)
    if seg.kind == "retreat":
        return _retreat(timeline, seg)
    if seg.kind == "lift":
        scene = _world(timeline, seg.index)[0]
        grasps = _changes(timeline, "grasp", seg.index)
        return tuple(_support(timeline, scene, t.object, seg, seg.start, tolerance) for t in grasps)
    nxt = timeline.lane_next(seg.index)
    if nxt is None and seg.index + 1 < len(timeline.segments):
        nxt = seg.index + 1
    if seg.kind == "place" and nxt is not None:
        scene = _world(timeline, seg.index)[0]
        releases = _changes(timeline, "release", nxt)
        return tuple(_support(timeline, scene, t.object, seg, seg.end, tolerance) for t in releases)
    return ()


def _changes(timeline: Timeline, kind: str, segment: int) -> list[Transition]:
    """The grasps or releases where a segment starts, by arms that it moves (two segments
    may start at the same instant: each change is recorded at the first of them)."""
    seg = timeline.segments[segment]
    return [
        t
        for t in timeline.transitions
        if t.kind == kind and abs(t.time - seg.start) <= _SAME and t.arms & seg.agents
    ]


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


def _retreat_before(timeline: Timeline, index: int) -> bool:
    """True when the segment before ``index`` is a retreat that ends where it starts."""
    prev, seg = timeline.segments[index - 1], timeline.segments[index]
    return prev.kind == "retreat" and abs(prev.end - seg.start) <= _SAME


def _retreat(timeline: Timeline, seg: SegmentRecord) -> tuple[NearContact, ...]:
    """The arms that let go where this run of retreats began, near where they let go."""
    first = seg.index
    while first > 0 and _retreat_before(timeline, first):
        first -= 1
    out = []
    start = timeline.segments[first].start
    for t in timeline.transitions:
        if t.kind == "release" and abs(t.time - start) <= _SAME:
            out += [
                NearContact(_grippers(timeline, t.object, arm), arm, None, _ee_at(timeline, arm, t.time))
                for arm in t.arms
            ]
    return tuple(out)


def _support(
    timeline: Timeline, scene: Scene, name: str, seg: SegmentRecord, at: float, tolerance: float
) -> NearContact:
    """The bodies an object touches at its pose at time ``at`` (it is held in ``seg``), near that pose."""
    held = timeline.held_in(seg.index, name)
    if held is None:  # not held in this segment: none of its contacts is allowed
        return NearContact(frozenset(), None, name, np.zeros(3))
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
            held = next((h for h in phase.held if h.object == near.object), None)
            if held is None:
                continue
            point = np.asarray(timeline.held_pose(held, q).position, dtype=float)
        if float(np.linalg.norm(point - near.reference)) <= zone:
            return True
    return False
