"""Compiled candidates of :func:`leglab.linkage.locks.near_locks` for RRR dyads."""

from __future__ import annotations

import numpy as np
from numba import njit

from .. import _numba  # noqa: F401  (numba's cache folder, before the kernels below are decorated)


@njit(cache=True, nogil=True)
def near_dyad(xy, i1, i2, r1, r2, out):  # pragma: no cover - compiled
    """out[b, n]: the closure c = (d^2 - (r1 - r2)^2) ((r1 + r2)^2 - d^2) / (r1 + r2)^4 of the dyad
    on points xy[:, :, i1] and xy[:, :, i2] has a positive local minimum at sample n (cyclic)
    smaller than 4 times its larger change to a neighbour."""
    B, N = xy.shape[0], xy.shape[1]
    c = np.empty(N)
    for b in range(B):
        s = r1[b] + r2[b]
        dm = (r1[b] - r2[b]) ** 2
        sc = 1.0 / (s * s * s * s)
        for n in range(N):
            dx = xy[b, n, i2, 0] - xy[b, n, i1, 0]
            dy = xy[b, n, i2, 1] - xy[b, n, i1, 1]
            d2 = dx * dx + dy * dy
            c[n] = (d2 - dm) * (s * s - d2) * sc
        for n in range(N):
            v = c[n]
            p = c[n - 1] if n > 0 else c[N - 1]
            q = c[n + 1] if n < N - 1 else c[0]
            if v > 0.0 and v <= p and v <= q and v < 4.0 * max(abs(p - v), abs(q - v)):
                out[b, n] = True
