"""Compiled (numba) Levenberg-Marquardt IK kernel for serial chains (DH or general placements).

Why a kernel: one IK solve is ~20 iterations of FK + Jacobian + a 6x6 solve on tiny
arrays, where NumPy's per-call overhead (~1 us per operation, hundreds per iteration)
dominates; the compiled loop is ~30x faster per target (``bench/bench_chain.py``). Its FK
and Jacobian are tested against :mod:`leglab.chain.kinematics` (the NumPy path).

The geometry arguments are ``SerialChain.kernel_geometry``; its ``alpha`` is
``[cos alpha; sin alpha]`` (2, n), computed once per model.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .. import _numba  # noqa: F401  (numba's cache folder, before the kernels below are decorated)
from ._kin_kernel import columns, walk


@njit(cache=True, nogil=True, error_model="numpy")
def fk_jac(conv, pris, a, alpha, d, theta, offset, base, place, tool, q, T, J):  # pragma: no cover - compiled
    """Tool pose ``T`` (4, 4) and geometric Jacobian ``J`` (6, n) at ``q`` (n,).

    ``conv``: 0 standard DH, 1 modified DH, 2 general (``place`` (n, 4, 4) then the motion)."""
    n = q.shape[0]
    zs = np.empty((n, 3))
    ps = np.empty((n, 3))
    walk(conv, pris, a, alpha, d, theta, offset, base, place, tool, q, T, zs, ps)
    columns(pris, T, zs, ps, J)


@njit(cache=True, nogil=True, error_model="numpy")
def _task_error(T, p_t, R_t, mask, e):  # pragma: no cover - compiled
    for r in range(3):
        e[r] = p_t[r] - T[r, 3]
    # rotation error log(R_t R^T); M = R_t R^T in scalars (no array allocated per call)
    m00 = R_t[0, 0] * T[0, 0] + R_t[0, 1] * T[0, 1] + R_t[0, 2] * T[0, 2]
    m01 = R_t[0, 0] * T[1, 0] + R_t[0, 1] * T[1, 1] + R_t[0, 2] * T[1, 2]
    m02 = R_t[0, 0] * T[2, 0] + R_t[0, 1] * T[2, 1] + R_t[0, 2] * T[2, 2]
    m10 = R_t[1, 0] * T[0, 0] + R_t[1, 1] * T[0, 1] + R_t[1, 2] * T[0, 2]
    m11 = R_t[1, 0] * T[1, 0] + R_t[1, 1] * T[1, 1] + R_t[1, 2] * T[1, 2]
    m12 = R_t[1, 0] * T[2, 0] + R_t[1, 1] * T[2, 1] + R_t[1, 2] * T[2, 2]
    m20 = R_t[2, 0] * T[0, 0] + R_t[2, 1] * T[0, 1] + R_t[2, 2] * T[0, 2]
    m21 = R_t[2, 0] * T[1, 0] + R_t[2, 1] * T[1, 1] + R_t[2, 2] * T[1, 2]
    m22 = R_t[2, 0] * T[2, 0] + R_t[2, 1] * T[2, 1] + R_t[2, 2] * T[2, 2]
    w0, w1, w2 = m21 - m12, m02 - m20, m10 - m01
    cos = min(1.0, max(-1.0, 0.5 * (m00 + m11 + m22 - 1.0)))
    sin = 0.5 * np.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    th = np.arctan2(sin, cos)
    if cos < -0.99:  # near pi: the axis from the symmetric part, (M + M^T)/2 - cos I = (1 - cos) k k^T,
        # its column of the largest diagonal entry (exact at any angle, not only at pi)
        if m00 >= m11 and m00 >= m22:
            a0, a1, a2 = m00 - cos, 0.5 * (m10 + m01), 0.5 * (m20 + m02)
        elif m11 >= m22:
            a0, a1, a2 = 0.5 * (m01 + m10), m11 - cos, 0.5 * (m21 + m12)
        else:
            a0, a1, a2 = 0.5 * (m02 + m20), 0.5 * (m12 + m21), m22 - cos
        nrm = np.sqrt(a0 ** 2 + a1 ** 2 + a2 ** 2)
        sgn = 1.0 if a0 * w0 + a1 * w1 + a2 * w2 >= 0 else -1.0
        e[3], e[4], e[5] = a0 / nrm * sgn * th, a1 / nrm * sgn * th, a2 / nrm * sgn * th
    else:
        f = 0.5 + th * th / 12.0 if sin < 1e-9 else th / (2.0 * sin)
        e[3], e[4], e[5] = w0 * f, w1 * f, w2 * f
    cost = 0.0
    for r in range(6):
        if not mask[r]:
            e[r] = 0.0
        cost += 0.5 * e[r] * e[r]
    return cost


@njit(cache=True, nogil=True, error_model="numpy")
def _done(e, tol):  # pragma: no cover - compiled
    return np.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2) <= tol and np.sqrt(e[3] ** 2 + e[4] ** 2 + e[5] ** 2) <= tol


@njit(cache=True, nogil=True, error_model="numpy")
def _inside(q, lo, hi):  # pragma: no cover - compiled
    for i in range(q.shape[0]):
        if q[i] < lo[i] - 1e-12 or q[i] > hi[i] + 1e-12:
            return False
    return True


@njit(cache=True, nogil=True, error_model="numpy")
def _solve_spd(H, g, L, dq):  # pragma: no cover - compiled
    """``dq = H^-1 g`` by Cholesky (H symmetric positive definite, n x n); False if it is not."""
    n = g.shape[0]
    for j in range(n):
        acc = H[j, j]
        for k in range(j):
            acc -= L[j, k] * L[j, k]
        if not acc > 0.0:
            return False
        L[j, j] = np.sqrt(acc)
        for i in range(j + 1, n):
            acc = H[i, j]
            for k in range(j):
                acc -= L[i, k] * L[j, k]
            L[i, j] = acc / L[j, j]
    for i in range(n):  # L y = g
        acc = g[i]
        for k in range(i):
            acc -= L[i, k] * dq[k]
        dq[i] = acc / L[i, i]
    for i in range(n - 1, -1, -1):  # L^T dq = y
        acc = dq[i]
        for k in range(i + 1, n):
            acc -= L[k, i] * dq[k]
        dq[i] = acc / L[i, i]
    return True


@njit(cache=True, nogil=True, error_model="numpy")
def solve_lm(
    conv, pris, a, alpha, d, theta, offset, base, place, tool,
    p_t, R_t, mask, q0, U, box_lo, box_hi, lo, hi, mid, tol, max_iter,
    q_out, pos_out, ori_out, iters_out, ok_out,
):  # pragma: no cover - compiled
    """Solve B targets from ``q0`` (B, n), restarting from ``box_lo + (box_hi - box_lo) U[b, k]``
    (clipped to the limits; ``U`` (B, restarts, n) uniform draws) for targets still unsolved.

    Attempts alternate between steps projected onto ``[lo, hi]`` and free steps whose
    converged solution must lie within the limits; revolute joints are shifted by whole
    turns towards ``mid`` after each step. The best in-limit iterate is kept; its masked
    position and orientation errors go to ``pos_out``, ``ori_out``.
    """
    B, n = q0.shape
    R = U.shape[1]
    T = np.empty((4, 4))
    J = np.empty((6, n))
    e = np.empty(6)
    T2 = np.empty((4, 4))
    J2 = np.empty((6, n))
    e2 = np.empty(6)
    e_best = np.empty(6)
    zs = np.empty((n, 3))
    ps = np.empty((n, 3))
    H = np.empty((n, n))
    L = np.empty((n, n))
    g = np.empty(n)
    dq = np.empty(n)
    q = np.empty(n)
    qn = np.empty(n)
    for b in range(B):
        best = np.inf
        its = 0
        for attempt in range(R + 1):
            for i in range(n):  # the start, evaluated as the first trial step
                if attempt == 0:
                    qn[i] = min(hi[i], max(lo[i], q0[b, i]))
                else:
                    qn[i] = min(hi[i], max(lo[i], box_lo[i] + (box_hi[i] - box_lo[i]) * U[b, attempt - 1, i]))
            free = attempt % 2 == 1
            first = True
            cost = np.inf
            mu = 1e-3
            stall = 0
            k = 0  # iterations of this attempt, failed factorisations included
            while True:
                # the one place the chain is evaluated (FK, Jacobian and task error are compiled
                # into this kernel once): at the start, then at each trial step
                walk(conv, pris, a, alpha, d, theta, offset, base, place, tool, qn, T2, zs, ps)
                columns(pris, T2, zs, ps, J2)
                cost2 = _task_error(T2, p_t[b], R_t[b], mask, e2)
                if not first:
                    its += 1
                    stall = 0 if cost2 < 0.9 * cost else stall + 1
                    mu = max(mu / 5.0, 1e-12) if cost2 < cost else min(mu * 4.0, 1e12)
                    k += 1
                if first or cost2 < cost:  # take the step: swap the buffers (no array copies)
                    q, qn = qn, q
                    T, T2 = T2, T
                    J, J2 = J2, J
                    e, e2 = e2, e
                    cost = cost2
                first = False
                stop = True
                while True:  # the next trial step, or stop
                    if cost < best and _inside(q, lo, hi):
                        best = cost
                        for i in range(n):
                            q_out[b, i] = q[i]
                        for r in range(6):
                            e_best[r] = e[r]
                    if _done(e, tol) or stall >= 12 or k == max_iter:
                        break
                    scale = 1e-12
                    for i in range(n):
                        acc = 0.0
                        for r in range(6):
                            if mask[r]:
                                acc += J[r, i] * e[r]
                        g[i] = acc
                        for j in range(i, n):
                            acc = 0.0
                            for r in range(6):
                                if mask[r]:
                                    acc += J[r, i] * J[r, j]
                            H[i, j] = acc
                            H[j, i] = acc
                        scale += H[i, i] / n
                    for i in range(n):
                        H[i, i] += mu * scale
                    if not _solve_spd(H, g, L, dq):
                        mu = min(mu * 4.0, 1e12)
                        stall += 1
                        k += 1
                        continue
                    for i in range(n):
                        qn[i] = q[i] + dq[i]
                        if not pris[i]:
                            qn[i] += 2 * np.pi * np.rint((mid[i] - qn[i]) / (2 * np.pi))
                        if not free:
                            qn[i] = min(hi[i], max(lo[i], qn[i]))
                    stop = False
                    break
                if stop:
                    break
            if best < np.inf and _done(e_best, tol):
                break
        if best == np.inf:  # nothing within the limits: report the last iterate
            for i in range(n):
                q_out[b, i] = q[i]
            for r in range(6):
                e_best[r] = e[r]
        iters_out[b] = its
        ok_out[b] = best < np.inf and _done(e_best, tol)
        pos_out[b] = np.sqrt(e_best[0] ** 2 + e_best[1] ** 2 + e_best[2] ** 2)
        ori_out[b] = np.sqrt(e_best[3] ** 2 + e_best[4] ** 2 + e_best[5] ** 2)


@njit(cache=True, nogil=True, error_model="numpy")
def check_pose(t, tol):  # pragma: no cover - compiled
    """Validate one 4x4 target: 0 ok, 1 not finite, 2 rotation not orthonormal, 3 a reflection,
    4 last row not [0, 0, 0, 1]; and the orthonormality error."""
    for i in range(4):
        for j in range(4):
            if not np.isfinite(t[i, j]):
                return 1, 0.0
    err = 0.0
    for i in range(3):
        for j in range(3):
            acc = 0.0
            for k in range(3):
                acc += t[k, i] * t[k, j]
            err = max(err, abs(acc - (1.0 if i == j else 0.0)))
    if err > tol:
        return 2, err
    det = (t[0, 0] * (t[1, 1] * t[2, 2] - t[1, 2] * t[2, 1]) - t[0, 1] * (t[1, 0] * t[2, 2] - t[1, 2] * t[2, 0])
           + t[0, 2] * (t[1, 0] * t[2, 1] - t[1, 1] * t[2, 0]))
    if det < 0:
        return 3, err
    if abs(t[3, 0]) > tol or abs(t[3, 1]) > tol or abs(t[3, 2]) > tol or abs(t[3, 3] - 1.0) > tol:
        return 4, err
    return 0, err
