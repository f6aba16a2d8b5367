"""The built-in scenarios: problem files from the paper's examples."""

from __future__ import annotations

import re
from importlib import resources
from pathlib import Path

import yaml

from bmmplan.errors import ProblemError


def scenario_names() -> tuple[str, ...]:
    """Names of the built-in scenarios, sorted."""
    folder = resources.files("bmmplan.scenarios")
    return tuple(sorted(p.name[: -len(".yaml")] for p in folder.iterdir() if p.name.endswith(".yaml")))


def scenario_path(name: str) -> Path:
    """The file of a built-in scenario.

    Raises:
        ProblemError: no scenario of that name (the message lists them).
    """
    if name not in scenario_names():
        raise ProblemError(
            f"neither a problem file nor a built-in scenario; built-in scenarios: {', '.join(scenario_names())}",
            source=name,
        )
    return Path(str(resources.files("bmmplan.scenarios") / f"{name}.yaml"))


def scenario_description(name: str) -> str:
    """The first sentence of a scenario's description."""
    raw = yaml.safe_load(scenario_path(name).read_text())
    text = " ".join(str(raw.get("description", "")).split())
    first = re.split(r"(?<!Fig)\.\s", text, maxsplit=1)[0]
    return first.rstrip(".") + "." if first else ""
