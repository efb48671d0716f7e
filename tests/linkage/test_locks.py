"""Exact lock detection: windows of any width, found from the closure condition's roots."""

from dataclasses import replace

import numpy as np
import pytest

import leglab
from leglab.errors import AssemblyError
from leglab.io import loads
from leglab.linkage import assemble, assemble_numpy
from leglab.linkage.gait import gait_metrics
from leglab.linkage.locks import check_turns, find_locks, full_turn

from ..models import BETA, DOUBLE_ROCKER, SLIDER, G, R, window_fourbar


@pytest.mark.parametrize("width_deg", [0.5, 0.01])
def test_narrow_window_found_exactly(width_deg):
    m, hi = window_fourbar(width_deg)
    # the samples of optimize and sweep (360), and for 0.01 deg those of gait_metrics (3600), miss it
    for n in (360, 3600) if width_deg < 0.1 else (360,):
        assert assemble(m, np.linspace(0, 2 * np.pi, n, endpoint=False)).ok.all()
    locks = find_locks(m)
    assert not locks.ok and len(locks.windows) == 1 and not locks.change_points
    w = locks.windows[0]
    assert w.dyad == "C" and w.width == pytest.approx(np.radians(width_deg), abs=1e-9)
    # analytic boundaries by the law of cosines in triangle O-B-A (angle at O from O->B)
    gamma = np.arccos((R * R + G * G - hi * hi) / (2 * R * G))
    assert w.start == pytest.approx((BETA + gamma) % (2 * np.pi), abs=1e-9)
    assert w.end == pytest.approx((BETA + 2 * np.pi - gamma) % (2 * np.pi), abs=1e-9)
    # independent check of the boundary: the dyad is exactly stretched there
    for t in (w.start, w.end):
        A = R * np.array([np.cos(t), np.sin(t)])
        assert np.hypot(*(A - [G * np.cos(BETA), G * np.sin(BETA)])) == pytest.approx(hi, rel=1e-13)
    mid = w.start + w.width / 2
    assert not assemble_numpy(m, [mid]).ok.any()
    assert gait_metrics(m).ok == np.False_ and not full_turn(m)
    with pytest.raises(AssemblyError, match="dyad C cannot close for crank angles"):
        check_turns(m)


def test_change_point_parallelogram_30_40_30_40():
    text = """
kind: linkage
name: parallelogram
units: {length: mm}
ground: {O: [0, 0], B: [40, 0]}
crank: {name: A, pivot: O, length: 30}
joints:
  - {name: C, from: [A, B], lengths: [40, 30], side: left}
  - {name: P, frame: [A, C], at: [20, 10]}
foot: P
"""
    m = loads(text)
    locks = find_locks(m)
    assert not locks.windows and not locks.ok
    # stretched (|AB| = 70) with the crank at 180 deg, folded (|AB| = 10) at 0 deg
    assert sorted(round(np.degrees(c.angle), 9) for c in locks.change_points) == [0.0, 180.0]
    assert {c.dyad for c in locks.change_points} == {"C"}
    g = gait_metrics(m)
    assert g.ok == np.False_
    assert not full_turn(m)
    with pytest.raises(AssemblyError, match="change point"):
        check_turns(m)


def test_downstream_dyad_window_refined_by_brentq():
    j = leglab.load("jansen")
    th = np.linspace(0, 2 * np.pi, 20000, endpoint=False)
    asm = assemble(j, th)
    dist = np.linalg.norm(asm.point("D") - asm.point("E"), axis=-1)
    t0 = th[np.argmax(dist)]
    from scipy.optimize import minimize_scalar

    def neg(t):
        s = assemble_numpy(j, [t])
        return -float(np.linalg.norm(s.point("D") - s.point("E")))

    dmax = -minimize_scalar(neg, bounds=(t0 - 1e-3, t0 + 1e-3), method="bounded", options={"xatol": 1e-12}).fun
    P = j.params.copy()
    DF, EF = j.param_index("DF"), j.param_index("EF")
    P[EF] = dmax * (1 - 1e-9) - P[DF]  # F (from D and E, downstream of two dyads) locks in a narrow window
    m = replace(j.with_params(P), phase=0.0007)  # shifted off the 0.1 deg grid's samples
    assert assemble(m, np.linspace(0, 2 * np.pi, 3600, endpoint=False)).ok.all()
    locks = find_locks(m)
    assert [w.dyad for w in locks.windows] == ["F"]
    w = locks.windows[0]
    assert 0 < w.width < 2 * np.pi / 3600  # narrower than the bracketing grid
    for t, inside in ((w.start, 1e-7), (w.end, -1e-7)):
        a = assemble_numpy(m, [t - inside, t + inside])
        assert list(a.ok) == [True, False]  # closes just outside, not just inside
        s = assemble_numpy(m, [t - 2 * inside])
        d = np.linalg.norm(s.point("D") - s.point("E"))
        assert d == pytest.approx(P[DF] + P[EF], rel=1e-9)
    assert not full_turn(m)


