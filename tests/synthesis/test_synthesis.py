import json
import re

import numpy as np
import pandas as pd
import pytest

import leglab
from leglab import sweep
from leglab.errors import ConvergenceError, LeglabError, ModelError
from leglab.linkage import check_full_rotation, crank_torque
from leglab.linkage.gait import gait_metrics
from leglab.synthesis import coupler_path, freudenstein, optimize, scale, synthesize_path
from leglab.synthesis import metrics as synth_metrics
from leglab.synthesis import path as synth_path

from ..cli_helpers import run


def test_optimizer_recovers_a_perturbed_design():
    j = leglab.load("jansen")
    names = ["BC", "BE"]
    P = j.params.copy()
    for n in names:
        P[j.param_index(n)] *= 1.05
    pert = j.with_params(P)
    g = gait_metrics(j, samples=360)
    targets = {"stroke": float(g.stroke), "step_height": float(g.step_height), "path_width": float(g.path_width),
               "stance_straightness_rms": float(g.stance_straightness_rms)}
    res = optimize(pert, vary={n: (0.9 * j.param(n), 1.1 * j.param(n)) for n in names}, targets=targets,
                   constraints={"min_transmission_angle": 0.05}, budget=2500, seed=3)
    for k, v in targets.items():
        assert res.metrics[k] == pytest.approx(v, rel=2e-3)
    for n in names:
        assert res.model.param(n) == pytest.approx(j.param(n), rel=5e-3)
    assert res.history and res.history[-1][1] <= res.history[0][1]
    assert res.nfev <= 2500 and res.history[-1][0] <= res.nfev


def test_returned_design_meets_its_constraints_and_saves(tmp_path):
    h = leglab.load("hoeken")
    res = optimize(h, vary={"AC": (0.045, 0.055), "BC": (0.045, 0.055)}, targets={"step_height": (">=", 0.02), "stroke": "max"},
                   budget=1500, seed=1)
    m = res.model
    check_full_rotation(m)
    g = gait_metrics(m)
    assert g.step_height >= 0.02 - 1e-6
    assert g.min_transmission_angle >= min(np.radians(30), gait_metrics(h).min_transmission_angle) - 1e-9
    assert g.max_foot_speed <= 3 * gait_metrics(h).max_foot_speed
    back = leglab.load(leglab.io.save(m, tmp_path / "best.yaml"))
    np.testing.assert_allclose(back.params, m.params)


def test_torque_target():
    h = leglab.load("hoeken")
    res = optimize(h, vary={"P.u": (0.08, 0.11)}, targets={"torque_peak": "min", "stroke": (">=", 0.07)}, budget=400, seed=0)
    assert res.metrics["torque_peak"] <= res.start_metrics["torque_peak"] + 1e-12
    assert res.metrics["stroke"] >= 0.07 - 1e-6


