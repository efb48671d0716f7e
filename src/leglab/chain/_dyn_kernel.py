"""Compiled (numba) Newton-Euler and mass-matrix kernels for batches of serial-chain states.

Why a kernel: Newton-Euler is a per-sample recursion over the joints; with NumPy each of
its ~300 vector operations touches the whole batch once, which is memory-bound at ~2 us per
configuration, slower than a C++ loop. The compiled loop keeps one configuration in
registers. The NumPy implementations in :mod:`leglab.chain.dynamics` are the oracle these
kernels are tested against.

How they are compiled: :func:`rnea` and :func:`mass` (with the shared :func:`frames`) once
each, for one signature (the callers pass read-only C-contiguous inputs), serial and releasing
the GIL; a large batch is cut into contiguous parts that run in threads
(:mod:`leglab._threads`) instead of numba's ``parallel=True`` and a one-thread twin, which
cost two to three times the compile time.

The geometry arguments are ``SerialChain.kernel_geometry``; its ``alpha`` is
``[cos alpha; sin alpha]`` (2, n), computed once per model.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .. import _numba  # noqa: F401  (numba's cache folder, before the kernels below are decorated)


@njit(cache=True, nogil=True, error_model="numpy")
def frames(conv, pris, a, alpha, d, theta, offset, base, place, q, F):  # pragma: no cover - compiled
    """Link frames 0..n of one configuration into F (n+1, 3, 4).

    ``conv``: 0 standard DH, 1 modified DH, 2 general (``place`` (n, 4, 4), then the motion)."""
    n = q.shape[0]
    for r in range(3):
        for k in range(4):
            F[0, r, k] = base[r, k]
    for i in range(n):
        th = theta[i] + (0.0 if pris[i] else q[i] + offset[i])
        di = d[i] + (q[i] + offset[i] if pris[i] else 0.0)
        c, s = np.cos(th), np.sin(th)
        ca, sa = alpha[0, i], alpha[1, i]
        for r in range(3):
            x, y, z, o = F[i, r, 0], F[i, r, 1], F[i, r, 2], F[i, r, 3]
            if conv == 2:  # place[i], then Rz(th) Tz(di)
                px = x * place[i, 0, 0] + y * place[i, 1, 0] + z * place[i, 2, 0]
                py = x * place[i, 0, 1] + y * place[i, 1, 1] + z * place[i, 2, 1]
                pz = x * place[i, 0, 2] + y * place[i, 1, 2] + z * place[i, 2, 2]
                F[i + 1, r, 3] = o + x * place[i, 0, 3] + y * place[i, 1, 3] + z * place[i, 2, 3] + di * pz
                F[i + 1, r, 0] = c * px + s * py
                F[i + 1, r, 1] = c * py - s * px
                F[i + 1, r, 2] = pz
            elif conv == 0:  # Rz Tz Tx Rx
                u = c * x + s * y
                w = c * y - s * x
                F[i + 1, r, 3] = o + di * z + a[i] * u
                F[i + 1, r, 0] = u
                F[i + 1, r, 1] = ca * w + sa * z
                F[i + 1, r, 2] = ca * z - sa * w
            else:  # Rx Tx Rz Tz
                yr = ca * y + sa * z
                zr = ca * z - sa * y
                F[i + 1, r, 3] = o + a[i] * x + di * zr
                F[i + 1, r, 0] = c * x + s * yr
                F[i + 1, r, 1] = c * yr - s * x
                F[i + 1, r, 2] = zr


@njit(cache=True, nogil=True, error_model="numpy")
def _cross(a0, a1, a2, b0, b1, b2):  # pragma: no cover - compiled
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True, nogil=True, error_model="numpy")
def rnea(conv, pris, a, alpha, d, theta, offset, base, place, mass, com, inertia, Q, QD, QDD, g, out):  # pragma: no cover
    """Newton-Euler torques for every row of Q, QD, QDD (B, n) into out (B, n); no friction."""
    n = Q.shape[1]
    F = np.empty((n + 1, 3, 4))
    zs = np.empty((n, 3))
    ps = np.empty((n, 3))
    cs = np.empty((n, 3))
    fs = np.empty((n, 3))
    ns = np.empty((n, 3))
    off = 0 if conv == 0 else 1
    for b in range(Q.shape[0]):
        frames(conv, pris, a, alpha, d, theta, offset, base, place, Q[b], F)
        for i in range(n):
            for r in range(3):
                zs[i, r] = F[i + off, r, 2]
                ps[i, r] = F[i + off, r, 3]
                cs[i, r] = F[i + 1, r, 3] + F[i + 1, r, 0] * com[i, 0] + F[i + 1, r, 1] * com[i, 1] + F[i + 1, r, 2] * com[i, 2]
        w0 = w1 = w2 = 0.0
        l0 = l1 = l2 = 0.0
        r0, r1, r2 = -g[0], -g[1], -g[2]
        q0, q1, q2 = ps[0, 0], ps[0, 1], ps[0, 2]
        for i in range(n):
            z0, z1, z2 = zs[i, 0], zs[i, 1], zs[i, 2]
            m0, m1, m2 = ps[i, 0] - q0, ps[i, 1] - q1, ps[i, 2] - q2
            t0, t1, t2 = _cross(l0, l1, l2, m0, m1, m2)
            u0, u1, u2 = _cross(w0, w1, w2, m0, m1, m2)
            v0, v1, v2 = _cross(w0, w1, w2, u0, u1, u2)
            r0, r1, r2 = r0 + t0 + v0, r1 + t1 + v1, r2 + t2 + v2
            qd, qdd = QD[b, i], QDD[b, i]
            if pris[i]:
                k0, k1, k2 = _cross(w0, w1, w2, z0, z1, z2)
                r0 += 2.0 * qd * k0 + qdd * z0
                r1 += 2.0 * qd * k1 + qdd * z1
                r2 += 2.0 * qd * k2 + qdd * z2
            else:
                k0, k1, k2 = _cross(w0, w1, w2, z0 * qd, z1 * qd, z2 * qd)
                l0, l1, l2 = l0 + z0 * qdd + k0, l1 + z1 * qdd + k1, l2 + z2 * qdd + k2
                w0, w1, w2 = w0 + z0 * qd, w1 + z1 * qd, w2 + z2 * qd
            q0, q1, q2 = ps[i, 0], ps[i, 1], ps[i, 2]
            e0, e1, e2 = cs[i, 0] - q0, cs[i, 1] - q1, cs[i, 2] - q2
            t0, t1, t2 = _cross(l0, l1, l2, e0, e1, e2)
            u0, u1, u2 = _cross(w0, w1, w2, e0, e1, e2)
            v0, v1, v2 = _cross(w0, w1, w2, u0, u1, u2)
            m = mass[i]
            fs[i, 0], fs[i, 1], fs[i, 2] = m * (r0 + t0 + v0), m * (r1 + t1 + v1), m * (r2 + t2 + v2)
            # N = Iw al + w x Iw w, with Iw = R I R^T
            R = F[i + 1]
            I = inertia[i]
            a0 = R[0, 0] * l0 + R[1, 0] * l1 + R[2, 0] * l2  # R^T al
            a1 = R[0, 1] * l0 + R[1, 1] * l1 + R[2, 1] * l2
            a2 = R[0, 2] * l0 + R[1, 2] * l1 + R[2, 2] * l2
            b0 = R[0, 0] * w0 + R[1, 0] * w1 + R[2, 0] * w2  # R^T w
            b1 = R[0, 1] * w0 + R[1, 1] * w1 + R[2, 1] * w2
            b2 = R[0, 2] * w0 + R[1, 2] * w1 + R[2, 2] * w2
            ia0 = I[0, 0] * a0 + I[0, 1] * a1 + I[0, 2] * a2
            ia1 = I[1, 0] * a0 + I[1, 1] * a1 + I[1, 2] * a2
            ia2 = I[2, 0] * a0 + I[2, 1] * a1 + I[2, 2] * a2
            ib0 = I[0, 0] * b0 + I[0, 1] * b1 + I[0, 2] * b2
            ib1 = I[1, 0] * b0 + I[1, 1] * b1 + I[1, 2] * b2
            ib2 = I[2, 0] * b0 + I[2, 1] * b1 + I[2, 2] * b2
            wa0 = R[0, 0] * ia0 + R[0, 1] * ia1 + R[0, 2] * ia2
            wa1 = R[1, 0] * ia0 + R[1, 1] * ia1 + R[1, 2] * ia2
            wa2 = R[2, 0] * ia0 + R[2, 1] * ia1 + R[2, 2] * ia2
            ww0 = R[0, 0] * ib0 + R[0, 1] * ib1 + R[0, 2] * ib2
            ww1 = R[1, 0] * ib0 + R[1, 1] * ib1 + R[1, 2] * ib2
            ww2 = R[2, 0] * ib0 + R[2, 1] * ib1 + R[2, 2] * ib2
            x0, x1, x2 = _cross(w0, w1, w2, ww0, ww1, ww2)
            ns[i, 0], ns[i, 1], ns[i, 2] = wa0 + x0, wa1 + x1, wa2 + x2
        f0 = f1 = f2 = 0.0
        n0 = n1 = n2 = 0.0
        pn0, pn1, pn2 = ps[n - 1, 0], ps[n - 1, 1], ps[n - 1, 2]
        for i in range(n - 1, -1, -1):
            p0, p1, p2 = ps[i, 0], ps[i, 1], ps[i, 2]
            a0, a1, a2 = _cross(cs[i, 0] - p0, cs[i, 1] - p1, cs[i, 2] - p2, fs[i, 0], fs[i, 1], fs[i, 2])
            b0, b1, b2 = _cross(pn0 - p0, pn1 - p1, pn2 - p2, f0, f1, f2)
            n0 = ns[i, 0] + a0 + n0 + b0
            n1 = ns[i, 1] + a1 + n1 + b1
            n2 = ns[i, 2] + a2 + n2 + b2
            f0, f1, f2 = fs[i, 0] + f0, fs[i, 1] + f1, fs[i, 2] + f2
            if pris[i]:
                out[b, i] = zs[i, 0] * f0 + zs[i, 1] * f1 + zs[i, 2] * f2
            else:
                out[b, i] = zs[i, 0] * n0 + zs[i, 1] * n1 + zs[i, 2] * n2
            pn0, pn1, pn2 = p0, p1, p2








@njit(cache=True, nogil=True, error_model="numpy")
def mass(conv, pris, a, alpha, d, theta, offset, base, place, mass_, com, inertia, arm, Q, out):  # pragma: no cover
    """Mass matrices (armature ``arm`` on the diagonal) of every row of Q (B, n) into out (B, n, n), by composite
    bodies: the momentum of links k..n-1 moving with joint k's unit motion, projected on joint j <= k."""
    n = Q.shape[1]
    F = np.empty((n + 1, 3, 4))
    C = np.empty((n, 10))  # composite of links i..n-1: mass, m c (3), inertia about the world origin (6)
    S = np.empty((n, 6))  # joint motion (angular; linear velocity of the point at the world origin)
    off = 0 if conv == 0 else 1
    for b in range(Q.shape[0]):
        frames(conv, pris, a, alpha, d, theta, offset, base, place, Q[b], F)
        m0 = h0 = h1 = h2 = 0.0
        i00 = i11 = i22 = i01 = i02 = i12 = 0.0
        for i in range(n - 1, -1, -1):
            R = F[i + 1]
            m = mass_[i]
            c0 = R[0, 3] + R[0, 0] * com[i, 0] + R[0, 1] * com[i, 1] + R[0, 2] * com[i, 2]
            c1 = R[1, 3] + R[1, 0] * com[i, 0] + R[1, 1] * com[i, 1] + R[1, 2] * com[i, 2]
            c2 = R[2, 3] + R[2, 0] * com[i, 0] + R[2, 1] * com[i, 1] + R[2, 2] * com[i, 2]
            # R I R^T, upper triangle
            wa = wb = wc = wd = we = wf = 0.0
            for r in range(3):
                for k in range(3):
                    Irk = inertia[i, r, k]
                    if Irk != 0.0:
                        wa += R[0, r] * Irk * R[0, k]
                        wb += R[1, r] * Irk * R[1, k]
                        wc += R[2, r] * Irk * R[2, k]
                        wd += R[0, r] * Irk * R[1, k]
                        we += R[0, r] * Irk * R[2, k]
                        wf += R[1, r] * Irk * R[2, k]
            cc = c0 * c0 + c1 * c1 + c2 * c2
            m0 += m
            h0 += m * c0
            h1 += m * c1
            h2 += m * c2
            i00 += wa + m * (cc - c0 * c0)
            i11 += wb + m * (cc - c1 * c1)
            i22 += wc + m * (cc - c2 * c2)
            i01 += wd - m * c0 * c1
            i02 += we - m * c0 * c2
            i12 += wf - m * c1 * c2
            C[i, 0], C[i, 1], C[i, 2], C[i, 3] = m0, h0, h1, h2
            C[i, 4], C[i, 5], C[i, 6], C[i, 7], C[i, 8], C[i, 9] = i00, i11, i22, i01, i02, i12
            z0, z1, z2 = F[i + off, 0, 2], F[i + off, 1, 2], F[i + off, 2, 2]
            if pris[i]:
                S[i, 0] = S[i, 1] = S[i, 2] = 0.0
                S[i, 3], S[i, 4], S[i, 5] = z0, z1, z2
            else:
                p0, p1, p2 = F[i + off, 0, 3], F[i + off, 1, 3], F[i + off, 2, 3]
                S[i, 0], S[i, 1], S[i, 2] = z0, z1, z2
                S[i, 3], S[i, 4], S[i, 5] = _cross(p0, p1, p2, z0, z1, z2)
        for k in range(n):
            # momentum of the composite k.. moving with joint k's unit motion: p = m v + w x h, L = I w + h x v
            w0, w1, w2, v0, v1, v2 = S[k, 0], S[k, 1], S[k, 2], S[k, 3], S[k, 4], S[k, 5]
            m, h0, h1, h2 = C[k, 0], C[k, 1], C[k, 2], C[k, 3]
            x0, x1, x2 = _cross(w0, w1, w2, h0, h1, h2)
            p0, p1, p2 = m * v0 + x0, m * v1 + x1, m * v2 + x2
            y0, y1, y2 = _cross(h0, h1, h2, v0, v1, v2)
            L0 = C[k, 4] * w0 + C[k, 7] * w1 + C[k, 8] * w2 + y0
            L1 = C[k, 7] * w0 + C[k, 5] * w1 + C[k, 9] * w2 + y1
            L2 = C[k, 8] * w0 + C[k, 9] * w1 + C[k, 6] * w2 + y2
            for j in range(k + 1):
                v = S[j, 0] * L0 + S[j, 1] * L1 + S[j, 2] * L2 + S[j, 3] * p0 + S[j, 4] * p1 + S[j, 5] * p2
                out[b, j, k] = v
                out[b, k, j] = v
            out[b, k, k] += arm[k]
