"""Planar geometry shared by the rooms that draw, cut and weigh polygons: the convex hull of a
point set and the signed distance of a point to a convex polygon's boundary (the static
stability margin's measure).

Why a room: the cut sheet's part outlines, the viewer's support polygons and the walker's
stability margin all need the same hull; one implementation (:mod:`.hull`, NumPy) and its
compiled twin (:mod:`._kernel`, for numba kernels that call it per sample) are kept here,
tested against each other, so the three cannot drift apart.
"""

from __future__ import annotations

from .hull import convex_hull, polygon_margin

__all__ = ["convex_hull", "polygon_margin"]