@pytest.mark.parametrize("targets", [
    {"stroke": "max", "stance_straightness_rms": "min"},
    {"stroke": "max", "stance_straightness_rms": "min", "step_height": 0.02},
])
def test_nsga2_front_is_non_dominated_and_true(targets):
    h = leglab.load("hoeken")
    res = optimize(h, vary={"P.u": (0.08, 0.11), "BC": (0.047, 0.053)}, targets=targets, method="nsga2", budget=800, seed=2)
    f = res.pareto
    assert len(f) >= 3 and res.nfev <= 800
    cols = [-f["stroke"].to_numpy(), f["stance_straightness_rms"].to_numpy()]
    if len(targets) > 2:
        cols.append(np.abs(f["step_height"].to_numpy() - 0.02))
    obj = np.stack(cols, axis=-1)
    for i in range(len(f)):  # nobody is at least as good in every objective and better in one
        assert not np.any(np.all(obj <= obj[i], axis=-1) & np.any(obj < obj[i], axis=-1))
    # every row is what the design really gives
    row = f.iloc[len(f) // 2]
    P = h.params.copy()
    P[h.param_index("P.u")], P[h.param_index("BC")] = row["P.u"], row["BC"]
    g = gait_metrics(h.with_params(P), samples=360)
    assert float(g.stroke) == pytest.approx(row["stroke"], rel=1e-9)
    import matplotlib

    matplotlib.use("Agg")
    from leglab.plot import plot_front

    ax = plot_front(f, "stroke", "stance_straightness_rms")
    assert len(ax.lines[0].get_xdata()) == len(f)


def test_infeasible_targets_name_the_constraint():
    j = leglab.load("jansen")
    with pytest.raises(ModelError, match="no design within these bounds assembles"):
        optimize(j, vary={"AC": (0.07, 0.09)}, targets={"stroke": 0.06}, budget=200)
    with pytest.raises(ConvergenceError, match="failed most often: min_transmission_angle"):
        optimize(j, vary={"BC": (0.040, 0.043)}, targets={"stroke": 0.06}, constraints={"min_transmission_angle": 1.4}, budget=200)
    with pytest.raises(ModelError, match="unknown parameter"):
        optimize(j, vary={"XY": (0, 1)}, targets={"stroke": 0.06})
    with pytest.raises(ModelError, match="unknown metric"):
        optimize(j, vary={"BC": (0.04, 0.045)}, targets={"elegance": "max"})
    with pytest.raises(ModelError, match="lower < upper"):
        optimize(j, vary={"BC": (0.045, 0.04)}, targets={"stroke": 0.06})


@pytest.mark.parametrize("side", ["left", "right"])
def test_freudenstein_reproduces_its_precision_points(side):
    from leglab.synthesis import FourBar

    known = FourBar(0.03, 0.1, 0.08, 0.1, side)
    th = np.radians([30.0, 75.0, 120.0])
    ph = known.output_angle(th)  # precision points of a real four-bar
    fb = freudenstein(th, ph, ground=0.1)
    np.testing.assert_allclose(fb.output_angle(th), ph, atol=1e-9)
    np.testing.assert_allclose([fb.a, fb.b, fb.c], [0.03, 0.1, 0.08], rtol=1e-9)
    # and new precision points (a function to generate) are met exactly
    fb2 = freudenstein(np.radians([20.0, 50.0, 80.0]), np.radians([100.0, 115.0, 135.0]), ground=0.1)
    np.testing.assert_allclose(fb2.output_angle(np.radians([20.0, 50.0, 80.0])), np.radians([100.0, 115.0, 135.0]), atol=1e-9)


def test_coupler_path_through_points():
    h = leglab.load("hoeken")
    asm = leglab.linkage.assemble(h, np.radians([100, 140, 180, 220, 260]))
    pts = asm.point("P")
    P = h.params.copy()
    P[h.param_index("P.u")] = 0.09
    start = h.with_params(P)
    res = coupler_path(start, pts, vary={"P.u": (0.08, 0.12)}, budget=600)
    assert res.metrics["max_distance"] < 1e-9
    assert res.model.param("P.u") == pytest.approx(0.1, rel=1e-9)


FB_VARY = {"AC": (0.045, 0.07), "BC": (0.04, 0.065), "B.x": (0.05, 0.07), "P.u": (0.09, 0.15), "P.v": (0.02, 0.07)}


def _perturbed(model, names, f=1.07):
    P = model.params.copy()
    for n in names:
        P[model.param_index(n)] *= f
    return model.with_params(P)


@pytest.mark.parametrize("timed", [False, True])
def test_coupler_points_recovered(timed):
    """A linkage's own coupler points given back as targets: its dimensions come back to 1e-6."""
    fb = leglab.load("fourbar")
    th = np.radians(np.arange(10.0, 360.0, 36.0))
    pts = leglab.linkage.assemble(fb, th).point("P")
    vary = dict(FB_VARY, **({"phase": (-0.5, 0.5)} if timed else {}))
    res = synthesize_path(_perturbed(fb, FB_VARY), pts, vary=vary, timing=th if timed else None, budget=3000, seed=4)
    for n in FB_VARY:
        assert res.model.param(n) == pytest.approx(fb.param(n), rel=1e-6), n
    assert res.error < 1e-20 and res.met.all() and res.nfev <= 3000
    np.testing.assert_allclose(res.reached, pts, atol=1e-9)
    if timed:
        np.testing.assert_allclose(res.theta, th, atol=1e-12)
        assert res.model.phase == pytest.approx(0.0, abs=1e-6)
    else:  # matched in order, counter-clockwise, at the true crank angles
        assert res.sense == 1
        np.testing.assert_allclose(np.angle(np.exp(1j * (res.theta - th))), 0.0, atol=1e-6)


def test_frame_pose_and_phase_are_design_variables():
    """Targets from the four-bar turned by 0.3 rad about its crank pivot, shifted and re-phased:
    rotation, shift and phase are recovered, and the saved linkage draws the same points."""
    fb = leglab.load("fourbar")
    vary = {"rotation": (-1.0, 1.0), "shift_x": (-0.05, 0.05), "shift_y": (-0.05, 0.05), "phase": (-1.0, 1.0), "AC": (0.045, 0.07)}
    pb = synth_path.path_problem(fb, np.zeros((3, 2)) + [[0, 0], [1, 0], [0, 1]], vary=vary)
    x_true = np.array([0.3, 0.012, -0.021, 0.2, 0.055])
    truth = pb.linkage(x_true)
    th = np.radians(np.arange(0.0, 360.0, 40.0))
    pts = leglab.linkage.assemble(truth, th).point("P")
    # the saved linkage and the problem's own evaluation agree (rotation and shift folded in)
    foot, _, _ = synth_path.foot_at(pb, x_true[None, :], th[None, :])
    np.testing.assert_allclose(foot[0], pts, atol=1e-14)
    res = synthesize_path(fb, pts, vary=vary, timing=th, budget=3000, seed=0)
    got = np.array([res.design[k] for k in vary])
    np.testing.assert_allclose(got, x_true, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(res.model.params, truth.params, rtol=1e-6, atol=1e-9)


def test_projection_is_the_bounded_linear_least_squares_solution():
    """With timing, the shift and the foot's offsets (the foot is affine in them) are solved per
    design: the answer is SciPy's bounded linear least squares on the system built from the
    assembled linkages (an independent path), with and without bounds active."""
    from scipy.optimize import lsq_linear

    fb = leglab.load("fourbar")
    th = np.radians([30.0, 45.0, 60.0, 75.0, 90.0])
    pts = np.array([[0.02, 0.02], [0.02, 0.025], [0.02, 0.03], [0.02, 0.035], [0.02, 0.04]])
    vary = {"P.u": (-0.3, 0.3), "P.v": (-0.3, 0.3), "rotation": (0.0, 2 * np.pi), "shift_x": (-0.1, 0.1),
            "shift_y": (-0.1, 0.1)}
    pb = synth_path.path_problem(fb, pts, vary=vary, timing=th)
    lin = synth_path.linear_variables(pb)
    assert [pb.names[j] for j in lin] == ["P.u", "P.v", "shift_x", "shift_y"]
    rng = np.random.default_rng(7)
    X = pb.lo + rng.random((12, pb.dim)) * (pb.hi - pb.lo)
    Xp = synth_path.project(pb, X, np.broadcast_to(th, (len(X), len(th))))
    np.testing.assert_array_equal(Xp[:, 2], X[:, 2])  # rotation is not touched
    active = 0
    for x, xp in zip(X, Xp, strict=True):
        def feet(y, x=x):
            z = x.copy()
            z[lin] = y
            return leglab.linkage.assemble(pb.linkage(z), th).point("P").ravel()

        f0 = feet(np.zeros(lin.size))
        A = np.stack([feet(np.eye(lin.size)[i]) - f0 for i in range(lin.size)], axis=1)
        ref = lsq_linear(A, pts.ravel() - f0, bounds=(pb.lo[lin], pb.hi[lin]), tol=1e-14, lsmr_tol="auto")
        cost = lambda y, f0=f0, A=A: np.sum((A @ y + f0 - pts.ravel()) ** 2)  # noqa: E731
        assert cost(xp[lin]) <= cost(ref.x) * (1 + 1e-9) + 1e-24
        np.testing.assert_allclose(xp[lin], ref.x, atol=1e-9)
        active += bool(np.any(np.isclose(xp[lin], pb.lo[lin]) | np.isclose(xp[lin], pb.hi[lin])))
    assert 0 < active < len(X)  # both cases were tried


def test_mm_and_m_give_the_same_design():
    fb = leglab.load("fourbar")
    th = np.radians(np.arange(0.0, 360.0, 45.0))
    pts = leglab.linkage.assemble(fb, th).point("P") + 0.002 * np.cos(3 * th)[:, None]  # not exactly reachable
    start = _perturbed(fb, FB_VARY)
    a = synthesize_path(start, pts, vary=FB_VARY, budget=1500, seed=3)
    mm = {k: (1000 * lo, 1000 * hi) for k, (lo, hi) in FB_VARY.items()}
    b = synthesize_path(scale(start, 1000.0), 1000 * pts, vary=mm, budget=1500, seed=3)
    np.testing.assert_allclose(b.model.params, 1000 * a.model.params, rtol=1e-6)
    assert b.error == pytest.approx(1e6 * a.error, rel=1e-6)


def test_evaluations_count_every_design():
    seen = {"n": 0}
    orig_eval, orig_foot = synth_path.evaluate, synth_path.foot_at

    def counted_eval(pb, X):
        seen["n"] += len(np.atleast_2d(X))
        return orig_eval(pb, X)

    def counted_foot(pb, X, th):
        seen["n"] += len(np.atleast_2d(X))
        return orig_foot(pb, X, th)

    fb = leglab.load("fourbar")
    th = np.radians(np.arange(0.0, 360.0, 60.0))
    pts = leglab.linkage.assemble(fb, th).point("P")
    for budget, timing in ((200, None), (1000, None), (1000, th)):  # timed: the foot offsets solved in closed form
        seen["n"] = 0
        res = synthesize_path(_perturbed(fb, FB_VARY), pts, vary=FB_VARY, timing=timing, budget=budget, seed=1,
                              evaluate=counted_eval, foot_at=counted_foot)
        assert res.nfev == seen["n"] <= budget
        ev = [e for e, _ in res.history]
        assert ev == sorted(ev) and ev[-1] <= budget
        best = [b for _, b in res.history]
        assert all(b2 <= b1 for b1, b2 in zip(best, best[1:], strict=False))
    # the gait optimiser counts the same way
    seen["n"] = 0
    orig_m = synth_metrics.evaluate

    def counted_m(ev, x):
        seen["n"] += len(np.atleast_2d(x))
        return orig_m(ev, x)

    h = leglab.load("hoeken")
    for method in ("de", "nsga2"):
        seen["n"] = 0
        res = optimize(h, vary={"P.u": (0.08, 0.11), "BC": (0.047, 0.053)}, targets={"stroke": "max", "step_height": 0.02},
                       method=method, budget=300, seed=0, evaluate=counted_m)
        assert res.nfev == seen["n"] <= 300, method


def test_unreachable_and_unassemblable_targets():
    fb = leglab.load("fourbar")
    far = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])  # a metre square: out of any design's reach
    res = synthesize_path(fb, far, vary=FB_VARY, budget=400, seed=0)
    assert not res.met.any() and res.error > 0.5
    assert leglab.linkage.locks.find_locks(res.model).ok  # what is returned turns fully, whatever the error
    with pytest.raises(ConvergenceError, match="dyad C could not close"):
        synthesize_path(fb, far, vary={"AC": (0.001, 0.002), "BC": (0.001, 0.002)}, budget=200, seed=0)
    with pytest.raises(ModelError, match="timing: expected 4"):
        synthesize_path(fb, far, vary=FB_VARY, timing=[0.0, 1.0])
    with pytest.raises(ModelError, match="unknown parameter"):
        synthesize_path(fb, far, vary={"XY": (0, 1)})
    with pytest.raises(ModelError, match="coincide"):
        synthesize_path(fb, np.zeros((3, 2)), vary=FB_VARY)


