"""Robustness end to end: random networks and malformed files solve, fail cleanly or are refused; kills leave no torn files."""

from __future__ import annotations

import copy
import csv
import itertools
import json
import os
import resource
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from bmmplan.bench.scaling import WallSettings, wall_network
from bmmplan.cli import app
from bmmplan.errors import ProblemError
from bmmplan.problem.loading import problem_from_dict
from bmmplan.robot.agents import ARMS
from bmmplan.robot.capability import load_or_build
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_path
from bmmplan.search import TwoLayerSearch
from bmmplan.search_result import SearchStatus
from bmmplan.search_setup import SearchSettings
from bmmplan.solution import solution_dict
from bmmplan.validation import validate

BOARD = yaml.safe_load(scenario_path("attach_board").read_text())
BOARD_TEXT = scenario_path("attach_board").read_text()
CLI = [sys.executable, "-c", "from bmmplan.cli import main; main()"]
OUTPUTS = ("solution.json", "trajectory.csv", "tree.html", "schedule.png", "replay.html")
SEARCH_LIMIT = 20.0
FEW = settings(
    max_examples=5,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)


@pytest.fixture(scope="module", autouse=True)
def capability_maps(robot: Robot) -> None:
    """Build (or read) the default capability maps once, so no timed run pays for a build."""
    for arm in ARMS:
        load_or_build(robot, arm)


# --------------------------------------------------------------------------- random valid networks


@st.composite
def board_networks(draw: st.DrawFn) -> dict[str, Any]:
    """A random sub-network of the Fig. 1/2 tasks, objects shifted on the table, extra precedence edges."""
    raw = copy.deepcopy(BOARD)
    names = [t["name"] for t in raw["tasks"]]
    keep = draw(st.lists(st.sampled_from(names), min_size=1, max_size=4, unique=True))
    raw["tasks"] = [t for t in raw["tasks"] if t["name"] in keep]
    if "attach_part" not in keep:  # only a container holds
        for task in raw["tasks"]:
            task.pop("hold", None)
    raw["relations"] = [r for r in raw["relations"] if all(v in keep for k, v in r.items() if k != "type")]
    for a, b in itertools.pairwise(keep):
        related = any({a, b} <= set(r.values()) for r in raw["relations"])
        if not related and draw(st.booleans()):
            raw["relations"].append({"type": "precedence", "before": a, "after": b})
    for obj in raw["objects"]:
        obj["pose"][1] += draw(st.floats(-0.08, 0.08))
    for task in raw["tasks"]:
        if task["name"].startswith("pick"):  # sometimes lifted out of reach: infeasible
            task["post"][0][2] += draw(st.sampled_from([0.0, 0.0, 1.5]))
    return raw


def _search_outcome(raw: dict[str, Any], robot: Robot, seed: int) -> str:
    """Load and search in-process: 'solved' (the plan is valid), 'infeasible' (with a report) or 'rejected'."""
    try:
        problem = problem_from_dict(raw, "<random network>")
    except ProblemError as exc:
        assert str(exc), "a rejection names what is wrong"
        return "rejected"
    search = TwoLayerSearch(problem, robot, SearchSettings(time_limit=SEARCH_LIMIT, seed=seed))
    cpu = time.thread_time()
    result = search.run()
    # CPU time of this thread, which the search runs in, not wall time: the search stops on
    # its wall clock, so it spends at most the limit plus its last step in CPU time, while on a
    # busy machine the wall time of that last step stretches without bound (t_max 8 s: the
    # search's own clock said 11 s at load 6 on 2 cores, using 5 s of CPU)
    assert time.thread_time() - cpu <= 1.1 * SEARCH_LIMIT
    if result.plan is None:
        assert result.status in (SearchStatus.INFEASIBLE, SearchStatus.TIMEOUT)
        assert result.report is not None and result.report.lines()
        return "infeasible"
    report = validate(solution_dict(result, problem, robot, "full", seed), problem, robot=robot)
    assert report.valid, [v.message for v in report.violations]
    return "solved"


@FEW
@given(raw=board_networks(), seed=st.integers(0, 2**16))
def test_random_board_networks_solve_validly_or_fail_cleanly(
    raw: dict[str, Any], seed: int, robot: Robot
) -> None:
    """Random sub-networks of the board scene solve with a valid plan, end with a report, or are refused."""
    outcome = _search_outcome(raw, robot, seed)
    event(outcome)
    assert outcome in ("solved", "infeasible", "rejected")


@pytest.mark.slow
@settings(max_examples=3, deadline=None, derandomize=True, database=None)
@given(
    tasks=st.sampled_from([4, 8]),
    spacing=st.floats(2.0, 4.0),
    jitter=st.floats(0.0, 0.1),
    ordered=st.booleans(),
    seed=st.integers(0, 100),
)
def test_random_wall_networks_solve_validly_or_fail_cleanly(
    tasks: int, spacing: float, jitter: float, ordered: bool, seed: int, robot: Robot
) -> None:
    """Generated wall networks with random parameters always load, and solve validly or end with a report."""
    raw = wall_network(WallSettings(tasks=tasks, spacing=spacing, jitter=jitter, ordered=ordered, seed=seed))
    outcome = _search_outcome(raw, robot, seed)
    event(outcome)
    assert outcome in ("solved", "infeasible")


