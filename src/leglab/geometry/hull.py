"""Convex hull and polygon margin in NumPy: the reference implementation (and the oracle of
the compiled :mod:`._kernel`)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .._types import Array

__all__ = ["convex_hull", "polygon_margin"]


def _chain(seq: list[list[float]], tol: float) -> list[list[float]]:
    """One half of Andrew's monotone chain over sorted points: a point is dropped while the
    turn ``(b - a) x (p - a)`` it makes is at most ``tol`` (collinear points are dropped)."""
    out: list[list[float]] = []
    for p in seq:
        while len(out) >= 2:
            (ax, ay), (bx, by) = out[-2], out[-1]
            if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) > tol:
                break
            out.pop()
        out.append(p)
    return out


def convex_hull(points: ArrayLike, *, tol: float = 0.0, rel_tol: float = 0.0) -> Array:
    """Convex hull of planar points, counter-clockwise, without collinear or repeated vertices.

    Andrew's monotone chain: the distinct points are sorted by ``(x, y)``; the hull starts at
    the smallest and a vertex counts where the boundary turns left by more than
    ``tol + rel_tol * extent**2`` (cross product of the two edges; ``extent`` is the points'
    largest coordinate range).

    Parameters
    ----------
    points : (K, 2) points (any shape that reshapes to it)
    tol, rel_tol : the absolute and the relative (to the squared extent) turn below which a
        vertex is dropped as collinear

    Returns
    -------
    (M, 2) the hull's vertices; up to two distinct points come back sorted as they are (a
    point, a segment), and collinear points give the segment's two ends.

    >>> convex_hull([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5], [1, 0]]).tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    """
    p = np.unique(np.asarray(points, float).reshape(-1, 2), axis=0)
    if len(p) <= 2:
        return p
    turn = tol + rel_tol * max(np.ptp(p, axis=0).max(), 1e-300) ** 2
    pts = p.tolist()
    lower, upper = _chain(pts, turn), _chain(pts[::-1], turn)
    hull = lower[:-1] + upper[:-1]
    return np.array(hull if len(hull) >= 2 else [pts[0], pts[-1]], dtype=float)


def polygon_margin(hull: ArrayLike, q: ArrayLike) -> float:
    """Signed distance from the point ``q`` to the boundary of a convex polygon: positive
    inside, negative outside (the static stability margin of a centre of mass over the hull
    of the feet down).

    Parameters
    ----------
    hull : (M, 2) the polygon's vertices, counter-clockwise (as :func:`convex_hull` gives);
        one or two vertices are a point or a segment (``q`` is then outside, at its distance)
    q : (2,) the point

    Returns
    -------
    float, -inf for an empty polygon.

    >>> polygon_margin([[0, 0], [2, 0], [2, 2], [0, 2]], [1.0, 0.5])
    0.5
    """
    h = np.asarray(hull, float).reshape(-1, 2)
    qx, qy = (float(v) for v in np.asarray(q, float).reshape(2))
    if len(h) == 0:
        return float("-inf")
    dmin = np.inf
    inside = len(h) >= 3
    for t in range(len(h)):
        ax, ay = float(h[t, 0]), float(h[t, 1])
        bx, by = float(h[(t + 1) % len(h), 0]), float(h[(t + 1) % len(h), 1])
        ex, ey = bx - ax, by - ay
        L2 = ex * ex + ey * ey
        u = 0.0 if L2 == 0 else min(max(((qx - ax) * ex + (qy - ay) * ey) / L2, 0.0), 1.0)
        dx, dy = qx - (ax + u * ex), qy - (ay + u * ey)
        dmin = min(dmin, float(np.sqrt(dx * dx + dy * dy)))
        if len(h) >= 3 and ex * (qy - ay) - ey * (qx - ax) < 0:
            inside = False
    return float(dmin if inside else -dmin)