def test_ordered_matching_is_optimal():
    """The compiled and the NumPy dynamic programme agree and match a brute force over every
    cyclic order-keeping assignment (small cases)."""
    from itertools import combinations_with_replacement

    from leglab.synthesis.path import _match, _match_fast

    rng = np.random.default_rng(0)
    D2 = rng.random((6, 3, 10))
    cost_np, idx_np = _match(D2, cuts=10)
    cost_nb, idx_nb = _match_fast(D2)
    for b in range(6):
        best = min(sum(D2[b, k, (s + m[k]) % 10] for k in range(3))
                   for s in range(10) for m in ([0, *c] for c in combinations_with_replacement(range(10), 2)))
        assert cost_np[b] == pytest.approx(best)
        assert cost_nb[b] >= best - 1e-12
        # an out-of-order passage costs at least as much
        assert sum(D2[b, k, idx_np[b, k]] for k in range(3)) == pytest.approx(cost_np[b])


def test_untimed_error_is_the_error_at_the_matched_angles():
    """The error reported for a design is the distance at the crank angles it reports (in order
    within one turn), never an estimate of it: a parabola's estimate can undershoot to 0, and the
    search would keep a design that is not as good as it says."""
    fb = leglab.load("fourbar")
    pts = leglab.linkage.assemble(fb, np.radians([20.0, 75.0, 130.0, 185.0, 240.0])).point("P") + [[0.002, -0.001]]
    pb = synth_path.path_problem(fb, pts, vary=FB_VARY)
    rng = np.random.default_rng(3)
    X = pb.lo + rng.random((400, pb.dim)) * (pb.hi - pb.lo)
    ev = synth_path.evaluate(pb, X)
    ok = ev.violation <= 0
    assert ok.sum() > 100
    foot, worst, _ = synth_path.foot_at(pb, X[ok], ev.theta[ok])
    np.testing.assert_allclose(ev.error[ok], np.sum((foot - pts) ** 2, axis=(-1, -2)), rtol=1e-12, atol=1e-18)
    assert np.all(worst == 0)
    for th, sg in zip(ev.theta[ok], ev.sense[ok], strict=True):
        assert synth_path._ordered(th, sg)


