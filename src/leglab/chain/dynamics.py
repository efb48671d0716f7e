"""Rigid-body dynamics of DH chains: ``M(q) qdd + C(q, qd) qd + G(q) + F(qd) = tau``.

All functions broadcast over leading dimensions like the kinematics. Quantities are in the
world frame (the base transform is included, so ``model.gravity``, given in the base frame,
is rotated into it). Each link ``i`` carries the body attached after joint ``i``: mass
``m_i``, COM ``model.com[i]`` in link frame ``i`` and inertia ``model.inertia[i]`` about the
COM in link-frame axes.

- :func:`inverse_dynamics`: recursive Newton-Euler (forward pass of velocities and
  accelerations joint to joint, backward pass of forces and moments), vectorised over the
  batch.
- :func:`mass_matrix`: ``M = sum_i m_i Jv_i^T Jv_i + Jw_i^T R_i I_i R_i^T Jw_i`` from the
  COM Jacobians of every link (plus the joint armature on the diagonal).
- :func:`christoffel` / :func:`coriolis_matrix`: ``C_ij = sum_k Gamma_ijk qd_k`` with the
  Christoffel symbols of the first kind ``Gamma_ijk = (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i)/2``.
  These are the unique coefficients, symmetric in ``j, k``, of the velocity-product torque
  ``h_i(qd) = sum_jk Gamma_ijk qd_j qd_k``, so they are read off the Newton-Euler velocity
  terms by polarisation (``n (n + 1) / 2`` batched passes); tests check them against the
  derivative of ``M``. With them ``dM/dt - 2C`` is skew-symmetric.
- :func:`gravity_torque`: the torque that holds the chain still, ``G(q)``.
- joint terms (off by default): ``armature`` adds to ``M``'s diagonal, ``viscous`` and
  ``coulomb`` give ``F(qd) = viscous qd + coulomb sign(qd)``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._threads import readonly, run_parts
from .._types import Array
from ..errors import ConvergenceError, ModelError
from .kinematics import PARALLEL_FROM, Frame, Vec, _axes, _cross, _sub, _tool, _walk, check_q, kernel_args, threads_for
from .model import SerialChain

__all__ = [
    "inverse_dynamics",
    "mass_matrix",
    "christoffel",
    "coriolis_matrix",
    "gravity_torque",
    "friction_torque",
    "forward_dynamics",
    "Energy",
    "energy",
    "Trajectory",
    "simulate",
]


def _need_inertia(model: SerialChain) -> None:
    if not model.has_inertia:
        raise ModelError(f"{model.name}: has no inertial parameters (mass, inertia or armature); dynamics needs them")


def _add(a: Vec, b: Vec) -> Vec:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _scale(a: Vec, s: Any) -> Vec:
    return (a[0] * s, a[1] * s, a[2] * s)


def _dot(a: Vec, b: Vec) -> Any:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _rot(frame: Frame, v: Any) -> Vec:
    """World components of a vector given in the frame's axes (``R v``)."""
    X, Y, Z, _ = frame
    return tuple(X[r] * v[0] + Y[r] * v[1] + Z[r] * v[2] for r in range(3))


def _inertia_times(frame: Frame, I: Array, w: Vec) -> Vec:
    """``R I R^T w`` for the link frame's rotation R (zero inertia costs nothing)."""
    if not I.any():
        return (0.0, 0.0, 0.0)
    X, Y, Z, _ = frame
    local = (_dot(X, w), _dot(Y, w), _dot(Z, w))  # R^T w
    Il = tuple(sum(I[r, k] * local[k] for k in range(3) if I[r, k] != 0.0) for r in range(3))
    return _rot(frame, Il)


def _gravity_world(model: SerialChain, g: ArrayLike | None) -> Array:
    gb = model.gravity if g is None else np.asarray(g, float)
    if gb.shape != (3,) or not np.all(np.isfinite(gb)):
        raise ModelError("gravity: expected three finite numbers (base frame)")
    return model.base[:3, :3] @ gb


def _inertial(model: SerialChain) -> tuple[Any, ...]:
    """The kernels' geometry (:func:`kinematics.kernel_args` without the tool), then mass, com,
    inertia and armature likewise as private C-contiguous float64 copies (one signature)."""
    got = model.__dict__.get("_kernel_inertial")
    if got is None:
        got = (*kernel_args(model)[:-1],
               *(np.array(x, np.float64, order="C") for x in (model.mass, model.com, model.inertia, model.armature)))
        object.__setattr__(model, "_kernel_inertial", got)
    return got


