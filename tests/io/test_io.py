import numpy as np
import pytest

import leglab
from leglab.errors import ModelError
from leglab.io import atomic_write, loads
from leglab.safefile import LEDGER

GOOD = """
kind: serial
name: two
units: {length: mm, angle: deg}
joints:
  - {type: revolute, a: 300, alpha: 90, limits: [-90, 90], mass: 1.0, com: [10, 0, 0],
     inertia: [1000, 2000, 3000, 0, 0, 0]}
  - {type: prismatic, theta: 90, d: 50, limits: [0, 100]}
"""


def test_units_are_converted_once():
    m = loads(GOOD)
    np.testing.assert_allclose(m.a, [0.3, 0.0])
    np.testing.assert_allclose(m.alpha, [np.pi / 2, 0.0])
    np.testing.assert_allclose(m.theta, [0.0, np.pi / 2])
    np.testing.assert_allclose(m.d, [0.0, 0.05])
    np.testing.assert_allclose(m.qlim, [[-np.pi / 2, np.pi / 2], [0.0, 0.1]])
    np.testing.assert_allclose(m.com[0], [0.01, 0, 0])
    np.testing.assert_allclose(np.diag(m.inertia[0]), [1e-3, 2e-3, 3e-3])  # kg mm^2 -> kg m^2
    assert not m.a.flags.writeable


def test_zoo_loads():
    for name in leglab.list_models():
        assert leglab.load(name).name == name


@pytest.mark.parametrize(
    "text, msg",
    [
        ("kind: serial\nname: x\njoints:\n  - {type: slider}\n", r"joints\[0\].type: expected 'revolute' or"),
        ("kind: serial\nname: x\njoints:\n  - {type: revolute, colour: red}\n", r"joints\[0\].colour: unknown key"),
        ("kind: serial\nname: x\njoints:\n  - {type: revolute, a: .nan}\n", r"joints\[0\].a"),
        ("kind: serial\nname: x\njoints: []\n", "joints"),
        ("kind: serial\nname: x\njoints:\n  - {type: revolute, inertia: [1, 1, -1, 0, 0, 0]}\n", "semi-definite"),
        ("kind: serial\nname: x\njoints:\n  - {type: revolute, limits: [1, -1]}\n", "lower <= upper"),
        ("kind: robot\nname: x\n", "kind: expected one of"),
        ("kind: serial\nname: x\njoints: [\n", "YAML syntax error at line"),
        ("- 1\n- 2\n", "mapping"),
        (
            "kind: serial\nname: x\nbase: [[1,1,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\njoints:\n  - {type: revolute}\n",
            "base: rotation part is not orthonormal",
        ),
    ],
)
def test_malformed_files_name_the_key(text, msg):
    with pytest.raises(ModelError, match=msg) as info:
        loads(text, "leg.yaml")
    assert str(info.value).startswith("leg.yaml")


def test_inertia_triangle_inequality_not_enforced():
    # the Puma's first link violates it (only Iyy nonzero); it must load
    puma = leglab.load("puma560")
    assert puma.inertia[0, 1, 1] == 0.35 and puma.inertia[0, 0, 0] == 0.0


def test_unknown_name_lists_zoo(tmp_path):
    with pytest.raises(ModelError, match="built-in: .*puma560"):
        leglab.load("nonesuch")
    with pytest.raises(ModelError, match="no such mechanism file"):
        leglab.load(tmp_path / "missing.yaml")


def test_atomic_write_keeps_old_file_on_failure(tmp_path):
    p = tmp_path / "a.txt"
    atomic_write(p, "old")

    with pytest.raises(TypeError):
        atomic_write(p, object())  # type: ignore[arg-type]
    assert p.read_text() == "old"
    assert [x.name for x in tmp_path.iterdir() if x.name != LEDGER] == ["a.txt"]  # no temporary left


def test_gravity_is_si_whatever_the_length_unit():
    j = leglab.load("jansen")  # a millimetre file
    assert j.gravity == (0.0, -9.81)
    m = loads(GOOD.replace("name: two", "name: two\ngravity: [0, 0, -9.81]"))
    np.testing.assert_allclose(m.gravity, [0, 0, -9.81])


def test_linkage_yaml_round_trip(tmp_path):
    from leglab.io import save
    from leglab.linkage import assemble
    from leglab.linkage.dynamics import mass_properties

    for name in ("jansen", "hoeken", "fourbar"):
        m = leglab.load(name)
        back = leglab.load(save(m, tmp_path / f"{name}.yaml"))
        th = np.linspace(0, 6, 13)
        np.testing.assert_allclose(assemble(back, th).xy, assemble(m, th).xy, atol=1e-15)
        a, b = mass_properties(m), mass_properties(back)
        np.testing.assert_allclose(a.mass, b.mass, rtol=1e-12)
        np.testing.assert_allclose(a.inertia, b.inertia, rtol=1e-12)
        assert back.parameter_names == m.parameter_names and back.gravity == m.gravity
