"""The end of a free two-arm carry: the straight carry where it is free, else a planned one.

Without ``base_post`` the object first goes in a straight line from where the
carry starts (above its support after the lift) to above its post pose, the
base solved by IK along the way; that is the carry when nothing is in the way.
Otherwise (or with ``base_post``, which the straight carry cannot honour) the
end is solved by IK — both arms at their grips on the object above the post
pose, the base at each ``base_post`` goal in turn or placed by the IK — and the
carry is planned between the two (:func:`~bmmplan.paths.carry.plan_carry`),
its object within a few decimetres of the heights of its ends. When no such
carry is found either (and without ``base_post``), the object is carried
overhead, where the arms hold it there: straight up to a lifted pose above the
shoulders (each of :data:`OVERHEAD` over the higher shoulder in turn), straight
across at that height to above the post pose and straight down, over whatever
stands lower in between.
Either way the object is then lowered onto its support when the task puts it
down.
"""

from __future__ import annotations

import dataclasses
import functools
import logging
import time
from collections.abc import Callable

import pinocchio as pin

from bmmplan.assignment.node import PruneReason, Rule
from bmmplan.assignment.pick_place import PickPlace, places
from bmmplan.assignment.prescribed import base_goals
from bmmplan.assignment.reach import Reach
from bmmplan.assignment.spatial_records import SpatialSettings, SpatialStats
from bmmplan.geometry import FloatArray, Pose
from bmmplan.paths.carry import plan_carry
from bmmplan.paths.constrained import ConstrainedRequest, plan_constrained
from bmmplan.paths.result import MotionResult
from bmmplan.problem.model import Grasp, Problem, TaskSpec
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.robot import Robot
from bmmplan.world.keyframes import KeyFrames
from bmmplan.world.state import WorldState, grip_targets

logger = logging.getLogger(__name__)

OVERHEAD = (0.05, 0.10, 0.15)  # [m] the overhead carry's object heights over the higher shoulder, in turn

Grips = tuple[tuple[Agent, Grasp], ...]
Frames = Callable[..., KeyFrames]


