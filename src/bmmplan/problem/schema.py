"""The layout of a problem file, as pydantic models (documented in ``docs/problem-format.md``).

Only the file's shape is checked here: types, counts, signs, finite numbers and
unknown keys. Names that refer to each other are checked by
:mod:`bmmplan.problem.build`, the task network by :mod:`bmmplan.problem.network`.
Every model forbids unknown keys and names the known ones in its error.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    AllowInfNan,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    Strict,
    StrictBool,
    StrictInt,
    StringConstraints,
    model_validator,
)
from pydantic_core import PydanticCustomError

# A non-unit quaternion is normalised when its norm is within this of 1 (rounded
# values such as 0.7071), rejected otherwise.
QUATERNION_TOLERANCE = 1e-2

POSE_HELP = "6 numbers (x y z roll pitch yaw) or 7 (x y z qx qy qz qw)"

# Bounds on what a file may say (documented in docs/problem-format.md).
MAX_COORDINATE = 1000.0
"""The largest |x|, |y|, |z| of any position [m]."""
MAX_ANGLE = 2.0 * math.pi
"""The largest |roll|, |pitch|, |yaw| of a pose or base pose [rad]."""
MIN_SIZE, MAX_SIZE = 1e-4, 100.0
"""The range of box sides, radii and lengths [m] (0.1 mm to 100 m)."""
MIN_SCALE, MAX_SCALE = 1e-6, 1e6
"""The range of mesh scale factors."""
MAX_POSES = 100_000
"""The most poses of one pose set (pre, post, keyframes, base_post)."""
MAX_ITEMS = 10_000
"""The most obstacles, objects, tasks, relations or contact pairs; the most grasps of an object."""

Number = Annotated[float, Strict(), AllowInfNan(False)]
Name = Annotated[str, StringConstraints(pattern=r"^[A-Za-z0-9_.\-]+$")]
Text = Annotated[str, Strict()]


def _within(value: float, bound: float, what: str, unit: str) -> None:
    if abs(value) > bound:
        raise PydanticCustomError(
            "out_of_range",
            "{what} = {value} {unit} is outside [-{bound}, {bound}] {unit}",
            {"what": what, "value": f"{value:.6g}", "unit": unit, "bound": f"{bound:.6g}"},
        )


def _pose_check(values: list[float]) -> list[float]:
    if len(values) not in (6, 7):
        raise PydanticCustomError(
            "pose_length", "expected {help}, got {count}", {"help": POSE_HELP, "count": len(values)}
        )
    for what, value in zip(("x", "y", "z"), values, strict=False):
        _within(value, MAX_COORDINATE, what, "m")
    if len(values) == 6:
        for what, value in zip(("roll", "pitch", "yaw"), values[3:], strict=True):
            _within(value, MAX_ANGLE, what, "rad")
    if len(values) == 7:
        norm = math.sqrt(sum(v * v for v in values[3:]))
        if abs(norm - 1.0) > QUATERNION_TOLERANCE:
            raise PydanticCustomError(
                "quaternion_norm",
                "the quaternion (qx qy qz qw) has norm {norm}; expected a unit quaternion "
                "(norm within {tol} of 1, which is then normalised)",
                {"norm": f"{norm:.4g}", "tol": str(QUATERNION_TOLERANCE)},
            )
    return values


PoseValues = Annotated[
    list[Number],
    AfterValidator(_pose_check),
    Field(json_schema_extra={"minItems": 6, "maxItems": 7, "description": POSE_HELP}),
]


def _range(low: float, high: float, what: str, unit: str) -> Callable[[float], float]:
    def check(value: float) -> float:
        if not low <= value <= high:
            raise PydanticCustomError(
                "out_of_range",
                "expected {what} from {low} to {high}{unit}, got {value}",
                {"what": what, "low": f"{low:g}", "high": f"{high:g}", "unit": unit, "value": f"{value:.6g}"},
            )
        return value

    return check


Size = Annotated[
    Number,
    AfterValidator(_range(MIN_SIZE, MAX_SIZE, "a size", " m")),
    Field(json_schema_extra={"minimum": MIN_SIZE, "maximum": MAX_SIZE}),
]
Scale = Annotated[
    Number,
    AfterValidator(_range(MIN_SCALE, MAX_SCALE, "a scale factor", "")),
    Field(json_schema_extra={"minimum": MIN_SCALE, "maximum": MAX_SCALE}),
]


def _base_check(values: list[float]) -> list[float]:
    _length(3, "3 numbers: x [m], y [m], yaw [rad]")(values)
    _within(values[0], MAX_COORDINATE, "x", "m")
    _within(values[1], MAX_COORDINATE, "y", "m")
    _within(values[2], MAX_ANGLE, "yaw", "rad")
    return values


def _length(count: int, what: str) -> Callable[[list[Any]], list[Any]]:
    def check(values: list[Any]) -> list[Any]:
        if len(values) != count:
            raise PydanticCustomError(
                "length", "expected {what}, got {got}", {"what": what, "got": f"{len(values)} items"}
            )
        return values

    return check


def _items(count: int, description: str) -> dict[str, Any]:
    return {"minItems": count, "maxItems": count, "description": description}


BaseValues = Annotated[
    list[Number],
    AfterValidator(_base_check),
    Field(json_schema_extra=_items(3, "x [m], y [m], yaw [rad]")),
]
SizeValues = Annotated[
    list[Size],
    AfterValidator(_length(3, "3 numbers: x y z [m]")),
    Field(json_schema_extra=_items(3, "full side lengths x y z [m]")),
]
ScaleValues = Annotated[
    list[Scale],
    AfterValidator(_length(3, "3 numbers: x y z scale factors")),
    Field(json_schema_extra=_items(3, "x y z scale factors")),
]
NamePair = Annotated[
    list[Name],
    AfterValidator(_length(2, "a pair of two names")),
    Field(json_schema_extra=_items(2, "two names of bodies allowed to touch")),
]


def _count_check(value: int) -> int:
    if value not in (1, 2):
        raise PydanticCustomError("count", "expected 1 or 2 manipulators, got {value}", {"value": value})
    return value


class FileModel(BaseModel):
    """A file model: frozen, and every unknown key is an error naming the known ones."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    @model_validator(mode="before")
    @classmethod
    def _known_keys(cls, data: Any) -> Any:
        if isinstance(data, dict):
            known = [f.alias or n for n, f in cls.model_fields.items()]
            for key in data:
                if key not in known:
                    close = difflib.get_close_matches(str(key), known, n=1)
                    hint = f"did you mean {close[0]!r}? " if close else ""
                    raise PydanticCustomError(
                        "unknown_key",
                        "unknown key {key}; {hint}known keys: {known}",
                        {"key": repr(str(key)), "name": str(key), "hint": hint, "known": ", ".join(known)},
                    )
        return data


