"""leglab: kinematics and dynamics of walking-machine leg mechanisms.

Subpackages load on first use (``leglab.walker``, ``leglab.chain``, ...), so a script or the
command line pays only for what it touches. Importing leglab has no side effect: numba's cache
folder is set by the first kernel module imported (:mod:`leglab._numba`).

>>> import leglab
>>> puma = leglab.load("puma560")
>>> puma.n
6
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from .errors import AssemblyError, ConvergenceError, LeglabError, ModelError, UnreachableError

if TYPE_CHECKING:
    from . import chain, drive, export, io, linkage, mobility, plot, report, results, rig, studies, sweep, synthesis, terrain, walker
    from .io import list_models, load, save

__version__ = "0.1.0"

_SUBPACKAGES = ("chain", "linkage", "mobility", "drive", "rig", "synthesis", "sweep", "terrain", "walker", "io", "plot",
                "report", "export", "results", "studies",
                "motion")  # deprecated (leglab.rig, leglab.drive): still reachable, left out of __all__
_FROM_IO = ("load", "save", "list_models")

__all__ = [
    "load",
    "save",
    "list_models",
    "chain",
    "linkage",
    "mobility",
    "drive",
    "rig",
    "synthesis",
    "sweep",
    "terrain",
    "walker",
    "io",
    "plot",
    "report",
    "export",
    "results",
    "studies",
    "LeglabError",
    "ModelError",
    "AssemblyError",
    "UnreachableError",
    "ConvergenceError",
    "__version__",
]


def __getattr__(name: str) -> Any:
    if name in _SUBPACKAGES:
        return importlib.import_module(f".{name}", __name__)
    if name in _FROM_IO:
        return getattr(importlib.import_module(".io", __name__), name)
    raise AttributeError(f"module 'leglab' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
