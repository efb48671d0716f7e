"""The machine synthesis study (``leglab.studies.machine_synthesis``): a quasi-static screen,
MuJoCo walks on training seeds, the chosen design and the stock re-walked on held-out seeds.

One small synthesis (the zoo's mini_beest, two Jansen lengths, a few designs, walks of 0.4 s,
two training seeds) runs once for the module, every walk it makes recorded on the way (which
machine, which seed, what it gave), so that the seeds, the counts and the pairing are checked
against what was actually walked, not against the result's own account of it.
"""

import numpy as np
import pytest

import leglab
from leglab.errors import ModelError
from leglab.linkage.assemble import assemble
from leglab.studies import machine_synthesis as ms
from leglab.walker.quasistatic import quasi_static

VARY = {"BC": (0.0405, 0.0425), "BE": (0.0385, 0.0400)}


@pytest.fixture(scope="module")
def run(mini):
    """The synthesis and every walk it made: (machine leg params, seed, summary) in order."""
    walked = []
    orig = ms._walk_job

    def recording(job):
        s = orig(job)
        walked.append((np.array(job.machine.legs[0].linkage.params), job.seed, s))
        return s

    mp = pytest.MonkeyPatch()
    mp.setattr(ms, "_walk_job", recording)
    try:
        r = ms.machine_synthesis(mini, vary=VARY, objectives=["cost_of_transport"], terrain="iso8608:C", seeds=2,
                                 held_out=2, budget=2, seconds=0.4, settle=0.1, screen_size=32, workers=1)
    finally:
        mp.undo()
    return r, walked


def test_held_out_seeds_are_disjoint_from_the_training_seeds(run):
    """The search walks only the training seeds; the held-out walks (the chosen design and the
    stock, the last four walks) only seeds from 1001, none of them a training seed."""
    r, walked = run
    assert r.training_seeds == (1, 2) and r.held_out_seeds == (ms.HELD_OUT_FROM, ms.HELD_OUT_FROM + 1)
    n_held = r.walks.held_out_walks
    search_seeds = {seed for _, seed, _ in walked[:-n_held]}
    held_seeds = {seed for _, seed, _ in walked[-n_held:]}
    assert search_seeds == set(r.training_seeds)
    assert held_seeds == set(r.held_out_seeds) and held_seeds.isdisjoint(search_seeds)
    assert all(iv.n == 2 for d in (r.held_out, r.stock_held_out, r.difference, r.training) for iv in d.values())


def test_the_counts_add_up(run):
    """Every walk is counted once: the stock's reference walks, designs x training seeds, the
    held-out pair; every screened design is rejected for one reason or passes; no design walked
    twice; the budget is a hard cap."""
    r, walked = run
    w = r.walks
    for s in (r.screen, r.search_screen):
        assert s.screened == s.locks + s.cannot_stand + s.tips + s.passed and s.screened > 0
    assert r.screen.screened == 32
    assert w.designs <= 2 and w.walks == w.designs * len(r.training_seeds)
    assert w.reference_walks == len(r.training_seeds) and w.held_out_walks == 2 * len(r.held_out_seeds)
    assert w.total_walks == len(walked)
    searched = [(tuple(p), seed) for p, seed, _ in walked[:-w.held_out_walks]]
    assert len(set(searched)) == len(searched)  # no design walked twice on one seed
    stock_in_box = all(lo <= r.x_start[i] <= hi for i, (lo, hi) in enumerate(VARY.values()))
    assert len(r.designs) == w.designs + stock_in_box and r.scores.shape == (len(r.designs), 1)
    assert r.times.total_s >= r.times.screen_s + r.times.search_s + r.times.held_out_s - 1e-6


def test_every_design_walked_passed_the_screen(run, mini):
    """No design is walked before the quasi-static screen: every leg walked turns fully and its
    machine rests with the centre of mass over its feet at every shaft angle (checked here with
    the assembly and the quasi-static layer directly)."""
    _, walked = run
    th = np.linspace(0, 2 * np.pi, 360, endpoint=False)
    leg = mini.legs[0].linkage
    for P in {tuple(p) for p, _, _ in walked}:
        P = np.array(P)
        assert assemble(leg, th, params=P).ok.all()
        qs = quasi_static(mini, params=P)
        assert qs.stable.all() and qs.margin.min() >= 0


