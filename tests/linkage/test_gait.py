import json

import numpy as np
import pytest

import leglab
from leglab.io import loads
from leglab.linkage.fourbar import toggle_positions, transmission_angles
from leglab.linkage.gait import gait_metrics
from leglab.mobility import of

from ..cli_helpers import run
from ..models import DOUBLE_ROCKER, SLIDER, fourbar_text


def test_hoeken_step_height_closed_form():
    """At crank angle 0 the foot is at its top, 20 (2 sqrt 6) mm high; the straight line is at 80 mm."""
    g = gait_metrics(leglab.load("hoeken"))
    assert g.ground_level == pytest.approx(0.080, abs=1e-9)
    assert g.step_height == pytest.approx(0.020 * (2 * np.sqrt(6) - 4), abs=1e-9)


def test_arc_stance_spans_the_turning_points():
    for name in ("jansen", "hoeken"):
        g = gait_metrics(leglab.load(name), stance="arc")
        assert g.stroke == pytest.approx(g.path_width, rel=1e-12)
        assert 0.3 < g.duty_factor < 0.8
        assert g.stance.startswith("arc")


def test_band_is_monotone_and_reported():
    j = leglab.load("jansen")
    duty = [gait_metrics(j, band=b).duty_factor for b in (0.0005, 0.001, 0.002, 0.004)]
    assert np.all(np.diff(duty) > 0)
    assert "0.001 m" in gait_metrics(j, band=0.001).stance


@pytest.mark.parametrize("k", [0.5, 3.0])
def test_gait_scales_geometrically(k):
    j = leglab.load("jansen")
    g1, gk = gait_metrics(j), gait_metrics(j.with_params(j.params * k))
    for f in ("stroke", "step_height", "path_width", "stance_straightness_rms", "max_foot_speed"):
        assert getattr(gk, f) == pytest.approx(k * getattr(g1, f), rel=1e-9)
    for f in ("duty_factor", "stance_speed_cv", "foot_speed_ratio", "min_transmission_angle"):
        assert getattr(gk, f) == pytest.approx(getattr(g1, f), rel=1e-9)


def test_batched_gait_equals_single_designs():
    j = leglab.load("jansen")
    P = j.params * np.random.default_rng(2).uniform(0.97, 1.03, (6, j.params.size))
    g = gait_metrics(j, params=P, samples=720)
    for i in range(6):
        one = gait_metrics(j.with_params(P[i]), samples=720)
        if not one.ok:
            assert not g.ok[i] and np.isnan(g.stroke[i])
            continue
        for f in ("stroke", "duty_factor", "step_height", "min_transmission_angle"):
            assert getattr(g, f)[i] == pytest.approx(getattr(one, f), rel=1e-9)


def test_transmission_angle_of_a_parallelogram_is_constant_angle_between_bars():
    """For the Hoeken four-bar check the reported extremes by brute force from positions."""
    m = leglab.load("hoeken")
    (ta,) = transmission_angles(m, samples=3600)
    asm = leglab.linkage.assemble(m, np.linspace(0, 2 * np.pi, 3600, endpoint=False))
    A, B, C = asm.point("A"), asm.point("B"), asm.point("C")
    u, v = A - C, B - C
    mu = np.arccos(np.sum(u * v, -1) / np.linalg.norm(u, axis=-1) / np.linalg.norm(v, axis=-1))
    assert ta.mu_min == pytest.approx(mu.min()) and ta.mu_max == pytest.approx(mu.max())


def test_toggle_positions_make_crank_and_coupler_collinear():
    m = loads(fourbar_text(1.0, 3.0, 2.5, 3.2))
    (angles,) = toggle_positions(m).values()
    assert len(angles) == 2
    asm = leglab.linkage.assemble(m, angles)
    O, A, C = asm.point("O"), asm.point("A"), asm.point("C")
    cross = (A - O)[:, 0] * (C - A)[:, 1] - (A - O)[:, 1] * (C - A)[:, 0]
    np.testing.assert_allclose(cross, 0, atol=1e-10)
    # at a toggle the rocker angle is extreme: |OC| = crank + coupler or coupler - crank
    d = np.sort(np.linalg.norm(C - O, axis=-1))
    np.testing.assert_allclose(d, [2.0, 4.0], atol=1e-9)


