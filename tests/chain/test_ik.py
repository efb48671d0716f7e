import numpy as np
import pytest
from hypothesis import given, settings

import leglab
from leglab.chain import (
    forward_kinematics,
    inverse_kinematics,
    planar_ik,
    random_configuration,
    serial_chain,
)
from leglab.errors import ModelError, UnreachableError
from leglab.spatial import rotation_log

from ..strategies import chains


def test_puma_100_random_full_poses():
    puma = leglab.load("puma560")
    rng = np.random.default_rng(2024)
    q_true = random_configuration(puma, (100,), rng)
    targets = forward_kinematics(puma, q_true)
    res = inverse_kinematics(puma, targets, rng=1)
    assert res.converged.sum() >= 99
    ok = res.converged
    # independent check of the claimed accuracy: FK of the answer against the target
    T = forward_kinematics(puma, res.q[ok])
    pos = np.linalg.norm(T[:, :3, 3] - targets[ok, :3, 3], axis=-1)
    ang = np.linalg.norm(rotation_log(T[:, :3, :3] @ np.swapaxes(targets[ok, :3, :3], -1, -2)), axis=-1)
    assert pos.max() < 1e-9 and ang.max() < 1e-9
    assert np.all(res.q[ok] >= puma.qlim[:, 0] - 1e-12) and np.all(res.q[ok] <= puma.qlim[:, 1] + 1e-12)
    np.testing.assert_allclose(res.position_error[ok], pos, atol=1e-12)


def test_unreachable_is_reported_not_faked():
    arm = serial_chain(a=[1.0, 1.0])
    res = inverse_kinematics(arm, [3.0, 0.0, 0.0])
    assert not res.converged
    assert res.position_error == pytest.approx(1.0, abs=1e-6)
    # out of the plane: z cannot be reached at all
    res = inverse_kinematics(arm, [1.0, 0.5, 0.2])
    assert not res.converged and res.position_error == pytest.approx(0.2, abs=1e-6)


def test_masked_planar_task_on_redundant_paper_leg():
    leg = leglab.load("paper_leg_dh")
    rng = np.random.default_rng(3)
    q = random_configuration(leg, (20,), rng)
    T = forward_kinematics(leg, q)
    mask = [True, True, False, False, False, True]  # x, y and heading in the leg plane
    res = inverse_kinematics(leg, T, mask=mask)
    assert res.converged.all()
    T2 = forward_kinematics(leg, res.q)
    np.testing.assert_allclose(T2[:, :2, 3], T[:, :2, 3], atol=1e-9)


@pytest.mark.parametrize("elbow", [1, -1])
def test_planar_3r_analytic_matches_numeric(elbow):
    leg = leglab.load("planar_3r_leg")
    arm = serial_chain(a=leg.a, base=leg.base, tool=leg.tool)  # the same leg without limits
    rng = np.random.default_rng(5)
    q = rng.uniform(-2, 2, (50, 3))
    q[:, 1] = elbow * rng.uniform(0.2, 2.5, 50)
    T = forward_kinematics(arm, q)
    phi = np.arctan2(T[:, 1, 0], T[:, 0, 0])
    target = np.column_stack([T[:, 0, 3], T[:, 1, 3], phi])
    qa = planar_ik(arm, target, elbow=elbow)
    np.testing.assert_allclose(np.angle(np.exp(1j * (qa - q))), 0, atol=1e-9)
    res = inverse_kinematics(arm, T, q0=qa + 0.05, mask=[1, 1, 0, 0, 0, 1])
    assert res.converged.all()
    np.testing.assert_allclose(np.angle(np.exp(1j * (res.q - qa))), 0, atol=1e-8)


