"""Inverse kinematics of DH chains: batched damped least squares and analytic planar IK.

The numeric solver is Levenberg-Marquardt on the task error
``e = [p_target - p; log(R_target R^T)]`` (world axes), restricted to the rows selected by
``mask``, with per-target adaptive damping, projection onto the joint limits and random
restarts (alternating between steps projected onto the limits and free steps whose answer
must then fall within them). The loop runs in a compiled kernel (``_ik_kernel``): a solve
is dozens of tiny FK/Jacobian/6x6 steps, where NumPy's per-operation overhead dominates.

The paper inverts ``J`` (and pre-multiplies by inverse link transforms); that fails for its
own 5R+1P planar leg, whose Jacobian has rank 4 everywhere. Damped least squares with a
task mask handles redundant and rank-deficient chains.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._threads import run_parts, workers
from .._types import Array
from ..errors import ModelError, UnreachableError
from ..spatial import as_finite, check_transform, inverse_transform
from ._ik_kernel import check_pose, solve_lm
from .kinematics import check_q, kernel_args, kernel_input
from .model import SerialChain

__all__ = ["IKResult", "inverse_kinematics", "planar_ik", "random_configuration"]

PARALLEL_TARGETS = 16  # targets from which a batch is cut into parts solved in threads (tens of us each)


@dataclass(frozen=True)
class IKResult:
    """Batched IK result; every field has the leading shape of the targets.

    Attributes
    ----------
    q : (..., n) best joint values found
    converged : (...,) bool, task error below ``tol`` (and within limits)
    iterations : (...,) iterations used, restarts included
    position_error : (...,) norm of the masked position error (m)
    orientation_error : (...,) norm of the masked orientation error (rad)
    """

    q: Array
    converged: NDArray[np.bool_]
    iterations: NDArray[np.int64]
    position_error: Array
    orientation_error: Array


def random_configuration(
    model: SerialChain, shape: tuple[int, ...] = (), rng: np.random.Generator | None = None
) -> Array:
    """Uniform random joint values within the limits, shape ``shape + (n,)``.

    Unlimited revolute joints draw from ``[-pi, pi]``; unlimited prismatic joints from
    ``[-1, 1]`` m.
    """
    rng = np.random.default_rng() if rng is None else rng
    lo, hi = _sampling_box(model)
    return lo + (hi - lo) * rng.random(shape + (model.n,))


def _sampling_box(model: SerialChain) -> tuple[Array, Array]:
    default = np.where(model.prismatic, 1.0, np.pi)
    lo = np.where(np.isfinite(model.qlim[:, 0]), model.qlim[:, 0], -default)
    hi = np.where(np.isfinite(model.qlim[:, 1]), model.qlim[:, 1], default)
    return lo, hi


def _task(model: SerialChain, target: ArrayLike, mask: ArrayLike | None) -> tuple[Array, Array, NDArray[np.bool_]]:
    """Return target positions (..., 3), rotations (..., 3, 3) and the 6-row mask."""
    t = as_finite(target, "target")
    if t.shape[-2:] == (4, 4):
        check_transform(t, "target")
        p, R = t[..., :3, 3], t[..., :3, :3]
        default = np.ones(6, bool)
    elif t.shape[-1:] == (3,):
        p = t
        R = np.broadcast_to(np.eye(3), t.shape[:-1] + (3, 3))
        default = np.array([1, 1, 1, 0, 0, 0], bool)
    else:
        raise ModelError(
            f"target: expected a 4x4 pose or a 3-vector position (with leading batch "
            f"dimensions), got shape {t.shape}"
        )
    if mask is None:
        m = default
    else:
        m = np.asarray(mask, bool)
        if m.shape != (6,):
            raise ModelError(f"mask: expected 6 booleans [vx, vy, vz, wx, wy, wz], got {m.shape}")
        if not m.any():
            raise ModelError("mask: selects no task row")
        if t.shape[-1:] == (3,) and m[3:].any():
            raise ModelError("mask: a position target has no orientation rows to select")
    return p, R, m


def inverse_kinematics(
    model: SerialChain,
    target: ArrayLike,
    *,
    q0: ArrayLike | None = None,
    mask: ArrayLike | None = None,
    tol: float = 1e-10,
    max_iter: int = 100,
    restarts: int = 20,
    respect_limits: bool = True,
    rng: np.random.Generator | int | None = None,
) -> IKResult:
    """Solve ``FK(q) = target`` for one or many targets by damped least squares.

    Parameters
    ----------
    model
        The chain.
    target
        A pose ``(..., 4, 4)`` (``T_world_tool``) or a position ``(..., 3)``.
    q0
        Initial guess ``(n,)`` or ``(..., n)``; the middle of the limits by default.
    mask
        Six booleans selecting the task rows ``[x, y, z, wx, wy, wz]``; all rows for a
        pose, the position rows for a position. A planar leg uses e.g. ``[1, 1, 0, 0, 0, 1]``.
    tol
        Convergence on the masked position error (m) and orientation error (rad).
    max_iter
        Iterations per attempt; ``restarts`` further attempts start from random
        configurations within the limits for the targets still unsolved.
    respect_limits
        Project every step onto the joint limits.
    rng
        Seed or generator for the restarts (reproducible by default: seed 0).

    Returns
    -------
    IKResult
        An unreachable target gives ``converged=False`` and the best residual found.

    Examples
    --------
    >>> from leglab.chain import serial_chain, forward_kinematics
    >>> arm = serial_chain(a=[1.0, 1.0])
    >>> res = inverse_kinematics(arm, [1.2, 0.7, 0.0])
    >>> bool(res.converged), float(res.position_error) < 1e-10
    (True, True)
    """
    static = _static(model, respect_limits)
    p_t, R_t, m, batch = _fast_task(target, mask)
    if p_t is None:
        p_t, R_t, m = _task(model, target, mask)
        batch = p_t.shape[:-1]
    B = math.prod(batch)
    if B == 0:
        raise ModelError(f"target: an empty batch (shape {np.shape(target)}); give at least one target")
    if not (isinstance(max_iter, (int, np.integer)) and max_iter >= 1):
        raise ModelError(f"max_iter: expected a positive whole number, got {max_iter!r}")
    if not (isinstance(restarts, (int, np.integer)) and restarts >= 0):
        raise ModelError(f"restarts: expected a whole number >= 0, got {restarts!r}")
    if not (isinstance(tol, (int, float, np.floating)) and math.isfinite(tol) and tol > 0):
        raise ModelError(f"tol: expected a positive number, got {tol!r}")
    p_t = np.ascontiguousarray(p_t.reshape(B, 3))
    if R_t.shape != batch + (3, 3):
        R_t = np.broadcast_to(R_t, batch + (3, 3))
    R_t = np.ascontiguousarray(R_t.reshape(B, 3, 3))
    lo, hi, lim_lo, lim_hi, mid, q_mid = static
    if q0 is None:
        q = np.empty((B, model.n))
        q[:] = q_mid
        planar = model.__dict__.get("_ik_planar")
        if planar is None:
            planar = _is_planar_rr(model)
            object.__setattr__(model, "_ik_planar", planar)
        if planar:
            q = np.ascontiguousarray(_analytic_seed(model, p_t, R_t, m, q))
    else:
        q = np.ascontiguousarray(np.broadcast_to(check_q(model, q0, "q0"), batch + (model.n,)).reshape(B, model.n))
    U = _unit_draws(rng, (B, int(restarts), model.n))
    q_out = np.empty((B, model.n))
    pos = np.empty(B)
    ori = np.empty(B)
    iters = np.zeros(B, np.int64)
    done = np.zeros(B, np.bool_)
    # C-contiguous writable inputs (copies where not): the kernel compiles one signature
    ins = (kernel_input(p_t), kernel_input(R_t), kernel_input(m), kernel_input(q), kernel_input(U))
    geo = kernel_args(model)
    tol, max_iter = float(tol), int(max_iter)
    T = 1 if B < PARALLEL_TARGETS else workers()
    if T == 1:
        solve_lm(*geo, *ins, lo, hi, lim_lo, lim_hi, mid, tol, max_iter, q_out, pos, ori, iters, done)  # type: ignore[call-arg]
    else:
        p_r, R_r, m_r, q_r, U_r = ins

        def part(i: int, j: int) -> None:
            solve_lm(*geo, p_r[i:j], R_r[i:j], m_r, q_r[i:j], U_r[i:j], lo, hi, lim_lo, lim_hi, mid, tol, max_iter,  # type: ignore[call-arg]
                     q_out[i:j], pos[i:j], ori[i:j], iters[i:j], done[i:j])

        run_parts(part, B, T, grain=max(4, -(-B // (4 * T))))
    return IKResult(
        q=q_out.reshape(batch + (model.n,)),
        converged=done.reshape(batch),
        iterations=iters.reshape(batch),
        position_error=pos.reshape(batch),
        orientation_error=ori.reshape(batch),
    )


_POSITION_MASK = np.array([1, 1, 1, 0, 0, 0], bool)
_POSE_MASK = np.ones(6, bool)
_EYE3 = np.eye(3)
_MESSAGES = {1: "contains NaN or infinity", 3: "rotation part is a reflection (det < 0)",
             4: "last row must be [0, 0, 0, 1]"}


def _fast_task(target: ArrayLike, mask: ArrayLike | None) -> tuple[Any, Any, Any, tuple[int, ...]]:
    """One 4x4 pose or one 3-vector without a mask: validated in the compiled kernel
    (``(None, ...)`` for anything else, which :func:`_task` then checks)."""
    if mask is not None or not isinstance(target, np.ndarray) or target.dtype != np.float64:
        return None, None, None, ()
    if target.shape == (4, 4):
        code, err = check_pose(kernel_input(target), 1e-6)  # C-contiguous writable: one signature
        if code:
            msg = f"rotation part is not orthonormal (error {err:.2e})" if code == 2 else _MESSAGES[code]
            raise ModelError(f"target: {msg}")
        return target[:3, 3], target[:3, :3], _POSE_MASK, ()
    if target.shape == (3,):
        if not np.isfinite(target).all():
            raise ModelError("target: contains NaN or infinity")
        return target, _EYE3, _POSITION_MASK, ()
    return None, None, None, ()


def _static(model: SerialChain, respect_limits: bool) -> tuple[Array, ...]:
    """Per-model arrays every solve needs (derived once from the frozen model): the sampling
    box, the limits the steps respect, the middle of the limits and the default start."""
    key = "_ik_static_limits" if respect_limits else "_ik_static_free"
    got = model.__dict__.get(key)
    if got is None:
        lo, hi = _sampling_box(model)
        lim_lo = model.qlim[:, 0] if respect_limits else np.full(model.n, -np.inf)
        lim_hi = model.qlim[:, 1] if respect_limits else np.full(model.n, np.inf)
        q_mid = np.clip(_middle(model.qlim[:, 0], model.qlim[:, 1]), lim_lo, lim_hi)
        got = tuple(np.ascontiguousarray(x, float) for x in (lo, hi, lim_lo, lim_hi, _middle(lim_lo, lim_hi), q_mid))
        for x in got:
            x.flags.writeable = False
        object.__setattr__(model, key, got)
    return got


@functools.lru_cache(maxsize=1)
def _seed0_stream(count: int) -> Array:
    """The first ``count`` uniform draws of ``default_rng(0)``: the restarts of every call with
    the default seed start from the same numbers, so they are drawn once (private: only the
    kernel reads them, nothing writes them)."""
    return np.random.default_rng(0).random(count)


def _unit_draws(rng: np.random.Generator | int | None, shape: tuple[int, ...]) -> Array:
    """Uniform draws on [0, 1) for the restarts; the default seed's are the same every call."""
    count = math.prod(shape)
    if rng is None and count <= 4096:
        return _seed0_stream(4096)[:count].reshape(shape)
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(0 if rng is None else rng)
    return gen.random(shape)