def test_length_bounds_from_zero():
    fb = leglab.load("fourbar")
    pts = leglab.linkage.assemble(fb, np.radians([0.0, 90.0, 180.0])).point("P")
    pb = synth_path.path_problem(fb, pts, vary={"AC": (0, 0.07), "P.u": (-0.1, 0.1)})
    assert pb.lo[0] == pytest.approx(0.07e-6) and pb.lo[1] == -0.1
    with pytest.raises(ModelError, match="lower bound must be positive"):
        synth_path.path_problem(fb, pts, vary={"AC": (-0.01, 0.07)})


def test_published_design_error_is_the_literatures():
    """Cabrera, Simon, Prado (2002), five points at prescribed crank angles: their design's error
    by the closed form the papers use (the half-angle solution of the loop equation) equals
    leglab's, 1.8270e-6 (as Nguyen-Van et al., Symmetry 2022, also evaluate it)."""
    r1, r2, r3, r4, rcx, rcy = 3.0630424, 1.9959624, 3.305823, 2.524706, 1.645158, 1.708959
    pts = np.array([(3, 3), (2.759, 3.363), (2.372, 3.663), (1.890, 3.862), (1.355, 3.943)])
    t2 = np.array([np.pi / 6, np.pi / 4, np.pi / 3, 5 * np.pi / 12, np.pi / 2])
    k1, k4, k5 = r1 / r2, r1 / r3, (r4**2 - r1**2 - r2**2 - r3**2) / (2 * r3 * r2)
    d, e, f = np.cos(t2) - k1 + k4 * np.cos(t2) + k5, -2 * np.sin(t2), k1 + (k4 - 1) * np.cos(t2) + k5
    t3 = 2 * np.arctan((-e - np.sqrt(e * e - 4 * d * f)) / (2 * d))
    paper = np.stack([r2 * np.cos(t2) + rcx * np.cos(t3) - rcy * np.sin(t3), r2 * np.sin(t2) + rcx * np.sin(t3) + rcy * np.cos(t3)], -1)
    fb = leglab.io.loads(f"""
kind: linkage
name: cabrera2002
ground: {{O: [0, 0], B: [{r1}, 0]}}
crank: {{name: A, pivot: O, length: {r2}}}
joints:
  - {{name: C, from: [A, B], lengths: [{r3}, {r4}], side: left}}
  - {{name: P, frame: [A, C], at: [{rcx}, {rcy}]}}
foot: P
""")
    pb = synth_path.path_problem(fb, pts, vary={"AC": (1.0, 5.0)}, timing=t2)
    ev = synth_path.evaluate(pb, [[r3]])
    assert ev.error[0] == pytest.approx(np.sum((paper - pts) ** 2), rel=1e-9)
    assert ev.error[0] == pytest.approx(1.8270e-6, rel=1e-4)


def test_saved_design_is_rounded_and_described(tmp_path):
    fb = leglab.load("fourbar")
    th = np.radians(np.arange(0.0, 360.0, 45.0))
    pts = leglab.linkage.assemble(fb, th).point("P") + [0.0005, -0.0003]
    res = synthesize_path(_perturbed(fb, FB_VARY), pts, vary=FB_VARY, budget=1200, seed=2)
    text = leglab.io.dumps(res.model)
    back = leglab.load(leglab.io.save(res.model, tmp_path / "d.yaml"))
    reached = leglab.linkage.assemble(back, res.theta).point("P")
    assert float(np.sum((reached - pts) ** 2)) == pytest.approx(res.error, rel=1e-6)
    assert "synthesised by leglab" in back.description
    for v in res.model.params:  # no float noise: at most 15 significant digits, usually far fewer
        assert float(f"{v:.15g}") == v
    assert "0000000" not in text.split("links")[0].replace("0.0000", "")


