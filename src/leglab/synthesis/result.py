"""The one result of every synthesis, in the style of SciPy's ``OptimizeResult``.

:func:`~leglab.synthesis.optimize` (gait and torque targets), :func:`~leglab.synthesis.synthesize_path`
(a foot path through points) and :func:`~leglab.synthesis.coupler_path` all return a
:class:`SynthesisResult`. The fields common to any optimisation carry SciPy's names (``x``,
``fun``, ``nfev``, ``success``, ``message``), so a reader who knows ``scipy.optimize`` knows
them; the fields only one kind of synthesis fills (the metrics of a gait synthesis, the
matched points of a path) default to empty or ``None``.

The search's own record (:class:`leglab.synthesis.search.SearchResult`) stays apart: it is
in the unit cube the search works in, knows no model, and is read only by the problems that
turn it into this result.

Deprecated for one release (each warns, naming its replacement): ``evaluations`` (use
``nfev``), ``objective`` (``fun``), a path result's ``x[name]`` and ``x.items()`` (the old
``x`` was a dict; use ``design``), and the class name ``PathResult``.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._types import Array, BoolArray
from ..linkage.model import Linkage

__all__ = ["SynthesisResult"]


def _deprecated(old: str, new: str) -> None:
    warnings.warn(f"SynthesisResult.{old} is deprecated; use SynthesisResult.{new}", DeprecationWarning, stacklevel=3)


class _DesignVector(np.ndarray):
    """The design vector ``(D,)``; for one release it also answers the old path result's dict
    access by variable name (``x["AC"]``, ``x.items()``, ...), with a DeprecationWarning
    naming ``design``. Every array operation is the plain array's."""

    _names: tuple[str, ...]

    def __new__(cls, x: Array, names: tuple[str, ...]) -> _DesignVector:
        obj = np.asarray(x, dtype=float).view(cls)
        obj._names = tuple(names)
        return obj

    def __array_finalize__(self, obj: Any) -> None:
        self._names = getattr(obj, "_names", ())

    def __reduce__(self) -> Any:  # pickles (and copies) as the plain array
        return (np.asarray, (np.array(self),))

    def _named(self, old: str) -> dict[str, float]:
        _deprecated(f"x{old}", "design")
        return dict(zip(self._names, (float(v) for v in np.asarray(self)), strict=True))

    def __getitem__(self, key: Any) -> Any:
        if isinstance(key, str):
            return self._named("[name]")[key]
        return super().__getitem__(key)

    def keys(self) -> Any:
        return self._named(".keys()").keys()

    def values(self) -> Any:
        return self._named(".values()").values()

    def items(self) -> Any:
        return self._named(".items()").items()

    def get(self, key: str, default: Any = None) -> Any:
        return self._named(".get()").get(key, default)


@dataclass(frozen=True, eq=False)
class SynthesisResult:
    """The best design a synthesis found, and how it was found.

    Common to every synthesis (SciPy's names):

    - ``x`` ``(D,)``: the design variables of the best design (SI), in the order of ``names``
      (the keys of ``vary``); ``design`` gives them by name;
    - ``fun``: the objective there: for targets, the summed target terms (scale-free, 0 when
      every target is met); for a path, its ``error`` (m^2);
    - ``nfev``: every design evaluated, the starting design included (at most the budget);
    - ``success``: True (a search that finds no feasible design raises ``ConvergenceError``);
    - ``message``: how it ended;
    - ``history``: the best ranking value so far against evaluations, ``[(nfev, best), ...]``;
    - ``model``: the best design as a full linkage (saves to YAML; for a walker, its leg);
    - ``restarts``: differential evolution's restarts (None for NSGA-II).

    A gait and torque synthesis (:func:`~leglab.synthesis.optimize`): ``metrics`` and
    ``start_metrics`` (the best and the starting design's), ``feasible_fraction`` (of the
    designs evaluated) and, for NSGA-II, ``pareto`` (a DataFrame: the varied parameters and
    every target's metric per non-dominated design; ``model`` is the front's compromise).

    A path (:func:`~leglab.synthesis.synthesize_path`): ``error`` (the literature's: sum of
    squared distances, m^2), ``theta`` ``(K,)`` (matched crank angles of the saved model,
    rad), ``targets`` and ``reached`` ``(K, 2)`` (m), ``distance`` ``(K,)``, ``met`` ``(K,)``
    (within ``tolerance``, m), ``sense`` (+1 counter-clockwise); ``rms_distance``.
    """

    x: Array
    fun: float
    nfev: int
    success: bool
    message: str
    history: list[tuple[int, float]]
    model: Linkage
    names: tuple[str, ...] = ()
    restarts: int | None = None
    metrics: dict[str, float] = field(default_factory=dict)
    start_metrics: dict[str, float] = field(default_factory=dict)
    feasible_fraction: float | None = None
    pareto: Any = None
    error: float | None = None
    theta: Array | None = None
    targets: Array | None = None
    reached: Array | None = None
    distance: Array | None = None
    met: BoolArray | None = None
    tolerance: float | None = None
    sense: int | None = None

    def __post_init__(self) -> None:
        x = np.asarray(self.x, dtype=float)
        if x.shape != (len(self.names),):
            raise ValueError(f"SynthesisResult: x has shape {x.shape}, expected ({len(self.names)},), one value per name")
        object.__setattr__(self, "x", _DesignVector(x, self.names))

    @property
    def design(self) -> dict[str, float]:
        """The design variables by name (SI): ``dict(zip(names, x))``."""
        return dict(zip(self.names, (float(v) for v in np.asarray(self.x)), strict=True))

    @property
    def rms_distance(self) -> float | None:
        """Root mean square distance between the targets and the foot (m); None without targets."""
        return None if self.distance is None else float(np.sqrt(np.mean(self.distance**2)))

    @property
    def evaluations(self) -> int:
        """Deprecated: :attr:`nfev`."""
        _deprecated("evaluations", "nfev")
        return self.nfev

    @property
    def objective(self) -> float:
        """Deprecated: :attr:`fun`."""
        _deprecated("objective", "fun")
        return self.fun
