"""Hostile and absurd input: every file `check`, `solve` and `validate` are given ends in exit 0, 1 or 2, never a traceback.

The corpus in ``tests/hostile/`` holds one small file of each kind; large or
special files (a FIFO, ``/dev/zero``, files over the size limit) are made at test
time. Runs that could hang or grow are subprocesses under resource limits.
"""

from __future__ import annotations

import copy
import math
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from bmmplan.assignment.spatial import SpatialChecker
from bmmplan.cli import app
from bmmplan.errors import ProblemError, RobotError
from bmmplan.problem import load_problem
from bmmplan.reading import PROBLEM_LIMIT
from bmmplan.robot.robot import Robot
from bmmplan.robot.scene import Mesh
from bmmplan.scenarios import scenario_path
from bmmplan.validation.plan_file import SolutionFileError, read_solution

CORPUS = Path(__file__).parent / "hostile"
BOARD = yaml.safe_load(scenario_path("attach_board").read_text())
MEMORY_LIMIT = 1 << 30  # bytes of address space a run may use (1 GiB)
CPU_LIMIT = 30  # CPU seconds a run may use: a resource limit, not a wall-clock bound
# The child sets its limits itself, first thing, and writes its own peak resident memory
# (VmHWM of /proc/self/status) to the file named by PEAK_FILE when it exits: the rusage of a
# forked child also counts the memory of this (large) test process at the fork.
LIMITED_CLI = [
    sys.executable,
    "-c",
    "import atexit, os, resource\n"
    f"resource.setrlimit(resource.RLIMIT_CPU, ({CPU_LIMIT}, {CPU_LIMIT}))\n"
    f"resource.setrlimit(resource.RLIMIT_AS, ({MEMORY_LIMIT}, {MEMORY_LIMIT}))\n"
    "def peak():\n"
    "    line = next(l for l in open('/proc/self/status') if l.startswith('VmHWM:'))\n"
    "    open(os.environ['PEAK_FILE'], 'w').write(line.split()[1])\n"
    "atexit.register(peak)\n"
    "from bmmplan.cli import main\n"
    "main()",
]
HANG_TIMEOUT = 300.0  # wall-clock seconds: generous, only catches hangs (a busy machine must not fail a run)

# file -> (field path, words of the message); the field path is "" where the file as a whole is at fault
EXPECTED = {
    "alias_bomb.yaml": ("", "more than 1,000,000 values once aliases are expanded"),
    "angle_1e300.yaml": ("objects[0].pose", "pitch = 1e+300 rad is outside"),
    "base_x_1e9.yaml": ("start.base", "x = 1e+09 m is outside [-1000, 1000] m"),
    "below_floor.yaml": ("objects[0].pose", "would reach 50.05 m below the floor"),
    "binary_tag.yaml": ("name", "got a value tagged !!binary"),
    "box_1e-300.yaml": ("objects[0].shape.size[1]", "expected a size from 0.0001 to 100 m"),
    "box_1e300.yaml": ("objects[0].shape.size[0]", "expected a size from 0.0001 to 100 m"),
    "custom_tag.yaml": ("objects[0].pose", "got a value tagged !pose"),
    "empty_agents.yaml": ("tasks[0].agents", "an empty mapping; expected some of its keys (type, count)"),
    "empty_start.yaml": ("start", "an empty mapping; expected some of its keys (base, left, right)"),
    "grasp_100m.yaml": ("objects[0].grasps[0].pose", "the grasp is 99.95 m from the surface of 'ball'"),
    "huge_int.json": ("start.base[0]", "got an integer of 5000 digits"),
    "huge_int.yaml": ("objects[0].pose[0]", "got an integer of 5000 digits"),
    "huge_int_key.yaml": ("an integer of 5000 digits (at most 4300)", "unknown key"),
    "mesh_dotdot.yaml": ("objects[0].shape.path", "/etc/passwd is outside the problem's folder"),
    "mesh_empty.yaml": ("objects[0].shape.path", "not a readable mesh"),
    "mesh_garbage.yaml": ("objects[0].shape.path", "not a readable mesh"),
    "mesh_is_yaml.yaml": ("objects[0].shape.path", "not a readable mesh"),
    "mesh_no_triangles.yaml": ("objects[0].shape.path", "not a readable mesh"),
    "mesh_passwd.yaml": ("objects[0].shape.path", "/etc/passwd is outside the problem's folder"),
    "mesh_proc.yaml": ("objects[0].shape.path", "is outside the problem's folder"),
    "mesh_wrong_type.yaml": (
        "objects[0].shape.path",
        "not a supported mesh type; supported: .obj, .stl, .dae",
    ),
    "pose_1e308.yaml": ("objects[0].pose", "x = 1e+308 m is outside [-1000, 1000] m"),
    "python_tag.yaml": ("description", "got a value tagged !!python/object/apply:os.system"),
    "robot_missing.yaml": ("robot", "agents file not found: "),
    "robot_without_extension.yaml": ("robot", "'rob/agents' is a path but not of an agents YAML file"),
    "set_tag.yaml": ("start", "got a value tagged !!set"),
    "yaw_10.yaml": ("tasks[0].base_post[0]", "yaw = 10 rad is outside"),
}


