"""The rules a task network must satisfy before its windows are built.

:func:`check_network` rejects networks whose relations cannot all hold; each
error names the relation or task by its field path in the problem file
(``relations[1].after``), what is wrong and what was expected.
"""

from __future__ import annotations

import difflib
from collections import defaultdict, deque

from bmmplan.errors import ProblemError
from bmmplan.geometry import Pose, pose_distance
from bmmplan.problem.model import MotionKind, Relation, RelationKind, TaskNetwork

# The keys a relation uses in a problem file for its first and second task.
RELATION_FIELDS: dict[RelationKind, tuple[str, str]] = {
    RelationKind.PRECEDENCE: ("before", "after"),
    RelationKind.IMMEDIACY: ("from", "to"),
    RelationKind.CONCURRENCE: ("container", "embedded"),
}
_ORDERING = (RelationKind.PRECEDENCE, RelationKind.IMMEDIACY)
_SAME_POSE = 1e-6  # [m] and [rad]: two poses closer than this are one pose

Edge = tuple[str, str, int]  # first task, second task, relation index


def check_network(network: TaskNetwork, *, source: str = "") -> None:
    """Reject networks whose relations cannot all hold.

    Checked: unique task names; relations name known tasks, not the same task
    twice, and are not repeated; immediacy goes from one task into one task on
    the same object, with a hand-over pose both agree on; concurrence needs an
    arm for the container and another for the embedded task, so both need one
    arm, nothing is embedded twice or nested, and containers (only they) have
    ``hold``; no cycle, and no container/embedded pair ordered either way.

    Raises:
        ProblemError: the first rule broken, with the field path.
    """
    _check_names(network, source)
    _check_immediacy(network, source)
    _check_handover(network, source)
    _check_concurrence(network, source)
    _check_order(network, source)


def _err(source: str, field: str, message: str, expected: str = "") -> ProblemError:
    return ProblemError(message, source=source, field=field, expected=expected)


def _at(i: int, rel: Relation, second: bool) -> str:
    return f"relations[{i}].{RELATION_FIELDS[rel.kind][int(second)]}"


def _check_names(network: TaskNetwork, source: str) -> None:
    seen: dict[str, int] = {}
    for i, t in enumerate(network.tasks):
        if t.name in seen:
            raise _err(
                source,
                f"tasks[{i}].name",
                f"duplicate task name {t.name!r}; already used by tasks[{seen[t.name]}]",
                "a unique name",
            )
        seen[t.name] = i
    known = ", ".join(network.names)
    rels: dict[Relation, int] = {}
    for i, rel in enumerate(network.relations):
        for second, name in ((False, rel.first), (True, rel.second)):
            if name not in seen:
                close = difflib.get_close_matches(name, network.names, n=1)
                hint = f"did you mean {close[0]!r}? " if close else ""
                raise _err(
                    source,
                    _at(i, rel, second),
                    f"unknown task {name!r}; {hint}known tasks: {known}",
                    "a task name",
                )
        if rel.first == rel.second:
            raise _err(
                source, f"relations[{i}]", f"task {rel.first!r} is related to itself", "two different tasks"
            )
        if rel in rels:
            raise _err(source, f"relations[{i}]", f"repeats relations[{rels[rel]}]", "each relation once")
        rels[rel] = i


def _check_immediacy(network: TaskNetwork, source: str) -> None:
    index = {t.name: i for i, t in enumerate(network.tasks)}
    out: dict[str, int] = {}
    into: dict[str, int] = {}
    for i, rel in enumerate(network.relations):
        if rel.kind is not RelationKind.IMMEDIACY:
            continue
        a, b = network.task(rel.first), network.task(rel.second)
        if a.name in out:
            j = out[a.name]
            raise _err(
                source,
                _at(i, rel, False),
                f"{a.name!r} already hands its object over to {network.relations[j].second!r} (relations[{j}]); immediacy from one task into two is contradictory",
                "at most one immediacy out of a task",
            )
        if b.name in into:
            j = into[b.name]
            raise _err(
                source,
                _at(i, rel, True),
                f"{b.name!r} already takes its object over from {network.relations[j].first!r} (relations[{j}]); immediacy into one task from two is contradictory",
                "at most one immediacy into a task",
            )
        out[a.name], into[b.name] = i, i
        if a.object != b.object:
            raise _err(
                source,
                f"relations[{i}]",
                f"immediacy hands an object over from {a.name!r} (object {a.object!r}) to {b.name!r} (object {b.object!r})",
                "both tasks on the same object",
            )
        if b.pre and not any(same_pose(p, q) for p in b.pre for q in a.post):
            raise _err(
                source,
                f"tasks[{index[b.name]}].pre",
                f"{b.name!r} takes its object over from {a.name!r} (relations[{i}]) but none of its pre poses is a post pose of {a.name!r}",
                f"a pre pose shared with {a.name}.post, or no pre",
            )


