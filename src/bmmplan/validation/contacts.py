"""The contact rules of docs/solution-format.md, as one :class:`ContactPhase` per segment.

Within a segment nothing changes about who holds what or which contacts are
allowed (grasps and releases happen where segments meet), so a segment is a
phase: its held objects ride on their carrying arms, the others rest where the
:class:`~bmmplan.validation.timeline.Timeline` says, and these bodies may touch:

- the robot's disabled self-collision pairs and the problem's ``allowed_contacts``;
- a held object and the grippers of the arms holding it;
- in an ``approach`` segment, the segment task's object and the grippers of the
  arms that hold it in the next segment but not in this one;
- after a release, the released object and the releasing arm's gripper, from
  the release until the end of the next task whose agent set contains that arm
  (its last segment), or only until that task's ``carry`` segment when the arm
  grips that task's object in it; with no such task, until the plan's end.
"""

from __future__ import annotations

from dataclasses import dataclass

from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Attachment, Obstacle, Scene
from bmmplan.validation.plan_file import SegmentRecord
from bmmplan.validation.timeline import Timeline

Pair = frozenset[str]


@dataclass(frozen=True)
class ContactPhase:
    """The world of one segment, for collision checking.

    Attributes:
        segment: the segment's index.
        start: its start [s].
        end: its end [s].
        attachments: the held objects, each on its carrying arm.
        resting: the objects not held, as obstacles at their resting poses.
        scene: the problem's obstacles plus ``resting``, with every allowed pair.
        allowed: every pair of body names that may touch in this phase.
    """

    segment: int
    start: float
    end: float
    attachments: tuple[Attachment, ...]
    resting: tuple[Obstacle, ...]
    scene: Scene
    allowed: frozenset[Pair]


def contact_phases(timeline: Timeline) -> list[ContactPhase]:
    """One phase per segment of the plan, in order."""
    problem, robot = timeline.problem, timeline.robot
    shapes = {o.name: o.shape for o in problem.objects}
    touching = _release_allowances(timeline)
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
        pairs = set(touching[seg.index]) | _approach_allowances(timeline, seg, robot)
        allowed = problem.scene.allowed_contacts | frozenset(pairs)
        scene = Scene(problem.scene.obstacles + resting, allowed)
        phases.append(ContactPhase(seg.index, seg.start, seg.end, attachments, resting, scene, allowed))
    return phases


def _gripper_pairs(robot: Robot, name: str, arms: frozenset[Agent]) -> set[Pair]:
    return {frozenset((name, link)) for arm in arms for link in robot.gripper_links[arm]}


def _approach_allowances(timeline: Timeline, seg: SegmentRecord, robot: Robot) -> set[Pair]:
    """The grippers closing on the task's object at the end of an approach segment."""
    if seg.kind != "approach" or seg.index + 1 >= len(timeline.segments):
        return set()
    name = timeline.problem.network.task(seg.task).object
    closing = timeline.holders_at(name, seg.index + 1) - timeline.holders_at(name, seg.index)
    return _gripper_pairs(robot, name, closing)


def _task_agents(timeline: Timeline) -> dict[str, frozenset[Agent]]:
    """Each task's agent set: from the schedule, else from its first segment."""
    out = {s.task: s.agents for s in reversed(timeline.segments)}
    out.update({r.task: r.agents for r in reversed(timeline.plan.schedule)})
    return out


def _release_allowances(timeline: Timeline) -> list[set[Pair]]:
    """Per segment, the (released object, releasing gripper link) pairs allowed by the release rule."""
    segs = timeline.segments
    agents = _task_agents(timeline)
    out: list[set[Pair]] = [set() for _ in segs]
    for tr in timeline.transitions:
        if tr.kind != "release":
            continue
        for arm in tr.arms - timeline.holders_at(tr.object, tr.segment):
            pairs = _gripper_pairs(timeline.robot, tr.object, frozenset({arm}))
            for i in _allowance_segments(timeline, tr.segment, arm, agents):
                out[i] |= pairs
    return out


def _allowance_segments(
    timeline: Timeline, first: int, arm: Agent, agents: dict[str, frozenset[Agent]]
) -> range:
    """Segments, from ``first`` on, in which a gripper that let go at ``first``'s start may still touch."""
    segs = timeline.segments
    nxt = next((s for s in segs[first:] if arm in agents[s.task]), None)
    if nxt is None:
        return range(first, len(segs))
    mine = [s for s in segs if s.task == nxt.task and s.index >= nxt.index]
    obj = timeline.problem.network.task(nxt.task).object
    for s in mine:
        if s.kind == "carry" and arm in timeline.holders_at(obj, s.index):
            return range(first, s.index)
    return range(first, mine[-1].index + 1)
