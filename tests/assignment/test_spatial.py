"""The spatial check's cost: a grip the capability map rules out builds no collision checker."""

from __future__ import annotations

from bmmplan.assignment.node import Rule
from bmmplan.geometry import Pose
from bmmplan.paths.constrained import ConstrainedRequest
from bmmplan.problem.loading import load_problem
from bmmplan.robot.agents import Agent
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_path
from bmmplan.search_setup import SearchSettings, build_components


def test_a_grip_the_capability_map_rules_out_builds_no_checker(robot: Robot) -> None:
    """long_part's part lies out of the right arm's reach from the start: the map prunes
    the arm-only pick before any collision checker is built for the grasp."""
    problem = load_problem(scenario_path("long_part"))
    parts = build_components(problem, robot, SearchSettings(seed=0))
    spatial = parts.spatial
    built = spatial.checkers.built
    outcome = spatial.check(
        problem.network.task("pick_part"), robot.agent_set(frozenset({Agent.RIGHT})), parts.start
    )
    assert not outcome.ok and outcome.reason is not None
    assert outcome.reason.rule is Rule.CAPABILITY_MAP
    assert spatial.checkers.built == built
    assert spatial.stats.capmap_queries >= 1 and spatial.stats.closed_form_calls == 0


def test_a_path_out_of_the_arms_reach_is_ruled_out_by_the_map(robot: Robot) -> None:
    """A line that takes the object 3 m from where the base stands is pruned by the map
    without following it; a 5 cm line is left to the follower, as is any path with the base."""
    problem = load_problem(scenario_path("long_part"))
    parts = build_components(problem, robot, SearchSettings(seed=0))
    spatial, q = parts.spatial, parts.start.q
    assert q is not None
    grip = Pose.identity()
    here = Pose.from_se3(robot.ee_pose(q, Agent.RIGHT))
    right = robot.agent_set(frozenset({Agent.RIGHT}))
    far = ConstrainedRequest.line(here, here.translated(3.0, 0.0, 0.0), {Agent.RIGHT: grip})
    near = ConstrainedRequest.line(here, here.translated(0.05, 0.0, 0.0), {Agent.RIGHT: grip})
    reason = spatial.reach.out_of_reach(right, q, far)
    assert reason is not None and reason.rule is Rule.CAPABILITY_MAP
    assert spatial.reach.out_of_reach(right, q, near) is None
    assert spatial.reach.out_of_reach(robot.agent_set(frozenset({Agent.RIGHT, Agent.BASE})), q, far) is None