def test_held_out_difference_is_paired_by_seed(run):
    """The held-out difference is chosen - stock seed by seed (its mean and spread from the recorded walks)."""
    r, walked = run
    held = walked[-r.walks.held_out_walks:]
    mine = {seed: s for p, seed, s in held if np.allclose(p, r.leg.params)}
    stock = {seed: s for p, seed, s in held if np.allclose(p, r.start.legs[0].linkage.params)}
    if r.is_stock:
        pytest.skip("the stock was chosen: both halves are the same design")
    d = [mine[k]["cost_of_transport"] - stock[k]["cost_of_transport"] for k in r.held_out_seeds]
    iv = r.difference["cost_of_transport"]
    assert iv.mean == pytest.approx(np.mean(d), rel=1e-12) and iv.std == pytest.approx(np.std(d, ddof=1), rel=1e-12)
    assert r.beats["cost_of_transport"] == (iv.high < 0)


def test_chosen_design_is_the_best_walked_in_training(run):
    """One objective: the design chosen has the lowest training mean of the feasible designs
    walked, its leg the one saved, its description naming how it was made."""
    r, _ = run
    feas = np.flatnonzero(r.feasible_mask)
    assert feas.size and r.scores[feas, 0].min() == pytest.approx(r.training["cost_of_transport"].mean, rel=1e-12)
    k = [r.start.legs[0].linkage.param_index(n) for n in r.names]
    np.testing.assert_array_equal(r.leg.params[k], r.x)
    assert all(lg.linkage is r.leg for lg in r.machine.legs)
    assert "synthesised by leglab" in r.leg.description and "iso8608:C" in r.leg.description


def test_pareto_compromise_and_choice():
    """Several objectives: the front is the non-dominated feasible rows, the choice the one
    nearest the ideal point in the front's normalised objectives; with none feasible, the least violating."""
    F = np.array([[1.0, 4.0], [2.0, 2.0], [4.0, 1.0], [3.0, 3.0], [0.5, 0.5]])
    G = np.array([[-1, 0], [-1, 0], [-1, 0], [-1, 0], [0.2, 0]], float)  # the last breaks a constraint
    best, front = ms._choose(F, G)
    assert set(front) == {0, 1, 2} and best == 1
    best, front = ms._choose(F[:, :1], G)
    assert best == 0 and front is None
    G_bad = np.array([[0.5, 0], [0.1, 0], [0.0, 1.0], [0.3, 0], [0.2, 0]])
    assert ms._choose(F, G_bad) == (1, None)


def test_figure_keys():
    """Objectives and constraints name the walk summary's own keys, or those keys without their unit."""
    assert ms.figure_key("torque_rms") == "torque_rms_Nm" and ms.figure_key("cost_of_transport") == "cost_of_transport"
    assert ms.figure_key("torque_band_peak_Nm") == "torque_band_peak_Nm"
    assert ms.figure_key("stability_margin", constraint=True) == "min_stability_margin_m"
    fields = leglab.walker.summary.WalkSummary.__dataclass_fields__
    assert all(k in fields for k in ms.CONSTRAINT_FIGURES)


@pytest.mark.parametrize(("kwargs", "msg"), [
    ({"vary": {"XY": (0.04, 0.05)}}, "unknown parameter 'XY'"),
    ({"vary": {"BC": (0.042, 0.042)}}, "lower < upper"),
    ({"vary": {}}, "at least one of the leg's dimensions"),
    ({"objectives": ["speed_of_light"]}, "objective 'speed_of_light'"),
    ({"objectives": []}, "give at least one"),
    ({"constraints": {"happiness": (">=", 1.0)}}, "constraint 'happiness'"),
    ({"constraints": {"stability_margin": ("=", 0.01)}}, "expected ('>=', value)"),
    ({"seeds": 1001}, "training seeds from 1 to 1000"),
    ({"held_out": 1}, "at least 2 held-out seeds"),
    ({"budget": 0}, "at least one design"),
    ({"seconds": 0.5, "settle": 1.0}, "longer than its settling time"),
    ({"method": "de", "objectives": ["cost_of_transport", "torque_rms"]}, "several objectives take nsga2"),
    ({"terrain": "lava:3"}, "lava"),
    ({"terrain": "flat"}, "no held-out ground"),
    ({"terrain": "sinusoid:5:200"}, "no random part"),
])
def test_bad_input_is_a_clear_error(mini, kwargs, msg):
    """Each fails before any walk with a one-line ModelError naming what is wrong."""
    args = {"vary": {"BC": (0.040, 0.043)}, "objectives": ["cost_of_transport"], "seeds": 2, "budget": 2,
            "seconds": 0.4, "settle": 0.1, "screen_size": 16, "workers": 1} | kwargs
    with pytest.raises(ModelError) as exc:
        ms.machine_synthesis(mini, **args)
    assert msg in str(exc.value) and "\n" not in str(exc.value)