@pytest.mark.parametrize("name, m", [("jansen", 1), ("hoeken", 1), ("fourbar", 1), ("paper_leg", 1)])
def test_linkage_mobility(name, m):
    assert of(leglab.load(name)).mobility == m


def test_slider_crank_mobility():
    mob = of(loads(SLIDER))
    assert mob.mobility == 1 and mob.space == "planar"




def test_cli_linkage_commands(capsys, tmp_path):
    code, out, _ = run(capsys, "gait", "jansen", "--json")
    assert code == 0 and json.loads(out)["step_height_m"] == pytest.approx(0.02246, abs=1e-5)
    code, out, _ = run(capsys, "path", "hoeken", "--steps", "36", "--json")
    assert code == 0 and len(json.loads(out)["xy_m"]) == 36
    code, out, _ = run(capsys, "show", "jansen", "--json")
    d = json.loads(out)
    assert d["mobility"] == 1 and {lp["kind"] for lp in d["four_bar_loops"]} == {"crank-rocker"}
    png, gif = tmp_path / "leg.png", tmp_path / "leg.gif"
    assert run(capsys, "draw", "jansen", "--angle", "30", "-o", str(png))[0] == 0
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert run(capsys, "animate", "hoeken", "-o", str(gif), "--frames", "6")[0] == 0
    assert gif.read_bytes()[:3] == b"GIF"


def test_cli_rejects_a_double_rocker(capsys, tmp_path):
    f = tmp_path / "cheb.yaml"
    f.write_text(DOUBLE_ROCKER)
    code, _, err = run(capsys, "gait", str(f))
    assert code == 2 and "cannot turn a full revolution" in err and "dyad C" in err


@pytest.mark.parametrize("stance, band", [("band", None), ("band", 0.002), ("arc", None)])
@pytest.mark.parametrize("name", ["jansen", "hoeken", "fourbar"])
def test_fused_gait_kernel_equals_numpy_oracle(name, stance, band):
    from leglab.linkage.gait import gait_metrics_numpy

    m = leglab.load(name)
    P = m.params * np.random.default_rng(8).uniform(0.96, 1.04, (40, m.params.size))
    a = gait_metrics(m, samples=720, stance=stance, band=band, params=P)
    b = gait_metrics_numpy(m, samples=720, stance=stance, band=band, params=P)
    np.testing.assert_array_equal(a.ok, b.ok)
    assert a.ok.any()
    for f in ("stroke", "step_height", "path_width", "duty_factor", "stance_straightness_ptp", "stance_straightness_rms",
              "stance_speed_cv", "foot_speed_ratio", "max_foot_speed", "min_transmission_angle", "ground_level"):
        np.testing.assert_allclose(getattr(a, f), getattr(b, f), rtol=1e-7, atol=1e-12, err_msg=f)
    assert a.stance == b.stance


def test_walking_direction():
    """Jansen's foot moves +x in stance (the body walks -x), Hoeken's -x (walks +x); a mirrored
    leg walks the other way; batch, single design and NumPy oracle agree."""
    from leglab.linkage.gait import gait_metrics_numpy

    j, h = leglab.load("jansen"), leglab.load("hoeken")
    assert gait_metrics(j).direction == -1.0 and gait_metrics(h).direction == 1.0
    assert gait_metrics_numpy(j, samples=720).direction == -1.0
    # the foot's x velocity in stance, from the analytic foot path, has the opposite sign
    fp = leglab.linkage.foot_path(j, np.linspace(0, 2 * np.pi, 720, endpoint=False))
    low = fp.xy[:, 1] <= fp.xy[:, 1].min() + 0.05 * np.ptp(fp.xy[:, 1])
    assert np.mean(fp.dp[low, 0]) > 0
    P = np.stack([j.params, j.params * 1.01])
    assert gait_metrics(j, params=P).direction.tolist() == [-1.0, -1.0]
