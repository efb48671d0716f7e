"""See it move: the browser viewer (viser) and self-contained pages (Plotly).

``serve(model)`` starts the live viewer (:mod:`.server`); :mod:`.pages` writes HTML pages
that open without a network (``walk_page`` for a walk). The Plotly figures they hold, and the
geometry the viewer draws, come from the plotting room (:mod:`leglab.plot.interactive`,
:mod:`leglab.plot.scene`); their names are found here too. Viser or Plotly load only when
first used.
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = ["serve", "Viewer", "linkage_page", "walk_page", "linkage_animation", "foot_path_figure", "gait_table",
           "walk_side_view", "walk_series_figure"]

_WHERE = {"serve": ".server", "Viewer": ".server", "linkage_page": ".pages", "walk_page": ".pages",
          "linkage_animation": "..plot.interactive", "foot_path_figure": "..plot.interactive",
          "gait_table": "..plot.interactive", "walk_side_view": "..plot.interactive",
          "walk_series_figure": "..plot.interactive"}


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        return getattr(importlib.import_module(_WHERE[name], __name__), name)
    raise AttributeError(f"module 'leglab.view' has no attribute {name!r}")
