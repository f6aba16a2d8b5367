"""TOPP-RA, imported without matplotlib.

``toppra`` imports ``matplotlib.pyplot`` when it is imported
(``toppra.algorithm.algorithm`` and ``toppra.parametrizer``), for plotting helpers
that the planner never calls. matplotlib and pyplot cost about as much CPU as the
rest of TOPP-RA's import (SciPy's interpolation included), and the core loads no
plotting library. :func:`load_toppra` imports ``toppra`` with stand-ins for
``matplotlib`` and ``matplotlib.pyplot`` in ``sys.modules``, each of which imports the
real module when an attribute is first asked of it (so TOPP-RA's plots would still
work), and takes them out again at once: whoever imports matplotlib afterwards
(the views) gets the real one.
"""

from __future__ import annotations

import importlib
import sys
import types

__all__ = ["load_toppra"]

_PLOTTING = ("matplotlib", "matplotlib.pyplot")


class _Deferred(types.ModuleType):
    """Stands in for the module ``name``: imports the real one on first attribute use."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.__spec__ = None  # the import system asks a module in sys.modules for its spec

    def __getattr__(self, attr: str) -> object:
        # called only for what the stand-in does not hold itself
        return getattr(importlib.import_module(self.__name__), attr)


def load_toppra() -> types.ModuleType:
    """The ``toppra`` module, imported (once per process) without importing matplotlib."""
    if "toppra" in sys.modules or any(name in sys.modules for name in _PLOTTING):
        return importlib.import_module("toppra")  # imported already, or matplotlib is loaded anyway
    package, pyplot = _Deferred("matplotlib"), _Deferred("matplotlib.pyplot")
    package.pyplot = pyplot  # type: ignore[attr-defined]  # what `import matplotlib.pyplot as plt` binds
    sys.modules.update({"matplotlib": package, "matplotlib.pyplot": pyplot})
    try:
        return importlib.import_module("toppra")
    finally:
        for name, stand_in in (("matplotlib", package), ("matplotlib.pyplot", pyplot)):
            if sys.modules.get(name) is stand_in:
                del sys.modules[name]
