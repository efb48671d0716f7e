"""Deprecated: the figures of synthesis results live in :mod:`leglab.plot.synthesis`.

``plot_front`` and ``plot_before_after`` are still found here for one release, with a
:class:`DeprecationWarning`; the plotting module loads only when one of them is asked for
(synthesis sits below the plotting room and does not import it).
"""

from __future__ import annotations

from typing import Any

__all__: list[str] = []


def __getattr__(name: str) -> Any:
    from . import _moved_figure

    return _moved_figure(name, __name__)
