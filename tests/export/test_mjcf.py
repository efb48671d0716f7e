"""MJCF out: the file loads in MuJoCo and its kinematics match leglab's."""

import numpy as np
import pytest
from hypothesis import given, settings

import leglab
from leglab.chain import forward_kinematics, link_frames, mass_matrix, serial_chain, to_general
from leglab.errors import LeglabError, ModelError
from leglab.export.mjcf import linkage_qpos, to_mjcf, write_mjcf
from leglab.linkage import assemble
from leglab.safefile import LEDGER

from ..strategies import chains

mujoco = pytest.importorskip("mujoco")
RNG = np.random.default_rng(99)


def _load(text):
    m = mujoco.MjModel.from_xml_string(text)
    return m, mujoco.MjData(m)


def check_chain(chain, samples=4, tol=1e-9):
    m, d = _load(to_mjcf(chain))
    assert m.nq == chain.n
    frames_of = to_general(chain)
    tool = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, chain.tool_name)
    bodies = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, k) for k in chain.link_names[1:]]
    for _ in range(samples):
        q = np.clip(RNG.uniform(-2, 2, chain.n), chain.qlim[:, 0], chain.qlim[:, 1])
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        T = forward_kinematics(chain, q)
        np.testing.assert_allclose(d.site_xpos[tool], T[:3, 3], atol=tol)
        np.testing.assert_allclose(d.site_xmat[tool].reshape(3, 3), T[:3, :3], atol=tol)
        F = link_frames(frames_of, q)[1:]
        np.testing.assert_allclose(d.xpos[bodies], F[:, :3, 3], atol=tol)
        np.testing.assert_allclose(d.xmat[bodies].reshape(-1, 3, 3), F[:, :3, :3], atol=tol)
    return m, d


@pytest.mark.parametrize("name", ["puma560", "paper_leg_dh", "planar_3r_leg"])
def test_zoo_chain_kinematics_match(name):
    check_chain(leglab.load(name))


@settings(max_examples=15, deadline=None)
@given(chains())
def test_random_chains_kinematics_match(model):
    check_chain(model, samples=2)


def _box_inertia(rng, n):
    """Inertias of solid boxes in random orientations (physical: MuJoCo keeps them as given)."""
    out = []
    for _ in range(n):
        x, y, z = rng.uniform(0.02, 0.2, 3)
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        out.append(Q @ np.diag([y * y + z * z, x * x + z * z, x * x + y * y]) / 12 @ Q.T)
    return np.array(out)


def test_chain_mass_matrix_matches_mujoco():
    rng = np.random.default_rng(5)
    n = 5
    arm = serial_chain(a=rng.uniform(-0.4, 0.4, n), alpha=rng.uniform(-2, 2, n), d=rng.uniform(-0.3, 0.3, n),
                       prismatic=[False, True, False, False, True], mass=rng.uniform(0.5, 2, n),
                       com=rng.uniform(-0.1, 0.1, (n, 3)), inertia=_box_inertia(rng, n), armature=[0.01] * n)
    m, d = _load(to_mjcf(arm))
    for _ in range(3):
        q = rng.uniform(-1, 1, n)
        d.qpos[:] = q
        mujoco.mj_forward(m, d)
        M = np.zeros((n, n))
        mujoco.mj_fullM(m, d, M)
        np.testing.assert_allclose(M, mass_matrix(arm, q), atol=1e-9)


@pytest.mark.parametrize("name", ["jansen", "hoeken", "fourbar", "paper_leg"])
def test_linkage_on_a_fixed_hip(name):
    """Joint positions from leglab's solution close every equality connect to 1e-9 and put
    every pin and the foot where leglab puts them, over the crank's turn."""
    from leglab.walker.mujoco import build, loop_errors

    model = leglab.load(name)
    if not isinstance(model, leglab.linkage.Linkage):
        pytest.skip(f"{name} is not a linkage")
    m, d = _load(to_mjcf(model))  # the file, read back
    b = build(model)
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(m.njnt)]
    assert names == [mujoco.mj_id2name(b.model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(b.model.njnt)]
    assert m.neq == b.model.neq > 0 and all(t == mujoco.mjtEq.mjEQ_CONNECT for t in m.eq_type)
    leg = b.walker.legs[0]
    foot = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{leg.name}.foot")
    P0 = leg.to_body(assemble(model, np.mod(leg.linkage_angle(np.array([0.0]), b.walker.drive), 2 * np.pi)).xy[0])
    for th in np.linspace(0, 2 * np.pi, 9)[:-1]:
        d.qpos[:] = linkage_qpos(b, th)
        mujoco.mj_kinematics(m, d)
        b1, b2 = m.eq_obj1id, m.eq_obj2id
        p1 = d.xpos[b1] + np.einsum("kij,kj->ki", d.xmat[b1].reshape(-1, 3, 3), m.eq_data[:, 0:3])
        p2 = d.xpos[b2] + np.einsum("kij,kj->ki", d.xmat[b2].reshape(-1, 3, 3), m.eq_data[:, 3:6])
        assert np.abs(p1 - p2).max() < 1e-9
        dd = mujoco.MjData(b.model)
        dd.qpos[:] = d.qpos
        mujoco.mj_kinematics(b.model, dd)
        assert loop_errors(b, dd).max() < 1e-9
        psi = leg.linkage_angle(np.array([th]), b.walker.drive)
        xy = assemble(model, np.mod(psi, 2 * np.pi)).xy[0]
        np.testing.assert_allclose(d.geom_xpos[foot], leg.to_body(xy[model.foot]), atol=1e-9)
        for body in model.bodies:  # every pin of every link
            bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"{leg.name}.{body.name}")
            R = d.xmat[bid].reshape(3, 3)
            for i in body.points:
                world = d.xpos[bid] + R @ (P0[i] - _origin0(m, bid))
                np.testing.assert_allclose(world, leg.to_body(xy[i]), atol=1e-9, err_msg=body.name)