def _rnea(model: SerialChain, q: Array, qd: Array, qdd: Array, g_world: Array, tip: Array | None) -> Array:
    """Recursive Newton-Euler (compiled kernel; tip wrenches added as ``J^T w``), no friction."""
    from . import _dyn_kernel  # numba: loaded where a kernel runs, not with the module

    shape = np.broadcast_shapes(q.shape, qd.shape, qdd.shape)
    # read-only C-contiguous (broadcast views are read-only): one kernel signature
    Q, QD, QDD = (readonly(np.broadcast_to(x, shape).reshape(-1, model.n)) for x in (q, qd, qdd))
    B = Q.shape[0]
    out = np.empty(Q.shape)
    geo = _inertial(model)[:-1]
    g = readonly(np.asarray(g_world, np.float64))
    T = threads_for(B)
    if T == 1:
        _dyn_kernel.rnea(*geo, Q, QD, QDD, g, out)  # type: ignore[call-arg]
    else:
        def part(lo: int, hi: int) -> None:
            _dyn_kernel.rnea(*geo, Q[lo:hi], QD[lo:hi], QDD[lo:hi], g, out[lo:hi])  # type: ignore[call-arg]

        run_parts(part, B, T, grain=max(PARALLEL_FROM // 4, -(-B // (4 * T))))
    tau = out.reshape(shape)
    if tip is not None:
        from .kinematics import jacobian

        tau = tau + np.einsum("...ji,...j->...i", jacobian(model, np.broadcast_to(q, shape)), tip)
    return tau


def rnea_numpy(model: SerialChain, q: Array, qd: Array, qdd: Array, g_world: Array, tip: Array | None) -> Array:
    """Recursive Newton-Euler by NumPy broadcasting (the kernel's oracle); no joint friction."""
    shape = np.broadcast_shapes(q.shape, qd.shape, qdd.shape)[:-1]
    q = np.broadcast_to(q, shape + (model.n,))
    frames = _walk(model, q)
    axes = _axes(model, frames)
    zero = np.zeros(shape)
    qdj = np.moveaxis(np.broadcast_to(qd, shape + (model.n,)), -1, 0)
    qddj = np.moveaxis(np.broadcast_to(qdd, shape + (model.n,)), -1, 0)
    w: Vec = (zero, zero, zero)
    al: Vec = (zero, zero, zero)
    a_ref: Vec = (zero - g_world[0], zero - g_world[1], zero - g_world[2])  # base accelerates at -g
    p_prev: Vec = axes[0][1]
    F: list[Vec] = []
    N: list[Vec] = []
    C: list[Vec] = []
    for i in range(model.n):
        z, p = axes[i]
        arm = _sub(p, p_prev)
        a_here = _add(a_ref, _add(_cross(al, arm), _cross(w, _cross(w, arm))))  # body i-1 at p_i
        if model.prismatic[i]:
            a_ref = _add(a_here, _add(_scale(_cross(w, z), 2.0 * qdj[i]), _scale(z, qddj[i])))
        else:
            wz = _scale(z, qdj[i])
            al = _add(al, _add(_scale(z, qddj[i]), _cross(w, wz)))
            w = _add(w, wz)
            a_ref = a_here
        p_prev = p
        frame = frames[i + 1]
        c = _add(frame[3], _rot(frame, model.com[i]))
        r = _sub(c, p)
        a_c = _add(a_ref, _add(_cross(al, r), _cross(w, _cross(w, r))))
        m = model.mass[i]
        F.append(_scale(a_c, m))
        N.append(_add(_inertia_times(frame, model.inertia[i], al), _cross(w, _inertia_times(frame, model.inertia[i], w))))
        C.append(c)
    tau = np.empty(shape + (model.n,))
    if tip is not None:
        o = _tool(model, frames[-1])[3]
        f: Vec = tuple(np.broadcast_to(tip[..., k], shape) for k in range(3))  # type: ignore[assignment]
        nn: Vec = tuple(np.broadcast_to(tip[..., 3 + k], shape) for k in range(3))  # type: ignore[assignment]
        p_next = o
    else:
        f, nn, p_next = (zero, zero, zero), (zero, zero, zero), axes[-1][1]
    for i in reversed(range(model.n)):
        z, p = axes[i]
        # moment about p_i: own inertia forces plus what the outer links transmit
        nn = _add(_add(N[i], _cross(_sub(C[i], p), F[i])), _add(nn, _cross(_sub(p_next, p), f)))
        f = _add(F[i], f)
        tau[..., i] = _dot(z, f) if model.prismatic[i] else _dot(z, nn)
        p_next = p
    return tau


def friction_torque(model: SerialChain, qd: ArrayLike) -> Array:
    """Joint friction ``viscous qd + coulomb sign(qd)``, ``(..., n)``."""
    qd = check_q(model, qd, "qd")
    return model.viscous * qd + model.coulomb * np.sign(qd)


def inverse_dynamics(
    model: SerialChain,
    q: ArrayLike,
    qd: ArrayLike,
    qdd: ArrayLike,
    *,
    gravity: ArrayLike | None = None,
    tip_wrench: ArrayLike | None = None,
) -> Array:
    """Joint torques (forces for prismatic joints) for the motion ``(q, qd, qdd)``, ``(..., n)``.

    Parameters
    ----------
    gravity
        Gravitational acceleration in the base frame; ``model.gravity`` by default.
    tip_wrench
        ``(..., 6)`` ``[f; n]`` in world axes, the wrench the tool exerts on its environment at
        the tool origin (so ``tau`` gains ``J^T w``).

    >>> import leglab
    >>> puma = leglab.load("puma560")
    >>> tau = inverse_dynamics(puma, np.zeros(6), np.zeros(6), np.zeros(6))
    >>> tau.shape
    (6,)
    """
    _need_inertia(model)
    q, qd, qdd = check_q(model, q), check_q(model, qd, "qd"), check_q(model, qdd, "qdd")
    try:
        np.broadcast_shapes(q.shape, qd.shape, qdd.shape)
    except ValueError:
        raise ModelError(f"q, qd, qdd: batch shapes {q.shape}, {qd.shape}, {qdd.shape} do not broadcast") from None
    tip = None
    if tip_wrench is not None:
        tip = np.asarray(tip_wrench, float)
        if tip.shape[-1:] != (6,) or not np.all(np.isfinite(tip)):
            raise ModelError(f"tip_wrench: expected finite (..., 6) [fx, fy, fz, nx, ny, nz], got {tip.shape}")
    tau = _rnea(model, q, qd, qdd, _gravity_world(model, gravity), tip)
    return tau + model.armature * qdd + model.viscous * qd + model.coulomb * np.sign(qd)


def gravity_torque(model: SerialChain, q: ArrayLike, *, gravity: ArrayLike | None = None) -> Array:
    """``G(q)``: the joint torques that hold the chain still against gravity, ``(..., n)``."""
    _need_inertia(model)
    q = check_q(model, q)
    z = np.zeros(q.shape)
    return _rnea(model, q, z, z, _gravity_world(model, gravity), None)


def mass_matrix(model: SerialChain, q: ArrayLike) -> Array:
    """Joint-space mass matrix ``M(q)``, ``(..., n, n)``, symmetric positive definite.

    Compiled kernel by composite bodies (``M_jk``, ``j <= k``, is joint ``j``'s share of the
    momentum of links ``k..n`` moving with joint ``k``'s unit motion), plus the armature on the
    diagonal; its oracle :func:`mass_matrix_numpy` sums
    ``m_i Jv_i^T Jv_i + Jw_i^T (R_i I_i R_i^T) Jw_i`` over the COM Jacobians of every link.
    """
    from . import _dyn_kernel  # numba: loaded where a kernel runs, not with the module

    _need_inertia(model)
    q = check_q(model, q)
    Q = readonly(q.reshape(-1, model.n))  # read-only like _rnea's: frames is compiled once for both
    B = Q.shape[0]
    out = np.empty((B, model.n, model.n))
    args = _inertial(model)
    T = threads_for(B)
    if T == 1:
        _dyn_kernel.mass(*args, Q, out)  # type: ignore[call-arg]
    else:
        def part(lo: int, hi: int) -> None:
            _dyn_kernel.mass(*args, Q[lo:hi], out[lo:hi])  # type: ignore[call-arg]

        run_parts(part, B, T, grain=max(PARALLEL_FROM // 4, -(-B // (4 * T))))
    return out.reshape(q.shape + (model.n,))


def mass_matrix_numpy(model: SerialChain, q: ArrayLike) -> Array:
    """:func:`mass_matrix` by NumPy broadcasting, accumulated link by link (the oracle)."""
    _need_inertia(model)
    q = check_q(model, q)
    shape = q.shape[:-1]
    n = model.n
    frames = _walk(model, q)
    axes = _axes(model, frames)
    M = np.zeros(shape + (n, n))
    for i in range(n):
        frame = frames[i + 1]
        c = _add(frame[3], _rot(frame, model.com[i]))
        jv: list[Vec] = []
        jw: list[Vec | None] = []
        for j in range(i + 1):
            z, p = axes[j]
            if model.prismatic[j]:
                jv.append(z)
                jw.append(None)
            else:
                jv.append(_cross(z, _sub(c, p)))
                jw.append(z)
        Iw = [None if w is None else _inertia_times(frame, model.inertia[i], w) for w in jw]
        m = model.mass[i]
        for j in range(i + 1):
            for k in range(j + 1):
                val = m * _dot(jv[j], jv[k]) if m else 0.0
                wj, Ik = jw[j], Iw[k]
                if wj is not None and Ik is not None:
                    val = val + _dot(wj, Ik)
                M[..., j, k] += val
    M = M + np.swapaxes(np.tril(M, -1), -1, -2)
    return M + np.diag(model.armature)


def christoffel(model: SerialChain, q: ArrayLike) -> Array:
    """Christoffel symbols of the first kind ``Gamma[..., i, j, k]``, symmetric in ``j, k``."""
    _need_inertia(model)
    q = check_q(model, q)
    n = model.n
    zero = np.zeros(3)
    z = np.zeros(q.shape)
    E = np.eye(n)
    h_single = [_rnea(model, q, E[j], z, zero, None) for j in range(n)]  # h(e_j) = Gamma_ijj
    G = np.empty(q.shape[:-1] + (n, n, n))
    for j in range(n):
        G[..., :, j, j] = h_single[j]
        for k in range(j + 1, n):
            hjk = _rnea(model, q, E[j] + E[k], z, zero, None)
            G[..., :, j, k] = G[..., :, k, j] = 0.5 * (hjk - h_single[j] - h_single[k])
    return G


def coriolis_matrix(model: SerialChain, q: ArrayLike, qd: ArrayLike) -> Array:
    """Coriolis and centrifugal matrix ``C(q, qd)``, ``(..., n, n)``, from the Christoffel
    symbols: ``C_ij = sum_k Gamma_ijk qd_k``; ``C qd`` is the velocity-product torque and
    ``dM/dt - 2C`` is skew-symmetric."""
    qd = check_q(model, qd, "qd")
    return np.einsum("...ijk,...k->...ij", christoffel(model, q), qd)


def forward_dynamics(
    model: SerialChain,
    q: ArrayLike,
    qd: ArrayLike,
    tau: ArrayLike,
    *,
    gravity: ArrayLike | None = None,
    tip_wrench: ArrayLike | None = None,
) -> Array:
    """Joint accelerations ``qdd = M^-1 (tau - C qd - G - F)``, ``(..., n)``.

    Raises :class:`ConvergenceError` if the mass matrix is singular (a joint that moves no
    mass and has no armature).
    """
    q, qd, tau = check_q(model, q), check_q(model, qd, "qd"), check_q(model, tau, "tau")
    M = mass_matrix(model, q)
    zero = np.zeros(np.broadcast_shapes(q.shape, qd.shape))
    bias = inverse_dynamics(model, q, qd, zero, gravity=gravity, tip_wrench=tip_wrench)
    try:
        L = np.linalg.cholesky(M)
    except np.linalg.LinAlgError:
        raise ConvergenceError(
            f"{model.name}: the mass matrix is singular (a joint moves no mass; give the link mass or joint armature)"
        ) from None
    d = np.diagonal(L, axis1=-2, axis2=-1)
    if np.any(d < 1e-9 * np.max(d)):
        raise ConvergenceError(f"{model.name}: the mass matrix is numerically singular; give the joints some inertia")
    rhs = (tau - bias)[..., None]
    y = np.linalg.solve(L, rhs)
    return np.linalg.solve(np.swapaxes(L, -1, -2), y)[..., 0]


@dataclass(frozen=True)
class Energy:
    """Kinetic, potential and total mechanical energy (J), each ``(...)``."""

    kinetic: Array
    potential: Array

    @property
    def total(self) -> Array:
        return self.kinetic + self.potential


def energy(model: SerialChain, q: ArrayLike, qd: ArrayLike, *, gravity: ArrayLike | None = None) -> Energy:
    """``K = 1/2 qd^T M qd`` (that is, ``sum 1/2 m v.v + 1/2 w.I w`` plus armature) and
    ``V = -sum m g . c`` with the zero of potential at the base origin."""
    q, qd = check_q(model, q), check_q(model, qd, "qd")
    M = mass_matrix(model, q)
    K = 0.5 * np.einsum("...i,...ij,...j->...", qd, M, qd)
    g = _gravity_world(model, gravity)
    frames = _walk(model, q)
    V = np.zeros(q.shape[:-1])
    for i in range(model.n):
        c = _add(frames[i + 1][3], _rot(frames[i + 1], model.com[i]))
        V = V - model.mass[i] * (g[0] * c[0] + g[1] * c[1] + g[2] * c[2])
    return Energy(kinetic=K, potential=V)


@dataclass(frozen=True)
class Trajectory:
    """A simulated motion: ``t`` (T,), ``q``, ``qd``, ``qdd``, ``tau`` (T, n), energies (T,)."""

    t: Array
    q: Array
    qd: Array
    qdd: Array
    tau: Array
    kinetic: Array
    potential: Array

    @property
    def energy(self) -> Array:
        return self.kinetic + self.potential


def simulate(
    model: SerialChain,
    q0: ArrayLike,
    qd0: ArrayLike,
    t: ArrayLike,
    *,
    tau: ArrayLike | Callable[[float, Array, Array], ArrayLike] | None = None,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    method: str = "DOP853",
) -> Trajectory:
    """Integrate the equations of motion with SciPy's ``solve_ivp`` and sample at ``t``.

    ``tau`` is ``None`` (no actuation), an array ``(T, n)`` over ``t`` (linearly
    interpolated in between) or a callable ``tau(t, q, qd)``.
    """
    from scipy.integrate import solve_ivp

    q0, qd0 = check_q(model, q0, "q0"), check_q(model, qd0, "qd0")
    ts = np.asarray(t, float)
    if ts.ndim != 1 or ts.size < 2 or np.any(np.diff(ts) <= 0) or not np.all(np.isfinite(ts)):
        raise ModelError("t: expected an increasing 1-D array of at least two times")
    n = model.n
    table = None if tau is None or callable(tau) else np.asarray(tau, float)
    if table is not None and table.shape != (ts.size, n):
        raise ModelError(f"tau: expected shape ({ts.size}, {n}) over t, got {table.shape}")

    def torque(t_: float, q_: Array, qd_: Array) -> Array:
        if tau is None:
            return np.zeros(n)
        if callable(tau):
            return np.asarray(tau(t_, q_, qd_), float)
        assert table is not None
        return np.array([np.interp(t_, ts, table[:, k]) for k in range(n)])

    def rhs(t_: float, x: Array) -> Array:
        return np.concatenate([x[n:], forward_dynamics(model, x[:n], x[n:], torque(t_, x[:n], x[n:]))])

    sol = solve_ivp(rhs, (ts[0], ts[-1]), np.concatenate([q0, qd0]), t_eval=ts, rtol=rtol, atol=atol, method=method)
    if not sol.success:
        raise ConvergenceError(f"{model.name}: integration failed: {sol.message}")
    q, qd = sol.y[:n].T, sol.y[n:].T
    taus = np.array([torque(ti, qi, qdi) for ti, qi, qdi in zip(ts, q, qd, strict=True)])
    qdd = forward_dynamics(model, q, qd, taus)
    e = energy(model, q, qd)
    return Trajectory(t=ts, q=q, qd=qd, qdd=qdd, tau=taus, kinetic=e.kinetic, potential=e.potential)
