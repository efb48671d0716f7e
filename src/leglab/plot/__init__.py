"""Figures from results, in one room: the report and the viewer both draw from here.

- :mod:`.figures`: Matplotlib figures and animations written to files (``save_figure``,
  ``write_animation``, ``draw_linkage``, ``response``, ...); importing it puts Matplotlib on
  its Agg backend;
- :mod:`.interactive`: Plotly figures (the 'view' extra) that display inline in Jupyter and
  make the viewer's HTML pages (``linkage_animation``, ``walk_side_view``, ...);
- :mod:`.synthesis`: Matplotlib figures of synthesis results (``plot_front``, ``plot_before_after``);
- :mod:`.scene`: the geometry all of them draw (segments and points, NumPy only).

Every name loads its module (and Matplotlib or Plotly) on first use, so ``import leglab.plot``
costs nothing and a notebook using only the Plotly figures keeps its own Matplotlib backend.
Nothing here imports the viewer or the report (both sit above this room).

>>> from leglab import plot
>>> plot.FIGURE_FORMATS
('.png', '.svg', '.pdf')
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .figures import (
        ANIMATION_FORMATS,
        FIGURE_FORMATS,
        animate_chain,
        animate_linkage,
        animate_walk,
        check_figure_path,
        draw_chain,
        draw_linkage,
        foot_over_terrain,
        foot_path,
        response,
        save_figure,
        seed_histograms,
        walk_series,
        write_animation,
    )
    from .interactive import foot_path_figure, gait_table, linkage_animation, walk_series_figure, walk_side_view
    from .synthesis import plot_before_after, plot_front

_FIGURES = ("draw_linkage", "draw_chain", "foot_path", "animate_linkage", "animate_chain", "save_figure", "write_animation",
            "check_figure_path", "FIGURE_FORMATS", "ANIMATION_FORMATS", "response", "foot_over_terrain", "walk_series",
            "animate_walk", "seed_histograms")
_INTERACTIVE = ("linkage_animation", "foot_path_figure", "gait_table", "walk_side_view", "walk_series_figure")
_SYNTHESIS = ("plot_front", "plot_before_after")

_WHERE = {**dict.fromkeys(_FIGURES, "figures"), **dict.fromkeys(_INTERACTIVE, "interactive"),
          **dict.fromkeys(_SYNTHESIS, "synthesis")}

__all__ = ["draw_linkage", "draw_chain", "foot_path", "animate_linkage", "animate_chain", "save_figure", "write_animation",
           "check_figure_path", "FIGURE_FORMATS", "ANIMATION_FORMATS", "response", "foot_over_terrain", "walk_series",
           "animate_walk", "seed_histograms", "linkage_animation", "foot_path_figure", "gait_table", "walk_side_view",
           "walk_series_figure", "plot_front", "plot_before_after"]


def __getattr__(name: str) -> Any:
    """A figure function (or constant) from the module that holds it, loaded on first use."""
    if name in _WHERE:
        value = getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
        globals()[name] = value  # once loaded, a plain attribute (so monkeypatching it works as for a module)
        return value
    raise AttributeError(f"module 'leglab.plot' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
