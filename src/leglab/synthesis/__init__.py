"""Dimensional synthesis of leg linkages.

- :mod:`.path`: path generation through ordered (and optionally timed) target points, the
  literature's error, every design variable (dimensions, the frame's pose, the crank phase);
- :mod:`.metrics`: optimisation for gait and torque targets (differential evolution, or NSGA-II
  for a Pareto front over any number of targets);
- :mod:`.search`: the search itself (a hard evaluation budget, batched differential evolution
  with restarts, a least-squares stage), shared by both;
- :mod:`.classic`: Freudenstein's function generation and geometric scaling;
- :mod:`.result`: the one result every synthesis returns (:class:`SynthesisResult`, in the
  style of SciPy's ``OptimizeResult``; ``PathResult`` still works for one release, with a
  :class:`DeprecationWarning`).

The figures of synthesis results are in :mod:`leglab.plot.synthesis` (``leglab.synthesis.plot_front``
and ``plot_before_after`` still work for one release, with a :class:`DeprecationWarning`).
"""

from __future__ import annotations

import importlib
import warnings
from typing import Any

from .classic import FourBar, coupler_path, freudenstein, scale
from .metrics import METRICS, optimize
from .path import synthesize_path
from .result import SynthesisResult

__all__ = ["SynthesisResult", "optimize", "METRICS", "FourBar", "freudenstein", "coupler_path", "scale",
           "synthesize_path"]

_MOVED_FIGURES = ("plot_front", "plot_before_after")


def _moved_figure(name: str, module: str) -> Any:
    """A figure function moved to :mod:`leglab.plot.synthesis`, with a deprecation warning
    (loaded only when asked for: synthesis does not import the plotting room)."""
    if name not in _MOVED_FIGURES:
        raise AttributeError(f"module {module!r} has no attribute {name!r}")
    warnings.warn(f"{module}.{name} is deprecated; use leglab.plot.{name}", DeprecationWarning, stacklevel=3)
    return getattr(importlib.import_module("leglab.plot.synthesis"), name)


def __getattr__(name: str) -> Any:
    if name == "PathResult":  # deprecated for one release: the one result type
        warnings.warn("leglab.synthesis.PathResult is deprecated; use leglab.synthesis.SynthesisResult",
                      DeprecationWarning, stacklevel=2)
        return SynthesisResult
    return _moved_figure(name, __name__)
