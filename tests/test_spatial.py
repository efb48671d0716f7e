"""Rotations of :mod:`leglab.spatial` against SciPy's ``Rotation``: the roll-pitch-yaw matrix,
its inverse, and the quaternion conversions, broadcasting over leading dimensions."""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from leglab.spatial import quat_from_rpy, rotation_rpy, rpy_from_matrix, rpy_from_quat


def _angles(n: int = 200, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    a = rng.uniform(-np.pi, np.pi, (n, 3))
    a[:, 1] /= 2.0  # pitch in (-pi/2, pi/2)
    return a


def test_rotation_rpy_is_scipys_intrinsic_zyx():
    a = _angles()
    want = Rotation.from_euler("ZYX", a[:, ::-1]).as_matrix()
    np.testing.assert_allclose(rotation_rpy(a[:, 0], a[:, 1], a[:, 2]), want, atol=1e-14)
    assert rotation_rpy(a[:6, 0].reshape(2, 3), a[:6, 1].reshape(2, 3), 0.0).shape == (2, 3, 3, 3)


def test_rpy_from_matrix_and_from_quat_invert_it():
    a = _angles(seed=1)
    R = Rotation.from_euler("ZYX", a[:, ::-1])
    np.testing.assert_allclose(rpy_from_matrix(R.as_matrix()), a, atol=1e-12)
    q = R.as_quat(scalar_first=True)
    np.testing.assert_allclose(rpy_from_quat(q), a, atol=1e-12)
    np.testing.assert_allclose(rpy_from_quat(q.reshape(20, 10, 4)), a.reshape(20, 10, 3), atol=1e-12)


def test_rpy_from_matrix_composes_back_at_gimbal_lock():
    """At pitch +-90 deg only roll -+ yaw is defined: the angles returned (yaw 0) still give R."""
    for r, p, y in ((0.3, np.pi / 2, -2.0), (1.0, -np.pi / 2, 0.5), (-2.5, np.pi / 2, 2.9)):
        R = rotation_rpy(r, p, y)
        a = rpy_from_matrix(R)
        assert a[2] == 0.0 and abs(abs(a[1]) - np.pi / 2) < 1e-7
        np.testing.assert_allclose(rotation_rpy(*a), R, atol=1e-15)
    both = rpy_from_matrix(np.stack([rotation_rpy(0.3, np.pi / 2, -2.0), rotation_rpy(0.1, 0.2, 0.3)]))
    np.testing.assert_allclose(both[1], [0.1, 0.2, 0.3], atol=1e-15)


def test_quat_from_rpy_is_scipys_up_to_sign():
    a = _angles(seed=2)
    got = quat_from_rpy(a[:, 0], a[:, 1], a[:, 2])
    want = Rotation.from_euler("ZYX", a[:, ::-1]).as_quat(scalar_first=True)
    np.testing.assert_allclose(got * np.sign(got[:, :1] * want[:, :1]), want, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(got, axis=-1), 1.0, atol=1e-15)


def test_rpy_from_quat_clips_the_pitch_sine_like_the_scalar_formula():
    """The recorder's former per-sample math: identical bits, NaN included."""
    def scalar(q):
        w, x, y, z = q
        return (math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
                math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x)))),
                math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))

    rng = np.random.default_rng(3)
    qs = rng.normal(size=(500, 4))
    qs /= np.linalg.norm(qs, axis=1, keepdims=True)
    qs = np.vstack([qs, [[np.sqrt(0.5), 0, np.sqrt(0.5) * (1 + 1e-15), 0], [np.nan, 0, 0, 0], [1.0, 0, 0, 0]]])
    for q in qs:
        got = rpy_from_quat(q)
        want = np.array(scalar(q))
        assert np.array_equal(got, want, equal_nan=True), (q, got, want)