@pytest.mark.parametrize("f", [0.5, 2.0])
def test_scale_keeps_gait_in_proportion_and_torque_by_the_law(f):
    j = leglab.load("jansen")
    s = scale(j, f)
    g1, g2 = gait_metrics(j), gait_metrics(s)
    for k in ("stroke", "step_height", "path_width"):
        assert getattr(g2, k) == pytest.approx(f * getattr(g1, k), rel=1e-9)
    assert g2.duty_factor == pytest.approx(g1.duty_factor)
    th = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    # gravity torque ~ f^4 and inertial torque ~ f^5 at the same crank speed
    np.testing.assert_allclose(crank_torque(s, th, 0.0), f**4 * crank_torque(j, th, 0.0), rtol=1e-9, atol=1e-15)
    i1 = crank_torque(j, th, 5.0, gravity=(0, 0))
    np.testing.assert_allclose(crank_torque(s, th, 5.0, gravity=(0, 0)), f**5 * i1, rtol=1e-9, atol=1e-15)
    # at the Froude-similar speed everything scales by f^4
    full1 = crank_torque(j, th, 5.0)
    np.testing.assert_allclose(crank_torque(s, th, 5.0 / np.sqrt(f)), f**4 * full1, rtol=1e-9, atol=1e-15)
    p = scale(j, f, mass_scaling="planar")
    np.testing.assert_allclose(crank_torque(p, th, 0.0), f**3 * crank_torque(j, th, 0.0), rtol=1e-9, atol=1e-15)


def test_sweep_grid_matches_single_designs():
    j = leglab.load("jansen")
    df = sweep.run(j, vary={"BC": (0.040, 0.043), "BE": (0.038, 0.040)}, grid=3, metrics=["stroke", "step_height", "duty_factor"])
    assert len(df) == 9 and list(df.columns[:3]) == ["BC", "BE", "ok"]
    for _, row in df.iterrows():
        P = j.params.copy()
        P[j.param_index("BC")], P[j.param_index("BE")] = row["BC"], row["BE"]
        g = gait_metrics(j.with_params(P), samples=360)
        assert bool(row["ok"]) == bool(g.ok)
        if not g.ok:
            assert np.isnan(row["stroke"])
            continue
        assert row["stroke"] == pytest.approx(float(g.stroke), rel=1e-12)
        assert row["duty_factor"] == pytest.approx(float(g.duty_factor), rel=1e-12)
    full = sweep.run(j, vary={"BC": (0.040, 0.043)}, samples=20, seed=4)
    assert set(sweep.METRICS) <= set(full.columns)


@pytest.mark.parametrize("sampler", ["sobol", "lhs"])
def test_sweep_space_filling_samplers(sampler):
    from scipy.stats import qmc

    j = leglab.load("jansen")
    vary = {"BC": (0.040, 0.043), "BE": (0.038, 0.040)}
    names, pts = sweep.design_points(j, vary, samples=64, seed=1, sampler=sampler)
    lo, hi = np.array(list(vary.values())).T
    assert pts.shape == (64, 2) and np.all((pts >= lo) & (pts <= hi))
    U = (pts - lo) / (hi - lo)
    rnd = np.random.default_rng(1).random((64, 2))
    assert qmc.discrepancy(U) < qmc.discrepancy(rnd)  # more even than independent draws
    if sampler == "lhs":  # one point in every row and column of the 64 x 64 grid
        for d in range(2):
            assert sorted(np.floor(U[:, d] * 64).astype(int)) == list(range(64))
    names2, pts2 = sweep.design_points(j, vary, samples=64, seed=1, sampler=sampler)
    np.testing.assert_array_equal(pts, pts2)
    df = sweep.run(j, vary=vary, samples=16, seed=1, sampler=sampler, metrics=["stroke"])
    np.testing.assert_array_equal(df[["BC", "BE"]].to_numpy(), sweep.design_points(j, vary, samples=16, seed=1, sampler=sampler)[1])
    with pytest.raises(ModelError, match="sampler"):
        sweep.design_points(j, vary, samples=4, sampler="halton")


def test_sweep_ok_uses_exact_locks():
    from ..models import window_fourbar

    m, _ = window_fourbar(0.5)
    df = sweep.run(m, vary={"AC": (m.param("AC"), m.param("AC"))}, samples=2, metrics=["stroke"])
    assert not df.ok.any() and df.stroke.isna().all()


def test_dask_backend_gives_the_same_table():
    pytest.importorskip("dask.distributed")
    j = leglab.load("jansen")
    vary = {"BC": (0.039, 0.044), "AC": (0.048, 0.052)}
    local = sweep.run(j, vary=vary, samples=400, seed=1, metrics=["stroke", "path_width", "stance_speed_cv"], chunk_size=100)
    dist = sweep.run(j, vary=vary, samples=400, seed=1, metrics=["stroke", "path_width", "stance_speed_cv"], chunk_size=100,
                     backend="dask")
    pd.testing.assert_frame_equal(local, dist)


def test_sweep_bad_input(tmp_path, monkeypatch):
    monkeypatch.setattr(sweep, "CONNECT_TIMEOUT_S", 1.0)  # a closed port: Dask retries until its timeout (10 s)
    j = leglab.load("jansen")
    with pytest.raises(ModelError, match="exactly one of grid"):
        sweep.run(j, vary={"BC": (0.04, 0.045)})
    with pytest.raises(ModelError, match="unknown"):
        sweep.run(j, vary={"BC": (0.04, 0.045)}, samples=3, metrics=["charm"])
    with pytest.raises(LeglabError, match="cannot reach the Dask scheduler"):
        sweep.run(j, vary={"BC": (0.04, 0.045)}, samples=3, backend="dask", scheduler="tcp://127.0.0.1:9")