# --------------------------------------------------------------------------- malformed files


def _paths(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    out: list[tuple[Any, ...]] = []
    for key, child in items:
        out += [(*prefix, key), *_paths(child, (*prefix, key))]
    return out


JUNK = st.sampled_from(
    [None, "", "pick_prat", -1, 0, 1e9, float("nan"), float("inf"), True, [], {}, [1, 2], {"x": 1}]
)


@st.composite
def malformed_texts(draw: st.DrawFn) -> bytes:
    """The board file with one edit: a value dropped or replaced by junk, the text cut, or bytes spliced in."""
    kind = draw(st.sampled_from(["drop", "junk", "cut", "bytes"]))
    if kind in ("cut", "bytes"):
        data = BOARD_TEXT.encode()
        at = draw(st.integers(0, len(data)))
        return data[:at] + (draw(st.binary(min_size=1, max_size=12)) if kind == "bytes" else b"")
    raw = copy.deepcopy(BOARD)
    path = draw(st.sampled_from(_paths(raw)))
    box = raw
    for key in path[:-1]:
        box = box[key]
    if kind == "drop":
        del box[path[-1]]
    else:
        box[path[-1]] = draw(JUNK)
    return yaml.safe_dump(raw).encode()


@settings(max_examples=30, deadline=None, derandomize=True, database=None)
@given(text=malformed_texts())
def test_malformed_files_are_refused_or_handled_without_traceback(text: bytes) -> None:
    """`bmmplan solve` on an edited file exits 2 with one error line, or 0 / 1 as for any problem; no traceback."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "edited.yaml"
        path.write_bytes(text)
        args = ["solve", str(path), "--time-limit", "4", "--no-viz", "--out", str(Path(tmp) / "out")]
        result = CliRunner().invoke(app, args)
        event(f"exit {result.exit_code}")
        assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
        assert result.exit_code in (0, 1, 2) and "Traceback" not in result.output
        if result.exit_code == 2:
            assert result.output.startswith("error:") and len(result.output.strip().splitlines()) <= 3
        elif result.exit_code == 1:
            assert "no plan" in result.output
        else:
            assert validate(Path(tmp) / "out" / "solution.json").valid


# --------------------------------------------------------------------------- real processes


def _solve(args: list[str], timeout: float = 120) -> tuple[subprocess.CompletedProcess[str], float]:
    t0 = time.perf_counter()
    done = subprocess.run([*CLI, "solve", *args], capture_output=True, text=True, timeout=timeout)
    return done, time.perf_counter() - t0


def test_refusals_and_infeasibility_in_a_real_process(tmp_path: Path) -> None:
    """A broken file exits 2 with one line on stderr; an unreachable task exits 1 with why; neither prints a traceback."""
    bad = tmp_path / "bad.yaml"
    bad.write_text(BOARD_TEXT.replace("object: drill", "object: dril", 1))
    done, _ = _solve([str(bad), "--out", str(tmp_path / "a")])
    assert done.returncode == 2 and done.stderr.startswith("error:") and "dril" in done.stderr
    far = copy.deepcopy(BOARD)
    far["tasks"] = [t for t in far["tasks"] if t["name"] == "pick_tool"]
    far["tasks"][0]["post"] = [[9.0, 9.0, 4.0, 0, 0, 0]]
    far["relations"] = []
    (tmp_path / "far.yaml").write_text(yaml.safe_dump(far))
    done, _ = _solve(
        [str(tmp_path / "far.yaml"), "--no-viz", "--out", str(tmp_path / "b"), "--time-limit", "20"]
    )
    assert done.returncode == 1 and "no plan" in done.stdout
    # the pre-check names the task and how far out of reach its pose is
    said = " ".join(done.stdout.split())  # the console wraps long lines
    assert "pick_tool" in said and "above the highest point any arm reaches" in said
    assert "Traceback" not in done.stdout + done.stderr


def _caged() -> dict[str, Any]:
    """The board scene with the robot boxed in: key frames pass IK, no motion leaves the cage."""
    raw = copy.deepcopy(BOARD)
    walls = {"n": ((2.0, 0.05, 2.5), (0, 0.9)), "s": ((2.0, 0.05, 2.5), (0, -0.9))}
    walls |= {"e": ((0.05, 1.8, 2.5), (0.95, 0)), "w": ((0.05, 1.8, 2.5), (-0.95, 0))}
    for name, (size, (x, y)) in walls.items():
        raw["scene"]["obstacles"].append(
            {
                "name": f"cage_{name}",
                "shape": {"type": "box", "size": list(size)},
                "pose": [x, y, 1.25, 0, 0, 0],
            }
        )
    return raw


@pytest.mark.slow
def test_time_limit_is_honoured_by_the_process(tmp_path: Path) -> None:
    """A problem infeasible only in motion: the process ends on its own, having spent in CPU time
    at most 10% over t_max plus what a run with t_max ~0 spends (start-up and outputs)."""
    path = tmp_path / "caged.yaml"
    path.write_text(yaml.safe_dump(_caged()))
    base = [str(path), "--no-viz", "--out", str(tmp_path / "o"), "--time-limit"]
    limit = 8.0
    start_up = _solve_cpu([*base, "0.01"])[1]
    done, cpu = _solve_cpu([*base, str(limit)])
    assert done.returncode == 1 and "no plan" in done.stdout
    # CPU time, not wall time: the search stops on its wall clock, so the process spends at
    # most t_max plus its start-up and last step in CPU time, where on a busy machine the
    # wall time of both stretches without bound (a wall-time bound failed at load 7 on
    # 2 cores). The child is single-threaded so that CPU time cannot outrun wall time; the
    # start-up's CPU time varies by some 20% between runs on a loaded machine, hence 1.5.
    assert cpu <= 1.1 * limit + 1.5 * start_up, (cpu, start_up)


def _solve_cpu(args: list[str]) -> tuple[subprocess.CompletedProcess[str], float]:
    """A single-threaded ``bmmplan solve`` in a real process, and the CPU time it used [s]."""
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run([*CLI, "solve", *args], capture_output=True, text=True, timeout=300, env=env)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return done, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


@pytest.mark.slow
def test_same_seed_same_plan_across_processes(tmp_path: Path) -> None:
    """Two processes with the same seed write the same assignment and the same trajectory."""
    plans = []
    for run in ("a", "b"):
        # the first plan only: a timed improvement would make the final plan depend on the
        # machine's speed (and cost its seconds twice); `--improve-assignments` is tested in-process
        args = ["attach_board", "--seed", "3", "--no-viz", "--improve", "0", "--out", str(tmp_path / run)]
        done, _ = _solve(args)
        assert done.returncode == 0, done.stderr
        plans.append(json.loads((tmp_path / run / "solution.json").read_text()))
    assert plans[0]["assignments"] == plans[1]["assignments"]
    assert plans[0]["trajectory"] == plans[1]["trajectory"]


def _complete(path: Path) -> bool:
    """True when an output file is whole: parseable JSON / CSV, a PNG up to IEND, HTML up to its end tag."""
    data = path.read_bytes()
    if path.suffix == ".json":
        return "format" in json.loads(data)
    if path.suffix == ".csv":
        rows = list(csv.reader(data.decode().splitlines()))
        return data.endswith(b"\n") and len(rows) > 1 and len({len(r) for r in rows}) == 1
    if path.suffix == ".png":
        return data.startswith(b"\x89PNG\r\n\x1a\n") and data.endswith(b"IEND\xaeB`\x82")
    return data.rstrip().lower().endswith(b"</html>")


def _killed_run(out: Path, after: float | None) -> None:
    """Start a solve, SIGKILL it ``after`` seconds in (None: as soon as a temporary file appears)."""
    # its own process group, killed whole: the replay's meshcat server goes with it
    # the first plan only (--improve 0): the improvement writes nothing, it only stretches the run
    proc = subprocess.Popen(
        [*CLI, "solve", "attach_board", "--improve", "0", "--out", str(out)],
        stdout=subprocess.DEVNULL,
        start_new_session=True,
    )
    t0 = time.perf_counter()
    while proc.poll() is None and time.perf_counter() - t0 < 60:
        if (after is not None and time.perf_counter() - t0 >= after) or (
            after is None and out.exists() and any(p.suffix == ".tmp" for p in out.iterdir())
        ):
            os.killpg(proc.pid, signal.SIGKILL)
            break
        time.sleep(0.005)
    proc.wait(timeout=30)


@pytest.mark.slow
def test_a_killed_run_leaves_no_half_written_output(tmp_path: Path) -> None:
    """SIGKILL at random moments (and mid-write): each output file is absent or complete; others are temporaries."""
    t0 = time.perf_counter()
    _killed_run(tmp_path / "whole", after=300)
    whole = time.perf_counter() - t0
    assert all(_complete(tmp_path / "whole" / name) for name in OUTPUTS)
    moments: list[float | None] = [None, *np.random.default_rng(7).uniform(0.3, 1.0, 4) * whole]
    for k, after in enumerate(moments):
        out = tmp_path / f"killed_{k}"
        _killed_run(out, after)
        for path in out.iterdir() if out.exists() else ():
            if path.name in OUTPUTS:
                assert _complete(path), f"{path.name} torn by a kill at {after}"
            else:  # what a kill leaves behind is atomic_write's hidden temporary, never an output name
                assert path.name.startswith(".") and path.suffix == ".tmp", path.name
