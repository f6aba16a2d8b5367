"""replay.html: a self-contained meshcat animation of the plan."""

from __future__ import annotations

import base64
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import umsgpack
from PIL import Image

from bmmplan.viz import meshcat_server
from bmmplan.viz.replay import ReplaySettings, replay_html
from bmmplan.viz.shapes import path_name, robot_bodies

from .conftest import Solved

EXTERNAL = re.compile(
    r"""(?:src|href)\s*=\s*["']?\s*(?:https?:)?//|fetch\(\s*["'](?:https?:)?//|url\(\s*["']?https?:""", re.I
)


def _commands(page: str) -> list[dict[str, Any]]:
    """The meshcat commands inlined in the page, decoded."""
    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", page)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def test_replay_is_self_contained(views: dict[str, Path]) -> None:
    """The page references no http(s) script or asset: it opens offline."""
    page = views["replay.html"].read_text()
    assert "<script" in page and not EXTERNAL.search(page)
    assert not re.search(r"<script[^>]*\bsrc\s*=", page, re.I)


def test_replay_draws_robot_scene_and_objects(solved: Solved, views: dict[str, Path]) -> None:
    """There is a shape for every robot visual, obstacle and object."""
    paths = {c["path"] for c in _commands(views["replay.html"].read_text()) if c["type"] == "set_object"}
    _, bodies = robot_bodies(solved.robot)
    expected = [f"robot/{b.name}" for b in bodies]
    expected += [f"scene/{path_name(o.name)}" for o in solved.problem.scene.obstacles]
    expected += [f"objects/{path_name(o.name)}" for o in solved.problem.objects]
    for name in expected:
        assert f"/meshcat/bmmplan/{name}/shape" in paths


def test_replay_animates_every_body_over_the_whole_plan(solved: Solved, views: dict[str, Path]) -> None:
    """Each robot body and object has a track from 0 to the plan's end, about 15 frames a second."""
    (anim,) = [c for c in _commands(views["replay.html"].read_text()) if c["type"] == "set_animation"]
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    _, bodies = robot_bodies(solved.robot)
    for name in [f"robot/{b.name}" for b in bodies] + [f"objects/{o.name}" for o in solved.problem.objects]:
        clip = clips[f"/meshcat/bmmplan/{name}"]
        keys = clip["tracks"][0]["keys"]
        assert keys[0]["time"] == 0
        assert keys[-1]["time"] / clip["fps"] == pytest.approx(solved.data["cost_s"], abs=1 / clip["fps"])
        assert clip["fps"] == pytest.approx(15.0)


def test_replay_moves_the_held_object(solved: Solved, views: dict[str, Path]) -> None:
    """An object that is carried has positions that change in its track."""
    (anim,) = [c for c in _commands(views["replay.html"].read_text()) if c["type"] == "set_animation"]
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    for obj in solved.problem.objects:
        track = next(
            t for t in clips[f"/meshcat/bmmplan/objects/{obj.name}"]["tracks"] if t["name"] == ".position"
        )
        positions = np.array([k["value"] for k in track["keys"]])
        assert np.ptp(positions, axis=0).max() > 0.1


def test_replay_closes_the_meshcat_server(solved: Solved, monkeypatch: pytest.MonkeyPatch) -> None:
    """After the page is built the meshcat server subprocess has exited."""
    made: list[subprocess.Popen[bytes]] = []
    real = subprocess.Popen

    def recording(*args: Any, **kwargs: Any) -> subprocess.Popen[bytes]:
        proc = real(*args, **kwargs)
        made.append(proc)
        return proc

    monkeypatch.setattr(meshcat_server.subprocess, "Popen", recording)
    replay_html(solved.data, solved.problem, solved.robot, ReplaySettings(fps=2.0, max_frames=20))
    assert len(made) == 1 and made[0].poll() is not None


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_a_killed_parent_takes_its_meshcat_server_along() -> None:
    """SIGKILL on the process building a page (no cleanup runs) ends its server too."""
    code = (
        "import os, sys, time\n"
        "from bmmplan.viz import meshcat_server\n"
        "real = meshcat_server.subprocess.Popen\n"
        "def tell(*a, **k):\n"
        "    p = real(*a, **k); print(p.pid, flush=True); return p\n"
        "meshcat_server.subprocess.Popen = tell\n"
        "with meshcat_server.local_visualizer():\n"
        "    print('ready', flush=True); time.sleep(60)\n"
    )
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert parent.stdout is not None
    server = int(parent.stdout.readline())
    assert parent.stdout.readline().strip() == "ready"
    os.kill(parent.pid, signal.SIGKILL)
    parent.wait(timeout=10)
    parent.stdout.close()
    # a generous wait: the server notices its parent is gone within a second on an idle
    # machine, and a busy one must not fail the test by slowing that down
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and _alive(server):
        time.sleep(0.05)
    assert not _alive(server)


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as f:
            return f.read().split()[2] != "Z"  # a zombie has ended
    except FileNotFoundError:
        return False


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


def test_replay_renders_in_headless_chromium(views: dict[str, Path], tmp_path: Path) -> None:
    """Headless Chromium draws the robot: the screenshot is not blank and shows the arms' orange joints."""
    browser = _chromium()
    if browser is None:
        if os.environ.get("CI") == "true":
            pytest.fail("CI=true but no Chromium is installed (Debian packages chromium, chromium-driver)")
        pytest.skip("no Chromium installed")
    shot = tmp_path / "replay.png"
    flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--enable-unsafe-swiftshader",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={tmp_path / 'profile'}",
        "--window-size=1024,768",
        "--virtual-time-budget=4000",
    ]
    run = subprocess.run(
        [browser, *flags, f"--screenshot={shot}", views["replay.html"].resolve().as_uri()],
        capture_output=True,
        text=True,
        timeout=180,
        check=False,
    )
    assert shot.is_file(), run.stderr[-2000:]
    pixels = np.asarray(Image.open(shot).convert("RGB"), dtype=float)
    assert pixels.shape[:2] == (768, 1024)
    assert pixels.std() > 10
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    orange = (r > 120) & (r > 1.5 * g) & (g > 1.6 * b)
    assert orange.sum() > 200, "the robot's orange joints are not in the screenshot"
