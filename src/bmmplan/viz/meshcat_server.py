"""The local meshcat server that :mod:`bmmplan.viz.replay` builds its page with.

meshcat starts its server in a session of its own, so a ``solve`` killed with
SIGKILL (which no ``finally`` sees) would leave it running for good. This module
starts the same server itself, asking the kernel to end it when its parent dies
(Linux's ``PR_SET_PDEATHSIG``; elsewhere the ``finally`` alone ends it).
"""

from __future__ import annotations

import contextlib
import ctypes
import io
import signal
import subprocess
import sys
from collections.abc import Iterator

import meshcat
from meshcat.servers.zmqserver import match_zmq_url

from bmmplan.errors import BmmplanError

_PR_SET_PDEATHSIG = 1
STARTUP_LINES = 50  # the server names its ZMQ address within its first lines


def _die_with_parent() -> None:
    """In the child, before exec: ask for SIGKILL when the parent dies (Linux only)."""
    with contextlib.suppress(OSError, AttributeError):  # no prctl: the caller's cleanup ends it
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)


@contextlib.contextmanager
def local_visualizer() -> Iterator[meshcat.Visualizer]:
    """A meshcat Visualizer on a server subprocess that ends with the block, or with us.

    Raises:
        BmmplanError: the server does not start.
    """
    try:
        proc = subprocess.Popen(
            [sys.executable, "-u", "-m", "meshcat.servers.zmqserver"],
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            start_new_session=True,  # a Ctrl-C in the terminal reaches us, and we end it
            preexec_fn=_die_with_parent,
        )
    except OSError as exc:
        raise BmmplanError(f"cannot start the local meshcat server to build replay.html: {exc}") from None
    try:
        url = _zmq_url(proc)
        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its URL
            vis = meshcat.Visualizer(zmq_url=url)
        try:
            yield vis
        finally:
            vis.window.zmq_socket.close(linger=0)
    finally:
        proc.kill()
        proc.wait(timeout=10)
        if proc.stdout is not None:
            proc.stdout.close()


def _zmq_url(proc: subprocess.Popen[bytes]) -> str:
    assert proc.stdout is not None
    for _ in range(STARTUP_LINES):
        line = proc.stdout.readline().decode("utf-8", "replace").strip()
        url = match_zmq_url(line)
        if url:
            return str(url)
        if not line and proc.poll() is not None:
            break
    raise BmmplanError(
        f"cannot start the local meshcat server to build replay.html: it exited with code {proc.poll()}"
        if proc.poll() is not None
        else "cannot start the local meshcat server to build replay.html: it never gave its address"
    )
