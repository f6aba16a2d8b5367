"""The spatial check's settings, outcome and counts (shared by its parts)."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

from bmmplan.assignment.node import PruneReason
from bmmplan.assignment.pick_place import HandlingSettings
from bmmplan.paths.carry import CarrySettings
from bmmplan.paths.constrained import ConstrainedSettings
from bmmplan.world.keyframes import KeyFrames


@dataclass(frozen=True)
class HandoverSettings:
    """Where hand-over poses are sampled when a task gives none.

    Attributes:
        distances: how far ahead of the middle of the arms' mounts the object is [m].
        heights: how far above the mounts' middle it is [m].
        turns: the object is turned about the vertical by ``2 pi k / turns``,
            k = 0 .. turns - 1, from its orientation when the hand-over starts.
        tilts: then tipped about the base's forward axis by each of these angles [rad],
            all poses of one tilt before the next: an upright bottle held at its top
            and taken at its body has both grasps on one vertical line (the hands
            would cross), tipped on its side they lie left and right of each other.
    """

    distances: tuple[float, ...] = (0.5, 0.6, 0.4)
    heights: tuple[float, ...] = (0.0, 0.15, -0.15)
    turns: int = 8
    tilts: tuple[float, ...] = (0.0, math.pi / 2, -math.pi / 2)


@dataclass(frozen=True)
class SpatialSettings:
    """Settings of the spatial check.

    Attributes:
        use_capability_map: query the map before closed-form IK for single-arm sets.
        capmap_prune_below: a single-arm node is pruned when its pose's reachability
            index on the map is below this; above it, closed-form IK decides (the map's
            cells are coarse: near its threshold it errs both ways).
        closed_form: solve single-arm sets in closed form (else numerically).
        pre_tolerance: how far [m] / [rad] the object may be from a listed pre pose.
        padding: collision safety margin [m].
        goal_self_clearance: IK goals keep the robot's own links (one arm from the
            other, an arm from the base) this far apart [m]: a goal where the arms
            touch leaves the motion planner no room to reach it.
        lookahead_seeds: base poses tried for a container task whose embedded tasks
            would otherwise be out of the free arm's reach.
        constrained: settings of the constrained-path follower.
        handling: settings of the straight moves around grasps (approach, lift,
            place, retreat).
        min_hand_gap: two hands on one object keep the left end effector at least
            this far left of the right one, seen from the base [m] (uncrossed arms).
        handover: where hand-over poses are sampled.
        carry: settings of the planned two-arm carry.
    """

    use_capability_map: bool = True
    capmap_prune_below: float = 0.3
    closed_form: bool = True
    pre_tolerance: float = 1e-3
    padding: float = 0.0
    goal_self_clearance: float = 0.005
    lookahead_seeds: int = 12
    # check each followed step as finely as the p2p planner's final check (5 mm)
    constrained: ConstrainedSettings = field(default_factory=lambda: ConstrainedSettings(resolution=0.005))
    handling: HandlingSettings = field(default_factory=HandlingSettings)
    min_hand_gap: float = 0.05
    handover: HandoverSettings = field(default_factory=HandoverSettings)
    carry: CarrySettings = field(default_factory=CarrySettings)


class OutOfTime(Exception):
    """The search's deadline passed during a spatial check (never leaves :meth:`SpatialChecker.check`)."""


@dataclass(frozen=True)
class SpatialOutcome:
    """Key frames for a node, or the reason it is pruned."""

    keyframes: KeyFrames | None
    reason: PruneReason | None
    timed_out: bool = False  # the search's deadline passed first: the node is neither pruned nor admitted

    @property
    def ok(self) -> bool:
        """True when the node survives."""
        return self.keyframes is not None


@dataclass
class SpatialStats:
    """Counts of the spatial check's work."""

    checks: int = 0
    capmap_queries: int = 0
    closed_form_calls: int = 0
    numeric_calls: int = 0
    follow_calls: int = 0
    time_s: float = 0.0
    outcomes: Counter[str] = field(default_factory=Counter)
