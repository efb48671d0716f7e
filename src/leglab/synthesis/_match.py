"""Compiled (numba) cyclic monotone matching of ordered targets to a sampled cycle; the NumPy
version in :func:`leglab.synthesis.path._match` is its test oracle."""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .. import _numba  # noqa: F401  (numba's cache folder, before the kernels below are decorated)


@njit(cache=True)
def match(D2: NDArray[np.float64], starts: NDArray[np.int64]) -> tuple[NDArray[np.float64], NDArray[np.int64]]:  # pragma: no cover
    """For each design b: the targets k = 0..K-1 matched to samples with non-decreasing index
    within one turn, the first at one of ``starts[b]``, minimising the summed ``D2[b, k, n]``:
    the cost ``(B,)`` and the sample of each target ``(B, K)``."""
    B, K, N = D2.shape
    C = starts.shape[1]
    cost_out = np.empty(B)
    idx_out = np.zeros((B, K), np.int64)
    for b in range(B):
        cost = np.empty(N)
        pm = np.empty(N)
        back = np.zeros((K, N), np.int64)
        best = np.inf
        for c in range(C):
            s = starts[b, c]
            cost[:] = np.inf
            cost[0] = D2[b, 0, s]
            for k in range(1, K):
                run = np.inf
                arg = 0
                for m in range(N):
                    if cost[m] <= run:
                        run = cost[m]
                        arg = m
                    pm[m] = run
                    back[k, m] = arg
                for m in range(N):
                    cost[m] = D2[b, k, (s + m) % N] + pm[m]
            m_end = 0
            for m in range(1, N):
                if cost[m] < cost[m_end]:
                    m_end = m
            if cost[m_end] < best:
                best = cost[m_end]
                m = m_end
                for k in range(K - 1, -1, -1):
                    idx_out[b, k] = (s + m) % N
                    if k > 0:
                        m = back[k, m]
        cost_out[b] = best
    return cost_out, idx_out
