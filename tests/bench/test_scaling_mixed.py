"""The mixed-network generator: reproducible, every motion kind and relation, several
work areas apart, networks the loader and the pre-check accept, and small ones solve."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest

from bmmplan.api import solve
from bmmplan.bench.scaling_mixed import MixedSettings, mixed_network, mixed_problem
from bmmplan.errors import ProblemError
from bmmplan.problem.model import MotionKind, RelationKind
from bmmplan.problem.precheck import precheck
from bmmplan.robot.robot import Robot
from bmmplan.search_setup import SearchSettings
from bmmplan.solution import solution_dict
from bmmplan.validation import validate

# t_max far above what the search needs: it ends when it finds its plan, and a
# busy machine (which stretches wall time, the search's clock) cannot make it fail
NO_LIMIT = 1800.0


def test_the_same_seed_gives_the_same_network_and_another_seed_another() -> None:
    """Layouts are random but reproducible: a seed fixes them."""
    a, b = mixed_network(MixedSettings(tasks=16, seed=3)), mixed_network(MixedSettings(tasks=16, seed=3))
    assert a == b
    assert mixed_network(MixedSettings(tasks=16, seed=4))["scene"] != a["scene"]


@pytest.mark.parametrize("tasks", [1, 5, 8, 13])
def test_a_network_has_exactly_the_tasks_asked_for(tasks: int) -> None:
    """Motifs of 1 to 4 tasks add up to the size asked for, whatever the seed."""
    for seed in range(5):
        assert len(mixed_problem(MixedSettings(tasks=tasks, seed=seed)).network.tasks) == tasks


@pytest.mark.parametrize("tasks", [16, 32])
def test_every_motion_kind_and_relation_over_several_areas(tasks: int) -> None:
    """A network of 12 tasks or more has every motion kind (the hand-over too), a two-arm task, every relation,
    and three or more work areas whose tables stand apart."""
    for seed in range(5):
        problem = mixed_problem(MixedSettings(tasks=tasks, seed=seed))
        net = problem.network
        assert len(net.tasks) == tasks
        assert {t.motion for t in net.tasks} == set(MotionKind)
        assert any(t.agent_count == 2 for t in net.tasks)
        assert any(t.base_post for t in net.tasks if t.motion is MotionKind.STILL)
        assert {r.kind for r in net.relations} == set(RelationKind)
        tables = [o for o in problem.scene.obstacles if o.name.startswith("table_")]
        assert len(tables) >= 3
        for p, q in itertools.combinations(tables, 2):
            assert math.dist(p.pose.position[:2], q.pose.position[:2]) > 3.0


def test_precedence_appears_and_follows_the_motif_order() -> None:
    """Precedence links a motif to a later one, so the network stays acyclic (the loader checks)."""
    found = 0
    for seed in range(5):
        net = mixed_problem(MixedSettings(tasks=32, seed=seed)).network
        order = {t.name: i for i, t in enumerate(net.tasks)}
        for r in net.of_kind(RelationKind.PRECEDENCE):
            assert order[r.first] < order[r.second]
            found += 1
    assert found > 0


def test_generated_networks_pass_the_pre_check(robot: Robot) -> None:
    """No grasp of a generated network starts inside a table or wall, none is out of reach."""
    for seed in range(3):
        findings = precheck(mixed_problem(MixedSettings(tasks=16, seed=seed)), robot)
        assert not [f for f in findings if f.fatal], [str(f) for f in findings]


def test_bad_settings_are_refused_with_the_field() -> None:
    """No tasks, cells too close or an unknown motif kind: a ProblemError naming the field."""
    for settings, field in (
        (MixedSettings(tasks=0), "tasks"),
        (MixedSettings(cell=2.0), "cell"),
        (MixedSettings(kinds=("juggle",)), "kinds"),
    ):
        with pytest.raises(ProblemError) as err:
            mixed_network(settings)
        assert err.value.field == field


@pytest.mark.parametrize("kind", ["move", "handover"])
def test_a_small_generated_network_solves_with_a_valid_plan(robot: Robot, kind: str) -> None:
    """Two free pick-and-places, or a hand-over motif, in a generated area turned any way:
    solved and valid."""
    problem = mixed_problem(MixedSettings(tasks=2 if kind == "move" else 3, kinds=(kind,), seed=1))
    # t_max far above the need and the planners on their budgets in checks only: a busy
    # machine cannot fail it
    base = SearchSettings(seed=0, time_limit=900)
    motion = dataclasses.replace(base.motion, p2p=dataclasses.replace(base.motion.p2p, time_per_agent=120.0))
    constrained = dataclasses.replace(base.spatial.constrained, time_per_agent=120.0)
    settings = dataclasses.replace(
        base, motion=motion, spatial=dataclasses.replace(base.spatial, constrained=constrained)
    )
    result = solve(problem, settings, robot=robot)
    assert result.plan is not None, result.report.lines() if result.report else result.status
    report = validate(solution_dict(result, problem, robot, "full", 0), problem, robot=robot)
    assert report.valid, [str(v) for v in report.violations]
    assert np.isfinite(result.plan.cost)