def _not_empty(model: type[FileModel]) -> BeforeValidator:
    """A mapping that may be left out for its default, but not given empty (``agents: {}``)."""

    def check(data: Any) -> Any:
        if isinstance(data, dict) and not data:
            known = ", ".join(f.alias or n for n, f in model.model_fields.items())
            raise PydanticCustomError(
                "empty_mapping",
                "an empty mapping; expected some of its keys ({known}), or the key left out for its default",
                {"known": known},
            )
        return data

    return BeforeValidator(check)


class BoxSpec(FileModel):
    """A box centred on its frame."""

    type: Literal["box"]
    size: SizeValues


class CylinderSpec(FileModel):
    """A cylinder along its frame's z axis, centred on the frame."""

    type: Literal["cylinder"]
    radius: Size = Field(description="[m]")
    length: Size = Field(description="[m], along z")


class SphereSpec(FileModel):
    """A sphere centred on its frame."""

    type: Literal["sphere"]
    radius: Size = Field(description="[m]")


class MeshSpec(FileModel):
    """A triangle mesh file (path relative to the problem file), scaled per axis."""

    type: Literal["mesh"]
    path: Annotated[str, StringConstraints(min_length=1)]
    scale: ScaleValues = Field(default_factory=lambda: [1.0, 1.0, 1.0])


