"""URDF in and out: round trips, peers (yourdfpy, Pinocchio) and a URDF no one here wrote."""

import sys
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings

import leglab
from leglab.chain import forward_kinematics, inverse_dynamics, jacobian, mass_matrix, serial_chain
from leglab.chain.dynamics import friction_torque
from leglab.errors import LeglabError, ModelError
from leglab.export.urdf import to_urdf, write_urdf
from leglab.io.urdf import from_urdf, load_urdf

from ..strategies import chains

pin = pytest.importorskip("pinocchio")
RNG = np.random.default_rng(2026)


def _robots() -> Path | None:
    try:
        import cmeel  # the example-robot-data wheel installs under cmeel.prefix

        base = Path(cmeel.__file__).resolve().parent.parent / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
    except ImportError:
        import sys

        base = Path(sys.prefix) / "lib" / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
    return base if base.is_dir() else None


def robot_file(rel: str) -> Path:
    base = _robots()
    if base is None or not (base / rel).is_file():
        pytest.skip(f"example-robot-data is not installed (no {rel}); pip install example-robot-data")
    return base / rel


def pin_q(pm, q):
    """leglab joint values -> Pinocchio configuration (continuous joints are (cos, sin))."""
    out = pin.neutral(pm)
    for k, j in enumerate(pm.joints[1:]):
        if j.nq == 2:
            out[j.idx_q: j.idx_q + 2] = [np.cos(q[k]), np.sin(q[k])]
        else:
            out[j.idx_q] = q[k]
    return out


