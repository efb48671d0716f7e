"""Compiled (numba) integrator of the crank's reduced equation of motion under a DC motor
and foot-ground contact, for :func:`leglab.rig.analyze`.

Why a kernel: the state is one angle and one speed, but the right-hand side (tabulated
``I_eq``, ``I_eq'``, ``dV/dtheta``, the foot's velocity coefficients, the terrain and the
contact law) is evaluated ~150,000 times for ten 3600-step cycles; in Python that is
seconds, compiled it is milliseconds. Classical RK4 with a fixed sub-step chosen from the
system's fastest time constant; tested against SciPy's ``solve_ivp`` on the same
equations (``simulate_crank``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from .._threads import readonly


@njit(cache=True)
def _interp_periodic(th, tab):  # pragma: no cover - compiled
    S = tab.shape[0] - 1
    u = (th % (2 * np.pi)) / (2 * np.pi) * S
    i = int(u)
    if i >= S:
        i = S - 1
    f = u - i
    return tab[i] * (1 - f) + tab[i + 1] * f


@njit(cache=True)
def _interp_uniform(x, x0, dx, tab):  # pragma: no cover - compiled
    u = (x - x0) / dx
    if u <= 0.0:
        return tab[0]
    n = tab.shape[0] - 1
    if u >= n:
        return tab[n]
    i = int(u)
    f = u - i
    return tab[i] * (1 - f) + tab[i + 1] * f


@njit(cache=True)
def _segment(x, x0, dx, seg):  # pragma: no cover - compiled
    """The value of the grid segment holding x (a piecewise-constant slope); 0 off the grid."""
    u = (x - x0) / dx
    if u < 0.0 or u >= seg.shape[0]:
        return 0.0
    return seg[int(u)]


@njit(cache=True)
def _rhs(t, th, om, I_tab, dI_tab, dV_tab, px, py, p1x, p1y, ter_x0, ter_dx, ter_h, ter_s, direction,
         v_body, x0, body_y, law, k, npow, damp, mu, v_eps, tau_stall, w_nl, load_t0, load_dt, load_f, stance):  # pragma: no cover
    """Returns (theta'', ground fx, fy, normal force, penetration); body_y = (height at t = 0,
    vertical speed) so the body can follow a slope."""
    Ieq = _interp_periodic(th, I_tab)
    P1x = _interp_periodic(th, p1x)
    P1y = _interp_periodic(th, p1y)
    X = x0 + v_body * t + _interp_periodic(th, px)
    Y = body_y[0] + body_y[1] * t + _interp_periodic(th, py)
    Vx = v_body + om * P1x
    Vy = body_y[1] + om * P1y
    fx = 0.0
    fy = 0.0
    fn = 0.0
    delta = 0.0
    if law < 2:  # contact: 0 Hunt-Crossley, 1 Kelvin-Voigt
        u = direction * X
        h = _interp_uniform(u, ter_x0, ter_dx, ter_h)
        s = direction * _segment(u, ter_x0, ter_dx, ter_s)
        cg = 1.0 / np.sqrt(1.0 + s * s)
        delta = (h - Y) * cg
        dd = (s * Vx - Vy) * cg
        if delta > 0.0:
            if law == 0:
                fn = k * delta**npow * (1.0 + damp * dd)
            else:
                fn = k * delta + damp * dd
            if fn < 0.0:
                fn = 0.0
        vt = (Vx + s * Vy) * cg
        ft = -mu * fn * np.tanh(vt / v_eps)
        fx = (-s * fn + ft) * cg
        fy = (fn + s * ft) * cg
    else:  # prescribed upward force in stance
        if _interp_periodic(th, stance) > 0.5:
            fy = _interp_uniform(t, load_t0, load_dt, load_f)
            fn = fy
    q = tau_stall * (1.0 - om / w_nl) + fx * P1x + fy * P1y
    acc = (q - 0.5 * _interp_periodic(th, dI_tab) * om * om - _interp_periodic(th, dV_tab)) / Ieq
    return acc, fx, fy, fn, delta


@njit(cache=True, nogil=True)
def _integrate(t_out, th0, om0, substeps, I_tab, dI_tab, dV_tab, px, py, p1x, p1y, ter_x0, ter_dx, ter_h, ter_s,
              direction, v_body, x0, body_y, law, k, npow, damp, mu, v_eps, tau_stall, w_nl,
              load_t0, load_dt, load_f, stance, th_out, om_out, al_out):  # pragma: no cover - compiled
    """RK4 from (th0, om0) over t_out; returns the number of samples written (fewer if the crank stalls)."""
    n = t_out.shape[0]
    th, om = th0, om0
    for j in range(n):
        a, _, _, _, _ = _rhs(t_out[j], th, om, I_tab, dI_tab, dV_tab, px, py, p1x, p1y, ter_x0, ter_dx, ter_h, ter_s,
                             direction, v_body, x0, body_y, law, k, npow, damp, mu, v_eps, tau_stall, w_nl,
                             load_t0, load_dt, load_f, stance)
        th_out[j], om_out[j], al_out[j] = th, om, a
        if om <= 0.0:  # stalled: the record ends with the crank at rest
            om_out[j] = 0.0
            return j + 1
        if j == n - 1:
            break
        h = (t_out[j + 1] - t_out[j]) / substeps
        t = t_out[j]
        for _ in range(substeps):
            a1, _, _, _, _ = _rhs(t, th, om, I_tab, dI_tab, dV_tab, px, py, p1x, p1y, ter_x0, ter_dx, ter_h, ter_s,
                                  direction, v_body, x0, body_y, law, k, npow, damp, mu, v_eps, tau_stall, w_nl,
                                  load_t0, load_dt, load_f, stance)
            a2, _, _, _, _ = _rhs(t + h / 2, th + h / 2 * om, om + h / 2 * a1, I_tab, dI_tab, dV_tab, px, py, p1x, p1y,
                                  ter_x0, ter_dx, ter_h, ter_s, direction, v_body, x0, body_y, law, k, npow, damp, mu,
                                  v_eps, tau_stall, w_nl, load_t0, load_dt, load_f, stance)
            a3, _, _, _, _ = _rhs(t + h / 2, th + h / 2 * (om + h / 2 * a1), om + h / 2 * a2, I_tab, dI_tab, dV_tab,
                                  px, py, p1x, p1y, ter_x0, ter_dx, ter_h, ter_s, direction, v_body, x0, body_y, law, k,
                                  npow, damp, mu, v_eps, tau_stall, w_nl, load_t0, load_dt, load_f, stance)
            a4, _, _, _, _ = _rhs(t + h, th + h * (om + h / 2 * a2), om + h * a3, I_tab, dI_tab, dV_tab, px, py, p1x,
                                  p1y, ter_x0, ter_dx, ter_h, ter_s, direction, v_body, x0, body_y, law, k, npow, damp,
                                  mu, v_eps, tau_stall, w_nl, load_t0, load_dt, load_f, stance)
            th_new = th + h * (om + h / 6 * (a1 + a2 + a3))
            om = om + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
            th = th_new
            t += h
            if om <= 0.0:
                break
    return n


_INTS = (3, 19)  # substeps, law


def integrate(*args: Any) -> int:
    """:func:`_integrate` with its arguments normalised (input arrays read-only C-contiguous
    float64, the counts int, every other number float; the last three arrays are written):
    one compiled signature whatever the caller hands in."""
    n_in = len(args) - 3
    norm = [readonly(np.asarray(a, dtype=np.float64)) if isinstance(a, np.ndarray) else int(a) if i in _INTS else float(a)
            for i, a in enumerate(args[:n_in])]
    return int(_integrate(*norm, *args[n_in:]))