def test_zoo_and_known_lockers():
    for name in ("jansen", "hoeken", "fourbar"):
        assert find_locks(leglab.load(name)).ok, name
    dr = find_locks(loads(DOUBLE_ROCKER))
    assert dr.windows and not dr.ok and dr.windows[0].dyad == "C"
    # the slider-crank turns; with a rod shorter than the crank's reach of the line it locks
    sl = loads(SLIDER)
    assert find_locks(sl).ok
    P = sl.params.copy()
    P[sl.param_index("AS")] = 0.025
    lk = find_locks(sl.with_params(P))
    assert lk.windows and lk.windows[0].dyad == "S"
    for w in lk.windows:
        ok = assemble_numpy(sl, [w.start - 1e-7, w.start + 1e-7], params=P).ok
        assert list(ok) == [True, False]


def test_batched_full_turn_agrees_with_single_designs():
    fb = leglab.load("fourbar")
    rng = np.random.default_rng(5)
    P = fb.params * rng.uniform(0.7, 1.3, (40, fb.params.size))
    got = full_turn(fb, params=P)
    want = [find_locks(fb, params=p).ok for p in P]
    assert got.tolist() == want and 0 < got.mean() < 1


@pytest.mark.parametrize("rel", [1e-6, 1e-8, 1e-9, 0.0], ids=["0.6deg", "0.2deg", "0.06deg", "change-point"])
def test_batched_designs_find_downstream_windows_between_samples(rel):
    """In a batch (a sweep, an optimiser's population) a window of a dyad downstream of others
    that falls between the kernel's samples is still found: F of Jansen's leg with its bars just
    shorter than the farthest D-E distance locks for well under a sample (1 deg at 360), or
    touches it (a change point); the samples alone pass it."""
    from scipy.optimize import minimize_scalar

    from leglab import sweep
    from leglab.linkage import _kernel

    j = leglab.load("jansen")

    def neg(t):
        s = assemble_numpy(j, [t])
        return -float(np.linalg.norm(s.point("D") - s.point("E")))

    dmax = -minimize_scalar(neg, bounds=(np.radians(11.0), np.radians(12.2)), method="bounded", options={"xatol": 1e-14}).fun
    P = j.params.copy()
    P[j.param_index("DF")] = dmax * (1 - rel) - P[j.param_index("EF")]
    both = np.stack([j.params, P])
    th = np.linspace(0, 2 * np.pi, 360, endpoint=False)
    assert _kernel.gait(j, th, both, [], arc=False, band=None)[1].tolist() == [True, True]  # the samples miss it
    locks = find_locks(j, params=P)
    assert not locks.ok and {w.dyad for w in locks.windows} | {c.dyad for c in locks.change_points} == {"F"}
    assert all(w.width < np.radians(1.0) for w in locks.windows)
    assert gait_metrics(j, params=both, samples=360).ok.tolist() == [True, False]
    assert full_turn(j, params=both, sampled_ok=[True, True], samples=360).tolist() == [True, False]
    names = ["DF"]
    got = sweep.evaluate(j, names, both[:, [j.param_index("DF")]], ["stroke"], 360, "band")
    assert got["ok"].tolist() == [True, False] and np.isnan(got["stroke"][1])


def test_compiled_candidate_scan_is_the_numpy_criterion():
    """The compiled scan of near_locks (RRR dyads) flags the samples the NumPy criterion does."""
    from leglab.linkage import _kernel
    from leglab.linkage import locks as L

    j = leglab.load("jansen")
    rng = np.random.default_rng(2)
    P = j.params * rng.uniform(0.9, 1.1, (300, j.params.size))
    th = np.linspace(0, 2 * np.pi, 360, endpoint=False)
    checked = 0
    for k in (j.steps.index(s) for s in j.steps if s.kind.value == "dyad"):
        s = j.steps[k]
        pts = sorted(set(s.refs))
        xy, _, _, _ = _kernel.solve(j, th, P, store=np.array(pts, np.int64), want_va=False)
        with np.errstate(invalid="ignore"):
            c = L._closure(j, k, L._stored(j, xy, pts), P.T[:, :, None])
            want = L._minima_near_zero(c, np.roll(c, 1, axis=-1), np.roll(c, -1, axis=-1))
        got = L._near_dyad(xy, pts.index(s.refs[0]), pts.index(s.refs[1]), np.ascontiguousarray(P[:, s.params[0]]),
                           np.ascontiguousarray(P[:, s.params[1]]))
        np.testing.assert_array_equal(got, want)
        checked += int(want.sum())
    assert checked > 0  # some candidates among them
