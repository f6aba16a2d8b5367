"""Shared pieces of the benchmark-harness tests; registers the ``slow`` marker."""

from __future__ import annotations

import pytest


def pytest_configure(config: pytest.Config) -> None:
    """Register ``slow`` (tests that run real searches in subprocesses; deselect with -m 'not slow')."""
    config.addinivalue_line(
        "markers", "slow: runs real searches in subprocesses (deselect with -m 'not slow')"
    )
