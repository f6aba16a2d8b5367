"""The hand-over: the arm that holds an object passes it to the other arm.

A hand-over happens where both arms reach: at one of the task's ``post`` poses,
or, when it has none, at a pose in front of the robot (ahead of the middle of the
two arms' mounts, at a few distances and heights, the object turned about the
vertical by a few angles, then also tipped on its side). For each pose and each grasp of the receiving arm the
check asks, in order: are the arms uncrossed (the left hand left of the right
one, seen from the base)? does each arm reach its grasp by closed-form IK? is
there a collision-free configuration of both arms with the object held at the
pose by both? can the receiving arm approach its grasp along its approach, and
the giving arm, once it lets go, retreat along its own? The first pose and grasp
that pass are the node's key frames: both arms move the object (held by the
giver) and the receiver's pre-grasp into place point to point, the receiver
approaches and closes, the giver opens and retreats. The base stands still.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Iterator, Mapping

import numpy as np
import pinocchio as pin

from bmmplan.assignment.node import PruneReason, Rule
from bmmplan.assignment.pick_place import PickPlace
from bmmplan.assignment.reach import Reach
from bmmplan.assignment.spatial_records import SpatialSettings
from bmmplan.geometry import FloatArray, Pose
from bmmplan.problem.model import Grasp, Problem, TaskSpec
from bmmplan.robot.agents import ARMS, Agent, AgentSet
from bmmplan.robot.checker_cache import CheckerCache
from bmmplan.robot.robot import Robot
from bmmplan.world.keyframes import KeyFrames
from bmmplan.world.state import WorldState, grip_targets
from bmmplan.world.transition import advance, holding_state

Grips = tuple[tuple[Agent, Grasp], ...]


class Handover:
    """Finds a hand-over's key frames."""

    def __init__(
        self,
        robot: Robot,
        problem: Problem,
        reach: Reach,
        pick_place: PickPlace,
        checkers: CheckerCache,
        tick: Callable[[], None],
        settings: SpatialSettings,
    ) -> None:
        """Args: the robot, the problem, the IK side of the check, the straight moves, the
        checker cache, ``tick`` (called before each pose tried; it raises once the
        search's deadline has passed) and the spatial check's settings."""
        self.robot = robot
        self.problem = problem
        self.reach = reach
        self.pick_place = pick_place
        self.checkers = checkers
        self.tick = tick
        self.settings = settings

    def check(self, task: TaskSpec, agent_set: AgentSet, state: WorldState) -> KeyFrames | PruneReason:
        """The key frames of hand-over ``task`` from ``state``, or why there are none.

        Args:
            task: a ``handover`` task.
            agent_set: both arms (the base stands still).
            state: the world when it starts: one arm holds the object.
        """
        holding = state.holding(task.object)
        if holding is None or len(holding.grips) != 1:
            held = "nothing holds it" if holding is None else "both arms hold it"
            return PruneReason(Rule.GRASP, f"{task.name} passes {task.object} from one arm, but {held}")
        giver, kept = holding.grips[0]
        receiver = next(a for a in ARMS if a != giver)
        if state.held_by(receiver) is not None:
            busy = state.held_by(receiver)
            assert busy is not None
            return PruneReason(Rule.GRASP, f"the {receiver.value} arm holds {busy.object}")
        grasps = [g for g in self.problem.object(task.object).grasps_for(receiver) if g != kept]
        if not grasps:
            return PruneReason(Rule.GRASP, f"the {receiver.value} arm has no other grasp of {task.object}")
        assert state.q is not None
        q0 = np.asarray(state.q, dtype=float)
        first: PruneReason | None = None
        for pose in self.poses(task, q0, state.pose(task.object)):
            for grasp in grasps:
                self.tick()
                grips: Grips = ((giver, kept), (receiver, grasp))
                found = self._try(task, agent_set, state, q0, pose, grips)
                if isinstance(found, KeyFrames):
                    return found
                first = first or found
        return first or PruneReason(Rule.IK, f"no hand-over pose of {task.object} that both arms reach")

    def poses(self, task: TaskSpec, q: FloatArray, current: Pose) -> Iterator[Pose]:
        """The task's post poses, or, without them, poses in front of the robot (see the module)."""
        if task.post:
            yield from task.post
            return
        cfg = self.settings.handover
        mounts = [self.robot.mount_pose(q, arm).translation for arm in ARMS]
        middle = 0.5 * (mounts[0] + mounts[1])
        yaw = float(self.robot.take(q, Agent.BASE)[2])
        ahead = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        turned = current.rotation()
        for tilt in cfg.tilts:
            tip = pin.AngleAxis(tilt, ahead).toRotationMatrix()
            for d, h, k in itertools.product(cfg.distances, cfg.heights, range(cfg.turns)):
                at = middle + d * ahead + np.array([0.0, 0.0, h])
                spin = pin.rpy.rpyToMatrix(0.0, 0.0, 2.0 * math.pi * k / cfg.turns)
                yield Pose.from_rotation(at, tip @ spin @ turned)

    def _try(
        self, task: TaskSpec, agent_set: AgentSet, state: WorldState, q0: FloatArray, pose: Pose, grips: Grips
    ) -> KeyFrames | PruneReason:
        """Key frames for one pose and pair of grips (giver first), or why not."""
        targets = {arm: t.to_se3() for arm, t in grip_targets(pose, grips).items()}
        if not self._uncrossed(q0, targets):
            return PruneReason(Rule.IK, "the arms would cross to hand over there", pose)
        for arm, target in targets.items():
            if not self.reach.reachable(arm, q0, target):
                return PruneReason(Rule.IK, f"the {arm.value} arm cannot reach its hand-over grasp", pose)
        arms = self.robot.agent_set(frozenset(ARMS))
        both = holding_state(self.problem, state, task, grips)
        checker = self.checkers.get(both.scene(self.problem, self.robot), both.attachments(self.problem))
        q_grasp = self.reach.ik(q0, arms, targets, checker)
        if isinstance(q_grasp, PruneReason):
            return q_grasp
        receiver = grips[1][0]
        one = self.robot.agent_set(frozenset({receiver}))
        moves = self.pick_place.approaches(task, one, grips, (receiver,), pose, q_grasp, state)
        if isinstance(moves, PruneReason):
            return moves
        after = advance(self.problem, state, task, agent_set, grips, pose, q_grasp, robot=self.robot)
        retreats = self.pick_place.retreats(both, after, q_grasp, self.tick)
        if isinstance(retreats, PruneReason):
            return retreats
        return KeyFrames(
            q0,
            q_grasp,
            q_grasp,
            grips,
            (receiver,),
            pose,
            pose,
            path=q_grasp[None, :],
            approach_agents=arms,
            q_pregrasp=moves.q_pregrasp,
            approaches=moves.moves,
        )

    def _uncrossed(self, q: FloatArray, targets: dict[Agent, pin.SE3]) -> bool:
        return uncrossed(self.robot, q, targets, self.settings.min_hand_gap)


def uncrossed(robot: Robot, q: FloatArray, targets: Mapping[Agent, pin.SE3], gap: float) -> bool:
    """True when the left target lies at least ``gap`` [m] left of the right one, seen
    from the base in ``q`` (the arms do not cross to reach them)."""
    base = robot.base_pose(q).to_se3().inverse()
    left = (base * targets[Agent.LEFT]).translation
    right = (base * targets[Agent.RIGHT]).translation
    return float(left[1] - right[1]) >= gap
