import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import leglab
from leglab.chain import (
    forward_kinematics,
    jacobian,
    jacobian_dot,
    link_frames,
    serial_chain,
    tip_acceleration,
    tip_velocity,
)
from leglab.errors import ModelError
from leglab.spatial import rotation_log

from ..strategies import chains

RNG = np.random.default_rng(7)


def fd_jacobian(model, q, h=1e-6):
    cols = []
    for i in range(model.n):
        e = np.zeros(model.n)
        e[i] = h
        Tp, Tm = forward_kinematics(model, q + e), forward_kinematics(model, q - e)
        v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        w = rotation_log(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * h)
        cols.append(np.concatenate([v, w]))
    return np.stack(cols, axis=1)


def test_planar_2r_hand_computed():
    arm = serial_chain(a=[0.3, 0.2])
    q = np.array([0.4, -1.1])
    T = forward_kinematics(arm, q)
    x = 0.3 * np.cos(0.4) + 0.2 * np.cos(0.4 - 1.1)
    y = 0.3 * np.sin(0.4) + 0.2 * np.sin(0.4 - 1.1)
    np.testing.assert_allclose(T[:3, 3], [x, y, 0], atol=1e-15)
    np.testing.assert_allclose(T[:2, :2], [[np.cos(-0.7), -np.sin(-0.7)], [np.sin(-0.7), np.cos(-0.7)]])
    # textbook 2R Jacobian
    J = jacobian(arm, q)
    np.testing.assert_allclose(J[0], [-y, -0.2 * np.sin(-0.7)], atol=1e-15)
    np.testing.assert_allclose(J[1], [x, 0.2 * np.cos(-0.7)], atol=1e-15)
    np.testing.assert_allclose(J[5], [1, 1])


def test_prismatic_is_a_pure_translation():
    """The paper's Eq. 8 has a stray 1 (a shear); the DH prismatic transform does not."""
    slider = serial_chain(a=[0.0], prismatic=[True])
    T = forward_kinematics(slider, [0.25])
    np.testing.assert_allclose(T, [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.25], [0, 0, 0, 1]])


