"""TOPP-RA is imported without matplotlib, and matplotlib stays whole for whoever needs it later."""

from __future__ import annotations

import subprocess
import sys
import textwrap

# a fresh interpreter: the test process may have imported matplotlib already
_SCRIPT = textwrap.dedent(
    """
    import sys
    import numpy as np
    from bmmplan.motion.toppra_loader import load_toppra
    from bmmplan.motion.timing import time_parameterize
    from bmmplan.robot.robot import Robot

    toppra = load_toppra()
    assert "matplotlib" not in sys.modules and "matplotlib.pyplot" not in sys.modules
    robot = Robot.builtin()
    path = np.repeat(robot.home[None, :], 3, axis=0)
    path[1, 3] += 0.3
    path[2, 3:5] += 0.6
    timed = time_parameterize(robot, path)
    assert timed.method.value == "toppra" and "matplotlib" not in sys.modules
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    assert type(plt).__name__ == "module" and callable(plt.figure)
    import toppra.algorithm.algorithm as algorithm

    assert algorithm.plt.figure is plt.figure  # TOPP-RA's stand-in reaches the real pyplot
    print("ok")
    """
)


def test_toppra_loads_without_matplotlib_and_matplotlib_stays_usable() -> None:
    """load_toppra imports TOPP-RA (and times a path) with matplotlib unloaded; a later import of
    matplotlib.pyplot gets the real module, and TOPP-RA's own reference reaches it."""
    done = subprocess.run([sys.executable, "-c", _SCRIPT], capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip().endswith("ok")