def _middle(lo: Array, hi: Array) -> Array:
    """Middle of each joint range; 0 where a side is unlimited."""
    finite = np.isfinite(lo) & np.isfinite(hi)
    return np.where(finite, 0.5 * (np.where(finite, lo, 0.0) + np.where(finite, hi, 0.0)), 0.0)


def _is_planar_rr(model: SerialChain) -> bool:
    return (
        model.n in (2, 3)
        and model.is_dh
        and not model.prismatic.any()
        and bool(np.all(np.abs(model.alpha) < 1e-12))
        and bool(np.allclose(model.base[2, :3], [0, 0, 1]))
        and bool(np.allclose(model.tool[2, :3], [0, 0, 1]))
    )


def _planar_solve(model: SerialChain, t: Array, elbow: int) -> tuple[Array, NDArray[np.bool_], Array]:
    """Closed-form planar 2R/3R IK: joint values, reachable flags and the reach shortfall."""
    n = model.n
    Tb = inverse_transform(model.base)
    xy = np.einsum("ij,...j->...i", Tb[:2, :2], t[..., :2]) + Tb[:2, 3]
    base_heading = np.arctan2(model.base[1, 0], model.base[0, 0])
    tool_xy = model.tool[:2, 3]
    tool_heading = np.arctan2(model.tool[1, 0], model.tool[0, 0])
    if n == 3:
        phi = t[..., 2] - base_heading - tool_heading  # heading of frame 3
        last = np.array([model.a[2] + tool_xy[0], tool_xy[1]])
        c, s = np.cos(phi), np.sin(phi)
        wrist = xy - np.stack([c * last[0] - s * last[1], s * last[0] + c * last[1]], axis=-1)
        l2, beta = float(model.a[1]), 0.0
    else:
        wrist = xy
        v = np.array([model.a[1] + tool_xy[0], tool_xy[1]])
        l2, beta = float(np.hypot(*v)), float(np.arctan2(v[1], v[0]))
    l1 = float(model.a[0])
    r = np.sqrt(np.einsum("...i,...i->...", wrist, wrist))
    shortfall = np.abs(r - np.clip(r, abs(l1 - l2), l1 + l2))
    c2 = np.clip((r**2 - l1**2 - l2**2) / (2 * l1 * l2), -1.0, 1.0)
    t2 = elbow * np.arccos(c2)
    t1 = np.arctan2(wrist[..., 1], wrist[..., 0]) - np.arctan2(l2 * np.sin(t2), l1 + l2 * np.cos(t2))
    angles = [t1, t2 - beta]
    if n == 3:
        angles.append(phi - t1 - (t2 - beta))
    q = np.stack(angles, axis=-1) - (model.theta + model.offset)
    return np.angle(np.exp(1j * q)), shortfall <= 1e-12, shortfall