def test_planar_2r_with_tool_offset():
    T_tool = np.eye(4)
    T_tool[:3, 3] = [0.1, 0.05, 0.0]
    arm = serial_chain(a=[0.5, 0.4], tool=T_tool)
    q = np.array([0.3, 0.9])
    p = forward_kinematics(arm, q)[:2, 3]
    np.testing.assert_allclose(planar_ik(arm, p, elbow=1), q, atol=1e-12)
    with pytest.raises(UnreachableError, match="out of reach"):
        planar_ik(arm, [2.0, 0.0])


def test_target_validation():
    puma = leglab.load("puma560")
    bad = np.eye(4)
    bad[0, 1] = 1.0  # the paper's Eq. 8 shear is not a rigid transform
    with pytest.raises(ModelError, match="not orthonormal"):
        inverse_kinematics(puma, bad)
    with pytest.raises(ModelError, match="4x4 pose or a 3-vector"):
        inverse_kinematics(puma, [1.0, 2.0])
    with pytest.raises(ModelError, match="NaN"):
        inverse_kinematics(puma, [np.nan, 0, 0])


@settings(max_examples=40, deadline=None)
@given(chains())
def test_kernel_fk_and_jacobian_match_numpy_path(model):
    """The compiled IK kernel's FK and Jacobian agree with the NumPy implementation."""
    from leglab.chain import jacobian
    from leglab.chain._ik_kernel import fk_jac
    from leglab.chain.kinematics import kernel_args

    rng = np.random.default_rng(11)
    q = rng.uniform(-2, 2, model.n)
    T, J = np.empty((4, 4)), np.empty((6, model.n))
    fk_jac(*kernel_args(model), q, T, J)
    np.testing.assert_allclose(T, forward_kinematics(model, q), atol=1e-13)
    np.testing.assert_allclose(J, jacobian(model, q), atol=1e-13)


def test_numeric_ik_starts_from_the_closed_form_on_planar_legs():
    leg = leglab.load("planar_3r_leg")
    q = np.array([-1.9, 0.6, 1.3])
    res = inverse_kinematics(leg, forward_kinematics(leg, q), mask=[1, 1, 0, 0, 0, 1])
    assert res.converged and res.iterations == 0  # the closed form is already exact
    np.testing.assert_allclose(res.q, q, atol=1e-12)


