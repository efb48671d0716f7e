"""The comparison of machines: its statistics on cases with a known answer (no walking), and
a small comparison walked (a machine against itself and against a heavier copy)."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import pytest

from leglab.errors import ModelError
from leglab.studies.compare import (
    METRICS,
    CompareSensitivity,
    PairDifference,
    compare_machines,
    compare_summaries_by_seed,
    random_terrain,
)

T_975_2 = 4.302652729911275  # Student t, two-sided 95 %, 2 degrees of freedom (tables: 4.303)
T_975_1 = 12.706204736174698  # ... 1 degree of freedom (tables: 12.71)


def _runs(values: list[float], key: str = "torque_rms_Nm") -> list[dict[str, float]]:
    return [{key: v} for v in values]


def _stats(a: list[float], b: list[float], paired: bool = True, key: str = "torque_rms_Nm"):
    return compare_summaries_by_seed({"a": {"t": _runs(a, key)}, "b": {"t": _runs(b, key)}}, {"t": paired},
                                     metrics=(key,))


def test_the_paired_difference_has_the_student_interval_of_the_per_seed_differences():
    """d = b - a per seed = 1, 2, 3: mean 2, s = 1, half-width t(0.975, 2) / sqrt(3): the
    interval [-0.484, 4.484] holds 0, not separated."""
    stats, (p,) = _stats([10.0, 20.0, 30.0], [11.0, 22.0, 33.0])
    d = p.difference
    half = T_975_2 * 1.0 / math.sqrt(3)
    assert d.mean == pytest.approx(2.0) and d.std == pytest.approx(1.0) and d.n == 3
    assert (d.low, d.high) == (pytest.approx(2.0 - half), pytest.approx(2.0 + half))
    assert p.separated is False and p.verdict == "not separated" and p.better is None
    assert "not separated" in p.sentence() and "paired difference over 3 seeds" in p.sentence()
    a = stats[("a", "t")]["torque_rms_Nm"]  # each machine's own mean and interval: 20 +- t s / sqrt(3)
    assert a.mean == pytest.approx(20.0) and a.half_width == pytest.approx(T_975_2 * 10.0 / math.sqrt(3))


def test_common_random_numbers_separate_what_overlapping_intervals_hide():
    """b is a's torque plus 2 +- 0.1 N mm on every seed: the machines' own intervals (20 +- 25,
    22 +- 25 N mm) overlap, the paired difference [1.75, 2.25] N mm excludes 0: separated, b higher, and
    for a torque lower is better, so a is better."""
    stats, (p,) = _stats([0.010, 0.020, 0.030], [0.012, 0.0221, 0.0319])
    a, b = stats[("a", "t")]["torque_rms_Nm"], stats[("b", "t")]["torque_rms_Nm"]
    assert a.high > b.low and b.high > a.low  # overlapping
    d = p.difference
    assert d.mean == pytest.approx(0.002) and d.std == pytest.approx(0.0001)
    assert d.low == pytest.approx(0.002 - T_975_2 * 0.0001 / math.sqrt(3)) and d.low > 0
    assert p.separated is True and p.better == "a"
    assert p.sentence().startswith("on t, b's torque continuous (RMS) is higher than a's by +2 N·mm [+1.75, +2.25] "
                                   "(95 % interval of the paired difference over 3 seeds)")
    assert "separated; a is better (lower is better)" in p.sentence()


def test_a_machine_against_itself_is_not_separated_and_its_difference_is_exactly_zero():
    _, (p,) = _stats([0.013, 0.02, 0.017], [0.013, 0.02, 0.017])
    d = p.difference
    assert (d.mean, d.low, d.high, d.std) == (0.0, 0.0, 0.0, 0.0) and p.verdict == "not separated"


def test_higher_is_better_where_the_metric_says_so():
    _, (p,) = _stats([0.10, 0.12], [0.20, 0.23], key="mean_forward_speed_mps")
    assert p.difference.low > 0 and p.better == "b" and "(higher is better)" in p.sentence()
    s = 0.01 / math.sqrt(2)  # the sample standard deviation of d = 0.10, 0.11
    assert p.difference.half_width == pytest.approx(T_975_1 * s / math.sqrt(2))


def test_one_profile_gives_an_exact_difference():
    """Flat ground has no random part: one walk each, the difference exact (no bounds), separated
    when it is not 0."""
    stats, (p,) = _stats([5.0], [6.5], paired=False)
    assert p.difference.mean == 1.5 and p.difference.n == 1 and math.isnan(p.difference.low)
    assert p.separated is True and "the difference is exact" in p.sentence()
    assert stats[("a", "t")]["torque_rms_Nm"].mean == 5.0 and math.isnan(stats[("a", "t")]["torque_rms_Nm"].half_width)
    _, (q,) = _stats([5.0], [5.0], paired=False)
    assert q.separated is False and q.verdict == "not separated"
    with pytest.raises(ModelError, match="one walk per machine"):
        _stats([5.0, 6.0], [5.0, 6.0], paired=False)


def test_a_figure_not_finite_in_some_walk_is_undefined_never_averaged():
    stats, (p,) = _stats([0.1, float("nan")], [0.2, 0.3], key="cost_of_transport")
    assert stats[("a", "t")]["cost_of_transport"] is None and stats[("b", "t")]["cost_of_transport"] is not None
    assert p.difference is None and p.separated is None and p.verdict == "undefined" and "undefined" in p.sentence()
    assert p.to_dict()["difference"] is None


def test_random_terrains_are_the_seeded_kinds():
    assert [random_terrain(s) for s in ("flat", "iso8608:C", "rough", "random:3", "fractal:2", "sinusoid:3:80",
                                        "step:5", "slope:3")] == [False, True, True, True, True, False, False, False]


def _pair(mean: float, half: float, a: str = "a", b: str = "b") -> PairDifference:
    from leglab.studies.stats import Interval

    d = Interval(mean=mean, low=mean - half, high=mean + half, half_width=half, std=half, n=4)
    return PairDifference(metric="torque_rms_Nm", terrain="t", a=a, b=b, paired=True, difference=d)


def _sens(*settings: PairDifference) -> CompareSensitivity:
    labels = ["default", "timeconst=0.0005", "timeconst=0.0125", "mu=0.3", "mu=0.6"][:len(settings)]
    fields = {lab: ("", math.nan) if lab == "default" else (lab.split("=")[0], float(lab.split("=")[1])) for lab in labels}
    return CompareSensitivity(fields=fields, grounds={lab: lab for lab in labels}, seeds=(1, 2),
                              pairs={lab: (p,) for lab, p in zip(labels, settings, strict=True)})


def test_a_verdict_holds_across_the_range_only_if_separated_with_one_sign_at_every_setting():
    main = _pair(2.0, 0.5)
    held = _sens(main, _pair(1.0, 0.5), _pair(3.0, 2.0))
    assert held.holds_across(main) is True and held.sentence(main).startswith("holds across the ground's range")
    weak = _sens(main, _pair(1.0, 0.5), _pair(1.0, 2.0))  # the third setting's interval holds 0
    assert weak.holds_across(main) is False and "timeconst=0.0125: not separated" in weak.sentence(main)
    flipped = _sens(main, _pair(-1.0, 0.5))  # separated, but the other way
    assert flipped.holds_across(main) is False and "timeconst=0.0005: the other way" in flipped.sentence(main)
    # asked for the reversed pair (b, a), the same verdict
    back = _pair(-2.0, 0.5, a="b", b="a")
    assert held.holds_across(back) is True and flipped.holds_across(back) is False
    undefined = CompareSensitivity(fields=held.fields, grounds=held.grounds, seeds=(1, 2),
                                   pairs={**held.pairs, "mu=0.3": (replace(main, difference=None),)})
    assert undefined.holds_across(main) is None


# -- walked: a small comparison on rough ground (3 seeds: t = 4.3; each walk 0.6 s with the crank at 150 rpm, one
# turn in 0.4 s after the start-up); flat ground walked end to end in tests/cli/test_compare.py -------------------

@pytest.fixture(scope="module")
def quick(mini):
    """The mini_beest geared for 150 rpm (a turn in 0.4 s: short walks cover one)."""
    return replace(mini, motor=replace(mini.motor, gear_ratio=40.0))


@pytest.fixture(scope="module")
def study(quick):
    heavy = replace(quick, chassis=replace(quick.chassis, mass=4 * quick.chassis.mass))
    again = replace(quick)  # an equal machine, a distinct object: walked again
    return compare_machines({"quick": quick, "again": again, "heavy": heavy}, ["iso8608:C"], seeds=3,
                            seconds=0.6, settle=0.2, workers=1)


def test_the_same_machine_twice_walks_the_same_ground_and_differs_by_exactly_zero(study):
    """Common random numbers: the copy walks the very same seeds, so every figure of every walk
    is the same to the last digit and every paired difference is exactly 0."""
    t = "iso8608-C"
    assert study.cell("quick", t).values == study.cell("again", t).values
    assert study.cell("quick", t).walks == study.cell("again", t).walks == tuple(f"{t}-seed{k}" for k in (1, 2, 3))
    for p in study.pairs:
        if {p.a, p.b} == {"quick", "again"}:
            assert p.difference is not None and p.difference.mean == 0.0 and p.verdict == "not separated", p.sentence()


def test_a_heavier_body_needs_more_continuous_torque_on_both_grounds(study):
    """Four times the body's mass: the crank carries it, so its RMS torque rises on every seed;
    the paired difference separates, with the lighter machine the better."""
    t = "iso8608-C"
    p = study.pair("quick", "heavy", t, "torque_rms_Nm")
    assert p.paired and p.separated and p.difference.mean > 0 and p.better == "quick", p.sentence()
    back = study.pair("heavy", "quick", t, "torque_rms_Nm")
    assert back.difference.mean == -p.difference.mean and back.better == "quick" and back.separated
    heavy, light = study.cell("heavy", t), study.cell("quick", t)
    diffs = [h - q for h, q in zip(heavy.values["torque_rms_Nm"], light.values["torque_rms_Nm"], strict=True)]
    assert all(d > 0 for d in diffs) and p.difference.mean == pytest.approx(sum(diffs) / 3)


def test_the_result_holds_every_machine_terrain_and_pair(study):
    assert list(study.machines) == ["quick", "again", "heavy"] and study.terrains == {"iso8608-C": "iso8608:C"}
    assert len(study.cells) == 3 and len(study.pairs) == len(METRICS) * 3
    assert study.seeds == (1, 2, 3) and study.settle == 0.2
    c = study.cell("heavy", "iso8608-C")
    assert len(c.status) == 3 and set(c.values) == set(METRICS) and c.seeds == (1, 2, 3)
    json.dumps(c.to_dict(), allow_nan=True)
    assert len(study.verdicts()) == len(study.pairs)


def test_the_sensitivity_check_walks_every_setting_on_the_same_ground(quick):
    """Flat ground (one exact walk per machine and setting): four times the body's mass raises
    the RMS torque at every ground setting, so that verdict holds across the range; a machine
    against an equal copy differs by exactly 0 everywhere, which is never a verdict."""
    heavy = replace(quick, chassis=replace(quick.chassis, mass=4 * quick.chassis.mass))
    r = compare_machines({"quick": quick, "again": replace(quick), "heavy": heavy}, ["flat"], seeds=2, seconds=0.6,
                         settle=0.2, workers=1, sensitivity=True, sensitivity_seeds=2)
    s = r.sensitivity
    assert s is not None and list(s.pairs) == ["default", "timeconst=0.0005", "timeconst=0.0125", "mu=0.3", "mu=0.6"]
    assert s.fields["mu=0.3"] == ("mu", 0.3) and s.grounds["mu=0.3"].endswith("mu=0.3")
    torque = r.pair("quick", "heavy", "flat", "torque_rms_Nm")
    at = s.across(torque)
    assert all(p.difference.mean > 0 for p in at.values()) and s.holds_across(torque) is True
    assert len({p.difference.mean for p in at.values()}) == 5  # each setting walked, none a copy of another
    same = r.pair("quick", "again", "flat", "torque_rms_Nm")
    assert all(p.difference.mean == 0.0 for p in s.across(same).values()) and s.holds_across(same) is False
    assert all("across the ground's range" in v for v in r.verdicts())
    json.dumps(s.to_dict(), allow_nan=True)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"seeds": 1}, "needs at least 2 seeds"),
    ({"sensitivity": True, "sensitivity_seeds": 1}, "needs at least 2 seeds"),
    ({"sensitivity": True, "sensitivity_seeds": 3}, "must not exceed seeds"),
    ({"terrains": ["flat", "flat"]}, "given twice"),
    ({"terrains": ["bumpy"]}, "unknown terrain"),
    ({"terrains": []}, "at least one terrain"),
    ({"seconds": 0.6, "settle": 0.4}, "at most half a walk"),
    ({"seconds": 0.3, "settle": 0.0}, "under one crank turn"),
    ({"metrics": ["torque_peak_mNm"]}, "not a figure"),
])
def test_bad_settings_are_refused_before_any_walk(quick, kwargs, match):
    args = {"terrains": ["flat", "iso8608:C"], "seeds": 2, "seconds": 0.6, "settle": 0.2, **kwargs}
    with pytest.raises(ModelError, match=match):
        compare_machines({"a": quick, "b": quick}, args.pop("terrains"), workers=1, **args)


def test_one_machine_or_two_of_one_name_is_refused(quick):
    with pytest.raises(ModelError, match="at least two machines"):
        compare_machines([quick], ["flat"], seconds=0.6, settle=0.2)
    with pytest.raises(ModelError, match="two machines are named"):
        compare_machines([quick, quick], ["flat"], seconds=0.6, settle=0.2)


def test_the_figure_has_a_panel_per_figure_terrains_told_apart_in_greyscale():
    """A panel per figure; each terrain's bars differ from the others' in fill grey and hatch (so
    a greyscale print tells them apart); error bars only where the bounds are finite."""
    import numpy as np
    from matplotlib.colors import to_rgba

    from leglab.plot.compare import comparison_figure

    mean = np.array([[[1.0, 2.0], [1.5, np.nan]]] * 3)  # (3 figures, 2 machines, 2 terrains)
    low, high = mean - 0.1, mean + 0.1
    low[..., 0] = high[..., 0] = np.nan  # the first terrain: one exact walk
    fig = comparison_figure(mean, low, high, panels=["a", "b", "c"], machines=["m1", "m2"], terrains=["flat", "rough"])
    axes = [ax for ax in fig.axes if ax.get_title()]
    assert [ax.get_title() for ax in axes] == ["a", "b", "c"]
    bars = axes[0].patches
    assert len(bars) == 3  # two flat bars, one rough (the other undefined: n/a)
    styles = {(to_rgba(b.get_facecolor()), b.get_hatch()) for b in bars}
    assert len(styles) == 2 and len({s[0] for s in styles}) == 2 and len({s[1] for s in styles}) == 2
    assert len(axes[0].containers) >= 1 and any("n/a" == t.get_text() for t in axes[0].texts)
    caps = [c for c in axes[0].containers if type(c).__name__ == "ErrorbarContainer"]
    assert len(caps) == 1 and len(caps[0].lines[2][0].get_segments()) == 1  # one bounded bar: one error bar
    with pytest.raises(ModelError, match="must be"):
        comparison_figure(mean[:2], low, high, panels=["a", "b", "c"], machines=["m1", "m2"], terrains=["flat", "rough"])
