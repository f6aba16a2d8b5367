"""Fixtures for problem tests: the Fig. 2 example as a file and as plain data."""

from __future__ import annotations

import copy
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml

FIG2 = Path(__file__).resolve().parents[2] / "examples" / "fig2_network.yaml"


@pytest.fixture(scope="session")
def fig2_path() -> Path:
    """The paper's Fig. 2 network, as shipped in examples/."""
    return FIG2


@pytest.fixture(scope="session")
def fig2_data() -> dict[str, Any]:
    """The Fig. 2 file's data, read once (copy it before changing it)."""
    return yaml.safe_load(FIG2.read_text())


@pytest.fixture
def fig2_raw(fig2_data: dict[str, Any]) -> dict[str, Any]:
    """A fresh deep copy of the Fig. 2 file's data, free to change."""
    return copy.deepcopy(fig2_data)


@pytest.fixture
def write_problem(tmp_path: Path) -> Callable[..., Path]:
    """A function that writes plain data as a YAML problem file in a temporary folder."""

    def write(raw: Any, name: str = "problem.yaml") -> Path:
        path = tmp_path / name
        path.write_text(yaml.safe_dump(raw, sort_keys=False))
        return path

    return write