def test_fast_path_gives_the_checks_and_answers_of_the_general_path():
    """One pose (validated in the compiled check) and the same pose as a batch of one, with
    an explicit mask (validated in NumPy), give the same answer and the same messages."""
    from leglab.chain.ik import _unit_draws

    puma = leglab.load("puma560")
    T = forward_kinematics(puma, np.array([0.3, -0.2, 0.4, 0.1, 0.5, -0.3]))
    one = inverse_kinematics(puma, T)
    many = inverse_kinematics(puma, T[None], mask=np.ones(6, bool))
    np.testing.assert_array_equal(one.q, many.q[0])
    assert one.q.shape == (6,) and one.converged.shape == ()
    for bad, msg in ((np.diag([1.0, 1.0, -1.0, 1.0]), "reflection"), (np.full((4, 4), np.nan), "NaN"),
                     (np.eye(4) * 1.1, "not orthonormal"), (np.array([[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]),
                                                             "last row")):
        for t, kw in ((bad, {}), (bad[None], {"mask": np.ones(6, bool)})):
            with pytest.raises(ModelError, match=msg):
                inverse_kinematics(puma, t, **kw)
    with pytest.raises(ModelError, match="NaN"):
        inverse_kinematics(puma, np.array([np.nan, 0.0, 0.0]))
    for kw, msg in (({"max_iter": 0}, "max_iter"), ({"restarts": -1}, "restarts"), ({"tol": float("nan")}, "tol"),
                    ({"max_iter": 2.5}, "max_iter")):
        with pytest.raises(ModelError, match=msg):
            inverse_kinematics(puma, T, **kw)
    # the default seed's restarts are default_rng(0)'s draws, for small and large batches
    for shape in ((1, 20, 6), (50, 20, 6)):
        np.testing.assert_array_equal(_unit_draws(None, shape), np.random.default_rng(0).random(shape))
    np.testing.assert_array_equal(_unit_draws(7, (2, 3)), np.random.default_rng(7).random((2, 3)))


def test_each_chain_kernel_compiles_one_signature():
    """Whatever arrays the callers get (read-only, Fortran-ordered, strided, lists; one
    configuration or a batch cut across threads; DH or general placements), every compiled
    chain kernel is specialised once: a first run compiles each of them once, no more."""
    from leglab.chain import _dyn_kernel, _ik_kernel, _kin_kernel, inverse_dynamics, mass_matrix, to_general
    from leglab.chain.kinematics import pose_and_jacobian

    puma = leglab.load("puma560")
    rng = np.random.default_rng(5)
    big = rng.uniform(-2, 2, (2100, 6))
    ro = big[:3].copy()
    ro.flags.writeable = False
    for m in (puma, to_general(puma)):
        for q in (big, ro, np.asfortranarray(big[:5]), big[::2, :], [0.1] * 6, big[0]):
            forward_kinematics(m, q)
            pose_and_jacobian(m, q)
            inverse_dynamics(m, q, q, q)
            mass_matrix(m, q)
        T = forward_kinematics(m, big[:20])
        T_ro = T[0].copy()
        T_ro.flags.writeable = False
        for tgt, kw in ((T, {}), (T[:, :3, 3], {}), (np.asfortranarray(T[1]), {}), (T_ro, {}),
                        (T[2, :3, 3], {"mask": [1, 1, 1, 0, 0, 0]}), (T[:3, :3, 3].tolist(), {})):
            inverse_kinematics(m, tgt, restarts=1, max_iter=5, **kw)
    kernels = {"rows": _kin_kernel.rows, "rnea": _dyn_kernel.rnea, "mass": _dyn_kernel.mass,
               "solve_lm": _ik_kernel.solve_lm, "check_pose": _ik_kernel.check_pose}
    assert {k: len(f.signatures) for k, f in kernels.items()} == dict.fromkeys(kernels, 1)
    # the helpers they share are compiled with them (none when those were loaded from the disk cache)
    helpers = {"walk": _kin_kernel.walk, "columns": _kin_kernel.columns, "frames": _dyn_kernel.frames,
               "task_error": _ik_kernel._task_error, "solve_spd": _ik_kernel._solve_spd}
    assert all(len(f.signatures) <= 1 for f in helpers.values()), {k: f.signatures for k, f in helpers.items()}


def test_orientation_errors_near_half_a_turn_are_exact():
    """Between 172 and 180 degrees both the compiled IK error and ``rotation_log`` take the axis
    from the symmetric part; both must give the rotation vector the rotation was built from
    (they were exact only at 180 degrees, 0.12 rad off at 172.5)."""
    from leglab.chain import _ik_kernel
    from leglab.spatial import rotation_log

    rng = np.random.default_rng(5)
    for angle in (np.radians(172.5), np.radians(176), np.radians(179.9), np.pi):
        for _ in range(20):
            k = rng.normal(size=3)
            k /= np.linalg.norm(k)
            K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
            R_err = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K  # Rodrigues: the error R_t R^T
            T = np.eye(4)
            T[:3, :3] = _random_rotation(rng)
            e = np.zeros(6)
            _ik_kernel._task_error(T, np.zeros(3), np.ascontiguousarray(R_err @ T[:3, :3]), np.ones(6, dtype=np.bool_), e)
            for got in (e[3:], rotation_log(R_err)):
                if angle == np.pi:  # the axis' sign is free at exactly half a turn
                    assert min(np.abs(got - k * angle).max(), np.abs(got + k * angle).max()) < 1e-9
                else:
                    np.testing.assert_allclose(got, k * angle, atol=1e-9)


def _random_rotation(rng):
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q *= np.sign(np.diag(R))
    return Q if np.linalg.det(Q) > 0 else -Q
