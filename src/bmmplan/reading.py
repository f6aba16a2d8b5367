"""Bounded reading and strict parsing of the files bmmplan is given.

Problem files, agents descriptions and solution files are read here and nowhere
else: the path must name a regular file (not a FIFO, device, socket or folder)
of at most a size limit, and no more than that limit is ever read, so
``/dev/zero`` or a huge file fails at once. YAML is read by a strict loader:

- a key appears once per mapping;
- ``1e-3`` is a number (as in YAML 1.2) and dates stay strings;
- values the file's own schema cannot hold are not constructed but left as a
  :class:`RejectedValue` for validation to reject at its field path: a tag
  other than the core ones (``!!binary``, ``!!set``, ``!!python/...``, any
  custom ``!tag``) and an integer literal too long to convert (more than
  Python's 4300 digits; the same in JSON);
- at most :data:`MAX_YAML_VALUES` values once aliases are expanded (an alias
  counts again at each use), so a small file of nested aliases cannot expand
  into millions.

Each reader takes ``error``, the exception class of its file kind (called as
``error(message, source=path)``), so that the caller's messages keep their type.
"""

from __future__ import annotations

import json
import os
import re
import stat
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from bmmplan.errors import BmmplanError

MB = 1_000_000
PROBLEM_LIMIT = 1 * MB
"""Default size limit of problem files and agents descriptions [bytes]."""
SOLUTION_LIMIT = 50 * MB
"""Default size limit of solution files [bytes]."""
MESH_LIMIT = 50 * MB
"""Default size limit of mesh files [bytes]."""
LIMIT_ENV = "BMMPLAN_MAX_FILE_MB"
"""Environment variable that raises every size limit to at least this many MB."""
MAX_YAML_VALUES = 1_000_000
"""The most values (scalars, lists and mappings, aliases counted at each use) a YAML file may hold."""

ErrorFactory = Callable[..., BmmplanError]


@dataclass(frozen=True)
class RejectedValue:
    """A value the strict parsers do not construct; its ``repr`` says what it was.

    Validation rejects it at its field path like any value of the wrong type.
    """

    what: str

    def __repr__(self) -> str:
        return self.what


def size_limit(default: int) -> int:
    """A size limit [bytes]: ``default``, raised by ``BMMPLAN_MAX_FILE_MB`` when that is larger.

    Raises:
        BmmplanError: the variable is set but not a positive number.
    """
    text = os.environ.get(LIMIT_ENV, "").strip()
    if not text:
        return default
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not 0 < value < 1e9:
        raise BmmplanError(f"{LIMIT_ENV}: expected a positive number of megabytes, got {text!r}")
    return max(default, int(value * MB))


def _mb(size: int) -> str:
    return f"{size / MB:.3g} MB"


def regular_file(path: str | Path, *, expected: str, limit: int, error: ErrorFactory) -> os.stat_result:
    """The status of a regular file of at most ``limit`` bytes (symbolic links followed).

    Raises:
        BmmplanError: as ``error``: the file is missing, not a regular file,
            larger than ``limit`` or has an unusable name.
    """
    source = str(path)
    try:
        info = os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        raise error(f"file not found; expected {expected}", source=source) from None
    except OSError as exc:  # a name too long, a loop of links, no permission
        raise error(f"cannot use this path: {exc.strerror}; expected {expected}", source=source) from None
    except ValueError:  # a NUL character in the name
        raise error(
            f"not a usable file name (it holds a NUL character); expected {expected}", source=source
        ) from None
    _check_status(info, source, expected, limit, error)
    return info


def _check_status(info: os.stat_result, source: str, expected: str, limit: int, error: ErrorFactory) -> None:
    if stat.S_ISDIR(info.st_mode):
        raise error(f"is a directory; expected {expected}", source=source)
    if not stat.S_ISREG(info.st_mode):
        raise error(f"not a regular file (a device, FIFO or socket); expected {expected}", source=source)
    if info.st_size > limit:
        raise error(
            f"the file has {_mb(info.st_size)}, more than the limit of {_mb(limit)}; "
            f"set {LIMIT_ENV} to raise it",
            source=source,
        )


def read_text(path: str | Path, *, expected: str, limit: int, error: ErrorFactory) -> str:
    """A regular file's UTF-8 text, reading at most ``limit`` bytes.

    Args:
        path: the file.
        expected: what the file should be, for messages ("a problem file (.yaml or .json)").
        limit: the most bytes the file may hold (see :func:`size_limit`).
        error: the exception class to raise, called as ``error(message, source=path)``.

    Raises:
        BmmplanError: as ``error``: see :func:`regular_file`; or the file
            cannot be read or is not UTF-8.
    """
    source = str(path)
    regular_file(path, expected=expected, limit=limit, error=error)
    try:
        # O_NONBLOCK: a file swapped for a FIFO since the check does not block the open
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
        with os.fdopen(fd, "rb") as f:
            _check_status(os.fstat(f.fileno()), source, expected, limit, error)
            data = f.read(limit + 1)
    except OSError as exc:
        raise error(f"cannot read the file: {exc.strerror}", source=source) from None
    if len(data) > limit:
        raise error(
            f"the file holds more than the limit of {_mb(limit)}; set {LIMIT_ENV} to raise it", source=source
        )
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise error(f"not UTF-8 text; expected {expected}", source=source) from None


