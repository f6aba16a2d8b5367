"""OMPL's console output, routed to a Python logger while a planner runs.

OMPL logs "Random number generation already started" on each re-seed after the
first; the re-seed takes effect all the same, and that message is dropped.
"""

from __future__ import annotations

import contextlib
import logging
import os
import tempfile
from collections.abc import Iterator

import ompl.util as ou

_RESEED_NOTICE = "Random number generation already started"


@contextlib.contextmanager
def ompl_logging_to(target: logging.Logger) -> Iterator[None]:
    """Route OMPL's console output to ``target`` while the block runs."""
    fd, name = tempfile.mkstemp(prefix="bmmplan-ompl-", suffix=".log")
    os.close(fd)
    previous_level = ou.getLogLevel()
    handler = ou.OutputHandlerFile(name)
    ou.useOutputHandler(handler)
    ou.setLogLevel(ou.LogLevel.LOG_DEBUG if target.isEnabledFor(logging.DEBUG) else ou.LogLevel.LOG_WARN)
    try:
        yield
    finally:
        ou.restorePreviousOutputHandler()
        ou.setLogLevel(previous_level)
        del handler
        with open(name, encoding="utf-8", errors="replace") as f:
            text = f.read()
        os.remove(name)
        _forward(text, target)


def _forward(text: str, target: logging.Logger) -> None:
    """Send OMPL's log lines (a message and its indented continuation lines) to ``target``."""
    messages: list[str] = []
    for line in text.splitlines():
        if line.startswith(" ") and messages:
            messages[-1] += " " + line.strip()
        elif line.strip():
            messages.append(line.strip())
    for msg in messages:
        if _RESEED_NOTICE in msg:
            continue
        level = logging.INFO if msg.startswith(("Error", "Warning")) else logging.DEBUG
        target.log(level, "ompl: %s", msg)