def test_the_corpus_is_complete() -> None:
    """Every problem file of the corpus has its expected error, and every expectation its file."""
    files = {p.name for p in CORPUS.iterdir() if p.suffix in (".yaml", ".json")}
    assert files == set(EXPECTED)


@pytest.mark.parametrize("command", ["check", "solve"])
@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_hostile_file_is_one_error_line(name: str, command: str, tmp_path: Path) -> None:
    """`check` and `solve` on each corpus file exit 2 with one line naming the file, the field and the fault."""
    field, words = EXPECTED[name]
    path = CORPUS / name
    args = [command, str(path)] + (
        ["--no-viz", "--out", str(tmp_path), "--time-limit", "1"] * (command == "solve")
    )
    result = CliRunner().invoke(app, args)
    assert isinstance(result.exception, SystemExit), result.exception
    assert result.exit_code == 2, result.output
    where = f"{path}: {field}: " if field else f"{path}: "
    assert result.output.startswith(f"error: {where}"), result.output
    assert words in result.output
    assert len(result.output.strip().splitlines()) == 1


def test_mesh_link_out_of_the_folder_is_refused(tmp_path: Path) -> None:
    """A mesh that is a link from the problem's folder to a mesh outside it is refused; naming its folder admits it."""
    outside, inside = tmp_path / "elsewhere", tmp_path / "problem"
    outside.mkdir(), inside.mkdir()
    (outside / "crate.obj").write_bytes((scenario_path("attach_board").parent / "crate.obj").read_bytes())
    (inside / "crate.obj").symlink_to(outside / "crate.obj")
    raw = copy.deepcopy(BOARD)
    raw["scene"]["obstacles"][0]["shape"] = {"type": "mesh", "path": "crate.obj"}
    path = inside / "p.yaml"
    path.write_text(yaml.safe_dump(raw))
    with pytest.raises(ProblemError) as info:
        load_problem(path)
    assert info.value.field == "scene.obstacles[0].shape.path"
    assert "is outside the problem's folder" in str(info.value)
    assert isinstance(load_problem(path, mesh_dirs=[outside]).scene.obstacles[0].shape, Mesh)
    result = CliRunner().invoke(app, ["check", "--no-robot", "--mesh-dir", str(outside), str(path)])
    assert result.exit_code == 0, result.output
    raw["mesh_dirs"] = ["../elsewhere"]
    path.write_text(yaml.safe_dump(raw))
    assert isinstance(load_problem(path).scene.obstacles[0].shape, Mesh)


def test_replay_draws_no_mesh_that_is_not_a_regular_mesh_file(tmp_path: Path) -> None:
    """The replay's mesh drawing leaves out a device, a FIFO and an unsupported type (meshes of a problem were checked at loading)."""
    from bmmplan.viz.shapes import shape_drawable

    os.mkfifo(tmp_path / "fifo.obj")
    for path in ("/dev/zero", str(tmp_path / "fifo.obj"), "/etc/passwd"):
        assert shape_drawable(Mesh(path)) is None
    assert shape_drawable(Mesh(str(scenario_path("attach_board").parent / "crate.obj"))) is not None


def test_check_takes_a_scenario_name() -> None:
    """`check attach_board` checks the built-in scenario, as `solve attach_board` solves it."""
    result = CliRunner().invoke(app, ["check", "attach_board"])
    assert result.exit_code == 0, result.output
    assert "4 tasks, 3 relations, 2 windows" in result.output


