"""What the URDF reader (:mod:`leglab.io.urdf`) and writer (:mod:`leglab.export.urdf`) share:
the import of ``yourdfpy`` (the 'urdf' extra) and the stand-in bound for "no limit".

A private module below both, so that neither imports the other.
"""

from __future__ import annotations

from typing import Any

from ._extras import missing

__all__ = ["yourdfpy", "NO_LIMIT_RAD"]

NO_LIMIT_RAD = 1e6  # a revolute bound no motion reaches: written for a one-sided limit, read back as none


def yourdfpy() -> Any:
    """The ``yourdfpy`` module (with ``lxml``, its XML library, which the reader uses too), or
    leglab's one-line error naming the 'urdf' extra."""
    try:
        import lxml  # noqa: F401  (yourdfpy's XML library, which the reader uses too)
        import yourdfpy as y
    except ImportError as exc:
        raise missing("urdf", "URDF files", exc) from None
    return y
