import numpy as np
import pytest

import leglab
from leglab.errors import AssemblyError, ModelError
from leglab.io import loads
from leglab.linkage import StepKind, assemble, check_full_rotation, kinematics

from ..models import DOUBLE_ROCKER, SLIDER

TH = np.linspace(0, 2 * np.pi, 97)
LEGS = ["jansen", "hoeken", "fourbar"]



def models():
    return [leglab.load(n) for n in LEGS] + [loads(SLIDER)]


def rigid_pairs(model):
    """Every distance the model fixes, as (i, j, length), from its steps."""
    p = model.params
    out = []
    for s in model.steps:
        if s.kind is StepKind.CRANK:
            out.append((s.refs[0], s.point, p[s.params[0]]))
        elif s.kind is StepKind.DYAD:
            out += [(s.refs[0], s.point, p[s.params[0]]), (s.refs[1], s.point, p[s.params[1]])]
        elif s.kind is StepKind.SLIDER:
            out.append((s.refs[0], s.point, p[s.params[0]]))
        else:
            out.append((s.refs[0], s.point, np.hypot(p[s.params[0]], p[s.params[1]])))
    return out


@pytest.mark.parametrize("model", models(), ids=lambda m: m.name)
def test_every_length_holds(model):
    asm = assemble(model, TH)
    assert asm.ok.all()
    for i, j, L in rigid_pairs(model):
        d = np.linalg.norm(asm.xy[:, i] - asm.xy[:, j], axis=-1)
        np.testing.assert_allclose(d, L, rtol=1e-9)
    for s in model.steps:
        if s.kind is StepKind.SLIDER:  # the slider point stays on its line
            P, L1, L2 = (asm.xy[:, k] for k in (s.point, s.refs[1], s.refs[2]))
            d = L2 - L1
            np.testing.assert_allclose(d[:, 0] * (P - L1)[:, 1] - d[:, 1] * (P - L1)[:, 0], 0, atol=1e-15)


@pytest.mark.parametrize("model", models(), ids=lambda m: m.name)
def test_velocity_and_acceleration_match_finite_differences(model):
    """Along theta(t) = t0 + w t + al t^2 / 2, compare with central differences in time."""
    w, al, h = 2.3, -1.7, 1e-5
    th0 = TH[:-1] + 0.01
    kin = kinematics(model, th0, w, al)

    def x(t):
        return assemble(model, th0 + w * t + 0.5 * al * t * t).xy

    scale = np.abs(kin.xy).max()
    np.testing.assert_allclose(kin.v, (x(h) - x(-h)) / (2 * h), atol=1e-8 * scale * 100)
    np.testing.assert_allclose(kin.a, (x(h) - 2 * x(0) + x(-h)) / h**2, atol=1e-4 * scale * 100)
    # body angular velocities: finite differences of the body angles
    ang = [kinematics(model, th0 + w * t + 0.5 * al * t * t).angle for t in (-h, 0, h)]
    dang = np.angle(np.exp(1j * (ang[2] - ang[0]))) / (2 * h)
    np.testing.assert_allclose(kin.omega, dang, atol=1e-6)


@pytest.mark.parametrize("model", models(), ids=lambda m: m.name)
def test_params_batch_equals_building_each_variant(model):
    rng = np.random.default_rng(1)
    P = model.params * rng.uniform(0.98, 1.02, (4, 3, model.params.size))
    batch = kinematics(model, TH, 1.5, params=P)
    assert batch.xy.shape == (4, 3, TH.size, len(model.names), 2)
    for idx in np.ndindex(4, 3):
        one = kinematics(model.with_params(P[idx]), TH, 1.5)
        for f in ("xy", "v", "a", "omega"):
            np.testing.assert_allclose(getattr(batch, f)[idx], getattr(one, f), rtol=1e-9, atol=1e-12)


def test_scalar_angle_and_point_lookup():
    jansen = leglab.load("jansen")
    asm = assemble(jansen, 0.3)
    assert asm.xy.shape == (1, 8, 2) and asm.point("G").shape == (1, 2)
    with pytest.raises(ModelError, match="no point named 'Z'"):
        asm.point("Z")


def test_jansen_standard_drawing():
    """C above E, the foot below everything, D behind (left of) B."""
    a = assemble(leglab.load("jansen"), TH)
    C, D, E, G = (a.point(n) for n in "CDEG")
    assert np.all(C[:, 1] > E[:, 1]) and np.all(G[:, 1] < E[:, 1]) and np.all(D[:, 0] < -0.038)


def test_cannot_close_gives_nan_and_mask():
    jansen = leglab.load("jansen")
    p = jansen.params.copy()
    p[jansen.param_index("AC")] = 0.07  # C out of reach where |AB| < 70 - 41.5 mm
    asm = assemble(jansen, TH, params=p)
    assert not asm.ok.all() and asm.ok.any()
    assert np.isnan(asm.xy[~asm.ok]).all() and np.isfinite(asm.xy[asm.ok]).all()
    with pytest.raises(AssemblyError, match=r"dyad C cannot close for crank angles"):
        check_full_rotation(jansen, params=p)




def test_chebyshev_4_5_5_2_double_rocker_is_rejected():
    m = loads(DOUBLE_ROCKER)
    with pytest.raises(AssemblyError, match="cannot turn a full revolution"):
        check_full_rotation(m)


@pytest.mark.parametrize(
    "patch, msg",
    [
        ("{name: C, from: [A, Q], lengths: [50, 41.5], side: right}", "point 'Q' is unknown or used before"),
        ("{name: C, from: [A, D], lengths: [50, 41.5], side: right}", "point 'D' is unknown or used before"),
        ("{name: A, from: [A, B], lengths: [50, 41.5], side: right}", "duplicate point name 'A'"),
        ("{name: C, from: [A, B], lengths: [50, -1], side: right}", "positive lengths"),
        ("{name: C, from: [A, B], lengths: [50, 41.5], side: up}", "expected 'left' or 'right'"),
        ("{name: C, from: [A, B], lengths: [50, 41.5], side: right, colour: red}", "unknown key"),
    ],
)
def test_malformed_linkage_files(patch, msg):
    text = leglab.io.zoo_path("jansen").read_text()
    text = text.replace("{name: C, from: [A, B], lengths: [50, 41.5], side: right}", patch)
    with pytest.raises(ModelError, match=msg):
        loads(text, "leg.yaml")


def test_link_not_rigid_is_rejected():
    text = leglab.io.zoo_path("jansen").read_text().replace("points: [B, C, D]", "points: [B, C, G]")
    with pytest.raises(ModelError, match=r"links\[2\] \(bcd\).*not rigidly related"):
        loads(text, "leg.yaml")


def test_parameter_names():
    j = leglab.load("jansen")
    assert j.parameter_names[:5] == ("O.x", "O.y", "B.x", "B.y", "OA")
    assert {"AC", "BC", "BD", "CD", "AE", "BE", "DF", "EF", "EG", "FG"} <= set(j.parameter_names)
    assert j.param("BC") == pytest.approx(0.0415)
    assert {"P.u", "P.v"} <= set(leglab.load("hoeken").parameter_names)
