"""The compiled dyad-chain kernel against the NumPy oracle, and four-bar properties."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import leglab
from leglab.io import loads
from leglab.linkage import _kernel, assemble, assemble_numpy, foot_path, kinematics, kinematics_numpy, lock_ranges
from leglab.linkage.fourbar import grashof
from leglab.linkage.gait import gait_metrics, loop_points

from ..models import SLIDER, fourbar_text

TH = np.linspace(0, 2 * np.pi, 180, endpoint=False)




@pytest.mark.parametrize("name", ["jansen", "hoeken", "fourbar", "slider"])
def test_kernel_equals_numpy_path(name):
    model = loads(SLIDER) if name == "slider" else leglab.load(name)
    rng = np.random.default_rng(3)
    P = model.params * rng.uniform(0.93, 1.07, (50, model.params.size))
    a, b = kinematics(model, TH, 1.7, -0.6, params=P), kinematics_numpy(model, TH, 1.7, -0.6, params=P)
    np.testing.assert_array_equal(a.ok, b.ok)
    assert 0 < a.ok.mean() <= 1
    for f in ("xy", "v", "a"):
        np.testing.assert_allclose(getattr(a, f), getattr(b, f), rtol=1e-9, atol=1e-12)
    pa, pb = assemble(model, TH, params=P), assemble_numpy(model, TH, params=P)
    np.testing.assert_array_equal(pa.ok, pb.ok)
    np.testing.assert_allclose(pa.xy, pb.xy, atol=1e-12)


@pytest.mark.parametrize("name", ["jansen", "hoeken", "slider"])
def test_kernel_positions_are_the_numpy_paths_to_rounding(name):
    """No fastmath: the kernel's positions are the NumPy path's to a few units in the last
    place (it solves a rigid triangle, Jansen's B-C-D and E-F-G, once per design)."""
    model = loads(SLIDER) if name == "slider" else leglab.load(name)
    P = model.params * np.random.default_rng(5).uniform(0.95, 1.05, (20, model.params.size))
    a, b = assemble(model, TH, params=P), assemble_numpy(model, TH, params=P)
    np.testing.assert_array_equal(a.ok, b.ok)
    scale = np.nanmax(np.abs(b.xy))
    np.testing.assert_allclose(a.xy, b.xy, rtol=0, atol=64 * np.finfo(float).eps * scale)


def test_rigid_triangles_are_found():
    """A dyad on two points a link joins is a rigid triangle: Jansen's D (on B, C) and G (on E, F)."""
    j = leglab.load("jansen")
    c = _kernel.compile_linkage(j)
    rigid = {j.names[s.point]: j.parameter_names[c.prms[k, 2]] for k, s in enumerate(j.steps) if c.prms[k, 2] >= 0}
    assert rigid == {"D": "BC", "G": "EF"}
    assert (_kernel.compile_linkage(leglab.load("hoeken")).prms[:, 2] == -1).all()


def test_threads_give_the_same_numbers_as_one_thread():
    """Cutting a batch across threads (designs, or the angles of one long cycle) changes nothing."""
    j = leglab.load("jansen")
    P = j.params * np.random.default_rng(6).uniform(0.95, 1.05, (150, j.params.size))
    th = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    long = np.linspace(0, 2 * np.pi, 3 * _kernel.PARALLEL_SAMPLES + 7, endpoint=False)
    for params, angles in ((P, th), (j.params, long)):
        one = _kernel.solve(j, angles, params, w=1.3, al=0.2, threads=1)
        many = _kernel.solve(j, angles, params, w=1.3, al=0.2, threads=3)
        for x, y in zip(one, many, strict=True):
            np.testing.assert_array_equal(x, y)
        assert one[3].mean() > 0.5
    loops = loop_points(j)
    g1 = _kernel.gait(j, th, P, loops, arc=False, band=None, threads=1)
    g3 = _kernel.gait(j, th, P, loops, arc=False, band=None, threads=3)
    np.testing.assert_array_equal(g1[0], g3[0])
    np.testing.assert_array_equal(g1[1], g3[1])
    assert 0 < g1[1].mean() < 1


def test_gait_in_parts_equals_gait_at_once(monkeypatch):
    """gait() solves GAIT_SAMPLES samples at a time: the parts change nothing."""
    j = leglab.load("jansen")
    P = j.params * np.random.default_rng(7).uniform(0.97, 1.03, (30, j.params.size))
    whole = gait_metrics(j, samples=360, params=P)
    monkeypatch.setattr(_kernel, "GAIT_SAMPLES", 1000)  # two designs per part
    parts = gait_metrics(j, samples=360, params=P)
    for f in _kernel.GAIT_FIELDS:
        np.testing.assert_array_equal(getattr(whole, f), getattr(parts, f), err_msg=f)


def test_each_kernel_compiles_once():
    """One signature per kernel whatever the callers hand in (read-only or writable,
    scalar or per-angle rates, any subset of points): a first run compiles each once."""
    j = leglab.load("jansen")
    ro = j.params.copy()
    ro.flags.writeable = False
    th = np.linspace(0, 1, 7)
    assemble(j, th)
    assemble(j, th, params=np.tile(j.params, (3, 1)))
    kinematics(j, th, np.full(7, 2.0), 0.5, params=ro)
    kinematics(j, list(th), 1.0)
    foot_path(j, th, params=ro[None])
    gait_metrics(j, samples=64)
    gait_metrics(j, samples=64, stance="arc", params=np.tile(ro, (2, 1)))
    _kernel.gait(j, th, ro[None], [], arc=False, band=0.001, velocities=False)
    assert len(_kernel._chain.signatures) == 1
    assert len(_kernel._gait_metrics.signatures) == 1


@settings(max_examples=80, deadline=None)
@given(
    st.floats(0.2, 3.0), st.floats(0.2, 3.0), st.floats(0.2, 3.0), st.floats(0.2, 3.0), st.sampled_from(["left", "right"])
)
def test_grashof_class_predicts_rotation(r, c, k, g, side):
    """A random four-bar turns fully under its crank exactly when Grashof says the input can rotate."""
    gr = grashof(r, c, k, g)
    vals = sorted([r, c, k, g])
    margin = abs((vals[0] + vals[3]) - (vals[1] + vals[2]))
    if margin < 1e-3:  # too close to the change point to sample reliably
        return
    model = loads(fourbar_text(r, c, k, g, side))
    # can it close anywhere at all? (non-Grashof and some Grashof linkages lock over a range)
    ranges = lock_ranges(model, samples=7200)
    if gr.crank_can_rotate:
        assert ranges == []
    else:
        assert ranges != []


def test_grashof_kinds():
    assert grashof(1, 2.5, 2.5, 2).kind == "crank-rocker"
    assert grashof(2, 2.5, 2.5, 1).kind == "double-crank"
    assert grashof(2, 1, 2.5, 2.5).kind == "double-rocker"
    assert grashof(2.5, 2.5, 1, 2).kind == "rocker-crank"
    assert grashof(1, 2, 2, 1).kind == "change-point"
    assert grashof(3, 3, 3, 1).kind == "double-crank"
    assert grashof(2, 3, 3.5, 6).kind == "triple-rocker"
