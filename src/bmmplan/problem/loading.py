"""Problem files (YAML or JSON) to a validated :class:`~bmmplan.problem.model.Problem`.

Validation happens here, once: the file's syntax, its shape through the pydantic
models of :mod:`bmmplan.problem.schema`, then the names that refer to each other
(:mod:`bmmplan.problem.convert`) and the task network
(:func:`bmmplan.problem.network.check_network`). Every failure is a
:class:`~bmmplan.errors.ProblemError` naming the file and the field path.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from bmmplan.errors import ProblemError
from bmmplan.problem.build import build
from bmmplan.problem.model import ObjectSpec, Problem, Relation, TaskSpec
from bmmplan.problem.network import RELATION_FIELDS
from bmmplan.problem.schema import RELATION_TYPES, SHAPE_TYPES, ProblemFile
from bmmplan.reading import PROBLEM_LIMIT, parse_json, parse_yaml, read_text, size_limit
from bmmplan.robot.scene import Box, Cylinder, Mesh, Shape, Sphere

FILE_KINDS = "a problem file (.yaml, .yml or .json)"


def load_problem(path: str | Path, *, mesh_dirs: Sequence[str | Path] = ()) -> Problem:
    """Read and validate a problem file.

    Args:
        path: a ``.yaml``/``.yml`` file, or ``.json`` (read as JSON): a regular
            file of at most :data:`~bmmplan.reading.PROBLEM_LIMIT` bytes (see
            :func:`~bmmplan.reading.size_limit`).
        mesh_dirs: folders (relative to the current directory) that mesh paths
            may lie in besides the file's folder and its ``mesh_dirs``.

    Raises:
        ProblemError: the file is missing, not a regular file, too large,
            unreadable or invalid.
    """
    p = Path(path)
    text = read_text(p, expected=FILE_KINDS, limit=size_limit(PROBLEM_LIMIT), error=ProblemError)
    base_dir = p.resolve().parent
    return load_problem_text(text, str(p), base_dir=base_dir, mesh_dirs=mesh_dirs)


def load_problem_text(
    text: str,
    source: str = "<text>",
    *,
    base_dir: str | Path | None = None,
    mesh_dirs: Sequence[str | Path] = (),
) -> Problem:
    """Validate a problem given as text; JSON when ``source`` ends in ``.json``, YAML otherwise.

    Args:
        text: the file's content.
        source: its name, for messages and the default problem name.
        base_dir: where relative paths (robot, meshes) start; default: the
            current directory.
        mesh_dirs: as for :func:`load_problem`.

    Raises:
        ProblemError: the text is not YAML/JSON or the problem is invalid.
    """
    return problem_from_dict(_parse(text, source), source, base_dir=base_dir, mesh_dirs=mesh_dirs)


def _parse(text: str, source: str) -> dict[str, Any]:
    if not text.strip():
        raise ProblemError("the file is empty; expected a mapping with at least 'tasks'", source=source)
    if source.lower().endswith(".json"):
        raw = parse_json(text, source, ProblemError)
    else:
        raw = parse_yaml(text, source, ProblemError)
    if raw is None:
        raise ProblemError("the file has no content; expected a mapping with at least 'tasks'", source=source)
    if not isinstance(raw, dict):
        kind = "a list" if isinstance(raw, list) else type(raw).__name__
        raise ProblemError(f"expected a mapping (key: value) at the top level, got {kind}", source=source)
    return raw


def problem_from_dict(
    raw: Any, source: str = "", *, base_dir: str | Path | None = None, mesh_dirs: Sequence[str | Path] = ()
) -> Problem:
    """Validate a problem given as plain data (what a YAML or JSON file holds, or :func:`dump` gives).

    ``base_dir`` and ``mesh_dirs`` are as for :func:`load_problem_text`.

    Raises:
        ProblemError: the problem is invalid.
    """
    try:
        spec = ProblemFile.model_validate(raw)
    except ValidationError as exc:
        errors = exc.errors()
        field, message, expected = explain(errors[0])
        more = f" (and {len(errors) - 1} more errors)" if len(errors) > 1 else ""
        raise ProblemError(message + more, source=source, field=field, expected=expected) from None
    return build(spec, source, Path(base_dir) if base_dir is not None else None, mesh_dirs)


def field_path(loc: tuple[int | str, ...]) -> str:
    """A pydantic error location as a field path such as ``tasks[2].post[0]``.

    The tags pydantic adds for tagged unions (``shape.box``, ``relations[1].immediacy``)
    are left out: they are not keys of the file.
    """
    out = ""
    for i, part in enumerate(loc):
        if isinstance(part, int):
            out += f"[{part}]"
            continue
        prev = loc[i - 1] if i else None
        is_shape_tag = prev == "shape" and part in SHAPE_TYPES
        is_relation_tag = i >= 2 and loc[i - 2] == "relations" and isinstance(prev, int)
        if is_shape_tag or (is_relation_tag and part in RELATION_TYPES):
            continue
        out += f".{part}" if out else part
    return out


def _got(value: Any) -> str:
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)} items"
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return str(value).lower()
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


_EXPECTED = {
    "missing": "this required key",
    "float_type": "a number",
    "finite_number": "a finite number",
    "string_type": "a string",
    "string_pattern_mismatch": "a name of letters, digits, '_', '-' or '.'",
    "string_too_short": "a non-empty string",
    "int_type": "an integer",
    "bool_type": "true or false",
    "list_type": "a list",
    "model_type": "a mapping of keys to values",
    "dict_type": "a mapping of keys to values",
    "model_attributes_type": "a mapping of keys to values",
}
_OWN_MESSAGE = {  # errors of the schema's own checks: their message says what was expected
    "empty_mapping": "some of its keys, or the key left out",
    "out_of_range": "a value within the documented range (docs/problem-format.md)",
}


def explain(error: Any) -> tuple[str, str, str]:
    """Field path, message and expectation of one pydantic error (``ValidationError.errors()`` item)."""
    kind, ctx, got = error["type"], error.get("ctx") or {}, _got(error.get("input"))
    field = field_path(tuple(error["loc"]))
    if kind == "unknown_key":
        key = ctx["name"]
        return (f"{field}.{key}" if field else key), error["msg"], "one of the known keys"
    if kind == "missing":
        return field, "required key is missing", _EXPECTED[kind]
    if kind in _EXPECTED:
        return field, f"expected {_EXPECTED[kind]}, got {got}", _EXPECTED[kind]
    if kind in _OWN_MESSAGE:
        return field, str(error["msg"]), _OWN_MESSAGE[kind]
    if kind == "greater_than":
        expected = "a positive number" if ctx["gt"] == 0 else f"a number > {ctx['gt']}"
        return field, f"expected {expected}, got {got}", expected
    if kind == "literal_error":
        return field, f"expected {ctx['expected']}, got {got}", str(ctx["expected"])
    if kind == "too_short":
        expected = f"at least {ctx['min_length']} item(s)"
        return field, f"expected {expected}, got {ctx['actual_length']}", expected
    if kind == "too_long":
        expected = f"at most {ctx['max_length']} item(s)"
        return field, f"expected {expected}, got {ctx.get('actual_length', 'more')}", expected
    if kind in ("union_tag_invalid", "union_tag_not_found"):
        tags = SHAPE_TYPES if field.endswith("shape") else RELATION_TYPES
        known = ", ".join(tags)
        if kind == "union_tag_not_found":
            return f"{field}.type", f"required key is missing; known types: {known}", known
        return f"{field}.type", f"unknown type {ctx['tag']!r}; known types: {known}", known
    return field, str(error["msg"]), ""


def dump(problem: Problem) -> dict[str, Any]:
    """A problem as plain data (dicts, lists, strings, numbers) in the file layout.

    Poses are written as 7 numbers (x y z qx qy qz qw) and paths as the absolute
    paths the problem holds (with their folders in ``mesh_dirs``), so
    ``problem_from_dict(dump(p), p.source)`` equals ``p``.
    """
    shapes = [o.shape for o in problem.scene.obstacles] + [o.shape for o in problem.objects]
    folders = sorted({str(Path(s.path).parent) for s in shapes if isinstance(s, Mesh)})
    start: dict[str, Any] = {"base": list(problem.start.base)}
    for side in ("left", "right"):
        joints = getattr(problem.start, side)
        if joints is not None:
            start[side] = list(joints)
    return {
        "name": problem.name,
        "description": problem.description,
        "robot": problem.robot,
        **({"mesh_dirs": folders} if folders else {}),
        "start": start,
        "defaults": {"lift": problem.lift},
        "scene": {
            "obstacles": [
                {"name": o.name, "shape": _dump_shape(o.shape), "pose": o.pose.as_list()}
                for o in problem.scene.obstacles
            ]
        },
        "objects": [_dump_object(o) for o in problem.objects],
        "tasks": [_dump_task(t) for t in problem.network.tasks],
        "relations": [_dump_relation(r) for r in problem.network.relations],
        "allowed_contacts": sorted(sorted(pair) for pair in problem.scene.allowed_contacts),
    }


def _dump_shape(shape: Shape) -> dict[str, Any]:
    if isinstance(shape, Box):
        return {"type": "box", "size": list(shape.size)}
    if isinstance(shape, Cylinder):
        return {"type": "cylinder", "radius": shape.radius, "length": shape.length}
    if isinstance(shape, Sphere):
        return {"type": "sphere", "radius": shape.radius}
    return {"type": "mesh", "path": shape.path, "scale": list(shape.scale)}


def _dump_object(obj: ObjectSpec) -> dict[str, Any]:
    grasps = []
    for g in obj.grasps:
        grasp: dict[str, Any] = {"name": g.name, "pose": g.object_to_ee.as_list()}
        if g.arm is not None:
            grasp["arm"] = g.arm.value
        grasp["approach"] = {"direction": list(g.approach.direction), "distance": g.approach.distance}
        grasps.append(grasp)
    out: dict[str, Any] = {"name": obj.name, "shape": _dump_shape(obj.shape), "pose": obj.pose.as_list()}
    out["grasps"] = grasps
    if obj.rests_on is not None:
        out["rests_on"] = obj.rests_on
    return out


def _dump_task(task: TaskSpec) -> dict[str, Any]:
    out: dict[str, Any] = {
        "name": task.name,
        "object": task.object,
        "agents": {"type": task.agent_type, "count": task.agent_count},
        "motion": task.motion.value,
    }
    if task.pre:
        out["pre"] = [p.as_list() for p in task.pre]
    if task.post:
        out["post"] = [p.as_list() for p in task.post]
    if task.keyframes:
        out["keyframes"] = [p.as_list() for p in task.keyframes]
    if task.base_post:
        out["base_post"] = [list(b) for b in task.base_post]
    if task.hold:
        out["hold"] = True
    return out


def _dump_relation(rel: Relation) -> dict[str, Any]:
    first, second = RELATION_FIELDS[rel.kind]
    return {"type": rel.kind.value, first: rel.first, second: rel.second}
