"""Compiled (numba) twins of :mod:`.hull` for kernels that take a hull per sample (the walker's
stability margin): the points are gathered into preallocated buffers, so nothing allocates.

Tested against the NumPy functions of :mod:`.hull` in ``tests/test_geometry.py``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .. import _numba  # noqa: F401  (numba's cache folder, before the kernels below are decorated)

__all__ = ["insert_point", "monotone_chain", "boundary_margin"]


@njit(cache=True, nogil=True)
def insert_point(xs, ys, n, x, y, eps):  # pragma: no cover - compiled
    """Insert (x, y) into the first ``n`` points of (xs, ys), kept sorted by (x, y); a point
    within ``eps`` (in x and y) of its sorted predecessor is skipped. Returns the new count."""
    pos = n
    while pos > 0 and (xs[pos - 1] > x or (xs[pos - 1] == x and ys[pos - 1] > y)):
        pos -= 1
    if pos > 0 and abs(xs[pos - 1] - x) < eps and abs(ys[pos - 1] - y) < eps:
        return n
    for t in range(n, pos, -1):
        xs[t] = xs[t - 1]
        ys[t] = ys[t - 1]
    xs[pos] = x
    ys[pos] = y
    return n + 1


@njit(cache=True, nogil=True)
def monotone_chain(xs, ys, n, hx, hy, tol):  # pragma: no cover - compiled
    """Counter-clockwise convex hull (Andrew's monotone chain) of the ``n >= 1`` sorted,
    distinct points (xs, ys) into (hx, hy) (room for ``2 n + 1``): a vertex is dropped while
    its turn is at most ``tol``. Returns the vertex count ``h >= 1`` (as :func:`.hull.convex_hull`)."""
    h = 0
    for t in range(n):
        while h >= 2 and (hx[h - 1] - hx[h - 2]) * (ys[t] - hy[h - 2]) - (hy[h - 1] - hy[h - 2]) * (xs[t] - hx[h - 2]) <= tol:
            h -= 1
        hx[h] = xs[t]
        hy[h] = ys[t]
        h += 1
    lower = h + 1
    for t in range(n - 2, -1, -1):
        while h >= lower and (hx[h - 1] - hx[h - 2]) * (ys[t] - hy[h - 2]) - (hy[h - 1] - hy[h - 2]) * (xs[t] - hx[h - 2]) <= tol:
            h -= 1
        hx[h] = xs[t]
        hy[h] = ys[t]
        h += 1
    return max(h - 1, 1)  # the last point repeats the first


@njit(cache=True, nogil=True)
def boundary_margin(hx, hy, h, qx, qy):  # pragma: no cover - compiled
    """Signed distance from (qx, qy) to the boundary of the convex polygon of the first ``h``
    vertices of (hx, hy), counter-clockwise: positive inside, negative outside (as
    :func:`.hull.polygon_margin`; ``h >= 1``)."""
    dmin = np.inf
    inside = h >= 3
    for t in range(h):
        ax, ay = hx[t], hy[t]
        bx, by = hx[(t + 1) % h], hy[(t + 1) % h]
        ex, ey = bx - ax, by - ay
        L2 = ex * ex + ey * ey
        u = 0.0 if L2 == 0 else min(max(((qx - ax) * ex + (qy - ay) * ey) / L2, 0.0), 1.0)
        dx, dy = qx - (ax + u * ex), qy - (ay + u * ey)
        dmin = min(dmin, np.sqrt(dx * dx + dy * dy))
        if h >= 3 and ex * (qy - ay) - ey * (qx - ax) < 0:
            inside = False
    return dmin if inside else -dmin
