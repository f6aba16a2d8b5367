"""Bad problem files: one per rule, each with its own message and field path, and exit 2 from the CLI."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from bmmplan.cli import app
from bmmplan.errors import ProblemError
from bmmplan.problem import load_problem

Raw = dict[str, Any]


@dataclass(frozen=True)
class Case:
    """A rule, how to break it in the Fig. 2 file, and the error it must give."""

    rule: str
    change: Callable[[Raw], object]
    field: str
    message: str

    def __str__(self) -> str:
        return self.rule


def put(path: str, value: Any) -> Callable[[Raw], object]:
    """A change that sets the value at a dotted path (list items by number)."""

    def change(raw: Raw) -> None:
        *head, last = (int(p) if p.isdigit() else p for p in path.split("."))
        node: Any = raw
        for p in head:
            node = node.setdefault(p, {}) if isinstance(node, dict) else node[p]
        node[last] = value

    return change


def drop(path: str) -> Callable[[Raw], object]:
    """A change that removes the key at a dotted path."""

    def change(raw: Raw) -> None:
        *head, last = path.split(".")
        node: Any = raw
        for p in head:
            node = node[int(p)] if p.isdigit() else node[p]
        del node[last]

    return change


def relate(**relation: str) -> Callable[[Raw], object]:
    """A change that appends a relation (``frm`` stands for the key ``from``)."""
    rel = {("from" if k == "frm" else k): v for k, v in relation.items()}
    return lambda raw: raw["relations"].append(rel)


def rename(path: str, old: str, new: str) -> Callable[[Raw], object]:
    """A change that renames a key of the mapping at a dotted path (a typo)."""

    def change(raw: Raw) -> None:
        node: Any = raw
        for p in path.split(".") if path else []:
            node = node[int(p)] if p.isdigit() else node[p]
        node[new] = node.pop(old)

    return change


WALL_POSE = [1.6, 1.485, 1.1, 1.5707963267948966, 0.0, 0.0]

CASES = [
    # shape of the file
    Case(
        "pose of 5 numbers",
        put("tasks.0.post.0", [1, 2, 3, 4, 5]),
        "tasks[0].post[0]",
        "expected 6 numbers (x y z roll pitch yaw) or 7 (x y z qx qy qz qw), got 5",
    ),
    Case("pose of 8 numbers", put("objects.0.grasps.1.pose", [0] * 8), "objects[0].grasps[1].pose", "got 8"),
    Case(
        "nan in a pose",
        put("objects.0.pose.2", float("nan")),
        "objects[0].pose[2]",
        "expected a finite number, got nan",
    ),
    Case(
        "inf in a keyframe",
        lambda r: r["tasks"][0].update(motion="keyframes", keyframes=[[0, 0, float("inf"), 0, 0, 0]]),
        "tasks[0].keyframes[0][2]",
        "expected a finite number, got inf",
    ),
    Case(
        "string for a number",
        put("scene.obstacles.1.pose.0", "1.75"),
        "scene.obstacles[1].pose[0]",
        "expected a number, got '1.75'",
    ),
    Case("boolean for a number", put("start.base.2", True), "start.base[2]", "expected a number, got true"),
    Case(
        "zero box size",
        put("scene.obstacles.0.shape.size.1", 0.0),
        "scene.obstacles[0].shape.size[1]",
        "expected a size from 0.0001 to 100 m, got 0",
    ),
    Case(
        "negative radius",
        put("objects.1.shape.radius", -0.035),
        "objects[1].shape.radius",
        "expected a size from 0.0001 to 100 m, got -0.035",
    ),
    Case(
        "box size of 2 numbers",
        put("scene.obstacles.0.shape.size", [1.0, 1.0]),
        "scene.obstacles[0].shape.size",
        "expected 3 numbers: x y z [m], got 2 items",
    ),
    Case(
        "non-unit quaternion",
        put("objects.0.grasps.0.pose", [0, 0, 0, 0, 0, 0, 2]),
        "objects[0].grasps[0].pose",
        "norm 2; expected a unit quaternion",
    ),
    Case(
        "unknown shape type",
        put("scene.obstacles.0.shape.type", "cube"),
        "scene.obstacles[0].shape.type",
        "unknown type 'cube'; known types: box, cylinder, sphere, mesh",
    ),
    Case(
        "shape without type",
        drop("scene.obstacles.0.shape.type"),
        "scene.obstacles[0].shape.type",
        "required key is missing; known types: box",
    ),
    Case(
        "typo in a key",
        rename("objects.0", "grasps", "graps"),
        "objects[0].graps",
        "unknown key 'graps'; did you mean 'grasps'? known keys: name, shape, pose, grasps",
    ),
    Case(
        "typo in a top-level key",
        rename("", "relations", "relation"),
        "relation",
        "did you mean 'relations'?",
    ),
    Case(
        "relation keys of another type",
        put("relations.1", {"type": "precedence", "from": "pick_tool", "to": "attach_part"}),
        "relations[1].from",
        "known keys: type, before, after",
    ),
    Case(
        "unknown relation type",
        put("relations.0.type", "imediacy"),
        "relations[0].type",
        "unknown type 'imediacy'; known types: precedence, immediacy, concurrence",
    ),
    Case(
        "grasp for an unknown arm",
        put("objects.0.grasps.0.arm", "middle"),
        "objects[0].grasps[0].arm",
        "expected 'left' or 'right', got 'middle'",
    ),
    Case(
        "three manipulators",
        put("tasks.0.agents.count", 3),
        "tasks[0].agents.count",
        "expected 1 or 2 manipulators, got 3",
    ),
    Case(
        "unknown agent type",
        put("tasks.0.agents.type", "gripper"),
        "tasks[0].agents.type",
        "expected 'manipulator', got 'gripper'",
    ),
    Case(
        "unknown motion",
        put("tasks.1.motion", "teleport"),
        "tasks[1].motion",
        "expected 'free', 'linear', 'still', 'keyframes' or 'handover', got 'teleport'",
    ),
    Case("task without post", drop("tasks.1.post"), "tasks[1].post", "required key is missing"),
    Case(
        "task with empty post", put("tasks.1.post", []), "tasks[1].post", "expected at least 1 item(s), got 0"
    ),
    Case("no tasks", drop("tasks"), "tasks", "required key is missing"),
    Case(
        "name with a space",
        put("tasks.0.name", "pick part"),
        "tasks[0].name",
        "expected a name of letters, digits",
    ),
    Case(
        "base of 2 numbers",
        put("start.base", [0.0, 0.0]),
        "start.base",
        "expected 3 numbers: x [m], y [m], yaw [rad], got 2 items",
    ),
    Case(
        "contact of 3 names",
        put("allowed_contacts.0", ["board", "table", "wall"]),
        "allowed_contacts[0]",
        "expected a pair of two names, got 3 items",
    ),
    Case("objects not a list", put("objects", {"board": 1}), "objects", "expected a list, got a mapping"),
    # names that refer to each other
    Case(
        "duplicate object name",
        put("objects.1.name", "board"),
        "objects[1].name",
        "duplicate name 'board'; already used by objects[0]",
    ),
    Case(
        "object named like an obstacle",
        put("objects.0.name", "table"),
        "objects[0].name",
        "already used by scene.obstacles[0]",
    ),
    Case(
        "duplicate task name",
        put("tasks.1.name", "pick_part"),
        "tasks[1].name",
        "duplicate task name 'pick_part'; already used by tasks[0]",
    ),
    Case(
        "duplicate grasp name",
        put("objects.1.grasps.1.name", "handle_x"),
        "objects[1].grasps[1].name",
        "duplicate grasp name 'handle_x'",
    ),
    Case(
        "task on an unknown object",
        put("tasks.0.object", "bord"),
        "tasks[0].object",
        "unknown object 'bord'; known objects: board, drill",
    ),
    Case(
        "relation to an unknown task",
        put("relations.1.after", "atach_part"),
        "relations[1].after",
        "unknown task 'atach_part'; did you mean 'attach_part'? known tasks: pick_part, pick_tool, hold_part, attach_part",
    ),
    Case(
        "unknown built-in robot",
        put("robot", "bmm18"),
        "robot",
        "unknown built-in robot 'bmm18'; built-in robots: bmm17",
    ),
    Case("missing agents file", put("robot", "robots/mine.yaml"), "robot", "agents file not found"),
    Case(
        "missing mesh file",
        put("scene.obstacles.0.shape", {"type": "mesh", "path": "table.stl"}),
        "scene.obstacles[0].shape.path",
        "table.stl: file not found; expected a mesh file",
    ),
    Case(
        "contact of a body with itself",
        put("allowed_contacts.0", ["board", "board"]),
        "allowed_contacts[0]",
        "cannot touch itself",
    ),
    Case(
        "contact of two unknown bodies",
        put("allowed_contacts.0", ["bord", "tabel"]),
        "allowed_contacts[0]",
        "neither 'bord' nor 'tabel' is an obstacle or object; known: table, wall, board, drill",
    ),
    # task fields that depend on each other
    Case(
        "two arms without a grasp for each",
        lambda r: (
            put("tasks.1.agents.count", 2)(r),
            [g.update(arm="left") for g in r["objects"][1]["grasps"]],
        ),
        "tasks[1].agents.count",
        "has no pair of grasps, one for each arm",
    ),
    Case(
        "keyframes motion without keyframes",
        put("tasks.1.motion", "keyframes"),
        "tasks[1].keyframes",
        "motion: keyframes needs at least one key frame",
    ),
    Case(
        "keyframes on a free task",
        put("tasks.1.keyframes", [[2.15, -0.3, 1.2, 0, 0, 0]]),
        "tasks[1].keyframes",
        "key frames are only for motion: keyframes, not free",
    ),
    Case(
        "base_post on a linear task",
        lambda raw: (put("tasks.1.motion", "linear")(raw), put("tasks.1.base_post", [[1.0, 0.0, 0.0]])(raw)),
        "tasks[1].base_post",
        "base_post is only for motion: still or free, not linear",
    ),
    Case(
        "still task that moves",
        put("tasks.2.motion", "still"),
        "tasks[2].post",
        "a still task must end where it starts",
    ),
    # the task network
    Case(
        "task related to itself",
        put("relations.1.after", "pick_tool"),
        "relations[1]",
        "task 'pick_tool' is related to itself",
    ),
    Case(
        "repeated relation",
        relate(type="precedence", before="pick_tool", after="attach_part"),
        "relations[3]",
        "repeats relations[1]",
    ),
    Case(
        "cycle",
        relate(type="precedence", before="hold_part", after="pick_part"),
        "relations[3]",
        "cycle in the task order: pick_part -> hold_part -> pick_part (relations[0], relations[3])",
    ),
    Case(
        "embedded task before its container",
        relate(type="precedence", before="attach_part", after="hold_part"),
        "relations[2]",
        "'hold_part' contains 'attach_part', but embedded task 'attach_part' must end before its container starts: attach_part -> hold_part (relations[3])",
    ),
    Case(
        "container before its embedded task",
        relate(type="precedence", before="hold_part", after="attach_part"),
        "relations[2]",
        "but container 'hold_part' must end before it starts",
    ),
    Case(
        "embedded task before its container, through another",
        relate(type="precedence", before="attach_part", after="pick_part"),
        "relations[2]",
        "attach_part -> pick_part -> hold_part",
    ),
    Case(
        "immediacy from one task into two",
        relate(type="immediacy", frm="pick_part", to="pick_tool"),
        "relations[3].from",
        "'pick_part' already hands its object over to 'hold_part' (relations[0]); immediacy from one task into two",
    ),
    Case(
        "immediacy into one task from two",
        relate(type="immediacy", frm="pick_tool", to="hold_part"),
        "relations[3].to",
        "'hold_part' already takes its object over from 'pick_part' (relations[0]); immediacy into one task from two",
    ),
    Case(
        "immediacy between objects",
        put("relations.0", {"type": "immediacy", "from": "pick_tool", "to": "hold_part"}),
        "relations[0]",
        "immediacy hands an object over from 'pick_tool' (object 'drill') to 'hold_part' (object 'board')",
    ),
    Case(
        "hand-over pose not shared",
        put("tasks.2.pre", [WALL_POSE]),
        "tasks[2].pre",
        "none of its pre poses is a post pose of 'pick_part'",
    ),
    Case(
        "two-arm embedded task",
        put("tasks.3.agents.count", 2),
        "relations[2].embedded",
        "'attach_part' needs two (agents.count: 2) and the robot has two arms",
    ),
    Case(
        "two-arm container task",
        put("tasks.2.agents.count", 2),
        "relations[2].container",
        "'hold_part' needs two (agents.count: 2)",
    ),
    Case(
        "embedded in two containers",
        lambda r: (
            relate(type="concurrence", container="pick_part", embedded="attach_part")(r),
            put("tasks.0.hold", True)(r),
        ),
        "relations[3].embedded",
        "'attach_part' is already embedded in 'hold_part' (relations[2])",
    ),
    Case(
        "nested concurrence",
        lambda r: (
            r["relations"].pop(1),
            relate(type="concurrence", container="attach_part", embedded="pick_tool")(r),
        ),
        "relations[1].embedded",
        "'attach_part' is embedded in 'hold_part' and contains 'pick_tool'",
    ),
    Case(
        "container without hold",
        put("tasks.2.hold", False),
        "tasks[2].hold",
        "'hold_part' contains 'attach_part' but does not hold its object",
    ),
    Case(
        "hold without a contained task",
        put("tasks.1.hold", True),
        "tasks[1].hold",
        "'pick_tool' holds its object but contains no task",
    ),
    Case(
        "hand-over with one arm",
        lambda r: (put("tasks.1.motion", "handover")(r), put("tasks.1.agents", {"count": 1})(r)),
        "tasks[1].agents.count",
        "a hand-over passes the object from one arm to the other: it needs both arms",
    ),
    Case(
        "hand-over to no task",
        lambda r: (
            put("tasks.2.motion", "handover")(r),
            put("tasks.2.hold", False)(r),
            r["relations"].pop(2),
        ),
        "tasks[2].motion",
        "hand-over 'hold_part' gives its object on to no task",
    ),
    Case(
        "hand-over from no task",
        lambda r: (
            put("tasks.1.motion", "handover")(r),
            relate(type="immediacy", frm="pick_tool", to="attach_part")(r),
            r["relations"].pop(1),
        ),
        "tasks[1].motion",
        "hand-over 'pick_tool' takes its object from no task",
    ),
]


@pytest.mark.parametrize("case", CASES, ids=str)
def test_bad_file_names_its_field(case: Case, fig2_raw: Raw, write_problem: Callable[..., Path]) -> None:
    """Each broken rule raises a ProblemError naming the file, the field path and what was expected."""
    case.change(fig2_raw)
    path = write_problem(fig2_raw)
    with pytest.raises(ProblemError) as info:
        load_problem(path)
    assert info.value.field == case.field
    assert info.value.source == str(path)
    assert str(info.value).startswith(f"{path}: {case.field}: ")
    assert case.message in str(info.value)


@pytest.mark.parametrize("case", CASES, ids=str)
def test_bad_file_exits_2_with_one_line(
    case: Case, fig2_raw: Raw, write_problem: Callable[..., Path]
) -> None:
    """`bmmplan check` on each bad file prints one error line with file and field, exit 2, no traceback."""
    case.change(fig2_raw)
    path = write_problem(fig2_raw)
    result = CliRunner().invoke(app, ["check", str(path)])
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"error: {path}: {case.field}: ")
    assert "Traceback" not in result.output


def test_every_rule_has_its_own_message() -> None:
    """No two cases of the suite expect the same message at the same field."""
    assert len({(c.field, c.message) for c in CASES}) == len(CASES)


BAD = Path(__file__).resolve().parent / "bad"
BAD_FILES = {
    "empty.yaml": "the file is empty; expected a mapping with at least 'tasks'",
    "comments_only.yaml": "the file has no content; expected a mapping with at least 'tasks'",
    "bad_syntax.yaml": "not valid YAML: line 5, column 1: expected ',' or ']', but got '<stream end>'",
    "tab_indent.yaml": "not valid YAML: line 1, column 1: found character '\\t' that cannot start any token",
    "top_level_list.yaml": "expected a mapping (key: value) at the top level, got a list",
    "duplicate_key.yaml": "not valid YAML: line 3, column 1: duplicate key 'name'",
    "bad_syntax.json": "not valid JSON: line 1, column 25: Expecting value",
    "duplicate_key.json": "not valid JSON: line 1, column 1: duplicate key 'name'",
}


def _unreadable(tmp_path: Path, name: str) -> Path:
    path = tmp_path / name
    if name == "missing.yaml":
        return path
    if name == "folder.yaml":
        path.mkdir()
    else:
        path.write_bytes(b"name: \xff\xfe\n")
    return path


UNREADABLE = {
    "missing.yaml": "file not found; expected a problem file (.yaml, .yml or .json)",
    "folder.yaml": "is a directory; expected a problem file (.yaml, .yml or .json)",
    "latin1.yaml": "not UTF-8 text; expected a problem file (.yaml, .yml or .json)",
}


@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_unparsable_file_is_a_problem_error(name: str) -> None:
    """Files that are not a YAML/JSON mapping raise a ProblemError naming the file and the cause."""
    with pytest.raises(ProblemError) as info:
        load_problem(BAD / name)
    assert str(info.value) == f"{BAD / name}: {BAD_FILES[name]}"
    result = CliRunner().invoke(app, ["check", str(BAD / name)])
    assert result.exit_code == 2
    assert result.output == f"error: {BAD / name}: {BAD_FILES[name]}\n"


@pytest.mark.parametrize("name", sorted(UNREADABLE))
def test_unreadable_file_is_a_problem_error(name: str, tmp_path: Path) -> None:
    """A missing file, a folder or a file that is not UTF-8 gives one error line and exit 2."""
    path = _unreadable(tmp_path, name)
    with pytest.raises(ProblemError) as info:
        load_problem(path)
    assert str(info.value) == f"{path}: {UNREADABLE[name]}"
    result = CliRunner().invoke(app, ["check", str(path)])
    assert (result.exit_code, result.output) == (2, f"error: {path}: {UNREADABLE[name]}\n")
