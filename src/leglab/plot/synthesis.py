"""Figures of synthesis results (Matplotlib, loaded on first use): a Pareto front, and the
foot path before and after with the targets. Drawing only; the results come from
:mod:`leglab.synthesis` (``leglab.synthesis.plot_front`` and ``plot_before_after`` still work for
one release, with a :class:`DeprecationWarning`)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ModelError

__all__ = ["plot_front", "plot_before_after"]

BEFORE, AFTER = "tab:gray", "tab:orange"


def plot_front(front: Any, x: str, y: str, *, ax: Any = None, color: str | None = None, title: str | None = None) -> Any:
    """Scatter of a Pareto front (``result.pareto``) in two of its target columns; returns the axes."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5, 4))
    for c in (x, y):
        if c not in front.columns:
            raise ModelError(f"plot_front: no column {c!r} (columns: {', '.join(front.columns)})")
    d = front.sort_values(x)
    ax.plot(d[x], d[y], "o-", color=color or "C0", ms=4, lw=0.8)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_title(title or f"Pareto front ({len(front)} designs)")
    ax.grid(True, alpha=0.3)
    return ax


def plot_before_after(before: ArrayLike, after: ArrayLike, *, targets: ArrayLike | None = None,
                      reached: ArrayLike | None = None, scale: float = 1000.0, unit: str = "mm", ax: Any = None,
                      title: str = "foot path before and after") -> Any:
    """Foot paths ``(N, 2)`` (m) before (grey, dashed) and after (orange), the targets (black
    crosses, numbered) and where the foot is at each target's matched angle (orange dots), drawn
    in ``unit`` (``scale`` per metre)."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4.5))
    for xy, colour, style, label in ((before, BEFORE, "--", "before"), (after, AFTER, "-", "after")):
        a = np.asarray(xy, float) * scale
        a = np.vstack([a, a[:1]])
        ax.plot(a[:, 0], a[:, 1], style, color=colour, lw=1.5, label=label)
    if targets is not None:
        t = np.asarray(targets, float) * scale
        ax.plot(t[:, 0], t[:, 1], "x", color="black", ms=7, mew=1.5, label="targets")
        for k, (x, y) in enumerate(t):
            ax.annotate(str(k + 1), (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
    if reached is not None:
        r = np.asarray(reached, float) * scale
        ax.plot(r[:, 0], r[:, 1], "o", color=AFTER, ms=4, label="reached")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(f"x ({unit})")
    ax.set_ylabel(f"y ({unit})")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return ax