def test_puma_zero_pose():
    T = forward_kinematics(leglab.load("puma560"), np.zeros(6))
    np.testing.assert_allclose(T[:3, 3], [0.4318 + 0.0203, -0.15005, 0.67183 + 0.4318], atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(chains())
def test_jacobian_matches_finite_differences(model):
    q = RNG.uniform(-2, 2, model.n)
    np.testing.assert_allclose(jacobian(model, q), fd_jacobian(model, q), atol=2e-7)


@settings(max_examples=60, deadline=None)
@given(chains())
def test_jacobian_dot_matches_finite_differences(model):
    q, qd = RNG.uniform(-2, 2, model.n), RNG.uniform(-1, 1, model.n)
    h = 1e-6
    fd = (jacobian(model, q + h * qd) - jacobian(model, q - h * qd)) / (2 * h)
    np.testing.assert_allclose(jacobian_dot(model, q, qd), fd, atol=2e-6)


@settings(max_examples=30, deadline=None)
@given(chains())
def test_tip_acceleration_matches_second_difference(model):
    """The classical acceleration of the tool origin along q(t) = q0 + qd t + qdd t^2 / 2."""
    q0, qd, qdd = (RNG.uniform(-1, 1, model.n) for _ in range(3))
    h = 1e-4
    p = [forward_kinematics(model, q0 + qd * t + 0.5 * qdd * t * t)[:3, 3] for t in (-h, 0, h)]
    acc = (p[2] - 2 * p[1] + p[0]) / h**2
    np.testing.assert_allclose(tip_acceleration(model, q0, qd, qdd)[:3], acc, atol=1e-5)
    vel = (p[2] - p[0]) / (2 * h)
    np.testing.assert_allclose(tip_velocity(model, q0, qd)[:3], vel, atol=1e-6)


@settings(max_examples=20, deadline=None)
@given(chains(), st.integers(1, 4))
def test_batch_equals_loop(model, b):
    q = RNG.uniform(-2, 2, (b, 3, model.n))
    qd = RNG.uniform(-1, 1, (b, 3, model.n))
    T, J, Jd = forward_kinematics(model, q), jacobian(model, q), jacobian_dot(model, q, qd)
    assert T.shape == (b, 3, 4, 4) and J.shape == (b, 3, 6, model.n)
    for i in range(b):
        for k in range(3):
            np.testing.assert_allclose(T[i, k], forward_kinematics(model, q[i, k]), atol=1e-14)
            np.testing.assert_allclose(J[i, k], jacobian(model, q[i, k]), atol=1e-14)
            np.testing.assert_allclose(Jd[i, k], jacobian_dot(model, q[i, k], qd[i, k]), atol=1e-14)


pin = pytest.importorskip("pinocchio")


@settings(max_examples=40, deadline=None)
@given(chains())
def test_against_pinocchio(model):
    from ..oracles import to_pinocchio

    pm, fid = to_pinocchio(model)
    data = pm.createData()
    q, qd = RNG.uniform(-2, 2, model.n), RNG.uniform(-1, 1, model.n)
    pin.computeJointJacobians(pm, data, q)
    pin.updateFramePlacements(pm, data)
    np.testing.assert_allclose(forward_kinematics(model, q), data.oMf[fid].homogeneous, atol=1e-12)
    Jp = pin.getFrameJacobian(pm, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED).reshape(6, -1)
    np.testing.assert_allclose(jacobian(model, q), Jp, atol=1e-12)
    pin.computeJointJacobiansTimeVariation(pm, data, q, qd)
    Jdp = pin.getFrameJacobianTimeVariation(
        pm, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    ).reshape(6, -1)
    np.testing.assert_allclose(jacobian_dot(model, q, qd), Jdp, atol=1e-12)


def test_puma_against_pinocchio_at_named_poses():
    from ..oracles import to_pinocchio

    puma = leglab.load("puma560")
    pm, fid = to_pinocchio(puma)
    data = pm.createData()
    for q in ([0, 0, 0, 0, 0, 0], [0, np.pi / 2, -np.pi / 2, 0, 0, 0], [0, np.pi / 4, np.pi, 0, np.pi / 4, 0]):
        q = np.array(q, float)
        pin.framesForwardKinematics(pm, data, q)
        np.testing.assert_allclose(forward_kinematics(puma, q), data.oMf[fid].homogeneous, atol=1e-12)


def test_paper_leg_rank_is_four_everywhere():
    leg = leglab.load("paper_leg_dh")
    q = RNG.uniform(-np.pi, np.pi, (200, 6))
    ranks = np.linalg.matrix_rank(jacobian(leg, q), tol=1e-9)
    assert np.all(ranks == 4)
    # the slider axis is the base z axis: it moves the foot out of the plane
    J = jacobian(leg, q)
    np.testing.assert_allclose(J[:, :, 5], np.broadcast_to([0, 0, 1, 0, 0, 0], (200, 6)), atol=1e-15)


def test_inplane_slider_lengthens_the_leg():
    leg = leglab.load("paper_leg_dh_inplane")
    q = np.zeros(6)
    p0 = forward_kinematics(leg, q)[:3, 3]
    q[5] = 0.01
    p1 = forward_kinematics(leg, q)[:3, 3]
    np.testing.assert_allclose(p0, [0.34 + 0.03, 0, 0], atol=1e-12)
    np.testing.assert_allclose(p1 - p0, [0.01, 0, 0], atol=1e-12)


def test_frames_count_and_base():
    puma = leglab.load("puma560")
    F = link_frames(puma, np.zeros((5, 6)))
    assert F.shape == (5, 7, 4, 4)
    np.testing.assert_allclose(F[:, 0], np.broadcast_to(np.eye(4), (5, 4, 4)))


@pytest.mark.parametrize(
    "q, msg",
    [([0.0, 1.0], "expected 6 joint values"), ([0, 0, 0, 0, np.nan, 0], "NaN"), (["a"] * 6, "expected numbers")],
)
def test_bad_q(q, msg):
    with pytest.raises(ModelError, match=msg):
        forward_kinematics(leglab.load("puma560"), q)


@settings(max_examples=30, deadline=None)
@given(chains())
def test_frames_equal_product_of_link_matrices(model):
    """The component-wise product equals the plain product of the DH link matrices."""
    from leglab.chain import dh_transforms

    q = RNG.uniform(-2, 2, model.n)
    A = dh_transforms(model, q)
    T = model.base.copy()
    F = link_frames(model, q)
    for i in range(model.n):
        T = T @ A[i]
        np.testing.assert_allclose(F[i + 1], T, atol=1e-13)
    np.testing.assert_allclose(forward_kinematics(model, q), T @ model.tool, atol=1e-13)


@settings(max_examples=40, deadline=None)
@given(chains())
def test_general_placement_form_gives_the_same_kinematics(model):
    """A DH chain and its general-placement form (to_general) agree in FK, Jacobian, its
    derivative and in the compiled IK kernel's FK/Jacobian; the link transforms multiply to
    the frames."""
    from leglab.chain import dh_transforms, to_general
    from leglab.chain._ik_kernel import fk_jac
    from leglab.chain.kinematics import kernel_args

    g = to_general(model)
    q = RNG.uniform(-2, 2, (4, model.n))
    qd = RNG.uniform(-2, 2, (4, model.n))
    np.testing.assert_allclose(forward_kinematics(g, q), forward_kinematics(model, q), atol=1e-12)
    np.testing.assert_allclose(jacobian(g, q), jacobian(model, q), atol=1e-12)
    np.testing.assert_allclose(jacobian_dot(g, q, qd), jacobian_dot(model, q, qd), atol=1e-11)
    T, J = np.empty((4, 4)), np.empty((6, model.n))
    fk_jac(*kernel_args(g), q[0].copy(), T, J)
    np.testing.assert_allclose(T, forward_kinematics(model, q[0]), atol=1e-12)
    np.testing.assert_allclose(J, jacobian(model, q[0]), atol=1e-12)
    A = dh_transforms(g, q[0])
    F = link_frames(g, q[0])
    acc = g.base
    for i in range(g.n):
        acc = acc @ A[i]
        np.testing.assert_allclose(F[i + 1], acc, atol=1e-12)
    if model.convention.value == "modified":  # modified DH keeps its link frames
        np.testing.assert_allclose(F, link_frames(model, q[0]), atol=1e-12)


def test_general_chain_ik_and_names():
    from leglab.chain import inverse_kinematics, to_general

    puma = leglab.load("puma560")
    g = to_general(puma)
    assert g.joint_names == puma.joint_names and len(g.link_names) == 7
    assert "general placement" in repr(g)
    q = np.array([0.3, -0.5, 0.4, 0.2, 0.6, -0.3])
    res = inverse_kinematics(g, forward_kinematics(puma, q))
    assert bool(res.converged)
    np.testing.assert_allclose(forward_kinematics(puma, res.q), forward_kinematics(puma, q), atol=1e-9)


@pytest.mark.parametrize(
    "kw, msg",
    [
        (dict(a=[1.0], placement=[np.eye(4)]), "not both"),
        (dict(placement=np.eye(3)), "4x4"),
        (dict(placement=[np.diag([1.0, 1, -1, 1])]), "reflection"),
        (dict(a=[1.0, 1.0], joint_names=["a", "a"]), "unique"),
        (dict(a=[1.0, 1.0], link_names=["b", "c"]), "expected 3 names"),
        (dict(a=[1.0], convention="general"), "placements"),
    ],
)
def test_general_chain_bad_input(kw, msg):
    with pytest.raises(ModelError, match=msg):
        serial_chain(**kw)


@settings(max_examples=40, deadline=None)
@given(chains(), st.sampled_from([(), (3,), (2, 5), (2100,)]))
def test_compiled_fk_and_jacobian_match_the_numpy_oracle(model, shape):
    """The compiled kernel (one thread for small batches, parts in threads from 2048 on)
    equal the NumPy path, for DH and general placements."""
    from leglab.chain import to_general
    from leglab.chain.kinematics import forward_kinematics_numpy, jacobian_numpy, pose_and_jacobian

    q = RNG.uniform(-2, 2, shape + (model.n,))
    for m in (model, to_general(model)):
        T = forward_kinematics(m, q)
        J = jacobian(m, q)
        assert T.shape == shape + (4, 4) and J.shape == shape + (6, m.n)
        np.testing.assert_allclose(T, forward_kinematics_numpy(m, q), atol=1e-13)
        np.testing.assert_allclose(J, jacobian_numpy(m, q), atol=1e-13)
        T2, J2 = pose_and_jacobian(m, q)
        np.testing.assert_array_equal(T2, T)
        np.testing.assert_array_equal(J2, J)


def test_complex_joint_values_and_empty_limits_are_refused():
    """Issue 22, item 14: NumPy would drop the imaginary part with a warning; a lower limit of
    +inf leaves a joint no value."""
    import leglab
    from leglab.chain import forward_kinematics, serial_chain
    from leglab.errors import ModelError

    puma = leglab.load("puma560")
    with pytest.raises(ModelError, match="expected real numbers"):
        forward_kinematics(puma, np.zeros(6) + 1j)
    with pytest.raises(ModelError, match="leaves the joint no value"):
        serial_chain(a=[0.1], qlim=[[np.inf, np.inf]])