def test_robot_file_errors_name_the_problem_file(tmp_path: Path) -> None:
    """A broken agents file fails `check` with the problem file, `robot` and the agents file in the message."""
    (tmp_path / "rob.yaml").write_text("name: !!binary aGk=\n")
    raw = copy.deepcopy(BOARD) | {"robot": "rob.yaml"}
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(raw))
    result = CliRunner().invoke(app, ["check", str(path)])
    assert result.exit_code == 2
    assert result.output.startswith(f"error: {path}: robot: cannot load robot {tmp_path / 'rob.yaml'}: ")
    assert f"{tmp_path / 'rob.yaml'}: name: " in result.output


def test_agents_and_solution_files_are_read_with_the_same_bounds(tmp_path: Path) -> None:
    """An agents file or a solution file that is a device, a FIFO or too large is an error of its own kind."""
    os.mkfifo(tmp_path / "fifo")
    big = tmp_path / "big.yaml"
    big.write_text("# " + "x" * PROBLEM_LIMIT + "\n")
    for path in (Path("/dev/zero"), tmp_path / "fifo", big, tmp_path / ("x" * 300 + ".yaml")):
        with pytest.raises(RobotError):
            Robot.load(path)
    for path in (Path("/dev/zero"), tmp_path / "fifo", tmp_path / ("x" * 300 + ".json")):
        with pytest.raises(SolutionFileError):
            read_solution(path)
    agents = yaml.safe_load((resources.files("bmmplan.robot") / "data" / "bmm17.yaml").read_text())
    for urdf in ("/dev/zero", "x" * 300 + ".urdf"):
        (tmp_path / "agents.yaml").write_text(yaml.safe_dump(agents | {"urdf": urdf}))
        with pytest.raises(RobotError) as robot_info:
            Robot.load(tmp_path / "agents.yaml")
        assert robot_info.value.field == "urdf"
    huge = tmp_path / "solution.json"
    huge.write_text('{"format": ' + "9" * 5000 + "}")
    with pytest.raises(SolutionFileError) as info:
        read_solution(huge)
    assert info.value.field == "format" and "an integer of 5000 digits" in str(info.value)


def test_repeated_poses_are_kept_once() -> None:
    """20,000 copies of one post pose load as one pose (a pose set holds each pose once)."""
    raw = copy.deepcopy(BOARD)
    raw["tasks"][0]["post"] = [raw["tasks"][0]["post"][0]] * 20_000
    from bmmplan.problem import problem_from_dict

    problem = problem_from_dict(raw, "many.yaml", base_dir=scenario_path("attach_board").parent)
    assert len(problem.network.tasks[0].post) == 1


def test_spatial_check_stops_at_the_deadline(robot: Robot) -> None:
    """A spatial check whose deadline has passed tries no grasp or pose: it is timed out, not pruned."""
    from bmmplan.search import TwoLayerSearch

    problem = load_problem(scenario_path("attach_board"))
    search = TwoLayerSearch(problem, robot)
    checker = search.parts.tree_spatial
    assert isinstance(checker, SpatialChecker)
    task, agent_set = problem.network.tasks[0], robot.agent_sets[2]
    outcome = checker.check(task, agent_set, search.parts.start, deadline=time.perf_counter() - 1.0)
    assert outcome.timed_out and not outcome.ok
    assert checker.stats.numeric_calls == 0 and checker.stats.closed_form_calls == 0
    assert checker.check(task, agent_set, search.parts.start).timed_out is False


# --------------------------------------------------------------------------- subprocesses under limits


@dataclass(frozen=True)
class Run:
    """A finished CLI subprocess."""

    code: int
    stderr: str
    max_rss_bytes: int
    cpu_s: float


