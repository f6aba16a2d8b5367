"""Random damage to a real solution never crashes the validator: a report, or a SolutionFileError."""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from bmmplan.errors import BmmplanError
from bmmplan.problem.model import Problem
from bmmplan.robot.robot import Robot
from bmmplan.validation import ValidationReport, ValidationSettings, validate

VALUES: list[Any] = [
    None,
    0,
    -1,
    1e9,
    -1e9,
    "x",
    [],
    {},
    [0.0] * 7,
    True,
    0.5,
    [1, 2],
    "left",
    "carry",
    1e-300,
]


def leaf_paths(data: Any, rng: np.random.Generator, path: tuple[Any, ...] = ()) -> Iterator[tuple[Any, ...]]:
    """Paths to keys and items of the data (a few items of long lists), skipping stats and trees."""
    if isinstance(data, dict):
        for key, value in data.items():
            if key not in ("stats", "trees"):
                yield from leaf_paths(value, rng, (*path, key))
    elif isinstance(data, list):
        picks = rng.choice(len(data), 3, replace=False) if len(data) > 30 else range(len(data))
        for i in picks:
            yield from leaf_paths(data[int(i)], rng, (*path, int(i)))
    if path:
        yield path


def damage(data: Any, paths: list[tuple[Any, ...]], rng: np.random.Generator) -> None:
    """Delete or overwrite one to three random fields in place."""
    for _ in range(int(rng.integers(1, 4))):
        path = paths[int(rng.integers(len(paths)))]
        target = data
        try:
            for key in path[:-1]:
                target = target[key]
            if isinstance(target, dict) and rng.random() < 0.3:
                del target[path[-1]]
            else:
                target[path[-1]] = VALUES[int(rng.integers(len(VALUES)))]
        except (KeyError, IndexError, TypeError):
            continue


@pytest.mark.parametrize("seed", [0, 1])
def test_damaged_solutions_give_reports_or_clear_errors(
    solution_text: str, problem: Problem, robot: Robot, seed: int
) -> None:
    """Twenty damaged copies each give a report or raise a BmmplanError, never another exception."""
    rng = np.random.default_rng(seed)
    paths = list(leaf_paths(json.loads(solution_text), rng))
    outcomes = {"report": 0, "error": 0}
    for trial in range(20):
        data = json.loads(solution_text)
        damage(data, paths, rng)
        settings = ValidationSettings(check_collisions=trial % 5 == 0)
        try:
            assert isinstance(validate(data, problem, settings, robot=robot), ValidationReport)
            outcomes["report"] += 1
        except BmmplanError as exc:
            assert str(exc)
            outcomes["error"] += 1
    assert sum(outcomes.values()) == 20