ShapeSpec = Annotated[BoxSpec | CylinderSpec | SphereSpec | MeshSpec, Field(discriminator="type")]
SHAPE_TYPES = ("box", "cylinder", "sphere", "mesh")


class ObstacleSpec(FileModel):
    """A static body of the scene."""

    name: Name
    shape: ShapeSpec
    pose: PoseValues = Field(description="world pose")


def _direction_check(values: list[float]) -> list[float]:
    if len(values) != 3:
        raise PydanticCustomError(
            "length",
            "expected {what}, got {got}",
            {"what": "3 numbers: x y z", "got": f"{len(values)} items"},
        )
    if math.sqrt(sum(v * v for v in values)) < 1e-6:
        raise PydanticCustomError("direction", "expected a direction, got the zero vector", {})
    return values


Direction = Annotated[
    list[Number],
    AfterValidator(_direction_check),
    Field(json_schema_extra=_items(3, "a direction x y z in the end-effector frame (normalised)")),
]
# a straight approach shorter than 1 cm leaves no room between the pre-grasp and the contact zone
ApproachDistance = Annotated[float, Strict(), AllowInfNan(False), Field(ge=0.01, le=0.5)]
LiftDistance = Annotated[float, Strict(), AllowInfNan(False), Field(ge=0.0, le=0.5)]


class ApproachSpec(FileModel):
    """A grasp's straight approach: direction (end-effector frame) and distance [m]."""

    direction: Direction = Field(default_factory=lambda: [0.0, 0.0, 1.0])
    distance: ApproachDistance = Field(0.08, description="length of the straight approach [m]")


class DefaultsSpec(FileModel):
    """Defaults for the whole problem."""

    approach: ApproachSpec = Field(
        default_factory=ApproachSpec, description="every grasp's approach unless it has its own"
    )
    lift: LiftDistance = Field(
        0.05, description="straight lift off a support after a grasp, and descent onto one [m]"
    )


class GraspSpec(FileModel):
    """One way to hold an object: the end-effector pose in the object frame."""

    name: Name
    pose: PoseValues = Field(description="end-effector pose in the object frame")
    arm: Literal["left", "right"] | None = Field(None, description="the only arm that may use it")
    approach: ApproachSpec | None = Field(None, description="default: defaults.approach")


class ObjectFileSpec(FileModel):
    """A movable object."""

    name: Name
    shape: ShapeSpec
    pose: PoseValues = Field(description="initial world pose")
    grasps: list[GraspSpec] = Field(min_length=1, max_length=MAX_ITEMS)
    rests_on: Name | None = Field(
        None, description="another object this one rests on (or in): it moves with it until grasped itself"
    )


class AgentsNeed(FileModel):
    """The agents a task needs."""

    type: Literal["manipulator"] = "manipulator"
    count: Annotated[StrictInt, AfterValidator(_count_check), Field(json_schema_extra={"enum": [1, 2]})] = 1


RpyValues = Annotated[
    list[Number],
    AfterValidator(_length(3, "3 numbers: roll pitch yaw [rad]")),
    Field(json_schema_extra=_items(3, "roll pitch yaw [rad]")),
]


class PostOnSpec(FileModel):
    """Post poses on a support's top: the object resting anywhere on it."""

    support: Name = Field(description="a box obstacle with a level top")
    step: Annotated[float, Strict(), AllowInfNan(False), Field(ge=0.01, le=10.0)] = Field(
        0.1, description="spacing of the poses on the top [m]"
    )
    turns: Annotated[StrictInt, Field(ge=1, le=360)] = Field(
        1, description="headings about the vertical, 2 pi / turns apart"
    )
    orientation: RpyValues | None = Field(
        None, description="roll pitch yaw at rest [rad]; default: the object's initial orientation"
    )


