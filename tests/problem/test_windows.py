"""Temporal windows: the Fig. 2 network, ordering properties on random networks, contradictions."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, seed, settings
from hypothesis import strategies as st

from bmmplan.errors import ProblemError
from bmmplan.geometry import Pose
from bmmplan.problem import (
    Relation,
    RelationKind,
    TaskNetwork,
    TaskSpec,
    Window,
    check_network,
    load_problem,
    temporal_windows,
    window_of,
)

P, IMM, C = RelationKind.PRECEDENCE, RelationKind.IMMEDIACY, RelationKind.CONCURRENCE
UP = (Pose((0.0, 0.0, 1.0)),)


def task(name: str, *, obj: str = "", hold: bool = False, count: int = 1) -> TaskSpec:
    """A task on its own object (unless ``obj`` is given) with one post pose."""
    return TaskSpec(name, obj or f"{name}_object", UP, hold=hold, agent_count=count)


def network(names: str, *relations: tuple[RelationKind, str, str], holders: str = "") -> TaskNetwork:
    """Tasks named by the words of ``names``; those in ``holders`` hold their object."""
    held = set(holders.split())
    tasks = tuple(task(n, hold=n in held) for n in names.split())
    return TaskNetwork(tasks, tuple(Relation(k, a, b) for k, a, b in relations))


def test_fig2_windows(fig2_path: Path) -> None:
    """The paper's Fig. 2 network gives {PickPart, PickTool} then {HoldPart, AttachPart}."""
    problem = load_problem(fig2_path)
    assert temporal_windows(problem.network) == (
        Window(0, ("pick_part", "pick_tool")),
        Window(1, ("hold_part", "attach_part")),
    )


def test_independent_tasks_share_one_window() -> None:
    """Tasks with no relations are all assigned together, in file order."""
    assert temporal_windows(network("c a b")) == (Window(0, ("c", "a", "b")),)


def test_chain_gives_one_window_per_task() -> None:
    """A precedence/immediacy chain puts each task one window after the one before it."""
    tasks = (task("c"), task("b", obj="c_object"), task("a"))
    net = TaskNetwork(tasks, (Relation(P, "a", "b"), Relation(IMM, "b", "c")))
    assert [w.tasks for w in temporal_windows(net)] == [("a",), ("b",), ("c",)]


def test_window_is_one_past_the_latest_predecessor() -> None:
    """A task waits for its latest predecessor, not its earliest."""
    net = network("a b c d", (P, "a", "b"), (P, "b", "c"), (P, "a", "d"), (P, "c", "d"))
    windows = temporal_windows(net)
    assert [window_of(windows, n) for n in "abcd"] == [0, 1, 2, 3]


def test_embedded_task_takes_its_container_window() -> None:
    """A predecessor of the embedded task pushes the whole container group to a later window."""
    net = network(
        "hold x inner y", (C, "hold", "inner"), (P, "x", "inner"), (P, "inner", "y"), holders="hold"
    )
    assert [w.tasks for w in temporal_windows(net)] == [("x",), ("hold", "inner"), ("y",)]


def test_order_inside_a_window_respects_its_relations() -> None:
    """Two embedded tasks ordered against file order keep their order inside the shared window."""
    net = network("hold second first", (C, "hold", "first"), (C, "hold", "second"), (P, "first", "second"), holders="hold")  # fmt: skip
    assert temporal_windows(net) == (Window(0, ("hold", "first", "second")),)


def test_window_of_unknown_task_is_a_key_error() -> None:
    """Asking for the window of a task that is in none raises KeyError."""
    with pytest.raises(KeyError):
        window_of(temporal_windows(network("a")), "b")


def test_cycle_in_code_built_network_is_a_problem_error() -> None:
    """A cycle is rejected with the cycle named, also for networks built in code."""
    net = network("a b c", (P, "a", "b"), (P, "b", "c"), (P, "c", "a"))
    with pytest.raises(ProblemError, match=r"cycle in the task order: a -> b -> c -> a") as info:
        temporal_windows(net, source="mine")
    assert (info.value.source, info.value.field) == ("mine", "relations[2]")


def test_cycle_through_concurrent_groups_is_a_problem_error() -> None:
    """Two container groups that each wait for the other cannot be put into windows."""
    net = network(
        "c1 e1 c2 e2", (C, "c1", "e1"), (C, "c2", "e2"), (P, "e1", "c2"), (P, "e2", "c1"), holders="c1 c2"
    )
    with pytest.raises(ProblemError, match="through concurrent tasks, which share a window") as info:
        check_network(net)
    assert "e1 -> c2 (relations[2])" in str(info.value)
    assert "e2 -> c1 (relations[3])" in str(info.value)


def test_duplicate_task_in_code_built_network_is_a_problem_error() -> None:
    """Two tasks of one name are rejected with the second one's field path."""
    with pytest.raises(ProblemError, match="duplicate task name 'a'") as info:
        check_network(network("a b a"))
    assert info.value.field == "tasks[2].name"


@st.composite
def dags(draw: st.DrawFn) -> TaskNetwork:
    """Random acyclic precedence networks over shuffled file orders."""
    n = draw(st.integers(1, 9))
    names = [f"t{i}" for i in range(n)]
    edges = draw(
        st.sets(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)).filter(lambda e: e[0] < e[1]))
    )
    order = draw(st.permutations(names))
    return network(" ".join(order), *((P, names[a], names[b]) for a, b in sorted(edges)))


@seed(20240611)
@settings(max_examples=150, deadline=None)
@given(dags())
def test_windows_order_every_relation(net: TaskNetwork) -> None:
    """Every task is in exactly one window, each edge goes forward, and no task waits longer than needed."""
    windows = temporal_windows(net)
    assert [w.index for w in windows] == list(range(len(windows)))
    assert sorted(n for w in windows for n in w.tasks) == sorted(net.names)
    assert all(w.tasks for w in windows)
    for r in net.relations:
        assert window_of(windows, r.first) < window_of(windows, r.second)
    for name in net.names:
        level = window_of(windows, name)
        before = [window_of(windows, p) for p in net.must_end_before(name)]
        assert level == 1 + max(before, default=-1)
    for w in windows:
        file_order = [n for n in net.names if n in w.tasks]
        assert list(w.tasks) == file_order
