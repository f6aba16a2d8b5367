"""bmmplan: task assignment and motion planning for bi-manual mobile manipulators."""

from __future__ import annotations

import logging

from bmmplan.api import solve
from bmmplan.errors import BmmplanError, InfeasibleError, ProblemError, RobotError
from bmmplan.geometry import Pose, parse_pose
from bmmplan.motion.bound import PlanBound, lower_bound
from bmmplan.plan import Plan, TaskRecord
from bmmplan.problem import Problem, Window, load_problem, temporal_windows
from bmmplan.robot.agents import AGENT_SET_ORDER, Agent, AgentSet
from bmmplan.robot.collision import Clearance, CollisionChecker
from bmmplan.robot.robot import JointLimits, Robot
from bmmplan.robot.scene import Attachment, Box, Cylinder, Mesh, Obstacle, Scene, Sphere
from bmmplan.scenarios import scenario_names, scenario_path
from bmmplan.search_result import SearchResult, SearchStatus
from bmmplan.search_setup import Mode, SearchSettings
from bmmplan.solution import solution_dict, write_solution

logging.getLogger(__name__).addHandler(logging.NullHandler())

__version__ = "0.1.0"

__all__ = [
    "AGENT_SET_ORDER",
    "Agent",
    "AgentSet",
    "Attachment",
    "BmmplanError",
    "Box",
    "Clearance",
    "CollisionChecker",
    "Cylinder",
    "InfeasibleError",
    "JointLimits",
    "Mesh",
    "Mode",
    "Obstacle",
    "Plan",
    "PlanBound",
    "Pose",
    "Problem",
    "ProblemError",
    "Robot",
    "RobotError",
    "Scene",
    "SearchResult",
    "SearchSettings",
    "SearchStatus",
    "Sphere",
    "TaskRecord",
    "Window",
    "load_problem",
    "lower_bound",
    "parse_pose",
    "scenario_names",
    "scenario_path",
    "solution_dict",
    "solve",
    "temporal_windows",
    "write_solution",
]
