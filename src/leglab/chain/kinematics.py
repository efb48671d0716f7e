"""Forward kinematics, geometric Jacobian and its time derivative of serial chains (DH or
general placements).

Every function broadcasts over leading dimensions: ``q`` of shape ``(..., n)``.
Velocities are expressed in the world frame (the frame of ``T_world_base``, identity by
default) with rows ``[vx, vy, vz, wx, wy, wz]`` for the tool-frame origin.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._threads import run_parts, workers
from .._types import Array
from ..errors import ModelError
from .model import Convention, SerialChain

__all__ = [
    "check_q",
    "dh_transforms",
    "link_frames",
    "forward_kinematics",
    "joint_axes",
    "jacobian",
    "jacobian_dot",
    "tip_velocity",
    "tip_acceleration",
    "pose_and_jacobian",
    "forward_kinematics_numpy",
    "jacobian_numpy",
]


def check_q(model: SerialChain, q: ArrayLike, name: str = "q") -> Array:
    """Validate a joint array of shape ``(..., n)``: finite numbers, last axis ``n``."""
    if np.iscomplexobj(q):  # NumPy would drop the imaginary part with only a warning
        raise ModelError(f"{name}: expected real numbers, got complex values")
    try:
        arr = np.asarray(q, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ModelError(f"{name}: expected numbers, got {q!r}") from exc
    if arr.ndim == 0 or arr.shape[-1] != model.n:
        raise ModelError(
            f"{name}: expected {model.n} joint values (shape (..., {model.n})) for "
            f"{model.name!r}, got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise ModelError(f"{name}: contains NaN or infinity")
    return arr


def dh_transforms(model: SerialChain, q: ArrayLike) -> Array:
    """Link transforms ``A_i = T_{i-1}_i``, shape ``(..., n, 4, 4)``.

    Standard DH: ``A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha)``. Modified DH (Craig):
    ``A_i = Rx(alpha) Tx(a) Rz(theta) Tz(d)`` with ``a, alpha`` of the previous link.
    The prismatic transform is the pure translation ``Tz(d)`` with an identity rotation
    (the paper's Eq. 8 has a stray 1 at row 1, column 2, a shear; it is not used).
    General placements: ``A_i = placement[i] Rz(q_i + offset_i)`` (or ``Tz``).
    """
    q = check_q(model, q)
    var = q + model.offset
    if model.placement is not None:
        mot = np.broadcast_to(np.eye(4), q.shape + (4, 4)).copy()
        c, s = np.cos(var), np.sin(var)
        rev = ~model.prismatic
        mot[..., 0, 0] = np.where(rev, c, 1.0)
        mot[..., 0, 1] = np.where(rev, -s, 0.0)
        mot[..., 1, 0] = np.where(rev, s, 0.0)
        mot[..., 1, 1] = np.where(rev, c, 1.0)
        mot[..., 2, 3] = np.where(rev, 0.0, var)
        return np.asarray(model.placement @ mot)
    theta = np.where(model.prismatic, model.theta, model.theta + var)
    d = np.where(model.prismatic, model.d + var, model.d)
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(model.alpha), np.sin(model.alpha)
    a = model.a
    A = np.zeros(q.shape + (4, 4))
    if model.convention is Convention.STANDARD:
        A[..., 0, 0] = ct
        A[..., 0, 1] = -st * ca
        A[..., 0, 2] = st * sa
        A[..., 0, 3] = a * ct
        A[..., 1, 0] = st
        A[..., 1, 1] = ct * ca
        A[..., 1, 2] = -ct * sa
        A[..., 1, 3] = a * st
        A[..., 2, 1] = sa
        A[..., 2, 2] = ca
        A[..., 2, 3] = d
    else:
        A[..., 0, 0] = ct
        A[..., 0, 1] = -st
        A[..., 0, 3] = a
        A[..., 1, 0] = st * ca
        A[..., 1, 1] = ct * ca
        A[..., 1, 2] = -sa
        A[..., 1, 3] = -d * sa
        A[..., 2, 0] = st * sa
        A[..., 2, 1] = ct * sa
        A[..., 2, 2] = ca
        A[..., 2, 3] = d * ca
    A[..., 3, 3] = 1.0
    return A


# Internally a frame is four 3-vectors (x, y, z axes and origin), each a tuple of three
# broadcast arrays of the batch shape. Writing the DH product, the Jacobian and its
# derivative component by component on contiguous arrays is 3-10x faster than batched
# 4x4 products and cross products on (..., 3) arrays, with the same numbers (tests compare
# against the matrix product of :func:`dh_transforms` and against Pinocchio).
Vec = tuple[Any, Any, Any]
Frame = tuple[Vec, Vec, Vec, Vec]


def _cross(a: Vec, b: Vec) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _sub(a: Vec, b: Vec) -> Vec:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _walk(model: SerialChain, q: Array) -> list[Frame]:
    """Frames 0..n (base first) of the chain at ``q`` as component tuples."""
    var = np.moveaxis(q + model.offset, -1, 0)  # (n, ...): one contiguous array per joint
    per_joint = (model.n,) + (1,) * (var.ndim - 1)
    theta = model.theta.reshape(per_joint) + np.where(model.prismatic.reshape(per_joint), 0.0, var)
    ct, st = np.cos(theta), np.sin(theta)
    base = model.base
    X, Y, Z, P = ((base[0, k], base[1, k], base[2, k]) for k in range(4))
    frames: list[Frame] = [(X, Y, Z, P)]
    standard = model.convention is Convention.STANDARD
    place = model.placement
    for i in range(model.n):
        c, s = ct[i], st[i]
        if place is not None:  # placement[i], then Rz(theta) Tz(d) about the new z
            t = place[i]
            Xp, Yp, Zp = (tuple(X[r] * t[0, k] + Y[r] * t[1, k] + Z[r] * t[2, k] for r in range(3)) for k in range(3))
            P = tuple(P[r] + X[r] * t[0, 3] + Y[r] * t[1, 3] + Z[r] * t[2, 3] for r in range(3))
            if model.prismatic[i]:
                di = var[i]
                X, Y, Z = Xp, Yp, Zp
                P = (P[0] + di * Z[0], P[1] + di * Z[1], P[2] + di * Z[2])
            else:
                X, Y, Z = (
                    (c * Xp[0] + s * Yp[0], c * Xp[1] + s * Yp[1], c * Xp[2] + s * Yp[2]),
                    (c * Yp[0] - s * Xp[0], c * Yp[1] - s * Xp[1], c * Yp[2] - s * Xp[2]),
                    Zp,
                )
            frames.append((X, Y, Z, P))
            continue
        ca, sa = float(np.cos(model.alpha[i])), float(np.sin(model.alpha[i]))
        a = float(model.a[i])
        di = model.d[i] + var[i] if model.prismatic[i] else float(model.d[i])
        if standard:  # Rz(theta) Tz(d) Tx(a) Rx(alpha)
            u = (X[0] * c + Y[0] * s, X[1] * c + Y[1] * s, X[2] * c + Y[2] * s)
            w = (Y[0] * c - X[0] * s, Y[1] * c - X[1] * s, Y[2] * c - X[2] * s)
            P = tuple(P[k] + a * u[k] + di * Z[k] for k in range(3))
            X, Y, Z = (
                u,
                (ca * w[0] + sa * Z[0], ca * w[1] + sa * Z[1], ca * w[2] + sa * Z[2]),
                (ca * Z[0] - sa * w[0], ca * Z[1] - sa * w[1], ca * Z[2] - sa * w[2]),
            )
        else:  # Rx(alpha) Tx(a) Rz(theta) Tz(d)
            Yr = (ca * Y[0] + sa * Z[0], ca * Y[1] + sa * Z[1], ca * Y[2] + sa * Z[2])
            Zr = (ca * Z[0] - sa * Y[0], ca * Z[1] - sa * Y[1], ca * Z[2] - sa * Y[2])
            P = tuple(P[k] + a * X[k] + di * Zr[k] for k in range(3))
            X, Y, Z = (
                (c * X[0] + s * Yr[0], c * X[1] + s * Yr[1], c * X[2] + s * Yr[2]),
                (c * Yr[0] - s * X[0], c * Yr[1] - s * X[1], c * Yr[2] - s * X[2]),
                Zr,
            )
        frames.append((X, Y, Z, P))
    return frames


def _tool(model: SerialChain, last: Frame) -> Frame:
    """The tool frame ``last @ tool`` as component tuples."""
    t = model.tool
    if np.array_equal(t, np.eye(4)):
        return last
    X, Y, Z, P = last
    cols = []
    for k in range(3):
        cols.append(tuple(X[r] * t[0, k] + Y[r] * t[1, k] + Z[r] * t[2, k] for r in range(3)))
    Pt = tuple(P[r] + X[r] * t[0, 3] + Y[r] * t[1, 3] + Z[r] * t[2, 3] for r in range(3))
    return (cols[0], cols[1], cols[2], Pt)


def _to_matrix(frame: Frame, shape: tuple[int, ...]) -> Array:
    out = np.empty(shape + (4, 4))
    for k, col in enumerate(frame):
        for r in range(3):
            out[..., r, k] = col[r]
    out[..., 3, :] = (0.0, 0.0, 0.0, 1.0)
    return out


def link_frames(model: SerialChain, q: ArrayLike) -> Array:
    """World poses of the base and of every link frame, shape ``(..., n + 1, 4, 4)``.

    Frame 0 is ``T_world_base``; frame ``i`` is ``T_world_base A_1 ... A_i``. The tool
    transform is not included (see :func:`forward_kinematics`).

    >>> from leglab.chain import serial_chain
    >>> link_frames(serial_chain(a=[1.0, 1.0]), [0.0, np.pi / 2])[-1, :3, 3].round(12)
    array([1., 1., 0.])
    """
    q = check_q(model, q)
    frames = _walk(model, q)
    return np.stack([_to_matrix(f, q.shape[:-1]) for f in frames], axis=-3)


PARALLEL_FROM = 2048  # configurations from which a batch is cut into parts run in threads


def kernel_args(model: SerialChain) -> tuple[Any, ...]:
    """``model.kernel_geometry`` and ``model.tool`` as the compiled kernels take them: private
    C-contiguous float64 copies (bool for ``prismatic``), so each kernel compiles one signature
    whatever arrays the model was built from (derived once from the frozen model; writable,
    which numba checks faster per call than read-only arrays, and nothing writes them)."""
    got = model.__dict__.get("_kernel_args")
    if got is None:
        conv, pris, *rest = model.kernel_geometry
        got = (int(conv), np.array(pris, np.bool_, order="C"),
               *(np.array(x, np.float64, order="C") for x in (*rest, model.tool)))
        object.__setattr__(model, "_kernel_args", got)
    return got


def kernel_input(a: NDArray[Any]) -> NDArray[Any]:
    """``a`` if it is C-contiguous and writable, else a C-contiguous copy: the one layout the
    kernels are compiled for (the kernels do not write their inputs)."""
    return a if a.flags.c_contiguous and a.flags.writeable else np.array(a, order="C")


def threads_for(B: int, threads: int | None = None) -> int:
    """Threads a batch of ``B`` configurations runs in: one below :data:`PARALLEL_FROM`."""
    return 1 if B < PARALLEL_FROM else workers() if threads is None else max(1, int(threads))


def _kernel(model: SerialChain, q: Array, want_T: bool, want_J: bool) -> tuple[Array, Array]:
    """Tool poses (B..., 4, 4) and Jacobians (B..., 6, n) from the compiled kernel."""
    from . import _kin_kernel  # numba: loaded where a kernel runs, not with the module

    shape = q.shape[:-1]
    Q = kernel_input(q.reshape(-1, model.n))
    B = Q.shape[0]
    T = np.empty((B if want_T else 1, 4, 4))
    J = np.empty((B if want_J else 1, 6, model.n))
    args = kernel_args(model)
    T_ = threads_for(B)
    if T_ == 1:
        _kin_kernel.rows(*args, Q, T, J, want_T, want_J)  # type: ignore[call-arg]
    else:
        def part(lo: int, hi: int) -> None:
            _kin_kernel.rows(*args, Q[lo:hi], T[lo:hi] if want_T else T, J[lo:hi] if want_J else J, want_T, want_J)  # type: ignore[call-arg]

        run_parts(part, B, T_, grain=max(PARALLEL_FROM // 4, -(-B // (4 * T_))))
    return T.reshape(shape + (4, 4)) if want_T else T, J.reshape(shape + (6, model.n)) if want_J else J


def forward_kinematics(model: SerialChain, q: ArrayLike) -> Array:
    """World pose of the tool frame ``T_world_tool``, shape ``(..., 4, 4)`` (compiled kernel;
    :func:`forward_kinematics_numpy` is its oracle).

    >>> from leglab.chain import serial_chain
    >>> forward_kinematics(serial_chain(a=[1.0, 1.0]), [np.pi / 2, 0.0])[:3, 3].round(12)
    array([0., 2., 0.])
    """
    q = check_q(model, q)
    return _kernel(model, q, True, False)[0]


def forward_kinematics_numpy(model: SerialChain, q: ArrayLike) -> Array:
    """:func:`forward_kinematics` by NumPy broadcasting (the kernel's oracle)."""
    q = check_q(model, q)
    return _to_matrix(_tool(model, _walk(model, q)[-1]), q.shape[:-1])


def _axes(model: SerialChain, frames: list[Frame]) -> list[tuple[Vec, Vec]]:
    """(axis, point) of every joint: standard DH z_{i-1} at o_{i-1}; modified z_i at o_i."""
    sel = frames[:-1] if model.convention is Convention.STANDARD else frames[1:]
    return [(f[2], f[3]) for f in sel]


def joint_axes(frames: Array, model: SerialChain) -> tuple[Array, Array]:
    """Unit axes ``z`` and points ``p`` of every joint in the world, each ``(..., n, 3)``,
    from the frames of :func:`link_frames`.

    Standard DH: joint ``i`` moves about/along ``z_{i-1}`` through ``o_{i-1}``; modified
    DH: about/along ``z_i`` through ``o_i``.
    """
    sel = frames[..., :-1, :, :] if model.convention is Convention.STANDARD else frames[..., 1:, :, :]
    return sel[..., :3, 2], sel[..., :3, 3]


def _jac(model: SerialChain, frames: list[Frame], o: Vec, shape: tuple[int, ...]) -> Array:
    J = np.zeros(shape + (6, model.n))
    for j, (z, p) in enumerate(_axes(model, frames)):
        if model.prismatic[j]:
            for r in range(3):
                J[..., r, j] = z[r]
        else:
            lin = _cross(z, _sub(o, p))
            for r in range(3):
                J[..., r, j] = lin[r]
                J[..., 3 + r, j] = z[r]
    return J


def jacobian(model: SerialChain, q: ArrayLike) -> Array:
    """Geometric Jacobian of the tool-frame origin, world axes, shape ``(..., 6, n)``.

    Column ``i``: revolute ``[z_i x (o_tool - p_i); z_i]``, prismatic ``[z_i; 0]``, with
    ``z_i, p_i`` the joint's axis and a point on it (:func:`joint_axes`).
    """
    q = check_q(model, q)
    return _kernel(model, q, False, True)[1]


def jacobian_numpy(model: SerialChain, q: ArrayLike) -> Array:
    """:func:`jacobian` by NumPy broadcasting (the kernel's oracle)."""
    q = check_q(model, q)
    frames = _walk(model, q)
    return _jac(model, frames, _tool(model, frames[-1])[3], q.shape[:-1])


def pose_and_jacobian(model: SerialChain, q: ArrayLike) -> tuple[Array, Array]:
    """``(forward_kinematics, jacobian)`` at ``q`` from one pass over the chain."""
    q = check_q(model, q)
    return _kernel(model, q, True, True)


def _jac_and_dot(model: SerialChain, q: Array, qd: Array) -> tuple[Array, Array]:
    shape = np.broadcast_shapes(q.shape, qd.shape)[:-1]
    q = np.broadcast_to(q, shape + (model.n,))
    frames = _walk(model, q)
    o = _tool(model, frames[-1])[3]
    J = _jac(model, frames, o, shape)
    odot = np.einsum("...ij,...j->...i", J[..., :3, :], qd)
    odot_v: Vec = (odot[..., 0], odot[..., 1], odot[..., 2])
    Jd = np.zeros(shape + (6, model.n))
    qdj = np.moveaxis(np.broadcast_to(qd, shape + (model.n,)), -1, 0)
    zero = np.zeros(shape)
    w: Vec = (zero, zero, zero)  # angular velocity of the link carrying the current axis
    v: Vec = (zero, zero, zero)  # velocity of the current axis point
    axes = _axes(model, frames)
    for j, (z, p) in enumerate(axes):
        zdot = _cross(w, z)
        if model.prismatic[j]:
            for r in range(3):
                Jd[..., r, j] = zdot[r]
        else:
            lin1 = _cross(zdot, _sub(o, p))
            lin2 = _cross(z, _sub(odot_v, v))
            for r in range(3):
                Jd[..., r, j] = lin1[r] + lin2[r]
                Jd[..., 3 + r, j] = zdot[r]
        if j + 1 < model.n:  # carry w and v across joint j to the next axis point
            if model.prismatic[j]:
                v = tuple(v[r] + z[r] * qdj[j] for r in range(3))
            else:
                w = tuple(w[r] + z[r] * qdj[j] for r in range(3))
            arm = _cross(w, _sub(axes[j + 1][1], p))
            v = (v[0] + arm[0], v[1] + arm[1], v[2] + arm[2])
    return J, Jd


def jacobian_dot(model: SerialChain, q: ArrayLike, qd: ArrayLike) -> Array:
    """Time derivative of :func:`jacobian` along the motion ``qd``, shape ``(..., 6, n)``.

    Analytic: joint ``j``'s axis turns with the angular velocity ``w_j`` of the link that
    carries it, ``zdot_j = w_j x z_j``, and its point moves with ``pdot_j`` (both carried
    joint to joint in one pass); then a revolute column is
    ``[zdot_j x (o - p_j) + z_j x (odot - pdot_j); zdot_j]`` and a prismatic one
    ``[zdot_j; 0]``.
    """
    return _jac_and_dot(model, check_q(model, q), check_q(model, qd, "qd"))[1]


def tip_velocity(model: SerialChain, q: ArrayLike, qd: ArrayLike) -> Array:
    """Tool-origin twist ``J qd`` ``[v; w]`` in world axes, shape ``(..., 6)``."""
    qd = check_q(model, qd, "qd")
    return np.einsum("...ij,...j->...i", jacobian(model, q), qd)


def tip_acceleration(model: SerialChain, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array:
    """Tool-origin acceleration ``J qdd + Jdot qd`` ``[a; alpha]``, shape ``(..., 6)``.

    ``a`` is the classical (not spatial) linear acceleration of the tool origin.
    """
    qdd_a = check_q(model, qdd, "qdd")
    qd_a = check_q(model, qd, "qd")
    J, Jd = _jac_and_dot(model, check_q(model, q), qd_a)
    return np.einsum("...ij,...j->...i", J, qdd_a) + np.einsum("...ij,...j->...i", Jd, qd_a)