def compare_with_pinocchio(chain, pm, frame, n_samples=6, tol=1e-10, dynamics=True):
    data = pm.createData()
    fid = pm.getFrameId(frame)
    pm.gravity.linear = chain.base[:3, :3] @ chain.gravity
    for _ in range(n_samples):
        q, qd, qdd = (RNG.uniform(-1.5, 1.5, chain.n) for _ in range(3))
        q = np.clip(q, chain.qlim[:, 0], chain.qlim[:, 1])
        pq = pin_q(pm, q)
        pin.forwardKinematics(pm, data, pq)
        pin.updateFramePlacements(pm, data)
        np.testing.assert_allclose(forward_kinematics(chain, q), data.oMf[fid].homogeneous, atol=tol)
        Jp = pin.computeFrameJacobian(pm, data, pq, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(jacobian(chain, q), np.reshape(Jp, (6, chain.n)), atol=tol)
        if not dynamics:
            continue
        M = np.reshape(pin.crba(pm, data, pq), (chain.n, chain.n))
        M = np.triu(M) + np.triu(M, 1).T
        np.testing.assert_allclose(mass_matrix(chain, q) - np.diag(chain.armature), M, atol=tol)
        zero = np.zeros(chain.n)
        nle = pin.nonLinearEffects(pm, data, pq, qd)
        np.testing.assert_allclose(inverse_dynamics(chain, q, qd, zero) - friction_torque(chain, qd), nle, atol=tol)
        tau = pin.rnea(pm, data, pq, qd, qdd)
        got = inverse_dynamics(chain, q, qd, qdd) - friction_torque(chain, qd) - chain.armature * qdd
        np.testing.assert_allclose(got, tau, atol=tol)


@pytest.mark.parametrize("name", ["puma560", "paper_leg_dh", "planar_3r_leg", "paper_leg_dh_inplane"])
def test_zoo_round_trip_dh_urdf_leglab(name):
    m = leglab.load(name)
    back = from_urdf(to_urdf(m))
    assert back.convention.value == "general" and back.n == m.n
    assert back.joint_names == m.joint_names and back.link_names == m.link_names and back.tool_name == m.tool_name
    np.testing.assert_array_equal(back.prismatic, m.prismatic)
    np.testing.assert_allclose(back.qlim, m.qlim, atol=1e-12)
    q = np.clip(RNG.uniform(-2, 2, (8, m.n)), m.qlim[:, 0], m.qlim[:, 1])
    np.testing.assert_allclose(forward_kinematics(back, q), forward_kinematics(m, q), atol=1e-12)
    np.testing.assert_allclose(jacobian(back, q), jacobian(m, q), atol=1e-12)
    if m.has_inertia:
        M = mass_matrix(m, q) - np.diag(m.armature)  # URDF has no armature
        np.testing.assert_allclose(mass_matrix(back, q), M, atol=1e-12)


@settings(max_examples=15, deadline=None)
@given(chains(inertial=True))
def test_random_chains_round_trip_and_load_in_pinocchio(model):
    """Random standard / modified DH chains (random base and tool): the URDF reads back to the
    same FK, Jacobian and M, and Pinocchio's model of the file agrees to 1e-12."""
    text = to_urdf(model)
    back = from_urdf(text)
    q = RNG.uniform(-2, 2, (4, model.n))
    np.testing.assert_allclose(forward_kinematics(back, q), forward_kinematics(model, q), atol=1e-12)
    np.testing.assert_allclose(jacobian(back, q), jacobian(model, q), atol=1e-12)
    np.testing.assert_allclose(mass_matrix(back, q), mass_matrix(model, q), atol=1e-12)
    pm = pin.buildModelFromXML(text)
    assert pm.nv == model.n
    # gravity: URDF has none; leglab's (base frame) rotated into the world
    compare_with_pinocchio(model, pm, "tool", n_samples=2, tol=1e-12)


def test_exported_file_loads_in_yourdfpy_with_the_same_kinematics(tmp_path):
    import yourdfpy

    puma = leglab.load("puma560")
    path = write_urdf(puma, tmp_path / "puma.urdf")
    u = yourdfpy.URDF.load(str(path), load_meshes=False)
    assert u.actuated_joint_names == list(puma.joint_names)
    for _ in range(4):
        q = RNG.uniform(puma.qlim[:, 0], puma.qlim[:, 1])
        u.update_cfg(q)
        np.testing.assert_allclose(u.get_transform("tool", "base"), forward_kinematics(puma, q), atol=1e-12)
    pm = pin.buildModelFromUrdf(str(path))
    compare_with_pinocchio(puma, pm, "tool", n_samples=3, tol=1e-12)


def test_unlimited_and_prismatic_joints_and_friction_survive():
    arm = serial_chain(a=[0.3, 0.0, 0.2], d=[0.1, 0.0, 0.0], alpha=[0.5, -0.4, 0.0], prismatic=[False, True, False],
                       qlim=[[-np.inf, np.inf], [-np.inf, np.inf], [-1.0, np.inf]], viscous=[0.1, 0.2, 0.0],
                       coulomb=[0.0, 0.3, 0.05], mass=[1.0, 0.5, 0.2], com=[[-0.1, 0, 0]] * 3,
                       joint_names=["hip", "slide", "knee"], tool_name="foot")
    text = to_urdf(arm)
    assert 'type="continuous"' in text and 'name="foot"' in text
    back = from_urdf(text)
    np.testing.assert_array_equal(back.qlim, arm.qlim)
    np.testing.assert_allclose(back.viscous, arm.viscous)
    np.testing.assert_allclose(back.coulomb, arm.coulomb)
    assert back.tool_name == "foot" and back.joint_names == ("hip", "slide", "knee")
    compare_with_pinocchio(arm, pin.buildModelFromXML(text), "foot", n_samples=3, tol=1e-12)


def test_ur5_from_example_robot_data_matches_pinocchio():
    """A URDF written elsewhere (UR5: joint axes along y and z, rpy origins, fixed links at
    both ends): FK, Jacobian, M, nonlinear effects and RNEA equal Pinocchio's to 1e-10."""
    path = robot_file("ur_description/urdf/ur5_robot.urdf")
    ur5 = load_urdf(path)
    assert ur5.n == 6 and ur5.joint_names[0] == "shoulder_pan_joint"
    assert ur5.link_names[0] == "world" and ur5.tool_name == "wrist_3_link"
    pm = pin.buildModelFromUrdf(str(path))
    compare_with_pinocchio(ur5, pm, "wrist_3_link", n_samples=8, tol=1e-10)
    tool0 = from_urdf(path, tip="tool0")  # a tip through a fixed joint
    compare_with_pinocchio(tool0, pm, "tool0", n_samples=3, tol=1e-10)
    mid = from_urdf(path, root="upper_arm_link", tip="wrist_2_link")
    assert mid.joint_names == ("elbow_joint", "wrist_1_joint", "wrist_2_joint")


def test_panda_kinematics_and_its_finger_branch():
    path = robot_file("panda_description/urdf/panda.urdf")
    with pytest.raises(ModelError, match="several chains of 8 joints .* name the tip"):
        load_urdf(path)
    arm = from_urdf(path, tip="panda_hand_tcp")
    assert arm.n == 7
    pm = pin.buildModelFromUrdf(str(path))
    data = pm.createData()
    fid = pm.getFrameId("panda_hand_tcp")
    for _ in range(5):
        q = RNG.uniform(arm.qlim[:, 0], arm.qlim[:, 1])
        pq = np.concatenate([q, np.zeros(pm.nq - 7)])
        pin.framesForwardKinematics(pm, data, pq)
        np.testing.assert_allclose(forward_kinematics(arm, q), data.oMf[fid].homogeneous, atol=1e-10)
        Jp = pin.computeFrameJacobian(pm, data, pq, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(jacobian(arm, q), Jp[:, :7], atol=1e-10)


def _urdf(joints: str, links: str = "a b c d") -> str:
    body = "".join(f'<link name="{k}"/>' for k in links.split())
    return f'<robot name="t">{body}{joints}</robot>'


def _j(name, parent, child, kind="revolute", extra=""):
    lim = '<limit lower="-1" upper="1" effort="1" velocity="1"/>' if kind in ("revolute", "prismatic") else ""
    return f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{lim}{extra}</joint>'


CHAIN = _j("j1", "a", "b") + _j("j2", "b", "c")


@pytest.mark.parametrize(
    "text, kw, msg",
    [
        ("<robot name='x'><link name='a'/>", {}, "not a readable URDF"),
        ("this is not xml", {}, "no such URDF file"),
        ('<!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]><robot name="t">&x;</robot>', {}, "DOCTYPE or ENTITY"),
        (_urdf(CHAIN + _j("j3", "c", "zz")), {}, "parent link|child link 'zz' is not defined"),
        (_urdf(CHAIN + _j("j3", "c", "d") + _j("j4", "a", "d")), {}, "closed loop"),
        (_urdf(_j("j1", "a", "b") + _j("j2", "a", "c") + _j("j3", "b", "d")), {"root": "c", "tip": "d"},
         "not below root 'c' .*turns at 'a'.*branch"),
        (_urdf(_j("j1", "a", "b") + _j("j2", "a", "c"), "a b c"), {}, "several chains of 1 joints"),
        (_urdf(_j("j1", "a", "b", "floating") + _j("j2", "b", "c"), "a b c"), {}, "'j1' is floating"),
        (_urdf(CHAIN + _j("j3", "c", "d", "planar")), {}, "'j3' is planar"),
        (_urdf(CHAIN + _j("j3", "c", "d", extra='<mimic joint="j2"/>')), {}, "mimics 'j2'"),
        (_urdf(CHAIN), {"tip": "nope"}, "no link named 'nope'"),
        (_urdf(_j("j1", "a", "b", "fixed"), "a b"), {"tip": "b"}, "no moving joint"),
        (_urdf(CHAIN + _j("j3", "c", "d", extra='<axis xyz="0 0 0"/>')), {}, "zero axis"),
        (_urdf(CHAIN, "a b c d"), {}, "several root links"),
    ],
)
def test_bad_urdf_is_one_clear_line(text, kw, msg):
    with pytest.raises(ModelError, match=msg) as err:
        from_urdf(text, **kw)
    assert "\n" not in str(err.value) and len(str(err.value)) < 500


def test_write_refuses_a_folder_and_writes_nothing(tmp_path):
    puma = leglab.load("puma560")
    with pytest.raises(LeglabError, match="is a directory"):
        write_urdf(puma, tmp_path)
    with pytest.raises(LeglabError, match="no such directory"):
        write_urdf(puma, tmp_path / "missing" / "x.urdf")
    assert list(tmp_path.iterdir()) == []


YAML_ARM = """
kind: serial
name: yaml_arm
units: {length: mm, angle: deg}
base_link: pelvis
tool_link: foot
tool: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 250], [0, 0, 0, 1]]
joints:
  - {type: revolute, name: hip, link: thigh, origin: {xyz: [0, 0, 100], rpy: [0, 0, 0]}, limits: [-90, 90]}
  - {type: revolute, name: knee, link: shank, origin: {xyz: [0, 0, 300], rpy: [90, 0, 30]}, mass: 1.0, com: [0, 0, 120]}
  - {type: prismatic, name: slide, origin: {xyz: [10, 0, 0], rpy: [0, -45, 0]}, limits: [0, 50]}
"""

URDF_ARM = """<robot name="u">
  <link name="pelvis"/><link name="thigh"/><link name="shank"><inertial><origin xyz="0 0 0.12"/><mass value="1"/>
  <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link><link name="l3"/><link name="foot"/>
  <joint name="hip" type="revolute"><parent link="pelvis"/><child link="thigh"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/><limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1" velocity="1"/></joint>
  <joint name="knee" type="continuous"><parent link="thigh"/><child link="shank"/>
    <origin xyz="0 0 0.3" rpy="1.5707963267948966 0 0.5235987755982988"/><axis xyz="0 0 1"/></joint>
  <joint name="slide" type="prismatic"><parent link="shank"/><child link="l3"/>
    <origin xyz="0.01 0 0" rpy="0 -0.7853981633974483 0"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.05" effort="1" velocity="1"/></joint>
  <joint name="tip" type="fixed"><parent link="l3"/><child link="foot"/><origin xyz="0 0 0.25"/></joint>
</robot>"""


def test_chain_file_with_origins_equals_the_urdf(tmp_path):
    f = tmp_path / "arm.yaml"
    f.write_text(YAML_ARM)
    arm = leglab.load(str(f))
    ref = from_urdf(URDF_ARM)
    assert arm.convention.value == "general"
    assert arm.joint_names == ("hip", "knee", "slide") and arm.link_names == ("pelvis", "thigh", "shank", "link3")
    assert arm.tool_name == "foot"
    np.testing.assert_allclose(arm.qlim, ref.qlim, atol=1e-12)
    q = RNG.uniform(0, 0.05, (5, 3))
    np.testing.assert_allclose(forward_kinematics(arm, q), forward_kinematics(ref, q), atol=1e-12)
    np.testing.assert_allclose(mass_matrix(arm, q), mass_matrix(ref, q), atol=1e-12)


@pytest.mark.parametrize(
    "edit, msg",
    [
        (("name: yaml_arm", "name: yaml_arm\nconvention: standard"), "needs convention: general"),
        (("{type: prismatic, name: slide,", "{type: prismatic, a: 5, name: slide,"), "a are DH parameters"),
    ],
)
def test_chain_file_origin_errors(tmp_path, edit, msg):
    f = tmp_path / "arm.yaml"
    f.write_text(YAML_ARM.replace(*edit))
    with pytest.raises(ModelError, match=msg):
        leglab.load(str(f))


def test_joint_origins_are_the_urdf_origins():
    from leglab.chain import joint_origins

    puma = leglab.load("puma560")
    xyz, rpy = joint_origins(puma)
    import yourdfpy

    u = yourdfpy.URDF.load(__import__("io").BytesIO(to_urdf(puma).encode()), build_scene_graph=False, load_meshes=False)
    for i, name in enumerate(puma.joint_names):
        O = u.joint_map[name].origin
        np.testing.assert_allclose(O[:3, 3], xyz[i], atol=1e-12)
        from leglab.spatial import rotation_rpy as _rpy

        np.testing.assert_allclose(_rpy(*rpy[i]), O[:3, :3], atol=1e-12)


def test_the_reader_under_its_old_export_name_warns_and_is_the_same():
    import leglab.export.urdf as old

    for name, new in (("from_urdf", from_urdf), ("load_urdf", load_urdf)):
        with pytest.warns(DeprecationWarning, match=f"leglab.io.urdf.{name}"):
            assert getattr(old, name) is new
    with pytest.raises(AttributeError):
        _ = old.no_such_name


# Import -> export -> import
# Import -> export -> import is the identity for every URDF of example-robot-data that leglab
# reads as a chain (issue 24, item 1: a chain whose tip is its last moving link could not be
# written back). Checked field by field and, independently of the fields, by forward kinematics
# and the mass matrix at random configurations.

BASE = _robots()
FILES = sorted(BASE.rglob("*.urdf")) if BASE is not None else []


def _chains() -> list[tuple[str, object]]:
    out = []
    for f in FILES:
        try:
            out.append((str(f.relative_to(BASE)), from_urdf(f)))
        except ModelError:
            continue  # a tree leglab does not read as one chain without root/tip
    return out


CHAINS = _chains()


def test_most_of_example_robot_data_reads_as_chains() -> None:
    if BASE is None:
        pytest.skip("example-robot-data is not installed")
    assert len(CHAINS) >= 20, [name for name, _ in CHAINS]


def _same(a: object, b: object, where: str) -> None:
    for f in fields(a):  # type: ignore[arg-type]
        x, y = getattr(a, f.name), getattr(b, f.name)
        if f.name == "source":
            continue  # where it was read from
        if isinstance(x, np.ndarray):
            x, y = np.asarray(x), np.asarray(y)
            if x.dtype.kind == "f":
                fin = np.isfinite(x)
                assert (fin == np.isfinite(y)).all() and (x[~fin] == y[~fin]).all(), f"{where}: {f.name}"
                scale = max(1.0, float(np.abs(x[fin]).max())) if fin.any() else 1.0
                np.testing.assert_allclose(y[fin], x[fin], rtol=0, atol=1e-12 * scale, err_msg=f"{where}: {f.name}")
            else:
                assert (x == y).all(), f"{where}: {f.name}"
        elif x is not None and not isinstance(x, str | int | float | tuple | list):
            if hasattr(x, "__dataclass_fields__"):
                _same(x, y, f"{where}.{f.name}")
        else:
            assert x == y, f"{where}: {f.name}: {x!r} != {y!r}"


@pytest.mark.parametrize(("name", "chain"), CHAINS, ids=[n for n, _ in CHAINS])
def test_import_export_import_is_the_identity(name: str, chain: object) -> None:
    back = from_urdf(to_urdf(chain))  # type: ignore[arg-type]
    _same(chain, back, name)
    rng = np.random.default_rng(7)
    lo, hi = np.clip(chain.qlim[:, 0], -2, 2), np.clip(chain.qlim[:, 1], -2, 2)  # type: ignore[attr-defined]
    q = rng.uniform(lo, hi, (5, chain.n))  # type: ignore[attr-defined]
    np.testing.assert_allclose(forward_kinematics(back, q), forward_kinematics(chain, q), rtol=0, atol=1e-12)
    M0, M1 = mass_matrix(chain, q), mass_matrix(back, q)
    np.testing.assert_allclose(M1, M0, rtol=0, atol=1e-12 * max(1.0, float(np.abs(M0).max())))


# -- issue 22: messages naming the file and the link; UTF-16; no stray stderr -----------------

_BODY = '<inertial><mass value="{m}"/><inertia ixx="{i}" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>'


def _one(joint_extra: str = "", b_body: str = "", robot: str = ' name="t"', links: str = "") -> str:
    return (f'<robot{robot}><link name="a"/><link name="b">{b_body}</link>{links}<joint name="j1" type="revolute">'
            f'<parent link="a"/><child link="b"/>{joint_extra}</joint></robot>')


@pytest.mark.parametrize(
    "text, msg",
    [
        (_one('<origin xyz="0 nan 0.1"/>'), r"joint 'j1' \(to link 'b'\): its <origin> xyz or rpy is not finite"),
        (_one('<origin rpy="0 inf 0"/>'), r"joint 'j1' \(to link 'b'\): its <origin> xyz or rpy is not finite"),
        (_one(b_body=_BODY.format(m="nan", i=1)), r"link 'b': <inertial> mass must be a finite number >= 0, got nan"),
        (_one(b_body=_BODY.format(m="-1", i=1)), r"link 'b': <inertial> mass must be a finite number >= 0, got -1"),
        (_one(b_body=_BODY.format(m="1", i="nan")), r"link 'b': <inertial> inertia is not finite"),
        (_one(b_body=_BODY.format(m="1", i="-5")), r"link 'b' \(with what is fixed to it\): its inertia is not positive"),
        (_one('<axis xyz="nan 0 1"/>'), r"joint 'j1': its axis is not finite"),
        (_one('<limit lower="nan" upper="1" effort="1" velocity="1"/>'), r"joint 'j1': its <limit> lower and upper"),
        (_one('<dynamics damping="-1"/>'), r"joint 'j1': <dynamics> damping and friction must be finite and >= 0"),
        (_one(robot=""), r'the <robot> element has no name; URDF requires one \(<robot name="...">\)'),
        (_one(links='<link name="b"/>'), r"link 'b' is defined twice; each link needs its own name"),
        (_one(links='<link name="c"/><joint name="j1" type="fixed"><parent link="b"/><child link="c"/></joint>'),
         r"joint 'j1' is defined twice"),
        (_one(links='<link name="c"/><joint name="j2" type="revolute"><parent link="c"/><child link="b"/></joint>'),
         r"link 'b' is the child of joints 'j2' and 'j1': a closed loop, which leglab does not support"),
        (_one(links="<link/>"), r'link number 3 has no name; URDF requires one \(<link name="...">\)'),
        ("<robots name='x'/>", r"not a readable URDF \(the top element is <robots>, not <robot>\)"),
    ],
)
def test_urdf_errors_name_the_file_and_the_link(tmp_path, capsys, text, msg):
    """Each was 'placement: contains NaN or infinity', 'mass: ...', "KeyError: 'name'", or read
    silently (a duplicate link), with trimesh's RuntimeWarnings on stderr before it."""
    import warnings

    f = tmp_path / "r.urdf"
    f.write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning from trimesh on the way
        with pytest.raises(ModelError, match=f"^{f}: {msg}") as err:
            load_urdf(f)
    assert "\n" not in str(err.value)


def test_a_non_finite_visual_origin_is_ignored_without_a_warning():
    import warnings

    visual = '<visual><origin xyz="0 inf 0"/><geometry><box size="1 1 1"/></geometry></visual>'
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        chain = from_urdf(_one('<axis xyz="0 0 1"/>', b_body=visual))
    assert chain.n == 1


@pytest.mark.parametrize("encoding, declare", [("utf-16", False), ("utf-16", True), ("utf-16-le", True),
                                                ("utf-16-be", True), ("utf-8-sig", True), ("utf-32", True)])
def test_a_utf16_or_bom_urdf_reads_like_its_utf8_text(tmp_path, encoding, declare):
    text = _one('<origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><limit lower="-1" upper="2" effort="1" velocity="1"/>')
    name = encoding.upper().replace("-SIG", "").replace("-LE", "").replace("-BE", "")
    head = f'<?xml version="1.0" encoding="{name}"?>\n' if declare else ""
    f = tmp_path / "r.urdf"
    f.write_bytes((head + text).encode(encoding))
    got, want = load_urdf(f), from_urdf(text)
    assert list(got.joint_names) == list(want.joint_names) == ["j1"]
    np.testing.assert_array_equal(got.placement, want.placement)
    np.testing.assert_array_equal(got.qlim, want.qlim)


def test_a_urdf_in_neither_utf8_nor_utf16_is_refused_naming_the_byte(tmp_path):
    f = tmp_path / "r.urdf"
    f.write_bytes(_one().replace('name="b"', 'name="b\xe9"').encode("latin-1"))
    with pytest.raises(ModelError, match=r"r.urdf: not a readable URDF \(not UTF-8 text: byte \d+ is b'\\xe9'\)"):
        load_urdf(f)


# -- leglab's own URDF elements (leglab._urdf) against yourdfpy's reading of the same text ----------

_ODD = """<robot name="odd">
  <link name="a"><inertial><mass value="2.5"/><inertia ixx="0.1" iyy="0.2" izz="0.3" ixy="0.01"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.1 0 0"/><mass/></inertial></link>
  <link name="c"/><link name="d"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin rpy="0.3 1.5707963267948966 -2"/>
    <axis xyz="0 1 1"/><limit lower="-1" upper="2.5" effort="3" velocity="4"/><dynamics damping="0.2"/></joint>
  <joint name="j2" type="continuous"><parent link="b"/><child link="c"/><origin xyz="1 2 3"/></joint>
  <joint name="j3" type="prismatic"><parent link="c"/><child link="d"/><limit upper="0.5" effort="1" velocity="1"/>
    <mimic joint="j2"/></joint>
</robot>"""


def _yourdfpy_robot(text: str):
    import yourdfpy

    return yourdfpy.URDF.load(__import__("io").BytesIO(text.encode()), build_scene_graph=False, load_meshes=False).robot


def _close_or_none(a, b) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return bool(np.allclose(np.asarray(a, float), np.asarray(b, float), rtol=0, atol=1e-15))


@pytest.mark.parametrize("source", ["odd", "robot.urdf", "puma560"])
def test_the_urdf_elements_are_what_yourdfpy_reads(source):
    """Every field the chain reader uses, element by element, as yourdfpy reads the same text
    (a URDF with missing origins, rpy at gimbal lock, a mimic joint, partial limits and dynamics;
    the shipped example; leglab's own export)."""
    from lxml import etree

    from leglab._urdf import parse_robot

    text = {"odd": _ODD, "robot.urdf": (Path(__file__).parents[2] / "examples" / "robot.urdf").read_text(),
            "puma560": to_urdf(leglab.load("puma560"))}[source]
    ours = parse_robot(etree.fromstring(text.encode()), "t")
    theirs = _yourdfpy_robot(text)
    assert [lk.name for lk in ours.links] == [lk.name for lk in theirs.links]
    for a, b in zip(ours.links, theirs.links, strict=True):
        assert (a.inertial is None) == (b.inertial is None)
        if a.inertial is not None:
            assert _close_or_none(a.inertial.origin, b.inertial.origin) and _close_or_none(a.inertial.inertia, b.inertial.inertia)
            assert _close_or_none(a.inertial.mass, b.inertial.mass)
    assert [j.name for j in ours.joints] == [j.name for j in theirs.joints]
    for a, b in zip(ours.joints, theirs.joints, strict=True):
        assert (a.type, a.parent, a.child) == (b.type, b.parent, b.child)
        assert _close_or_none(a.origin, b.origin), a.name
        assert a.axis is None or _close_or_none(a.axis, b.axis)  # yourdfpy fills in x; the chain reader does too
        for mine, its, names in ((a.limit, b.limit, ("lower", "upper")), (a.dynamics, b.dynamics, ("damping", "friction"))):
            assert (mine is None) == (its is None)
            for f in names if mine is not None else ():
                v, w = getattr(mine, f), getattr(its, f)
                assert (v is None and w is None) or float(v) == float(w), (a.name, f)
        assert (a.mimic is None) == (b.mimic is None) and (a.mimic is None or a.mimic.joint == b.mimic.joint)


def test_origins_round_trip_through_rpy_text_even_at_gimbal_lock():
    from leglab._urdf import origin_attrib
    from leglab.spatial import rotation_rpy

    rng = np.random.default_rng(7)
    angles = [*rng.uniform(-3, 3, (20, 3)), (0.3, np.pi / 2, -2.0), (1.0, -np.pi / 2, 0.5), (0.0, 0.0, np.pi)]
    for r, p, y in angles:
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = rotation_rpy(r, p, y), rng.normal(size=3)
        a = origin_attrib(T)
        back = rotation_rpy(*[float(v) for v in a["rpy"].split()])
        assert np.abs(back - T[:3, :3]).max() < 1e-15 * 8 and [float(v) for v in a["xyz"].split()] == list(T[:3, 3])


@pytest.mark.parametrize(("text", "message"), [
    ('<robot name="r"><link name="a"/><joint name="j" type="fixed"><child link="a"/></joint></robot>', "no <parent"),
    ('<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="fixed"><parent link="a"/><child link="b"/>'
     '<origin xyz="1 2"/></joint></robot>', "needs 3 numbers"),
    ('<robot name="r"><link name="a"><inertial><mass value="heavy"/></inertial></link></robot>', "is not a number"),
])
def test_malformed_elements_are_one_line_errors(text, message):
    with pytest.raises(ModelError, match=message):
        from_urdf(text)


def test_writing_and_reading_urdf_loads_neither_yourdfpy_nor_trimesh(tmp_path):
    code = ("import sys, leglab; from leglab.export.urdf import write_urdf; "
            f"p = write_urdf(leglab.load('puma560'), {str(tmp_path / 'p.urdf')!r}); leglab.load(str(p)); "
            "print(sorted(m for m in ('yourdfpy', 'trimesh', 'scipy') if m in sys.modules))")
    out = __import__("subprocess").run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"
