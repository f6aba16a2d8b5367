"""The package's import graph, read from the source: no cycles, and layers that only point down.

Every import counts, at module level, inside functions and under ``TYPE_CHECKING``
alike: a function-local import hides a dependency from a reader but not from
this test. The rules are data (:data:`LAYERS`, :data:`ONLY`, :data:`NEVER`); a
new module joins the layer of its top-level name under ``bmmplan``.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator, Mapping
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = "bmmplan"

# The layers, lowest first. A module may import its own layer and those below it,
# never one above. ``bmmplan`` stands for the package's ``__init__`` (the public API).
LAYERS: tuple[tuple[str, ...], ...] = (
    (
        "errors",
        "geometry",
        "reading",
    ),  # the exception tree, poses and small array types, bounded file reading
    ("robot",),  # the robot model: kinematics, IK, collision, capability maps
    ("problem", "scenarios"),  # the task network, windows and scene; the built-in problem files
    ("paths",),  # following a prescribed path with IK, straight lines, path results
    ("world",),  # the world as tasks change it; the key-frame records assignment hands motion
    ("assignment",),  # who does each task, and whether they can (spatial checks)
    ("motion",),  # how: trajectories for a window's key frames
    (
        "plan",
        "parallel",
        "solution",
        "search",
        "backjump",
        "search_setup",
        "search_result",
        "api",
    ),  # the two-layer search
    ("validation",),  # the independent check of a plan file
    ("viz",),  # views of a solution
    ("bench", PACKAGE),  # benchmark runs; the public API
    ("cli",),  # the command line: the only layer that prints
)

# Layers that may import only these, wherever they stand in LAYERS.
ONLY: Mapping[str, frozenset[str]] = {
    # a plan is checked against the problem and the robot alone, never with the
    # planner's own code (it would share the planner's mistakes)
    "validation": frozenset({"errors", "geometry", "reading", "robot", "problem", "scenarios"}),
}

# Imports that are ruled out although LAYERS would allow them.
NEVER: frozenset[tuple[str, str]] = frozenset(
    {
        # views draw a finished solution; they never run a search
        ("viz", "search"),
        ("viz", "search_setup"),
        ("viz", "api"),
        # motion plans from plain key-frame records and imports nothing from assignment
        ("motion", "assignment"),
    }
)


def modules(src: Path, package: str) -> dict[str, Path]:
    """Every module of ``package`` under ``src``, by dotted name (a package by its ``__init__``)."""
    found = {}
    for path in sorted((src / package).rglob("*.py")):
        parts = path.relative_to(src).with_suffix("").parts
        found[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return found


def imported_modules(name: str, path: Path, mods: Mapping[str, Path]) -> Iterator[str]:
    """The package's modules that module ``name`` (at ``path``) imports, every ``import``
    statement in it counted. A name resolves to its longest prefix that is a module;
    ``from a import b`` is an import of ``a.b`` where that is a module, else of ``a``.
    The parent packages that Python initialises on the way are not counted."""
    is_package = path.name == "__init__.py"
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative: resolved against the importing module's package
                parts = name.split(".") if is_package else name.split(".")[:-1]
                parts = parts[: len(parts) - node.level + 1]
                base = ".".join([*parts, base] if base else parts)
            names = [f"{base}.{a.name}" if f"{base}.{a.name}" in mods else base for a in node.names]
        else:
            continue
        for target in names:
            while target and target not in mods:
                target = target.rpartition(".")[0]
            if target and target != name:
                yield target


def import_graph(src: Path, package: str) -> dict[str, set[str]]:
    """Module -> the package's modules it imports."""
    mods = modules(src, package)
    return {m: set(imported_modules(m, path, mods)) for m, path in mods.items()}


def layer(module: str) -> str:
    """The layer of a module: its top-level name under the package (the package itself for its ``__init__``)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def rank(name: str) -> int:
    """Position of a layer in :data:`LAYERS`, lowest first."""
    for k, names in enumerate(LAYERS):
        if name in names:
            return k
    raise AssertionError(f"layer {name!r} is not in LAYERS; add it where it belongs")


def broken_rule(importer: str, imported: str) -> str | None:
    """Why ``importer``'s layer must not import ``imported``'s, or None when it may."""
    if importer == imported:
        return None
    if importer in ONLY and imported not in ONLY[importer]:
        return f"{importer} may import only {', '.join(sorted(ONLY[importer]))}"
    if (importer, imported) in NEVER:
        return f"{importer} never imports {imported}"
    if rank(imported) > rank(importer):
        return f"{importer} is below {imported}"
    return None


def violations(graph: Mapping[str, set[str]]) -> list[tuple[str, str, str]]:
    """(importer, imported, the rule broken) for every import that breaks a layer rule."""
    out = []
    for m, targets in sorted(graph.items()):
        for t in sorted(targets):
            why = broken_rule(layer(m), layer(t))
            if why is not None:
                out.append((m, t, why))
    return out


def cycles(graph: Mapping[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    """The import graph of the installed source."""
    return import_graph(SRC, PACKAGE)


def test_no_module_imports_another_that_imports_it_back(graph: dict[str, set[str]]) -> None:
    """No import cycle between modules, however indirect and wherever the import statement stands."""
    assert cycles(graph) == []


def test_every_layer_is_named(graph: dict[str, set[str]]) -> None:
    """Each top-level module or package belongs to a layer of LAYERS (else the rules cannot place it)."""
    for m in graph:
        rank(layer(m))


def test_layers_only_point_down(graph: dict[str, set[str]]) -> None:
    """No module imports a higher layer, or one its layer is barred from."""
    broken = violations(graph)
    assert broken == [], "\n".join(f"{m} imports {t}: {why}" for m, t, why in broken)


def test_motion_and_assignment_are_layered(graph: dict[str, set[str]]) -> None:
    """Neither motion nor assignment imports the other: what both need lives in paths and world."""
    both = {"motion", "assignment"}
    crossing = [(m, t) for m, ts in graph.items() for t in ts if {layer(m), layer(t)} == both]
    assert crossing == []


def test_the_library_never_imports_the_cli(graph: dict[str, set[str]]) -> None:
    """Only the cli package imports the cli package."""
    assert [(m, t) for m, ts in graph.items() for t in ts if layer(t) == "cli" and layer(m) != "cli"] == []


def test_the_checks_catch_planted_violations(tmp_path: Path) -> None:
    """A function-local upward import, a barred import and a cycle in a small package are all found."""
    pkg = tmp_path / "demo"
    for sub in ("robot", "motion", "validation"):
        (pkg / sub).mkdir(parents=True)
        (pkg / sub / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "robot" / "a.py").write_text("def f():\n    from demo.motion import b\n")
    (pkg / "motion" / "b.py").write_text("from demo.robot.a import f\n")
    (pkg / "validation" / "c.py").write_text("from ..motion import b\n")
    g = import_graph(tmp_path, "demo")
    assert cycles(g) == [["demo.motion.b", "demo.robot.a"]]
    assert {(m, t) for m, t, _ in violations(g)} == {
        ("demo.robot.a", "demo.motion.b"),
        ("demo.validation.c", "demo.motion.b"),
    }
