"""bmmplan: task assignment and motion planning for bi-manual mobile manipulators."""

from __future__ import annotations

import logging

from bmmplan.errors import BmmplanError, InfeasibleError, ProblemError, RobotError
from bmmplan.geometry import Pose, parse_pose
from bmmplan.robot.agents import AGENT_SET_ORDER, Agent, AgentSet
from bmmplan.robot.collision import Clearance, CollisionChecker
from bmmplan.robot.robot import JointLimits, Robot
from bmmplan.robot.scene import Attachment, Box, Cylinder, Mesh, Obstacle, Scene, Sphere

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
    "Obstacle",
    "Pose",
    "ProblemError",
    "Robot",
    "RobotError",
    "Scene",
    "Sphere",
    "parse_pose",
]
