"""Compiled (numba) batched forward kinematics and geometric Jacobian of serial chains.

Why a kernel: the NumPy path (:mod:`leglab.chain.kinematics`, kept as the oracle these
kernels are tested against) walks the chain component by component over the whole batch,
which is memory-bound at about 1 us per configuration; the compiled loop keeps one
configuration's frame in registers and writes each result once.

How it is compiled: :func:`rows` (with :func:`walk` and :func:`columns`, which the IK kernel
shares) once, for one signature: the callers pass read-only C-contiguous inputs (see
:func:`leglab.chain.kinematics.kernel_args`). It is serial and releases the GIL; a large
batch is cut into contiguous parts that run in threads (:mod:`leglab._threads`), which costs
far less compile time than numba's ``parallel=True`` and a one-thread twin.

The geometry arguments are ``SerialChain.kernel_geometry``; its ``alpha`` is
``[cos alpha; sin alpha]`` (2, n), computed once per model.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .. import _numba  # noqa: F401  (numba's cache folder, before the kernels below are decorated)


@njit(cache=True, nogil=True, error_model="numpy")
def walk(conv, pris, a, alpha, d, theta, offset, base, place, tool, q, T, zs, ps):  # pragma: no cover - compiled
    """Tool pose into ``T`` (4, 4) at ``q`` (n,), and every joint's axis ``zs`` and point ``ps``
    (n, 3). ``conv``: 0 standard DH, 1 modified DH, 2 general (``place`` (n, 4, 4), then the motion)."""
    n = q.shape[0]
    x0, x1, x2 = base[0, 0], base[1, 0], base[2, 0]
    y0, y1, y2 = base[0, 1], base[1, 1], base[2, 1]
    z0, z1, z2 = base[0, 2], base[1, 2], base[2, 2]
    o0, o1, o2 = base[0, 3], base[1, 3], base[2, 3]
    for i in range(n):
        if pris[i]:
            th = theta[i]
            di = d[i] + q[i] + offset[i]
        else:
            th = theta[i] + q[i] + offset[i]
            di = d[i]
        c, s = np.cos(th), np.sin(th)
        if conv == 2:  # F = F @ place[i]
            P = place[i]
            o0 += x0 * P[0, 3] + y0 * P[1, 3] + z0 * P[2, 3]
            o1 += x1 * P[0, 3] + y1 * P[1, 3] + z1 * P[2, 3]
            o2 += x2 * P[0, 3] + y2 * P[1, 3] + z2 * P[2, 3]
            nx0 = x0 * P[0, 0] + y0 * P[1, 0] + z0 * P[2, 0]
            nx1 = x1 * P[0, 0] + y1 * P[1, 0] + z1 * P[2, 0]
            nx2 = x2 * P[0, 0] + y2 * P[1, 0] + z2 * P[2, 0]
            ny0 = x0 * P[0, 1] + y0 * P[1, 1] + z0 * P[2, 1]
            ny1 = x1 * P[0, 1] + y1 * P[1, 1] + z1 * P[2, 1]
            ny2 = x2 * P[0, 1] + y2 * P[1, 1] + z2 * P[2, 1]
            nz0 = x0 * P[0, 2] + y0 * P[1, 2] + z0 * P[2, 2]
            nz1 = x1 * P[0, 2] + y1 * P[1, 2] + z1 * P[2, 2]
            nz2 = x2 * P[0, 2] + y2 * P[1, 2] + z2 * P[2, 2]
            x0, x1, x2, y0, y1, y2, z0, z1, z2 = nx0, nx1, nx2, ny0, ny1, ny2, nz0, nz1, nz2
        elif conv == 1:  # Rx(alpha) Tx(a) first
            ca, sa = alpha[0, i], alpha[1, i]
            o0 += a[i] * x0
            o1 += a[i] * x1
            o2 += a[i] * x2
            y0, z0 = ca * y0 + sa * z0, ca * z0 - sa * y0
            y1, z1 = ca * y1 + sa * z1, ca * z1 - sa * y1
            y2, z2 = ca * y2 + sa * z2, ca * z2 - sa * y2
        zs[i, 0], zs[i, 1], zs[i, 2] = z0, z1, z2
        ps[i, 0], ps[i, 1], ps[i, 2] = o0, o1, o2
        # Rz(theta) Tz(d)
        o0 += di * z0
        o1 += di * z1
        o2 += di * z2
        x0, y0 = c * x0 + s * y0, c * y0 - s * x0
        x1, y1 = c * x1 + s * y1, c * y1 - s * x1
        x2, y2 = c * x2 + s * y2, c * y2 - s * x2
        if conv == 0:  # Tx(a) Rx(alpha) last
            ca, sa = alpha[0, i], alpha[1, i]
            o0 += a[i] * x0
            o1 += a[i] * x1
            o2 += a[i] * x2
            y0, z0 = ca * y0 + sa * z0, ca * z0 - sa * y0
            y1, z1 = ca * y1 + sa * z1, ca * z1 - sa * y1
            y2, z2 = ca * y2 + sa * z2, ca * z2 - sa * y2
    for k in range(3):
        t0, t1, t2 = tool[0, k], tool[1, k], tool[2, k]
        T[0, k] = x0 * t0 + y0 * t1 + z0 * t2
        T[1, k] = x1 * t0 + y1 * t1 + z1 * t2
        T[2, k] = x2 * t0 + y2 * t1 + z2 * t2
    t0, t1, t2 = tool[0, 3], tool[1, 3], tool[2, 3]
    T[0, 3] = o0 + x0 * t0 + y0 * t1 + z0 * t2
    T[1, 3] = o1 + x1 * t0 + y1 * t1 + z1 * t2
    T[2, 3] = o2 + x2 * t0 + y2 * t1 + z2 * t2
    T[3, 0] = 0.0
    T[3, 1] = 0.0
    T[3, 2] = 0.0
    T[3, 3] = 1.0


@njit(cache=True, nogil=True, error_model="numpy")
def columns(pris, T, zs, ps, J):  # pragma: no cover - compiled
    """Geometric Jacobian ``J`` (6, n) of the tool origin from the joint axes and points."""
    n = zs.shape[0]
    for j in range(n):
        z0, z1, z2 = zs[j, 0], zs[j, 1], zs[j, 2]
        if pris[j]:
            J[0, j], J[1, j], J[2, j] = z0, z1, z2
            J[3, j], J[4, j], J[5, j] = 0.0, 0.0, 0.0
        else:
            r0, r1, r2 = T[0, 3] - ps[j, 0], T[1, 3] - ps[j, 1], T[2, 3] - ps[j, 2]
            J[0, j] = z1 * r2 - z2 * r1
            J[1, j] = z2 * r0 - z0 * r2
            J[2, j] = z0 * r1 - z1 * r0
            J[3, j], J[4, j], J[5, j] = z0, z1, z2


@njit(cache=True, nogil=True, error_model="numpy")
def rows(conv, pris, a, alpha, d, theta, offset, base, place, tool, Q, T_out, J_out, want_T, want_J):  # pragma: no cover
    """Tool poses ``T_out`` (B, 4, 4) and/or Jacobians ``J_out`` (B, 6, n) for every row of ``Q`` (B, n).
    With ``want_T`` false ``T_out`` is not written (give a (1, 4, 4) array); with ``want_J``
    false likewise ``J_out``."""
    n = Q.shape[1]
    zs = np.empty((n, 3))
    ps = np.empty((n, 3))
    Ts = np.empty((4, 4))
    q = np.empty(n)  # a writable copy of the row: walk has the IK kernel's signature, compiled once
    for b in range(Q.shape[0]):
        for i in range(n):
            q[i] = Q[b, i]
        T = T_out[b] if want_T else Ts
        walk(conv, pris, a, alpha, d, theta, offset, base, place, tool, q, T, zs, ps)
        if want_J:
            columns(pris, T, zs, ps, J_out[b])