class TaskFileSpec(FileModel):
    """A state transition of one object."""

    name: Name
    object: Name
    agents: Annotated[AgentsNeed, _not_empty(AgentsNeed)] = Field(default_factory=AgentsNeed)
    pre: list[PoseValues] = Field(
        default_factory=list, max_length=MAX_POSES, description="empty: wherever the object is"
    )
    post: Annotated[list[PoseValues], Field(min_length=1, max_length=MAX_POSES)] | None = Field(
        None,
        description="required, unless post_on gives the poses or motion is handover (the planner then picks the pose)",
    )
    post_on: PostOnSpec | None = Field(None, description="more post poses: resting on a support's top")
    motion: Literal["free", "linear", "still", "keyframes", "handover"] = "free"
    keyframes: list[PoseValues] = Field(
        default_factory=list, max_length=MAX_POSES, description="for motion: keyframes"
    )
    base_post: list[BaseValues] = Field(
        default_factory=list,
        max_length=MAX_POSES,
        description="for motion: still, base poses [x, y, yaw] to end in",
    )
    hold: StrictBool = Field(False, description="a container task: hold the object at post")


class PrecedenceSpec(FileModel):
    """``before`` ends before ``after`` starts."""

    type: Literal["precedence"]
    before: Name
    after: Name


class ImmediacySpec(FileModel):
    """``to`` starts as ``from`` ends; the object is handed over."""

    type: Literal["immediacy"]
    from_: Name = Field(alias="from")
    to: Name


class ConcurrenceSpec(FileModel):
    """``container`` spans ``embedded``."""

    type: Literal["concurrence"]
    container: Name
    embedded: Name


RelationSpec = Annotated[PrecedenceSpec | ImmediacySpec | ConcurrenceSpec, Field(discriminator="type")]
RELATION_TYPES = ("precedence", "immediacy", "concurrence")


class StartSpec(FileModel):
    """The robot's start; arms left out start at the robot's home."""

    base: BaseValues = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    left: list[Number] | None = Field(
        None, max_length=100, description="joint values [rad], shoulder to wrist"
    )
    right: list[Number] | None = Field(
        None, max_length=100, description="joint values [rad], shoulder to wrist"
    )


class SceneSpec(FileModel):
    """The static world."""

    obstacles: list[ObstacleSpec] = Field(default_factory=list, max_length=MAX_ITEMS)


class ProblemFile(FileModel):
    """A whole problem file."""

    name: Name | None = Field(None, description="default: the file name without extension")
    description: Text = ""
    robot: Annotated[str, StringConstraints(min_length=1)] = Field(
        "bmm17", description="a built-in robot name or an agents YAML path relative to this file"
    )
    mesh_dirs: list[Annotated[str, StringConstraints(min_length=1)]] = Field(
        default_factory=list,
        max_length=100,
        description="folders (relative to this file) besides its own that mesh paths may lie in",
    )
    start: Annotated[StartSpec, _not_empty(StartSpec)] = Field(default_factory=StartSpec)
    defaults: DefaultsSpec = Field(default_factory=DefaultsSpec)
    scene: Annotated[SceneSpec, _not_empty(SceneSpec)] = Field(default_factory=SceneSpec)
    objects: list[ObjectFileSpec] = Field(default_factory=list, max_length=MAX_ITEMS)
    tasks: list[TaskFileSpec] = Field(min_length=1, max_length=MAX_ITEMS)
    relations: list[RelationSpec] = Field(default_factory=list, max_length=MAX_ITEMS)
    allowed_contacts: list[NamePair] = Field(default_factory=list, max_length=MAX_ITEMS)


def problem_json_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of a problem file."""
    schema = ProblemFile.model_json_schema(by_alias=True)
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "bmmplan problem"
    return schema
