"""The ablation modes: each leaves out one of the paper's techniques and differs from full mode only there."""

from __future__ import annotations

from dataclasses import replace

import pytest

from bmmplan.assignment.node import Node, NodeStatus, Rule
from bmmplan.motion.segments import FailureKind, MotionFailure
from bmmplan.motion.window import WindowPlan
from bmmplan.problem.loading import load_problem
from bmmplan.problem.model import Problem, Relation, RelationKind, TaskNetwork
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_path
from bmmplan.search import TwoLayerSearch
from bmmplan.search_result import SearchResult
from bmmplan.search_setup import Mode, SearchSettings, Techniques
from bmmplan.solution import solution_dict
from bmmplan.validation import validate
from bmmplan.world.state import WorldState

# t_max far above what the search needs: it ends when it finds its plan, and a
# busy machine (which stretches wall time, the search's clock) cannot make it fail
NO_LIMIT = 1800.0

SPATIAL_RULES = {Rule.CAPABILITY_MAP, Rule.IK, Rule.COLLISION, Rule.CONSTRAINED}


@pytest.fixture(scope="module")
def two_picks() -> Problem:
    """attach_board's two picks (the board, then the drill): two windows, one task each."""
    board = load_problem(scenario_path("attach_board"))
    net = board.network
    tasks = (net.task("pick_part"), net.task("pick_tool"))
    return replace(
        board, network=TaskNetwork(tasks, (Relation(RelationKind.PRECEDENCE, "pick_part", "pick_tool"),))
    )


def _search(problem: Problem, robot: Robot, mode: Mode, **kw: object) -> TwoLayerSearch:
    return TwoLayerSearch(problem, robot, SearchSettings(mode=mode, seed=0, time_limit=NO_LIMIT, **kw))  # type: ignore[arg-type]


def _nodes(result: SearchResult, search: TwoLayerSearch) -> list[Node]:
    return [n for t in search.parts.trees_built for n in t.nodes]


def test_each_mode_leaves_out_exactly_its_technique() -> None:
    """full uses all three techniques, each ablation drops one, the baseline none, the oracle full's."""
    assert Mode.FULL.techniques == Techniques(task_rules=True, spatial=True, caching=True)
    assert Mode.NO_SPATIAL.techniques == Techniques(spatial=False)
    assert Mode.NO_CACHING.techniques == Techniques(caching=False)
    assert Mode.NO_RULES.techniques == Techniques(task_rules=False)
    assert Mode.BASELINE.techniques == Techniques(task_rules=False, spatial=False, caching=False)
    assert Mode.ORACLE.techniques == Mode.FULL.techniques


@pytest.mark.parametrize("mode", [Mode.NO_SPATIAL, Mode.NO_CACHING, Mode.NO_RULES, Mode.BASELINE])
def test_every_ablation_mode_finds_a_valid_plan(two_picks: Problem, robot: Robot, mode: Mode) -> None:
    """Each ablation solves the two picks with a plan the independent validator accepts."""
    result = _search(two_picks, robot, mode).run()
    assert result.plan is not None, result.report
    assert result.first_plan_cpu_s is not None and 0 < result.first_plan_cpu_s <= result.cpu_s
    report = validate(solution_dict(result, two_picks, robot, mode.value, 0), two_picks, robot=robot)
    assert report.valid, [str(v) for v in report.violations]


def test_no_spatial_makes_no_spatial_decisions_but_samples_goals_alike(
    two_picks: Problem, robot: Robot
) -> None:
    """Without spatial checks the capability map is never asked and no node is pruned for reach or IK;
    the motion layer draws goals with the same sampler as full mode (closed-form IK for one arm)."""
    search = _search(two_picks, robot, Mode.NO_SPATIAL)
    result = search.run()
    assert result.plan is not None
    assert result.stats["capmap_queries"] == 0
    assert not SPATIAL_RULES & {n.reason.rule for n in _nodes(result, search) if n.reason is not None}
    assert search.parts.tree_spatial is None and search.parts.start.q is None
    assert search.parts.motion.stats.keyframe_checks >= 2  # one goal per node at least, drawn in motion
    assert result.stats["ik_closed_form_calls"] >= 1
    full = _search(two_picks, robot, Mode.FULL)
    assert full.parts.spatial.numeric.seeder is not None
    assert type(search.parts.spatial.numeric.seeder) is type(full.parts.spatial.numeric.seeder)
    assert full.parts.spatial.settings.closed_form and search.parts.spatial.settings.closed_form