def _origin0(m, bid):
    """World position of body ``bid``'s frame as built (shaft angle 0; bodies are unrotated)."""
    pos = np.zeros(3)
    while bid > 0:
        pos = pos + m.body_pos[bid]
        bid = m.body_parentid[bid]
    return pos


def test_walker_and_file_writing(tmp_path):
    walker = leglab.load("mini_beest")
    path = write_mjcf(walker, tmp_path / "w.xml")
    m = mujoco.MjModel.from_xml_path(str(path))
    assert m.neq > 0 and m.njnt > 1
    with pytest.raises(LeglabError, match="is a directory"):
        write_mjcf(walker, tmp_path)
    with pytest.raises(ModelError, match="takes a serial chain, a linkage or a walker"):
        to_mjcf("puma560")
    with pytest.raises(ModelError, match="takes no options"):
        to_mjcf(leglab.load("puma560"), dt=0.1)
    assert [p.name for p in tmp_path.iterdir() if p.name != LEDGER] == ["w.xml"]  # and leglab's ledger


@pytest.mark.parametrize("name", leglab.list_models())
def test_every_zoo_model_exports_an_mjcf_mujoco_reads(name):
    """Issue 24: every zoo chain, linkage and walker, read back from the text by MuJoCo itself."""
    m = mujoco.MjModel.from_xml_string(to_mjcf(leglab.load(name)))
    assert m.nbody > 1 and m.nv >= 1


BARE = """
kind: linkage
name: bare
units: {{length: mm}}
ground: {{O: [0, 0], B: [60, 0]}}
crank: {{name: A, pivot: O, length: 20}}
joints:
  - {{name: C, from: [A, B], lengths: [55, 50], side: left}}
  - {{name: P, frame: [A, C], at: [{at}]}}
foot: P
{links}
"""


@pytest.mark.parametrize(("at", "links"), [
    ("120, 45", ""),                                                     # no links: no mass anywhere (item 2)
    ("0, 0", "links:\n  - {name: coupler, points: [A, C, P], mass: 0.01}\n  - {name: rocker, points: [B, C], mass: 0.01}"),
    ("0, 0", ""),                                                        # the foot on the crank pin (item 3)
])
def test_linkages_without_masses_or_with_a_foot_on_a_pin_export(at, links):
    from leglab.io import loads
    from leglab.walker.mujoco import build, loop_errors

    model = loads(BARE.format(at=at, links=links))
    m = mujoco.MjModel.from_xml_string(to_mjcf(model))
    moving = m.body_mass[1:][m.body_dofnum[1:] > 0] if m.nbody > 1 else m.body_mass
    assert (m.body_mass[1:] > 0).all() and np.isfinite(m.body_inertia).all()
    if not links:  # a negligible body of 1 mg on each link, 1e-6 of nothing
        assert np.isclose(moving, 1e-6).any()
    b = build(model)
    d = mujoco.MjData(b.model)
    mujoco.mj_forward(b.model, d)
    assert np.abs(loop_errors(b, d)).max() < 1e-9


def test_a_zero_width_joint_range_is_held_by_an_equality():
    """Issue 24, item 6: a URDF joint with lower = upper (a locked joint) exports to an MJCF that
    MuJoCo reads, and the joint stays where its range holds it while the arm falls under gravity."""
    import re

    from leglab.export.urdf import to_urdf
    from leglab.io.urdf import from_urdf

    text = to_urdf(leglab.load("puma560"))
    first = re.search(r"<limit [^>]*/>", text).group(0)
    text = text.replace(first, '<limit effort="0.0" velocity="0.0" lower="0.25" upper="0.25"/>', 1)
    arm = from_urdf(text)
    assert tuple(arm.qlim[0]) == (0.25, 0.25)
    m = mujoco.MjModel.from_xml_string(to_mjcf(arm))
    d = mujoco.MjData(m)
    d.qpos[:] = 0.25 * (np.arange(m.nq) == 0)
    for _ in range(500):
        mujoco.mj_step(m, d)
    assert abs(d.qpos[0] - 0.25) < 1e-3 and np.abs(d.qpos[1:]).max() > 1e-3  # held; the others fall