def run_cli(*args: str) -> Run:
    """The CLI as a subprocess under a 1 GiB address-space limit and a CPU-time limit.

    The wall-clock timeout is generous: it only catches hangs.
    """

    peak_file = Path(tempfile.mkdtemp()) / "peak_kb"
    env = os.environ | {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "COLUMNS": "200"}
    env["PEAK_FILE"] = str(peak_file)
    proc = subprocess.Popen([*LIMITED_CLI, *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    timer = threading.Timer(HANG_TIMEOUT, proc.kill)
    timer.start()
    try:
        assert proc.stderr is not None
        stderr = proc.stderr.read().decode(errors="replace")
        _, status, usage = os.wait4(proc.pid, 0)
    finally:
        timer.cancel()
    proc.returncode = os.waitstatus_to_exitcode(status)
    peak = int(peak_file.read_text()) * 1024 if peak_file.is_file() else MEMORY_LIMIT  # no report: a failure
    shutil.rmtree(peak_file.parent, ignore_errors=True)
    return Run(proc.returncode, stderr, peak, usage.ru_utime + usage.ru_stime)


def assert_clean(run: Run, codes: tuple[int, ...] = (2,)) -> None:
    """Exit code among ``codes``, no traceback, under the memory limit."""
    assert run.code in codes, run.stderr[-2000:]
    assert "Traceback" not in run.stderr, run.stderr[-2000:]
    assert run.max_rss_bytes < MEMORY_LIMIT


@pytest.fixture(scope="module")
def special(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Files that are not regular, too large or badly named, made here rather than stored."""
    root = tmp_path_factory.mktemp("special")
    os.mkfifo(root / "fifo.yaml")
    (root / "zero.yaml").symlink_to("/dev/zero")
    (root / "folder.yaml").mkdir()
    obstacle = (
        "    - {name: o%d, shape: {type: box, size: [0.1, 0.1, 0.1]}, pose: [9.0, 9.0, 1.0, 0, 0, 0]}\n"
    )
    text = scenario_path("attach_board").read_text()
    many = "".join(obstacle % i for i in range(12_000))  # about 1.1 MB, over the 1 MB limit
    (root / "obstacles.yaml").write_text(text.replace("  obstacles:\n", "  obstacles:\n" + many, 1))
    (root / "long_string.yaml").write_text("description: " + "x" * 2 * PROBLEM_LIMIT + "\n" + text)
    return {
        "fifo": root / "fifo.yaml",
        "dev_zero": root / "zero.yaml",
        "folder": root / "folder.yaml",
        "obstacles": root / "obstacles.yaml",
        "long_string": root / "long_string.yaml",
        "long_name": root / ("x" * 300 + ".yaml"),
        "alias_bomb": CORPUS / "alias_bomb.yaml",
    }


SPECIAL_ERRORS = {
    "fifo": "not a regular file",
    "dev_zero": "not a regular file",
    "folder": "is a directory",
    "obstacles": "more than the limit of 1 MB; set BMMPLAN_MAX_FILE_MB to raise it",
    "long_string": "more than the limit of 1 MB",
    "long_name": "File name too long",
    "alias_bomb": "more than 1,000,000 values",
}


@pytest.mark.parametrize("kind", sorted(SPECIAL_ERRORS))
def test_special_files_fail_fast_in_check_and_validate(kind: str, special: dict[str, Path]) -> None:
    """A FIFO, /dev/zero, a folder, a file over the limit, a too-long name or an alias bomb: exit 2 at once."""
    run = run_cli("check", str(special[kind]))
    assert_clean(run)
    assert SPECIAL_ERRORS[kind] in run.stderr
    if kind in ("fifo", "dev_zero", "long_name"):
        assert_clean(run_cli("validate", str(special[kind])))


def test_solve_keeps_its_time_limit_with_thousands_of_post_poses(tmp_path: Path) -> None:
    """2,000 distinct unreachable post poses and --time-limit 1: solve ends without a plan (exit 1), cleanly."""
    raw = copy.deepcopy(BOARD)
    first = raw["tasks"][0]["post"][0]
    raw["tasks"][0]["post"] = [[first[0], first[1], 3.0 + 1e-4 * i, *first[3:]] for i in range(2000)]
    path = tmp_path / "many.yaml"
    path.write_text(yaml.safe_dump(raw))
    run = run_cli("solve", str(path), "--time-limit", "1", "--no-viz", "--out", str(tmp_path / "out"))
    assert_clean(run, (1,))


# --------------------------------------------------------------------------- mutations of a valid problem

HUGE = "HUGE_INTEGER"  # replaced in the file's text by an integer of 5000 digits
Key = tuple[str | int, ...]

values = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 1e-300, -1.0, 0, -7, HUGE]),
    st.sampled_from([None, True, "", "x" * 100, [], {}, [1.0] * 7, {"type": "box"}]),
    st.floats(-1e3, 1e3),
)


def keys(node: Any, prefix: Key = ()) -> list[Key]:
    """Every path to a value inside the data (the root excluded)."""
    out: list[Key] = []
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for key, child in items:
        out.append((*prefix, key))
        out += keys(child, (*prefix, key))
    return out


@st.composite
def mutated(draw: st.DrawFn) -> dict[str, Any]:
    """The attach_board data after one to three edits: delete a key, swap a value, add an unknown key."""
    raw = copy.deepcopy(BOARD)
    for _ in range(draw(st.integers(1, 3))):
        where = keys(raw)
        if not where:
            break
        path = draw(st.sampled_from(where))
        box = raw
        for part in path[:-1]:
            box = box[part]
        op = draw(st.sampled_from(["replace", "delete", "unknown_key"]))
        if op == "replace":
            box[path[-1]] = draw(values)
        elif op == "delete":
            del box[path[-1]]
        elif isinstance(box, dict):
            box[draw(st.sampled_from(["extra", "typo_key", "graps"]))] = draw(values)
    return raw


def write(raw: dict[str, Any], path: Path) -> Path:
    """The data as YAML, with the huge-integer marker written out as digits."""
    path.write_text(yaml.safe_dump(raw).replace(HUGE, "9" * 5000))
    return path


@settings(
    max_examples=5,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(raw=mutated())
def test_mutated_problem_never_crashes_check_or_solve(raw: dict[str, Any], tmp_path: Path) -> None:
    """check and solve (--time-limit 1) on a mutated attach_board exit 0, 1 or 2, no traceback, under 1 GiB."""
    path = write(raw, tmp_path / "mutated.yaml")
    check = run_cli("check", str(path))
    assert_clean(check, (0, 2))
    solve = run_cli("solve", str(path), "--time-limit", "1", "--no-viz", "--out", str(tmp_path / "out"))
    assert_clean(solve, (0, 1, 2))
    assert (check.code == 2) == (solve.code == 2)  # solve refuses exactly what check refuses


def test_the_documented_limits_are_those_of_the_code() -> None:
    """docs/problem-format.md states the size, value, coordinate, size-range, grasp and floor limits the code uses."""
    from bmmplan import reading
    from bmmplan.problem import placement, schema

    doc = (Path(__file__).parents[1] / "docs" / "problem-format.md").read_text()
    stated = [
        f"at most **{reading.PROBLEM_LIMIT // reading.MB} MB**",
        f"meshes {reading.MESH_LIMIT // reading.MB} MB, solution files {reading.SOLUTION_LIMIT // reading.MB} MB",
        reading.LIMIT_ENV,
        f"at most {reading.MAX_YAML_VALUES:,} values",
        f"at most {schema.MAX_ITEMS:,} obstacles",
        f"at most {schema.MAX_POSES:,} poses per pose set",
        f"within ±{schema.MAX_COORDINATE:g} m",
        "within ±2π rad",
        f"from {schema.MIN_SIZE * 1000:g} mm to {schema.MAX_SIZE:g} m",
        f"within {placement.MAX_GRASP_DISTANCE:g} m of its object's surface",
        f"more than {placement.FLOOR_TOLERANCE * 100:g} cm below the floor",
    ]
    assert 2 * math.pi == schema.MAX_ANGLE
    for text in stated:
        assert text in doc, text


@pytest.mark.parametrize("padding", [0, 70_000])
def test_both_yaml_parsers_are_strict(padding: int) -> None:
    """Short texts (pure-Python parser) and long ones (libyaml) reject the same things the same way."""
    from bmmplan.reading import FAST_YAML_FROM, RejectedValue, parse_yaml

    pad = "# " + "x" * padding + "\n"
    assert (len(pad) >= FAST_YAML_FROM) == (padding > 0)
    data = parse_yaml(
        pad + "a: !!binary aGk=\nb: " + "7" * 5000 + "\nc: 2001-12-14\nd: 1e-3\n", "t.yaml", ProblemError
    )
    assert isinstance(data["a"], RejectedValue) and isinstance(data["b"], RejectedValue)
    assert (data["c"], data["d"]) == ("2001-12-14", 0.001)
    with pytest.raises(ProblemError, match="duplicate key 'a'"):
        parse_yaml(pad + "a: 1\na: 2\n", "t.yaml", ProblemError)