def _check_handover(network: TaskNetwork, source: str) -> None:
    """A hand-over takes its object from a one-arm task that holds it and gives it on to
    a one-arm task that holds it next (immediacy both ways): it passes it from one hand
    to the other, never from or onto a support."""
    for i, t in enumerate(network.tasks):
        if t.motion is not MotionKind.HANDOVER:
            continue
        for into, other in (
            (True, network.immediate_predecessor(t.name)),
            (False, network.immediate_successor(t.name)),
        ):
            which = "takes its object from" if into else "gives its object on to"
            if other is None:
                raise _err(
                    source,
                    f"tasks[{i}].motion",
                    f"hand-over {t.name!r} {which} no task: it needs an immediacy "
                    + (
                        "into it from the task that holds the object"
                        if into
                        else "out of it to the task that holds it next"
                    ),
                    "immediacy relations into and out of a hand-over, from and to one-arm tasks",
                )
            if network.task(other).agent_count != 1:
                raise _err(
                    source,
                    f"tasks[{i}].motion",
                    f"hand-over {t.name!r} {which} {other!r}, which holds the object with two arms; "
                    "a hand-over passes it from one arm to the other",
                    "one-arm tasks (agents.count: 1) before and after a hand-over",
                )


def same_pose(a: Pose, b: Pose) -> bool:
    """True when two poses are one: closer than 1e-6 m and 1e-6 rad."""
    dp, dr = pose_distance(a, b)
    return dp <= _SAME_POSE and dr <= _SAME_POSE


def _check_concurrence(network: TaskNetwork, source: str) -> None:
    index = {t.name: i for i, t in enumerate(network.tasks)}
    container_of: dict[str, int] = {}
    conc = [(i, r) for i, r in enumerate(network.relations) if r.kind is RelationKind.CONCURRENCE]
    for i, rel in conc:
        for second, name in ((False, rel.first), (True, rel.second)):
            if network.task(name).agent_count != 1:
                raise _err(
                    source,
                    _at(i, rel, second),
                    f"{rel.first!r} contains {rel.second!r}, so each needs an arm of its own, but {name!r} needs two (agents.count: 2) and the robot has two arms",
                    "agents.count: 1 for both tasks of a concurrence",
                )
        if rel.second in container_of:
            j = container_of[rel.second]
            raise _err(
                source,
                _at(i, rel, True),
                f"{rel.second!r} is already embedded in {network.relations[j].first!r} (relations[{j}]); three overlapping tasks need three arms",
                "one container per embedded task",
            )
        container_of[rel.second] = i
    for i, rel in conc:
        inner = network.embedded_in(rel.second)
        if inner:
            raise _err(
                source,
                _at(i, rel, True),
                f"{rel.second!r} is embedded in {rel.first!r} and contains {inner[0]!r}; three overlapping tasks need three arms",
                "no nested concurrence",
            )
    for t in network.tasks:
        inner = network.embedded_in(t.name)
        if inner and not t.hold:
            raise _err(
                source,
                f"tasks[{index[t.name]}].hold",
                f"{t.name!r} contains {inner[0]!r} but does not hold its object",
                "hold: true on a container task",
            )
        if t.hold and not inner:
            raise _err(
                source,
                f"tasks[{index[t.name]}].hold",
                f"{t.name!r} holds its object but contains no task",
                "a concurrence relation with it as container, or hold: false",
            )


def ordering_edges(network: TaskNetwork) -> list[Edge]:
    return [(r.first, r.second, i) for i, r in enumerate(network.relations) if r.kind in _ORDERING]


def _chain(edges: list[Edge]) -> str:
    names = " -> ".join([edges[0][0], *(e[1] for e in edges)])
    return f"{names} ({', '.join(f'relations[{e[2]}]' for e in edges)})"