def test_cli_synth_and_sweep(capsys, tmp_path):
    best = tmp_path / "best.yaml"
    code, out, _ = run(capsys, "synth", "hoeken", "--vary", "P.u=90mm:110mm", "--target", "stroke=max",
                       "--target", "step_height>=15mm", "--budget", "300", "-o", str(best), "--json")
    assert code == 0 and best.exists() and best.with_suffix(".png").exists()
    d = json.loads(out)
    assert d["metrics"]["step_height_m"] >= 0.015 - 1e-6 and d["metrics"]["ok"] is True
    out_csv = tmp_path / "s.csv"
    code, out, _ = run(capsys, "sweep", "jansen", "--vary", "BC=38mm:45mm", "--samples", "500", "--metrics",
                       "stroke,step_height", "-o", str(out_csv))
    assert code == 0 and len(pd.read_csv(out_csv)) == 500
    pq = tmp_path / "s.parquet"
    assert run(capsys, "sweep", "jansen", "--vary", "BC=38mm:45mm", "--grid", "5", "-o", str(pq))[0] == 0
    assert len(pd.read_parquet(pq)) == 5
    for args, msg in ((("synth", "jansen", "--vary", "BC=45mm:38mm", "--target", "stroke=60mm"), "is reversed; LOW comes first"),
                      (("synth", "jansen", "--vary", "BC=38:45", "--target", "stroke=60mm"), "no design within these bounds"),
                      (("synth", "jansen", "--vary", "BC", "--target", "stroke=6cm"), "NAME=LOW:HIGH"),
                      (("synth", "jansen", "--vary", "BC=38mm:45mm", "--target", "stroke~6"), "--target"),
                      (("sweep", "jansen", "--vary", "BC=38mm:45mm", "--samples", "3", "--dask", "tcp://127.0.0.1:9"), "cannot reach")):
        code, _, err = run(capsys, *args)
        assert code == 2 and msg in err


