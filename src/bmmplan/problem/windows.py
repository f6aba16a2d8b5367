"""Temporal windows: the groups of tasks the search assigns together, in order.

A task's window is one past the latest window of anything that must end before
it starts (precedence and immediacy); a container task and the tasks embedded in
it share one window. Windows are built only for networks that pass
:func:`bmmplan.problem.network.check_network`.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

from bmmplan.problem.model import TaskNetwork
from bmmplan.problem.network import Edge, check_network, groups, ordering_edges


@dataclass(frozen=True)
class Window:
    """A temporal window: tasks the search assigns together.

    Attributes:
        index: position in the sequence of windows, from 0.
        tasks: task names in file order (a task that must end before another of
            the same window comes first).
    """

    index: int
    tasks: tuple[str, ...]


def temporal_windows(network: TaskNetwork, *, source: str = "") -> tuple[Window, ...]:
    """Group the tasks into ordered temporal windows.

    Args:
        network: the task network.
        source: the file it came from, for error messages.

    Raises:
        ProblemError: the network is contradictory (see :func:`check_network`).
    """
    check_network(network, source=source)
    group = groups(network)
    preds: dict[str, set[str]] = defaultdict(set)
    for a, b, _ in ordering_edges(network):
        if group[a] != group[b]:
            preds[group[b]].add(group[a])
    level: dict[str, int] = {}
    pending = list(dict.fromkeys(group.values()))
    while pending:  # the group graph is acyclic: every pass places at least one group
        rest = []
        for g in pending:
            if all(p in level for p in preds[g]):
                level[g] = 1 + max((level[p] for p in preds[g]), default=-1)
            else:
                rest.append(g)
        pending = rest
    count = 1 + max(level.values(), default=-1)
    windows = []
    for i in range(count):
        members = [t.name for t in network.tasks if level[group[t.name]] == i]
        windows.append(Window(i, _ordered(members, ordering_edges(network))))
    return tuple(windows)


def window_of(windows: tuple[Window, ...], task: str) -> int:
    """The index of the window holding ``task``.

    Raises:
        KeyError: no window holds it.
    """
    for w in windows:
        if task in w.tasks:
            return w.index
    raise KeyError(task)


def _ordered(members: list[str], edges: list[Edge]) -> tuple[str, ...]:
    """File order, except that a task that must end before another of the list comes first."""
    inside = set(members)
    preds: dict[str, set[str]] = {m: set() for m in members}
    for a, b, _ in edges:
        if a in inside and b in inside:
            preds[b].add(a)
    out: list[str] = []
    while len(out) < len(members):
        nxt = next(m for m in members if m not in out and preds[m] <= set(out))
        out.append(nxt)
    return tuple(out)
