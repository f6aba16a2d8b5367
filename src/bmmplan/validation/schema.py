"""The shape of ``solution.json`` as the validator reads it (docs/solution-format.md).

Only the keys the checks need are described; others (``stats``, ``trees``, ...)
are ignored. Numbers must be finite.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

FORMAT = "bmmplan-solution/1"

Arm = Literal["left", "right"]
Pose7 = Annotated[list[float], Field(min_length=7, max_length=7)]


class _Model(BaseModel):
    model_config = ConfigDict(extra="ignore", allow_inf_nan=False)


class HeldModel(_Model):
    """An object held during a segment."""

    object: str
    arm: Arm
    holders: Annotated[list[Arm], Field(min_length=1)]
    ee_to_object: Pose7


class SegmentModel(_Model):
    """One motion of the plan."""

    task: str
    kind: Literal["transit", "approach", "lift", "carry", "place", "retreat"]
    agents: str
    window: int
    start: float
    end: float
    held: list[HeldModel]


class EventModel(_Model):
    """A grasp or a release."""

    time: float
    type: Literal["grasp", "release"]
    object: str
    arms: Annotated[list[Arm], Field(min_length=1)]
    pose: Pose7


class ScheduleModel(_Model):
    """When a task runs."""

    task: str
    agents: str
    start: float
    end: float


class ObjectPosesModel(_Model):
    """An object's initial and final world poses."""

    initial: Pose7
    final: Pose7


class TrajectoryModel(_Model):
    """The sampled motion: k times and k rows of one value per joint."""

    times: Annotated[list[float], Field(min_length=1)]
    positions: list[list[float]]
    velocities: list[list[float]]
    accelerations: list[list[float]]


class ProblemRefModel(_Model):
    """Which problem and robot the plan is for."""

    name: str = ""
    source: str = ""
    robot: str = ""


class SolutionModel(_Model):
    """A solved ``solution.json``."""

    format: Literal["bmmplan-solution/1"]
    problem: ProblemRefModel
    status: Literal["solved"]
    cost_s: float
    joint_names: Annotated[list[str], Field(min_length=1)]
    schedule: list[ScheduleModel]
    segments: Annotated[list[SegmentModel], Field(min_length=1)]
    events: list[EventModel]
    objects: dict[str, ObjectPosesModel]
    trajectory: TrajectoryModel
