"""Self-contained HTML pages to share: Plotly figures with the plotly.js library inlined
(``include_plotlyjs=True``), so a page opens without a network. Written atomically through
:func:`leglab.safefile.atomic_write`, after the target is checked (nothing is computed for
a path that cannot be written)."""

from __future__ import annotations

import html
import os
from pathlib import Path
from typing import Any

from numpy.typing import ArrayLike

from ..errors import ModelError
from ..linkage.model import Linkage
from ..plot.interactive import foot_path_figure, gait_table, linkage_animation, walk_series_figure, walk_side_view
from ..safefile import atomic_write, check_file_target

__all__ = ["page_html", "linkage_page", "walk_page"]


def page_html(title: str, figures: list[Any], *, note: str = "") -> str:
    """One HTML document holding ``figures`` (plotly.js inlined once, in the first)."""
    parts = [f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{html.escape(title)}</title>"
             "<style>body{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em}</style></head><body>",
             f"<h1>{html.escape(title)}</h1>"]
    if note:
        parts.append(f"<p>{html.escape(note)}</p>")
    for k, fig in enumerate(figures):
        parts.append(fig.to_html(full_html=False, include_plotlyjs=(k == 0), auto_play=False))
    parts.append("<p><small>written by leglab</small></p></body></html>\n")
    return "\n".join(parts)


def linkage_page(model: Linkage, path: str | os.PathLike[str], *, frames: int = 72,
                 params: ArrayLike | None = None) -> Path:
    """A page with the animation over one crank turn, the foot path and the gait table."""
    if not isinstance(model, Linkage):
        raise ModelError(f"linkage_page: expected a linkage, got {type(model).__name__}")
    target = check_file_target(path)
    figs = [linkage_animation(model, frames=frames, params=params), foot_path_figure(model, params=params),
            gait_table(model, params=params)]
    note = model.description or ""
    return atomic_write(target, page_html(f"{model.name}", figs, note=note))


def walk_page(result: Any, path: str | os.PathLike[str], *, walker: Any = None, terrain: Any = None,
              frames: int = 60) -> Path:
    """A page with a walk's side view (animated; every link with ``walker``) and its time
    series; returns the path. What ``WalkResult.to_html`` wrote (this replaces it: a result
    does not import the viewer)."""
    target = check_file_target(path)
    figs = [walk_side_view(result, walker=walker, terrain=terrain, frames=frames), walk_series_figure(result)]
    s = result.summary
    note = f"motor: {result.motor}; ground: {result.ground}; status: {s.get('status', '')} {s.get('detail', '')}".strip()
    return atomic_write(target, page_html(f"{result.walker} on {result.terrain}", figs, note=note))