class TwoArmCarry:
    """Finds the post key frame and the path of a free two-arm carry."""

    def __init__(
        self,
        robot: Robot,
        problem: Problem,
        reach: Reach,
        pick_place: PickPlace,
        settings: SpatialSettings,
        stats: SpatialStats,
        tick: Callable[[], None],
        deadline: Callable[[], float],
    ) -> None:
        """Args: the robot, the problem, the IK side of the check, the straight moves, the
        spatial settings and counts, ``tick`` (raises once the search's deadline has
        passed) and ``deadline`` (that deadline, a ``time.perf_counter()`` value)."""
        self.robot = robot
        self.problem = problem
        self.reach = reach
        self.pick_place = pick_place
        self.settings = settings
        self.stats = stats
        self.tick = tick
        self.deadline = deadline

    def post(
        self,
        task: TaskSpec,
        agent_set: AgentSet,
        q_carry: FloatArray,
        grips: Grips,
        start: Pose,
        checker: CollisionChecker,
        carrying: WorldState,
        frames: Frames,
    ) -> KeyFrames | PruneReason:
        """The key frames from ``q_carry`` (the object at ``start``) to a post pose, or why none.

        Args:
            task, agent_set, grips: the node.
            q_carry: where the carry starts, shape (nq,).
            start: the object's pose there.
            checker: the carrying world's checker.
            carrying: the world while the object is carried.
            frames: builds the key frames from (post configuration, post pose, path).
        """
        hold = {arm: g.object_to_ee for arm, g in grips}
        lowers = places(self.problem, task)
        first: PruneReason | None = None
        for post in task.post:
            end = post.translated(0.0, 0.0, self.problem.lift) if lowers else post
            for result in self._carries(task, agent_set, q_carry, grips, start, end, hold, checker):
                if isinstance(result, PruneReason):
                    first = first or result
                    continue
                kf = frames(result.path[-1], post, result.path)
                if not lowers:
                    return kf
                down = self.pick_place.lower(task, agent_set, grips, post, result.path[-1], carrying)
                if isinstance(down, PruneReason):
                    first = first or down
                    continue
                return dataclasses.replace(kf, q_post=down.end, place=down)
        return first or PruneReason(
            Rule.TYPE_COUNT, f"{task.name} must end at a base pose; {agent_set.name} cannot move the base"
        )

    def _carries(
        self,
        task: TaskSpec,
        agent_set: AgentSet,
        q_carry: FloatArray,
        grips: Grips,
        start: Pose,
        end: Pose,
        hold: dict[Agent, Pose],
        checker: CollisionChecker,
    ) -> list[MotionResult | PruneReason]:
        """The straight carry, else a planned one per base goal: the first that can be
        followed, or why each failed."""
        out: list[MotionResult | PruneReason] = []
        if not task.base_post:
            self.tick()
            straight = self._straight(agent_set, q_carry, (start, end), hold, checker)
            if not isinstance(straight, PruneReason):
                return [straight]
            logger.debug("%s: %s", task.name, straight)
            out.append(straight)
        targets = grip_targets(end, grips)
        if not agent_set.has_base:  # the arms alone: the end must be within reach from here
            for arm, target in targets.items():
                if not self.reach.reachable(arm, q_carry, target.to_se3()):
                    why = f"the {arm.value} arm cannot reach its grip above the post pose from here"
                    return [*out, PruneReason(Rule.CAPABILITY_MAP, why, end)]
        for seed, solve_set in base_goals(self.robot, task, agent_set, q_carry):
            self.tick()
            q_goal = self.reach.ik(seed, solve_set, targets, checker)
            if isinstance(q_goal, PruneReason):
                out.append(q_goal)
                continue
            self.stats.follow_calls += 1
            planned = plan_carry(
                self.robot,
                checker,
                self.reach.numeric,
                q_carry,
                q_goal,
                agent_set,
                hold,
                self.settings.constrained,
                self.settings.carry,
                seed=int(self.reach.rng.integers(1, 2**31 - 1)),
                deadline=self.deadline(),
            )
            if planned.ok:
                return [planned]
            self.tick()  # cut short by the deadline: the node stays open, it is not pruned
            out.append(PruneReason(Rule.CONSTRAINED, f"planned two-arm carry: {planned.message}", end))
        for over in () if task.base_post else OVERHEAD:
            route = self._overhead(start, end, shoulder_height(self.robot) + over)
            if not route:
                continue
            self.tick()
            high = self._straight(agent_set, q_carry, route, hold, checker)
            if not isinstance(high, PruneReason):
                return [high]
            logger.debug("%s: %s", task.name, high)
            out.append(high)
        return out

    @staticmethod
    def _overhead(start: Pose, end: Pose, height: float) -> tuple[Pose, ...]:
        """The overhead route from ``start`` to ``end``: up to ``height`` [m] (the start's
        orientation), across at that height (turning to the end's), down; none when an
        end is that high already."""
        if height <= max(start.position[2], end.position[2]):
            return ()
        up = start.translated(0.0, 0.0, height - start.position[2])
        over = end.translated(0.0, 0.0, height - end.position[2])
        return (start, up, over, end)

    def _straight(
        self,
        agent_set: AgentSet,
        q_carry: FloatArray,
        route: tuple[Pose, ...],
        hold: dict[Agent, Pose],
        checker: CollisionChecker,
    ) -> MotionResult | PruneReason:
        """The carry along ``route`` (the object's poses, straight between them), or why it
        cannot be followed."""
        request = ConstrainedRequest.carry(route, hold)
        unreachable = self.reach.out_of_reach(agent_set, q_carry, request)
        if unreachable is not None:
            return unreachable
        self.stats.follow_calls += 1
        follow = self.settings.constrained
        if len(route) > 2:  # three legs: the planned carry's follower time
            slow = max(follow.time_per_agent, self.settings.carry.follow_time_per_agent)
            left = (self.deadline() - time.perf_counter()) / len(agent_set.agents)
            follow = dataclasses.replace(follow, time_per_agent=max(1e-3, min(slow, left)))
        res = plan_constrained(self.robot, checker, self.reach.numeric, q_carry, agent_set, request, follow)
        if res.ok:
            return res
        how = "free path" if len(route) == 2 else "free path overhead"
        return PruneReason(Rule.CONSTRAINED, f"{how}: {res.message}", res.failed_pose)


@functools.lru_cache(maxsize=8)
def shoulder_height(robot: Robot) -> float:
    """The higher of the arms' shoulders above the floor [m]: where each arm's second joint
    is at home (the base moves in the plane, so wherever it stands)."""
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, robot.home)
    heights = []
    for arm in (Agent.LEFT, Agent.RIGHT):
        joints = [
            j for j in range(1, robot.model.njoints) if robot.model.joints[j].idx_q in robot.indices(arm)
        ]
        heights.append(float(data.oMi[joints[1]].translation[2]))
    return max(heights)
