"""Broadcasting rotation and homogeneous-transform helpers.

All functions accept leading batch dimensions ``...`` and broadcast over them.
Transforms are named by frames: ``T_a_b`` maps coordinates in frame *b* to frame *a*, so
``T_a_c = T_a_b @ T_b_c``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ._types import Array
from .errors import ModelError

__all__ = [
    "rot_x",
    "rot_z",
    "rotation_rpy",
    "rpy_from_matrix",
    "rpy_from_quat",
    "quat_from_rpy",
    "transform",
    "inverse_transform",
    "rotation_log",
    "skew",
    "check_transform",
    "as_finite",
]


def as_finite(x: ArrayLike, name: str) -> Array:
    """Return ``x`` as a float array, raising :class:`ModelError` if it is not finite."""
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ModelError(f"{name}: expected numbers, got {x!r}") from exc
    if not np.all(np.isfinite(a)):
        raise ModelError(f"{name}: contains NaN or infinity")
    return a


def rot_x(angle: ArrayLike) -> Array:
    """Rotation matrices about x, shape ``(..., 3, 3)``.

    >>> rot_x(np.pi / 2).round(12)
    array([[ 1.,  0.,  0.],
           [ 0.,  0., -1.],
           [ 0.,  1.,  0.]])
    """
    a = np.asarray(angle, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([o, z, z, z, c, -s, z, s, c], axis=-1).reshape(a.shape + (3, 3))


def rot_z(angle: ArrayLike) -> Array:
    """Rotation matrices about z, shape ``(..., 3, 3)``."""
    a = np.asarray(angle, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([c, -s, z, s, c, z, z, z, o], axis=-1).reshape(a.shape + (3, 3))


def rotation_rpy(roll: ArrayLike, pitch: ArrayLike, yaw: ArrayLike) -> Array:
    """``R = Rz(yaw) Ry(pitch) Rx(roll)`` (URDF's ``rpy``, a walk's body attitude), shape
    ``(..., 3, 3)`` over the broadcast shape of the three angles (rad).

    >>> rotation_rpy(0.0, 0.0, np.pi / 2).round(12)
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [-0.,  0.,  1.]])
    """
    r, p, y = (np.asarray(a, float) for a in (roll, pitch, yaw))
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.stack([
        np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], axis=-1),
        np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], axis=-1),
        np.stack([-sp, cp * sr, cp * cr], axis=-1),
    ], axis=-2)


def rpy_from_matrix(R: ArrayLike) -> Array:
    """``(roll, pitch, yaw)`` ``(..., 3)`` of rotations ``R = Rz(yaw) Ry(pitch) Rx(roll)``
    ``(..., 3, 3)``, pitch in ``[-pi/2, pi/2]`` (the inverse of :func:`rotation_rpy`). At gimbal
    lock (``cos(pitch)`` within rounding of 0, where only roll - yaw or roll + yaw is defined)
    the yaw is 0 and the roll takes the whole turn about x, so the angles still compose to ``R``."""
    R = np.asarray(R, float)
    cp = np.hypot(R[..., 2, 1], R[..., 2, 2])
    lock = cp <= 4 * np.finfo(float).eps
    roll = np.where(lock, np.arctan2(-R[..., 1, 2], R[..., 1, 1]), np.arctan2(R[..., 2, 1], R[..., 2, 2]))
    yaw = np.where(lock, 0.0, np.arctan2(R[..., 1, 0], R[..., 0, 0]))
    return np.stack([roll, np.arctan2(-R[..., 2, 0], cp), yaw], axis=-1)


def rpy_from_quat(quat: ArrayLike) -> Array:
    """``(roll, pitch, yaw)`` ``(..., 3)`` of unit quaternions ``(..., 4)`` ordered
    ``(w, x, y, z)`` (MuJoCo's), for ``R = Rz(yaw) Ry(pitch) Rx(roll)``.

    The sine of the pitch is clipped to ``[-1, 1]`` (a NaN one counts as 1, as Python's
    ``min``/``max`` take it).

    >>> rpy_from_quat([np.cos(0.15), 0.0, np.sin(0.15), 0.0]).round(12).tolist()
    [0.0, 0.3, 0.0]
    """
    q = np.asarray(quat, float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    s = 2 * (w * y - z * x)
    s = np.where(s < 1.0, s, 1.0)
    s = np.where(s > -1.0, s, -1.0)
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.stack([roll, np.arcsin(s), yaw], axis=-1)


def quat_from_rpy(roll: ArrayLike, pitch: ArrayLike, yaw: ArrayLike = 0.0) -> Array:
    """Unit quaternions ``(..., 4)`` ordered ``(w, x, y, z)`` (MuJoCo's) of ``R = Rz(yaw)
    Ry(pitch) Rx(roll)``, over the broadcast shape of the angles (rad).

    The product ``q_z (q_y q_x)``: ``q_y q_x = (cp cr, cp sr, sp cr, -sp sr)`` of the half
    angles, then the yaw factor where the yaw is not zero (a zero yaw leaves ``q_y q_x``
    exactly, signed zeros included).

    >>> quat_from_rpy(0.0, 0.3, 0.0).round(12).tolist() == [round(np.cos(0.15), 12), 0.0, round(np.sin(0.15), 12), -0.0]
    True
    """
    r, p, y = (np.asarray(a, float) / 2 for a in (roll, pitch, yaw))
    cr, sr, cp, sp = np.cos(r), np.sin(r), np.cos(p), np.sin(p)
    w, x, v, z = cp * cr, cp * sr, sp * cr, -sp * sr
    cy, sy = np.cos(y), np.sin(y)
    q = np.stack([w, x, v, z], axis=-1)
    qz = np.stack([cy * w - sy * z, cy * x - sy * v, cy * v + sy * x, cy * z + sy * w], axis=-1)
    return np.where((y == 0)[..., None], q, qz)


def transform(R: ArrayLike, p: ArrayLike) -> Array:
    """Homogeneous transforms ``(..., 4, 4)`` from rotations ``(..., 3, 3)`` and ``(..., 3)``."""
    R = np.asarray(R, dtype=float)
    p = np.asarray(p, dtype=float)
    shape = np.broadcast_shapes(R.shape[:-2], p.shape[:-1])
    T = np.zeros(shape + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def inverse_transform(T: ArrayLike) -> Array:
    """Inverse of rigid transforms, ``(..., 4, 4)``, using ``R^T`` (no general inverse)."""
    T = np.asarray(T, dtype=float)
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    return transform(Rt, -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3]))


def skew(v: ArrayLike) -> Array:
    """Skew-symmetric cross-product matrices ``(..., 3, 3)`` with ``skew(a) @ b == a x b``."""
    v = np.asarray(v, dtype=float)
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    o = np.zeros_like(x)
    return np.stack([o, -z, y, z, o, -x, -y, x, o], axis=-1).reshape(v.shape[:-1] + (3, 3))


def rotation_log(R: ArrayLike) -> Array:
    """Rotation vectors ``(..., 3)`` (axis times angle in ``[0, pi]``) of rotations ``R``.

    Accurate near 0 and near pi (it uses the symmetric part there), which an IK solver
    needs when its orientation error is large.

    >>> rotation_log(rot_z(0.3)).round(12)
    array([0. , 0. , 0.3])
    """
    R = np.asarray(R, dtype=float)
    tr = R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2]
    cos = np.clip((tr - 1.0) / 2.0, -1.0, 1.0)
    w = np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]],
        axis=-1,
    )  # 2 sin(theta) * axis
    sin = 0.5 * np.linalg.norm(w, axis=-1)
    theta = np.arctan2(sin, cos)
    # generic and small-angle branch: theta / (2 sin theta) -> 1/2 as theta -> 0
    small = sin < 1e-9
    factor = np.where(small, 0.5 + theta**2 / 12.0, theta / (2.0 * np.where(small, 1.0, sin)))
    out = w * factor[..., None]
    # near pi: the axis from the symmetric part, (R + R^T)/2 - cos I = (1 - cos) a a^T (exact at
    # any angle; (R + I)/2 is a a^T only at pi itself)
    near_pi = cos < -0.99
    if np.any(near_pi):
        Rn = R[near_pi]
        B = 0.5 * (Rn + np.swapaxes(Rn, -1, -2)) - cos[near_pi][:, None, None] * np.eye(3)
        k = np.argmax(np.einsum("...ii->...i", B), axis=-1)
        col = np.take_along_axis(B, k[:, None, None], axis=-1)[..., 0]
        axis = col / np.linalg.norm(col, axis=-1, keepdims=True)
        wn = w[near_pi]
        sign = np.where(np.einsum("...i,...i->...", axis, wn) < 0, -1.0, 1.0)
        out[near_pi] = axis * (sign * theta[near_pi])[..., None]
    return out


def check_transform(T: ArrayLike, name: str = "transform", tol: float = 1e-6) -> Array:
    """Validate a 4x4 rigid transform (finite, orthonormal rotation, det +1, last row 0 0 0 1).

    Raises :class:`ModelError` with a precise message; returns the array as floats.
    """
    a = as_finite(T, name)
    if a.shape[-2:] != (4, 4):
        raise ModelError(f"{name}: expected a 4x4 matrix, got shape {a.shape}")
    if a.size == 0:
        raise ModelError(f"{name}: an empty batch (shape {a.shape}); give at least one transform")
    R = a[..., :3, :3]
    err = np.abs(np.einsum("...ki,...kj->...ij", R, R) - np.eye(3)).max()
    if err > tol:
        raise ModelError(f"{name}: rotation part is not orthonormal (error {err:.2e})")
    if np.any(np.linalg.det(R) < 0):
        raise ModelError(f"{name}: rotation part is a reflection (det < 0)")
    if np.abs(a[..., 3, :] - np.array([0.0, 0.0, 0.0, 1.0])).max() > tol:
        raise ModelError(f"{name}: last row must be [0, 0, 0, 1]")
    return a
