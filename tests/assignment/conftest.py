"""Fixtures for the assignment layer: the paper's Fig. 1/2 problem and a spatial check."""

from __future__ import annotations

import numpy as np
import pytest

from bmmplan.assignment.spatial import SpatialSettings
from bmmplan.problem.loading import load_problem
from bmmplan.problem.model import Problem
from bmmplan.robot.robot import Robot
from bmmplan.scenarios import scenario_path
from bmmplan.search_setup import Components, SearchSettings, build_components


@pytest.fixture(scope="module")
def board() -> Problem:
    """attach_board: PickPart, PickTool, HoldPart, AttachPart, the robot 2 m from the table."""
    return load_problem(scenario_path("attach_board"))


@pytest.fixture(scope="module")
def parts(board: Problem, robot: Robot) -> Components:
    """Spatial check and start state (closed-form and numerical IK; no capability map, for speed)."""
    settings = SearchSettings(seed=0, spatial=SpatialSettings(use_capability_map=False))
    return build_components(board, robot, settings)


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded generator."""
    return np.random.default_rng(0)
