"""Random mutations of a valid problem give a valid Problem or a ProblemError, never anything else."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import yaml
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from bmmplan.errors import ProblemError
from bmmplan.problem import Problem, dump, load_problem_text, problem_from_dict, temporal_windows

FIG2 = Path(__file__).resolve().parents[2] / "examples" / "fig2_network.yaml"
TEXT = FIG2.read_text()
DATA = yaml.safe_load(TEXT)
NAMES = [
    "pick_part",
    "pick_tool",
    "hold_part",
    "attach_part",
    "board",
    "drill",
    "table",
    "wall",
    "left",
    "mesh",
]

Path_ = tuple[str | int, ...]

values = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-3, 3),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=6),
    st.sampled_from(NAMES),
    st.sampled_from(["fig2_network.yaml", "../examples", "nul\x00/a.yaml", "x" * 300 + ".yml", "a/b"]),
    st.lists(st.floats(-2, 2), max_size=8),
    st.dictionaries(st.sampled_from(["type", "name", "pose", "x"]), st.sampled_from(NAMES), max_size=2),
)


def paths(node: Any, prefix: Path_ = ()) -> list[Path_]:
    """Every path to a value inside the data, containers included (the root excluded)."""
    out: list[Path_] = []
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for key, child in items:
        out.append((*prefix, key))
        out += paths(child, (*prefix, key))
    return out


def parent(raw: Any, path: Path_) -> Any:
    """The container holding the value at ``path``."""
    for key in path[:-1]:
        raw = raw[key]
    return raw


@st.composite
def mutated(draw: st.DrawFn) -> dict[str, Any]:
    """The Fig. 2 data after one to three random edits: replace, delete, duplicate or add a key."""
    raw = copy.deepcopy(DATA)
    for _ in range(draw(st.integers(1, 3))):
        where = paths(raw)
        if not where:
            break
        path = draw(st.sampled_from(where))
        box, key = parent(raw, path), path[-1]
        op = draw(st.sampled_from(["replace", "delete", "duplicate", "add_key"]))
        if op == "replace":
            box[key] = draw(values)
        elif op == "delete":
            del box[key]
        elif op == "duplicate" and isinstance(box, list):
            box.insert(int(key), copy.deepcopy(box[key]))
        elif isinstance(box[key], dict):
            box[key][draw(st.sampled_from(["hold", "arm", "typo", "post", "pre"]))] = draw(values)
    return raw


def assert_valid(problem: Problem) -> None:
    """A problem that loaded has windows and survives a round trip."""
    windows = temporal_windows(problem.network)
    assert sorted(n for w in windows for n in w.tasks) == sorted(problem.network.names)
    assert problem_from_dict(dump(problem), problem.source) == problem


@seed(4242)
@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_mutated_data_is_valid_or_a_problem_error(raw: dict[str, Any]) -> None:
    """Random edits of the Fig. 2 data load to a valid Problem or raise ProblemError."""
    try:
        problem = problem_from_dict(raw, "fuzz.yaml", base_dir=FIG2.parent)
    except ProblemError as exc:
        assert exc.source == "fuzz.yaml"
        return
    assert_valid(problem)


@seed(2424)
@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.integers(0, len(TEXT) - 1), st.integers(0, 3), st.sampled_from(list(":-[]{}#&*'\"\t\n ab0.,"))), min_size=1, max_size=4))  # fmt: skip
def test_mutated_text_is_valid_or_a_problem_error(edits: list[tuple[int, int, str]]) -> None:
    """Random character edits of the Fig. 2 file load to a valid Problem or raise ProblemError."""
    text = TEXT
    for at, cut, char in edits:
        text = text[:at] + char + text[at + cut :]
    try:
        problem = load_problem_text(text, "fuzz.yaml", base_dir=FIG2.parent)
    except ProblemError:
        return
    assert_valid(problem)