def _fail_window_2_once(search: TwoLayerSearch) -> dict[int, int]:
    """Make the first motion of window 2 fail (as a blocked path would); count each window's plans."""
    planner = search.parts.motion
    real = planner.plan
    seen: dict[int, int] = {}

    def plan(nodes: tuple[Node, ...], start: WorldState, deadline: float = float("inf")) -> WindowPlan:
        window = 0 if nodes[0].task == "pick_part" else 1
        seen[window] = seen.get(window, 0) + 1
        if window == 1 and seen[window] == 1:
            failure = MotionFailure(FailureKind.PATH, str(nodes[0].task), "blocked path (injected)")
            return WindowPlan((), start, failure)
        return real(nodes, start, deadline)

    planner.plan = plan  # type: ignore[method-assign]
    return seen


@pytest.mark.parametrize(("mode", "window_1_plans"), [(Mode.FULL, 1), (Mode.NO_CACHING, 2)])
def test_without_caching_a_motion_failure_replans_the_earlier_windows(
    two_picks: Problem, robot: Robot, mode: Mode, window_1_plans: int
) -> None:
    """After a motion failure in window 2, full mode keeps window 1's motion; no-caching plans it again."""
    search = _search(
        two_picks, robot, mode, spatial=replace(SearchSettings().spatial, use_capability_map=False)
    )
    seen = _fail_window_2_once(search)
    result = search.run()
    assert result.plan is not None
    assert seen[0] == window_1_plans and seen[1] == 2
    assert (result.stats["cache_hits"] >= 1) is (mode is Mode.FULL)
    failed = [n for n in _nodes(result, search) if n.reason and "injected" in n.reason.detail]
    assert failed and failed[0].status is NodeStatus.FAILED


def _forced(problem: Problem, robot: Robot, mode: Mode) -> TwoLayerSearch:
    """A search offered one assignment: the board with right+base, then the drill, a one-arm
    task, with both arms (which the type/count rule rules out; geometrically it is fine)."""
    search = _search(problem, robot, mode, restarts=0)
    search.parts.restrict = {"pick_part": "right+base", "pick_tool": "left+right"}
    return search


def _drill_node(search: TwoLayerSearch) -> Node:
    return next(n for t in search.parts.trees_built for n in t.nodes if n.task == "pick_tool")


def test_with_rules_a_breaking_node_is_pruned_when_generated(two_picks: Problem, robot: Robot) -> None:
    """Full mode prunes the breaking node at birth: no spatial check of it, no motion at all."""
    search = _forced(two_picks, robot, Mode.FULL)
    result = search.run()
    assert result.plan is None
    node = _drill_node(search)
    assert node.reason is not None and node.reason.rule is Rule.TYPE_COUNT
    assert "found after" not in node.reason.detail
    assert result.stats["spatial_checks"] == 1  # the board's node only
    assert result.stats["planner_calls"] == 0


def test_without_rules_a_breaking_node_fails_after_its_spatial_check(
    two_picks: Problem, robot: Robot
) -> None:
    """no-rules generates the node the rule would prune; it passes its spatial check, then fails on the rule."""
    search = _forced(two_picks, robot, Mode.NO_RULES)
    result = search.run()
    assert result.plan is None and result.stats["spatial_checks"] == 2
    node = _drill_node(search)
    assert node.status is NodeStatus.PRUNED and node.reason is not None
    assert node.reason.rule is Rule.TYPE_COUNT and "after its spatial check" in node.reason.detail
    assert result.stats["planner_calls"] == 0


def test_the_baseline_finds_a_broken_rule_only_after_planning_the_motion(
    two_picks: Problem, robot: Robot
) -> None:
    """Without rules or spatial checks, the breaking node's goal is drawn and its motion planned, then it fails."""
    search = _forced(two_picks, robot, Mode.BASELINE)
    result = search.run()
    assert result.plan is None
    node = _drill_node(search)
    assert node.status is NodeStatus.FAILED and node.reason is not None
    assert node.reason.rule is Rule.MOTION and "type/count" in node.reason.detail
    assert "after its motion was planned" in node.reason.detail
    assert search.parts.motion.stats.keyframe_checks >= 2  # the drill's goal was drawn too
    assert result.stats["p2p_calls"] >= 3  # both approaches, then at least the drill's carry


def test_a_check_that_cannot_be_posed_for_a_breaking_node_fails_it(robot: Robot) -> None:
    """long_part holds the part still while the base moves: with an arms-only set (the type/count rule's
    case) that path cannot even be posed; without rules the node fails on the rule, and the search goes on."""
    long_part = load_problem(scenario_path("long_part"))
    search = _search(long_part, robot, Mode.NO_RULES)
    result = search.run()
    assert result.plan is not None
    found = [
        n.reason for n in _nodes(result, search) if n.reason and "after its spatial check" in n.reason.detail
    ]
    assert any(r.rule is Rule.TYPE_COUNT and "moves the base while holding" in r.detail for r in found)
    report = validate(solution_dict(result, long_part, robot, "no-rules", 0), long_part, robot=robot)
    assert report.valid, [str(v) for v in report.violations]