def test_a_box_where_nothing_stands_is_an_error(mini):
    """A crank so long that no leg turns: the screen rejects every design, before any walk."""
    with pytest.raises(ModelError, match="none of the 16 designs screened over the box can walk") as exc:
        ms.machine_synthesis(mini, vary={"OA": (0.030, 0.035)}, seeds=2, budget=2, seconds=0.4, settle=0.1,
                             screen_size=16, workers=1)
    assert "16 lock" in str(exc.value)
    leg = mini.legs[0].linkage
    P = np.array(leg.params)
    P[leg.param_index("OA")] = 0.030
    assert not assemble(leg, np.linspace(0, 2 * np.pi, 360, endpoint=False), params=P).ok.all()


def _fake_walks(monkeypatch, figures):
    """Walks replaced by known figures of the leg design (``figures(BC, BE, seed)`` -> dict): the
    searches are checked against an optimum known in advance, without MuJoCo."""
    walked = []

    def fake(job):
        leg = job.machine.legs[0].linkage
        walked.append((leg.param("BC"), leg.param("BE"), job.seed))
        return {"status": "ok", **figures(leg.param("BC"), leg.param("BE"), job.seed)}

    monkeypatch.setattr(ms, "_walk_job", fake)
    return walked


def test_de_finds_a_known_optimum_and_keeps_the_budget(mini, monkeypatch):
    """One objective with its minimum at BC = 42 mm, BE = 39 mm (a bowl, the same offset per
    seed for every design): differential evolution ends nearer it than the stock, walks at most
    ``budget`` designs, and the paired held-out difference is exactly the bowl's."""
    def bowl(bc, be, seed):
        return {"cost_of_transport": 1.0 + ((bc - 0.042) ** 2 + (be - 0.039) ** 2) * 1e5 + 0.01 * seed}

    walked = _fake_walks(monkeypatch, bowl)
    r = ms.machine_synthesis(mini, vary=VARY, seeds=3, held_out=4, budget=30, seconds=0.4, settle=0.1, screen_size=32,
                             workers=1, seed=1)
    assert r.walks.designs <= 30 and len({(bc, be) for bc, be, s in walked if s < ms.HELD_OUT_FROM}) == r.walks.designs + 1
    stock = bowl(*r.x_start, 0)["cost_of_transport"]
    got = bowl(*r.x, 0)["cost_of_transport"]
    assert got < stock - 0.5 * (stock - 1.0)  # more than half the way down from the stock
    assert r.difference["cost_of_transport"].mean == pytest.approx(got - stock, rel=1e-9) and r.beats["cost_of_transport"]
    assert r.training["cost_of_transport"].mean == pytest.approx(got + 0.02, rel=1e-9)  # seeds 1..3: offsets 0.01..0.03


def test_nsga2_front_of_two_conflicting_objectives(mini, monkeypatch):
    """Two objectives, one wanting BC = 40.5 mm and the other 42.5 mm: every design of the front
    is non-dominated among those walked and the chosen one is on it; the budget holds."""
    _fake_walks(monkeypatch, lambda bc, be, seed: {"cost_of_transport": (bc - 0.0405) ** 2 * 1e5 + 0.1,
                                                   "torque_rms_Nm": (bc - 0.0425) ** 2 * 1e5 + 0.1})
    r = ms.machine_synthesis(mini, vary=VARY, objectives=["cost_of_transport", "torque_rms"], seeds=2, budget=12,
                             seconds=0.4, settle=0.1, screen_size=32, workers=1)
    assert r.method == "nsga2" and r.walks.designs <= 12 and r.pareto is not None
    F = r.scores
    for i in r.pareto:
        assert not np.any(np.all(F <= F[i], axis=1) & np.any(F < F[i], axis=1))
    chosen = int(np.flatnonzero(np.all(r.designs == r.x, axis=1))[0])
    assert chosen in r.pareto