def planar_ik(model: SerialChain, target: ArrayLike, *, elbow: int = 1) -> Array:
    """Closed-form IK of a planar 2R (position) or 3R (position and heading) chain.

    The chain must be all-revolute with every ``alpha = 0`` (it moves in the base xy
    plane). ``target`` is ``(..., 3)`` ``[x, y, phi]`` in the world frame for a 3R chain
    (``phi`` the tool heading about the base z axis) or ``(..., 2)`` ``[x, y]`` for a 2R
    chain; a tool offset in the last link's xy plane is allowed. ``elbow`` = +1 or -1 picks
    the branch (sign of the middle joint's angle). :func:`inverse_kinematics` uses it as
    its starting guess on such chains.

    Raises :class:`UnreachableError` if any target is out of reach.

    >>> from leglab.chain import serial_chain
    >>> planar_ik(serial_chain(a=[1.0, 1.0]), [1.0, 1.0]).round(12)
    array([0.        , 1.57079633])
    """
    if not _is_planar_rr(model):
        raise ModelError(f"{model.name}: planar_ik needs a planar 2R or 3R chain (all alpha = 0)")
    t = as_finite(target, "target")
    if t.shape[-1] != model.n:
        raise ModelError(f"target: a planar {model.n}R chain takes {model.n} values per target, got {t.shape}")
    q, ok, shortfall = _planar_solve(model, t, elbow)
    if not np.all(ok):
        raise UnreachableError(f"target out of reach of {model.name} by {float(shortfall.max()):.6g} m")
    return q


def _analytic_seed(model: SerialChain, p_t: Array, R_t: Array, m: NDArray[np.bool_], q: Array) -> Array:
    """Replace the starting guess by a closed-form solution within the limits, where one exists."""
    task_ok = (model.n == 2 and not m[3:].any()) or (model.n == 3 and m[5])
    if not (_is_planar_rr(model) and task_ok):
        return q
    heading = np.arctan2(R_t[:, 1, 0], R_t[:, 0, 0])
    t = np.column_stack([p_t[:, :2], heading]) if model.n == 3 else p_t[:, :2]
    for elbow in (-1, 1):
        qa, ok, _ = _planar_solve(model, t, elbow)
        qa = qa + 2 * np.pi * np.round((_middle(model.qlim[:, 0], model.qlim[:, 1]) - qa) / (2 * np.pi))
        ok &= np.all((qa >= model.qlim[:, 0]) & (qa <= model.qlim[:, 1]), axis=-1)
        q = np.where(ok[:, None], qa, q)
    return q