# --------------------------------------------------------------------------- YAML

_CORE = "tag:yaml.org,2002:"
_SCALARS = ("null", "bool", "int", "float", "str")
FAST_YAML_FROM = 64_000
"""Texts of this many characters or more are parsed by libyaml (when installed): about
five times faster, with terser syntax messages than the pure-Python parser's."""


class StrictLoader(yaml.SafeLoader):
    """The strict YAML loader (a SafeLoader; see the module docstring)."""


class FastStrictLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """:class:`StrictLoader` on libyaml's parser."""


def _short(tag: str) -> str:
    return "!!" + tag[len(_CORE) :] if tag.startswith(_CORE) else tag


def _mapping(loader: yaml.SafeLoader, node: yaml.MappingNode) -> dict[Any, Any]:
    seen: set[tuple[str, str]] = set()
    for key, _ in node.value:
        ident = (key.tag, str(key.value))
        if key.tag != _CORE + "merge" and ident in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key.value!r}", key.start_mark
            )
        seen.add(ident)
    return loader.construct_mapping(node, deep=True)


def _scalar(kind: str) -> Callable[[yaml.SafeLoader, yaml.Node], Any]:
    construct = yaml.SafeLoader.yaml_constructors[_CORE + kind]

    def build(loader: yaml.SafeLoader, node: yaml.Node) -> Any:
        try:
            return construct(loader, node)
        except (ValueError, KeyError, TypeError):
            text, most = str(node.value), sys.get_int_max_str_digits()
            if kind == "int" and sum(c.isdigit() for c in text) > most:
                return RejectedValue(f"an integer of {len(text)} digits (at most {most})")
            shown = text if len(text) <= 40 else text[:37] + "..."
            return RejectedValue(f"{shown!r} tagged {_short(node.tag)}")

    return build


def _rejected(loader: yaml.SafeLoader, node: yaml.Node) -> RejectedValue:
    return RejectedValue(f"a value tagged {_short(node.tag)} (only plain YAML values are read)")


for _loader in (StrictLoader, FastStrictLoader):
    for _kind in _SCALARS:
        _loader.add_constructor(_CORE + _kind, _scalar(_kind))
    _loader.add_constructor(_CORE + "map", _mapping)
    for _kind in ("binary", "timestamp", "omap", "pairs", "set"):
        _loader.add_constructor(_CORE + _kind, _rejected)
    _loader.add_constructor(None, _rejected)  # any other tag: !!python/..., !custom
    _loader.yaml_implicit_resolvers = {
        first: [(tag, rx) for tag, rx in resolvers if tag != _CORE + "timestamp"]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }
    _loader.add_implicit_resolver(
        _CORE + "float", re.compile(r"^[-+]?(?:\d+\.?\d*|\.\d+)[eE][-+]?\d+$"), list("-+.0123456789")
    )


def parse_yaml(text: str, source: str, error: ErrorFactory) -> Any:
    """YAML text as plain data, through the strict loader.

    Raises:
        BmmplanError: as ``error``: not valid YAML, nested too deeply, or more
            than :data:`MAX_YAML_VALUES` values.
    """
    try:
        loader = FastStrictLoader if len(text) >= FAST_YAML_FROM else StrictLoader  # SafeLoaders both
        raw = yaml.load(text, Loader=loader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        raise error(f"not valid YAML: {where}{exc.problem or exc.context}", source=source) from None
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise error(f"not valid YAML: {problem}", source=source) from None
    except RecursionError:
        raise error("not valid YAML: nested too deeply", source=source) from None
    if _count_exceeds(raw, MAX_YAML_VALUES):
        raise error(
            f"more than {MAX_YAML_VALUES:,} values once aliases are expanded "
            "(each use of an alias counts its values again)",
            source=source,
        )
    return raw


def _count_exceeds(raw: Any, limit: int) -> bool:
    """Whether the data holds more than ``limit`` values (shared and cyclic parts counted at each use)."""
    stack, count = [raw], 0
    while stack:
        value = stack.pop()
        count += 1
        if count > limit:
            return True
        if isinstance(value, dict):
            stack.extend(value.keys())
            stack.extend(value.values())
        elif isinstance(value, list):
            stack.extend(value)
    return False


# --------------------------------------------------------------------------- JSON


def _json_int(text: str) -> int | RejectedValue:
    try:
        return int(text)
    except ValueError:  # more digits than Python converts
        return RejectedValue(f"an integer of {len(text)} digits (at most {sys.get_int_max_str_digits()})")


def parse_json(text: str, source: str, error: ErrorFactory) -> Any:
    """JSON text as plain data; a key appears once per object.

    Raises:
        BmmplanError: as ``error``: not valid JSON, or nested too deeply.
    """
    try:
        return json.loads(text, object_pairs_hook=_unique_pairs, parse_int=_json_int)
    except RecursionError:
        raise error("not valid JSON: nested too deeply", source=source) from None
    except json.JSONDecodeError as exc:
        raise error(
            f"not valid JSON: line {exc.lineno}, column {exc.colno}: {exc.msg}", source=source
        ) from None


def _unique_pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise json.JSONDecodeError(f"duplicate key {key!r}", "", 0)
        out[key] = value
    return out
