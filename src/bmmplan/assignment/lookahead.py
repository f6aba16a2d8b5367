"""The look-ahead: after a task that moves the base, can the free arm still do what comes next?

A container's embedded tasks must have a post pose the free arm reaches from where
the base ends; a hand-over to a two-arm task needs the other arm to reach its grasp
of the object there. When the first key frames fail that test, other base poses
are tried (a seed guided towards what comes next first, then sampled ones) with
:meth:`LookAhead.first_that_holds`, for the task's start and for its end alike.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import TypeVar

import numpy as np
import pinocchio as pin

from bmmplan.assignment.node import PruneReason, Rule
from bmmplan.assignment.reach import Reach
from bmmplan.geometry import FloatArray, Pose
from bmmplan.problem.model import Grasp, MotionKind, Problem, TaskSpec
from bmmplan.robot.agents import Agent, AgentSet
from bmmplan.robot.checker_cache import CheckerCache
from bmmplan.robot.collision import CollisionChecker
from bmmplan.robot.robot import Robot
from bmmplan.world.keyframes import KeyFrames
from bmmplan.world.state import WorldState, grip_targets
from bmmplan.world.transition import holding_state

GRASP_APART = 0.05  # [m] grasps closer than this share one place on the object

T = TypeVar("T")


class LookAhead:
    """Keeps what comes next within reach of the free arm."""

    def __init__(
        self, robot: Robot, problem: Problem, reach: Reach, checkers: CheckerCache, tick: Callable[[], None]
    ) -> None:
        """Args: the robot, the problem, the IK side of the check, the checker cache, and
        ``tick``, called before each retry (it raises once the search's deadline has passed)."""
        self.robot = robot
        self.problem = problem
        self.reach = reach
        self.checkers = checkers
        self.tick = tick

    def first_that_holds(
        self,
        task: TaskSpec,
        seeds: Iterable[FloatArray],
        attempt: Callable[[FloatArray], T | None],
        frames: Callable[[T], KeyFrames],
    ) -> T | PruneReason:
        """The first ``attempt`` from one of ``seeds`` whose key frames (``frames``) keep what
        comes next within reach; why none does when they all fail."""
        for seed in seeds:
            self.tick()
            got = attempt(seed)
            if got is not None and self.holds(task, frames(got)):
                return got
        return PruneReason(
            Rule.IK, f"no base pose from which {self.names(task)} stay within reach of the free arm"
        )

    def seeds(
        self, q: FloatArray, agents: AgentSet, targets: Mapping[Agent, pin.SE3], guided: FloatArray | None
    ) -> list[FloatArray]:
        """The base poses to try: the guided seed first (when there is one), then sampled ones."""
        sampled = self.reach.numeric.seeder.seeds(
            q, agents, targets, self.reach.rng, self.reach.settings.lookahead_seeds
        )
        return [g for g in (guided,) if g is not None] + list(sampled)

    def holds(self, task: TaskSpec, kf: KeyFrames) -> bool:
        """True when what comes next is within reach of the arms that will do it.

        Checked after a task that moves the base: a container's embedded tasks
        must have a post pose the free arm reaches; a hand-over to a two-arm task
        needs the other arm to reach its grasp of the object where it now is.
        """
        net = self.problem.network
        holding = {a for a, _ in kf.grips}
        free = [a for a in (Agent.LEFT, Agent.RIGHT) if a not in holding]
        needs: list[tuple[list[Agent], list[pin.SE3]]] = []
        for name in net.embedded_in(task.name):
            emb = net.task(name)
            obj = self.problem.object(emb.object)
            needs.append(
                (
                    free,
                    [
                        (post * g.object_to_ee).to_se3()
                        for arm in free
                        for post in emb.post
                        for g in obj.grasps_for(arm)
                    ],
                )
            )
        succ = net.immediate_successor(task.name)
        if _takes_over(self.problem, succ, len(holding)):
            needs.append(
                (
                    free,
                    [
                        (kf.post_pose * g.object_to_ee).to_se3()
                        for arm in free
                        for g in self._free_grasps(task, kf, arm)
                    ],
                )
            )
        return all(
            any(self.reach.reachable(arm, kf.q_post, t) for arm in arms for t in targets)
            for arms, targets in needs
        )

    def targets(self, task: TaskSpec, kf: KeyFrames, at: Pose | None = None) -> dict[Agent, pin.SE3]:
        """The free arm's first target in what comes next (see :meth:`holds`).

        A hand-over's grasp is taken on the object at ``at`` (default: its post pose).
        """
        net = self.problem.network
        holding = {a for a, _ in kf.grips}
        free = [a for a in (Agent.LEFT, Agent.RIGHT) if a not in holding]
        for name in net.embedded_in(task.name):
            emb = net.task(name)
            obj = self.problem.object(emb.object)
            for arm in free:
                for g in obj.grasps_for(arm):
                    return {arm: (emb.post[0] * g.object_to_ee).to_se3()}
        succ = net.immediate_successor(task.name)
        if _takes_over(self.problem, succ, len(holding)):
            for arm in free:
                for g in self._free_grasps(task, kf, arm):
                    return {arm: ((at or kf.post_pose) * g.object_to_ee).to_se3()}
        return {}

    def _free_grasps(self, task: TaskSpec, kf: KeyFrames, arm: Agent) -> list[Grasp]:
        """The grasps of ``task``'s object that ``arm`` may take beside the grips it is held by:
        a two-arm task holds its object in two places, so a grasp within ``GRASP_APART`` of a
        held one (the same grasp, or it turned about its approach) is not the other arm's."""
        held = [np.asarray(g.object_to_ee.position) for _, g in kf.grips]
        return [
            g
            for g in self.problem.object(task.object).grasps_for(arm)
            if all(np.linalg.norm(np.asarray(g.object_to_ee.position) - h) >= GRASP_APART for h in held)
        ]

    def names(self, task: TaskSpec) -> str:
        """What comes next after ``task``: its embedded tasks and its immediate successor."""
        net = self.problem.network
        succ = net.immediate_successor(task.name)
        return ", ".join([*net.embedded_in(task.name), *([succ] if succ else [])])

    def seed_back_from_post(
        self,
        task: TaskSpec,
        agent_set: AgentSet,
        state: WorldState,
        grips: tuple[tuple[Agent, Grasp], ...],
        kf: KeyFrames,
    ) -> FloatArray | None:
        """A start seed for a task whose path moves the base: solve the end with the
        free arm at its next target, then move that base back by as much as the base
        travelled along the first attempt's path."""
        ahead = self.targets(task, kf)
        if not ahead:
            return None
        moving = holding_state(self.problem, state, task, grips)
        checker = self.checkers.get(moving.scene(self.problem, self.robot), moving.attachments(self.problem))
        targets = {a: t.to_se3() for a, t in grip_targets(kf.post_pose, grips).items()}
        end = self.guided_seed(kf.q_post, agent_set, targets, ahead, checker)
        if end is None:
            return None
        # the base travelled this far along the first attempt's path: start that much back
        bx, by, _ = self.robot.indices(Agent.BASE)
        end[bx] -= kf.q_post[bx] - kf.q_pre[bx]
        end[by] -= kf.q_post[by] - kf.q_pre[by]
        return end

    def guided_seed(
        self,
        q: FloatArray,
        agent_set: AgentSet,
        targets: Mapping[Agent, pin.SE3],
        ahead: Mapping[Agent, pin.SE3],
        checker: CollisionChecker,
    ) -> FloatArray | None:
        """A seed whose base also lets the free arm reach what comes next.

        Collision-aware IK over the set plus the free arm, with the free arm aimed
        at its next target; a free arm outside the set is then put back where it is.
        """
        if not ahead:
            return None
        full = self.robot.agent_set(frozenset(ahead) | agent_set.agents)
        self.reach.stats.numeric_calls += 1
        result = self.reach.numeric.solve(q, full, {**targets, **ahead}, checker, self.reach.rng)
        seed = np.array(result.q, dtype=float)
        for arm in ahead:
            if arm not in agent_set.agents:  # an arm outside the set keeps its joints
                idx = list(self.robot.indices(arm))
                seed[idx] = q[idx]
        return seed


def _takes_over(problem: Problem, succ: str | None, holding: int) -> bool:
    """True when the next task takes the object with more arms where it is now (a hand-over
    task moves it to where both arms reach first)."""
    if succ is None:
        return False
    nxt = problem.network.task(succ)
    return nxt.agent_count > holding and nxt.motion is not MotionKind.HANDOVER