def test_cli_synth_through_points(capsys, tmp_path):
    """Points in the model file's unit (mm for fourbar), timed in degrees: the table and JSON in
    mm, the design saved in mm, before and after drawn."""
    fb = leglab.load("fourbar")
    th = np.arange(0.0, 360.0, 45.0)
    pts = leglab.linkage.assemble(fb, np.radians(th)).point("P") * 1000
    csv = tmp_path / "pts.csv"
    csv.write_text("x,y,theta\n" + "".join(f"{x:.17g},{y:.17g},{t:.17g}\n" for (x, y), t in zip(pts, th, strict=True)))
    best = tmp_path / "best.yaml"
    start = tmp_path / "start.yaml"
    start.write_text("# my four-bar: the comments stay in the design saved\n"
                     + leglab.io.dumps(_perturbed(fb, ["AC", "BC"], 1.05), length="mm").replace("\njoints:", "\njoints:  # the dyads"))
    code, out, err = run(capsys, "synth", str(start), "--through", str(csv), "--vary", "AC=50mm:62mm", "--vary", "BC=45mm:56mm",
                         "--budget", "1500", "-o", str(best), "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["unit"] == "mm" and d["error_mm2"] < 1e-12 and all(d["met"])
    np.testing.assert_allclose(d["matched_crank_angles_deg"], th, atol=1e-9)
    np.testing.assert_allclose(d["reached_mm"], pts, atol=1e-6)
    text = best.read_text()
    assert "length: mm" in text and "lengths: [55, 50]" in text and "synthesised by leglab" in text
    assert text.splitlines()[1].startswith("# (the comments below were written for fourbar, the design this one was made from")
    assert text.splitlines()[2] == "# my four-bar: the comments stay in the design saved" and "joints:  # the dyads" in text
    assert re.search(r"^name: fourbar_path$", text, re.M)
    assert best.with_suffix(".png").exists()
    np.testing.assert_allclose(leglab.load(best).params, fb.params, rtol=1e-9)
    # untimed, a table in mm with the points met
    csv2 = tmp_path / "pts2.csv"
    csv2.write_text("x,y\n" + "".join(f"{x:.17g},{y:.17g}\n" for x, y in pts))
    code, out, _ = run(capsys, "synth", str(start), "--through", str(csv2), "--vary", "AC=50mm:62mm", "--vary", "BC=45mm:56mm",
                       "--budget", "1500", "--tolerance", "0.01mm", "-o", str(best), "--force")
    assert code == 0 and "target (mm)" in out and "yes" in out and " no" not in out.split("met")[1].split("AC")[0]
    for args, msg in ((("--through", str(tmp_path / "none.csv")), "cannot read"),
                      (("--through", str(csv), "--target", "stroke=max"), "not both"),
                      (("--through", str(csv), "--method", "nsga2"), "use de")):
        bad = tmp_path / "bad.csv"
        code, _, err = run(capsys, "synth", str(start), "--vary", "AC=50mm:62mm", *args, "-o", str(tmp_path / "n.yaml"))
        assert code == 2 and msg in err, err
    bad.write_text("a,b\n1,2\n")
    code, _, err = run(capsys, "synth", str(start), "--vary", "AC=50mm:62mm", "--through", str(bad), "-o", str(tmp_path / "n.yaml"))
    assert code == 2 and "header must be x,y" in err
    # sweep with a space-filling sampler
    out_csv = tmp_path / "s.csv"
    code, _, _ = run(capsys, "sweep", "jansen", "--vary", "BC=38mm:45mm", "--samples", "16", "--sampler", "sobol",
                     "--metrics", "stroke", "-o", str(out_csv))
    assert code == 0 and len(pd.read_csv(out_csv)) == 16
    assert json.loads(out_csv.with_name("s.csv.meta.json").read_text())["sampler"] == "sobol"


def test_save_keeps_the_files_comments_and_layout(tmp_path):
    """A design saved like the file it came from: every comment and line of the file stays, only
    the values change (in the file's units), and it loads back to the design; where the design
    no longer fits the file (an alias, another structure), the plain layout is written."""
    from dataclasses import replace

    from leglab.io.linkage import dumps_in_place

    text = leglab.io.zoo_path("jansen").read_text()
    j = leglab.load("jansen")
    P = j.params.copy()
    P[j.param_index("AC")] = 0.0512
    P[j.param_index("B.x")] = -0.0391
    new = replace(j.with_params(P), description="synthesised: stroke 60 mm # not a comment", phase=0.25)
    out = dumps_in_place(new, text)
    assert out is not None
    assert out.startswith("# written by leglab")
    a, b = text.splitlines(), out.splitlines()[1:]
    assert len(a) == len(b) and [x for x in a if x.lstrip().startswith("#")] == [x for x in b if x.lstrip().startswith("#")]
    changed = [(x, y) for x, y in zip(a, b, strict=True) if x != y]
    assert [y for _, y in changed] == ['description: "synthesised: stroke 60 mm # not a comment"', "  B: [-39.1, -7.8]",
                                        "crank: {name: A, pivot: O, length: 15, phase: 0.25}",
                                        "  - {name: C, from: [A, B], lengths: [51.2, 41.5], side: right}"]
    back = leglab.io.loads(out)
    np.testing.assert_allclose(back.params, P, rtol=1e-14)
    assert back.description == new.description and back.phase == 0.25
    # a file without a description gains one under its name; a value's own comment stays
    small = "kind: linkage\nname: fb  # mine\nground: {O: [0, 0], B: [60, 0]}  # pivots\ncrank: {name: A, pivot: O, length: 20}\n" \
            "joints:\n  - {name: C, from: [A, B], lengths: [55, 50], side: left}\nfoot: C\n"
    fb = leglab.io.loads(small)
    out = dumps_in_place(replace(fb.with_params(fb.params * 2), description="twice"), small)
    assert out is not None
    assert out.splitlines()[2:5] == ["name: fb  # mine", 'description: "twice"', "ground: {O: [0, 0], B: [120, 0]}  # pivots"]
    assert dumps_in_place(replace(fb, phase=0.1), small) is None  # no phase in the file to write it in
    assert dumps_in_place(leglab.load("hoeken"), small) is None  # another linkage
    assert dumps_in_place(j, leglab.io.zoo_path("paper_leg").read_text()) is None  # an alias
    leglab.io.save(new, tmp_path / "x.yaml", length="mm", like=leglab.io.zoo_path("paper_leg").read_text())
    np.testing.assert_allclose(leglab.load(tmp_path / "x.yaml").params, P, rtol=1e-13)  # the plain layout


def test_save_in_the_model_units_round_trips(tmp_path):
    for name in ("fourbar", "jansen", "hoeken"):
        m = leglab.load(name)
        for unit in ("mm", "cm", "m"):
            text = leglab.io.dumps(m, length=unit)
            assert f"length: {unit}" in text
            back = leglab.io.loads(text)
            np.testing.assert_allclose(back.params, m.params, rtol=1e-13)
            assert "00000000" not in text and "99999999" not in text  # no conversion noise
    with pytest.raises(ModelError, match="length unit"):
        leglab.io.dumps(leglab.load("fourbar"), length="ft")


def test_a_sweep_csv_row_reproduces_its_design_exactly(tmp_path):
    """Issue 24, item 7: numbers are written in their shortest round-trip form (10 significant
    digits before), so a design read back from its row gives the row's metrics to the last bit."""
    import csv

    j = leglab.load("jansen")
    df = sweep.run(j, vary={"BC": (0.040, 0.043), "BE": (0.038, 0.040)}, samples=6, seed=11,
                   metrics=["stroke", "step_height", "duty_factor"])
    path = sweep.write(df, tmp_path / "s.csv")
    rows = list(csv.DictReader(path.open(encoding="utf-8")))
    assert len(rows) == 6
    for row in rows:
        P = j.params.copy()
        P[j.param_index("BC")], P[j.param_index("BE")] = float(row["BC_m"]), float(row["BE_m"])
        # the sweep's own pass (the compiled kernel, a batch; one design alone takes NumPy's,
        # equal to ~1e-15) on the design read back
        g = gait_metrics(j, samples=360, params=P[None])
        if not g.ok[0]:
            assert row["ok"] == "False"
            continue
        assert float(row["stroke_m"]) == float(g.stroke[0])
        assert float(row["step_height_m"]) == float(g.step_height[0])
        assert float(row["duty_factor"]) == float(g.duty_factor[0])


@pytest.fixture(scope="module")
def two_results():
    """A small path synthesis and a small gait synthesis (seeded): one result type for both."""
    fb = leglab.load("fourbar")
    pts = leglab.linkage.assemble(fb, np.radians(np.arange(0.0, 360.0, 60.0))).point("P")
    vary = {"AC": (0.045, 0.07), "BC": (0.04, 0.065)}
    path = synthesize_path(_perturbed(fb, vary), pts, vary=vary, budget=200, seed=0)
    gait = optimize(leglab.load("hoeken"), vary={"P.u": (0.08, 0.11)}, targets={"stroke": "max"}, budget=100, seed=0)
    return path, gait


def test_one_result_type_with_scipys_names(two_results):
    from dataclasses import FrozenInstanceError

    from leglab.synthesis import SynthesisResult

    path, gait = two_results
    for r, names, budget in ((path, ("AC", "BC"), 200), (gait, ("P.u",), 100)):
        assert type(r) is SynthesisResult and r.success is True and r.message
        assert r.names == names and r.x.shape == (len(names),) and r.design == dict(zip(names, r.x.tolist(), strict=True))
        assert 0 < r.nfev <= budget and r.history[-1][0] <= r.nfev and isinstance(r.restarts, int)
        assert isinstance(r.fun, float) and isinstance(r.model, leglab.linkage.Linkage)
        with pytest.raises(FrozenInstanceError):
            r.fun = 0.0  # type: ignore[misc]
    # a path's fields; the gait's left empty
    assert path.fun == path.error and path.rms_distance == pytest.approx(float(np.sqrt(np.mean(path.distance**2))), rel=0)
    assert path.theta.shape == (6,) and path.reached.shape == (6, 2) and path.met.shape == (6,) and path.sense in (-1, 1)
    assert path.metrics == {} and path.start_metrics == {} and path.feasible_fraction is None and path.pareto is None
    # a gait synthesis's fields; the path's left empty
    assert gait.x[0] == gait.model.param("P.u") and gait.metrics["stroke"] >= gait.start_metrics["stroke"]
    assert 0 < gait.feasible_fraction <= 1 and gait.pareto is None
    assert gait.error is gait.theta is gait.targets is gait.reached is gait.distance is gait.met is None
    assert gait.rms_distance is None and gait.tolerance is None and gait.sense is None


def test_old_result_names_warn_and_give_the_same_values(two_results):
    import pickle
    import warnings

    from leglab.synthesis import SynthesisResult
    from leglab.synthesis.metrics import SynthesisResult as FromMetrics

    path, gait = two_results
    for r in (path, gait):
        with pytest.warns(DeprecationWarning, match="use SynthesisResult.nfev"):
            assert r.evaluations == r.nfev
        with pytest.warns(DeprecationWarning, match="use SynthesisResult.fun"):
            assert r.objective == r.fun
    # a path result's x was a dict of the design variables: by name it still answers, and warns
    with pytest.warns(DeprecationWarning, match="use SynthesisResult.design"):
        assert path.x["AC"] == path.design["AC"]
    with pytest.warns(DeprecationWarning, match="design"):
        assert dict(path.x.items()) == path.design
    with pytest.warns(DeprecationWarning, match="design"):
        assert list(path.x.keys()) == ["AC", "BC"] and list(path.x.values()) == list(path.design.values())
    with pytest.warns(DeprecationWarning, match="design"):
        assert path.x.get("BC") == path.design["BC"] and path.x.get("nope") is None
    with pytest.warns(DeprecationWarning, match="leglab.synthesis.SynthesisResult"):
        from leglab.synthesis import PathResult
    with pytest.warns(DeprecationWarning, match="leglab.synthesis.SynthesisResult"):
        from leglab.synthesis.path import PathResult as FromPath
    assert PathResult is FromPath is FromMetrics is SynthesisResult and isinstance(path, PathResult)
    with warnings.catch_warnings():  # as an array, x is a plain array: no warning
        warnings.simplefilter("error")
        np.testing.assert_array_equal(np.asarray(path.x) * 2, 2 * np.array(list(path.design.values())))
        assert path.x[0] == path.design["AC"] and path.x[1:].shape == (1,) and float(path.x.sum()) > 0
        back = pickle.loads(pickle.dumps(path))
        np.testing.assert_array_equal(back.x, path.x)
        assert back.design == path.design


def test_synth_through_points_passed_clockwise_saves_a_clockwise_design(capsys, tmp_path):
    """Issue 24, item 5: the JSON said crank_sense -1 and the file said ccw, so the saved design,
    animated or walked, passed the points in reverse order. Saved, loaded and evaluated again:
    the same error, and the points come in order as the saved crank turns."""
    fb = leglab.load("fourbar")
    th = np.radians(np.arange(360.0, 0.0, -40.0))  # the foot's points in clockwise crank order
    pts = leglab.linkage.assemble(fb, th).point("P") * 1000
    csv = tmp_path / "cw.csv"
    csv.write_text("x,y\n" + "".join(f"{x:.17g},{y:.17g}\n" for x, y in pts))
    start = tmp_path / "start.yaml"
    start.write_text(leglab.io.dumps(_perturbed(fb, ["AC", "BC"], 1.04), length="mm"))
    best = tmp_path / "best.yaml"
    code, out, err = run(capsys, "synth", str(start), "--through", str(csv), "--vary", "AC=50mm:62mm", "--vary", "BC=45mm:56mm",
                         "--budget", "1500", "-o", str(best), "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["crank_sense"] == -1
    saved = leglab.load(best)
    assert saved.sense == -1.0 and "sense: cw" in best.read_text()
    matched = np.radians(d["matched_crank_angles_deg"])
    again = leglab.linkage.assemble(saved, matched).point("P") * 1000
    np.testing.assert_allclose(np.sum((again - pts) ** 2), d["error_mm2"], rtol=1e-6, atol=1e-12)
    turned = (saved.sense * np.diff(matched)) % (2 * np.pi)  # the crank's travel from point to point
    assert np.sum(turned) < 2 * np.pi