def _check_order(network: TaskNetwork, source: str) -> None:
    edges = ordering_edges(network)
    _check_cycle(network, edges, source)
    _check_container_order(network, edges, source)
    _check_group_cycle(network, edges, source)


def _check_cycle(network: TaskNetwork, edges: list[Edge], source: str) -> None:
    cycle = _find_cycle(network.names, edges)
    if cycle:
        raise _err(
            source,
            f"relations[{cycle[-1][2]}]",
            f"cycle in the task order: {_chain(cycle)}",
            "no cycle of precedence and immediacy relations",
        )


def _check_container_order(network: TaskNetwork, edges: list[Edge], source: str) -> None:
    for i, rel in enumerate(network.relations):
        if rel.kind is not RelationKind.CONCURRENCE:
            continue
        c, e = rel.first, rel.second
        for a, b, what in (
            (e, c, "must end before its container starts"),
            (c, e, "must end before it starts"),
        ):
            path = _path(edges, a, b)
            if path:
                subject = f"embedded task {e!r}" if a == e else f"container {c!r}"
                raise _err(
                    source,
                    f"relations[{i}]",
                    f"{c!r} contains {e!r}, but {subject} {what}: {_chain(path)}",
                    "no precedence or immediacy path between a container and its embedded task",
                )


def _check_group_cycle(network: TaskNetwork, edges: list[Edge], source: str) -> None:
    group = groups(network)
    between = [(group[a], group[b], i) for a, b, i in edges if group[a] != group[b]]
    cycle = _find_cycle(tuple(dict.fromkeys(group.values())), between)
    if cycle:
        hops = ", ".join(
            f"{network.relations[i].first} -> {network.relations[i].second} (relations[{i}])"
            for *_, i in cycle
        )
        shared = "; ".join(
            f"{c} contains {', '.join(network.embedded_in(c))}" for c, *_ in cycle if network.embedded_in(c)
        )
        raise _err(
            source,
            f"relations[{cycle[-1][2]}]",
            f"cycle in the task order through concurrent tasks, which share a window: {hops}; {shared}",
            "no cycle between windows",
        )


def groups(network: TaskNetwork) -> dict[str, str]:
    """Each task's group: the container whose window it shares (itself if none)."""
    group = {t.name: t.name for t in network.tasks}
    for r in network.of_kind(RelationKind.CONCURRENCE):
        group[r.second] = r.first
    return group


def _find_cycle(nodes: tuple[str, ...], edges: list[Edge]) -> list[Edge] | None:
    """A cycle as a list of edges, or ``None`` when the graph is acyclic (iterative DFS)."""
    succ: dict[str, list[Edge]] = defaultdict(list)
    for e in edges:
        succ[e[0]].append(e)
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    for root in nodes:
        if root in state:
            continue
        stack: list[tuple[str, int]] = [(root, 0)]  # the current path, with the next edge to try
        trail: list[Edge] = []  # trail[j] leads from stack[j] to stack[j + 1]
        state[root] = 1
        while stack:
            node, k = stack[-1]
            if k == len(succ[node]):
                state[node] = 2
                stack.pop()
                if stack:
                    trail.pop()
                continue
            stack[-1] = (node, k + 1)
            edge = succ[node][k]
            if state.get(edge[1]) == 1:
                j = [n for n, _ in stack].index(edge[1])
                return [*trail[j:], edge]
            if edge[1] not in state:
                state[edge[1]] = 1
                trail.append(edge)
                stack.append((edge[1], 0))
    return None


def _path(edges: list[Edge], src: str, dst: str) -> list[Edge] | None:
    """The shortest chain of edges from ``src`` to ``dst``, or ``None`` (breadth first)."""
    succ: dict[str, list[Edge]] = defaultdict(list)
    for e in edges:
        succ[e[0]].append(e)
    came: dict[str, Edge] = {}
    queue = deque([src])
    while queue:
        node = queue.popleft()
        for e in succ[node]:
            if e[1] in came or e[1] == src:
                continue
            came[e[1]] = e
            if e[1] == dst:
                out = [e]
                while out[0][0] != src:
                    out.insert(0, came[out[0][0]])
                return out
            queue.append(e[1])
    return None
