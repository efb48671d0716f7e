"""Deprecated: the Plotly figures live in :mod:`leglab.plot.interactive` (figures in one room,
used by the viewer and the report). This module re-exports them for one release."""

from __future__ import annotations

import warnings

from ..plot.interactive import foot_path_figure, gait_table, linkage_animation, walk_series_figure, walk_side_view

warnings.warn("leglab.view.figures is deprecated; use leglab.plot.interactive", DeprecationWarning, stacklevel=2)

__all__ = ["linkage_animation", "foot_path_figure", "gait_table", "walk_side_view", "walk_series_figure"]
