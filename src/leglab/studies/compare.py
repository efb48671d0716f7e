"""Machines compared: each walked on each terrain over the same terrain seeds, every headline
figure as a mean with its 95 % interval, and the verdict of every pair.

The study of ``leglab compare``, :func:`compare_machines`. Each machine walks (MuJoCo) once
on each terrain without a random part (``flat``, a sinusoid, a step, a slope, a CSV profile:
one profile, so one walk is the whole answer, as the main job treats flat ground,
:mod:`leglab.studies.stats`) and once per seed on each random terrain (``iso8608:C``,
``rough``, ``random:A``, ``fractal:RMS``), **the same seeds for every machine** (common random
numbers: machine A and machine B cross the very same ground on seed 3). The figures
(:data:`METRICS`: speed, cost of transport, continuous and peak torque, stability margin,
heave and pitch, all from the walk's summary, :class:`leglab.walker.summary.WalkSummary`)
leave out the first ``settle`` s of every walk (the start-up).

- a machine on a terrain (:class:`MachineTerrain`): per figure the value of each walk and
  their mean with its two-sided Student t interval over the seeds
  (:func:`leglab.studies.stats.mean_interval`); on a terrain with one profile the one walk's
  value, exact, no interval;
- a pair of machines on a terrain (:class:`PairDifference`, second minus first): on a random
  terrain the **paired** difference, ``d_s = b_s - a_s`` per seed, its mean with the Student
  t interval of the ``d_s`` (what the terrain does to both machines alike cancels in ``d_s``:
  the honest test with common random numbers, and a sharper one than comparing the two
  machines' own intervals); *separated* when that interval excludes 0. On a terrain with one
  profile the difference of the two walks is exact: separated when it is not 0;
- :meth:`PairDifference.sentence`: the verdict in words, saying which machine is better where
  :data:`METRICS` says which way is better.

With ``sensitivity``, the comparison is made again at the ends of the ground's uncertain
contact (:func:`leglab.studies.main_job.sensitivity_range`: MuJoCo's contact time constant 2 dt
and 50 dt, friction 0.3 and 0.6, the main job's range and sources), every machine on the same
first ``sensitivity_seeds`` seeds; a verdict **holds across the range**
(:meth:`CompareSensitivity.holds_across`) when the pair is separated with the same sign at every
setting, the preset's own ground included (:class:`CompareSensitivity`).

A figure not finite in some walk (a cost of transport with an ideal motor, which draws no
electrical power; a stability margin of a machine never supported) is *undefined* for that
machine and terrain, never averaged. Pure: no printing, no folders
(:func:`leglab.report.write_comparison_report` writes the result).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..errors import ModelError
from ..terrain import SEEDED_KINDS, parse, seeded
from ..walker import Walker
from ..walker.ground import Ground, ground
from .base import Progress, default_workers, run_tasks, terrain_key
from .main_job import SENSITIVITY_SEEDS, sensitivity_grounds
from .stats import LEVEL, Interval, label, mean_interval

__all__ = ["ComparisonResult", "CompareSensitivity", "MachineTerrain", "PairDifference", "compare_machines",
           "compare_summaries_by_seed", "METRICS", "RANDOM_TERRAINS", "DEFAULT_SEEDS", "DEFAULT_SECONDS", "random_terrain"]

METRICS: dict[str, tuple[str, int]] = {
    "mean_forward_speed_mps": ("speed", +1),
    "cost_of_transport": ("cost of transport", -1),
    "torque_rms_Nm": ("torque continuous (RMS)", -1),
    "torque_band_peak_Nm": ("torque peak (band-limited)", -1),
    "min_stability_margin_m": ("stability margin min", +1),
    "body_heave_rms_m": ("body heave RMS", -1),
    "body_pitch_rms_rad": ("body pitch RMS", -1),
}
"""The compared figures: summary key -> (name, the better way: +1 higher is better, -1 lower).
Speed after the start-up; cost of transport ``P_el / (m g v)``; the crank torque a motor is
chosen by (:func:`leglab.walker.summary.motor_requirement`): continuous = the RMS of every
step's torque, peak = the peak of every step's torque low-passed at ``torque_band_hz``
(10 Hz); the smallest stability margin of the supporting feet's polygon while supported
(negative: the centre of mass left it); the body's heave (RMS of its height about the mean)
and pitch (RMS about the mean)."""

RANDOM_TERRAINS = SEEDED_KINDS
"""The terrain kinds made from a seed (:data:`leglab.terrain.SEEDED_KINDS`, the parser's); every other kind is one profile."""
DEFAULT_SEEDS = 8
"""Terrain seeds per random terrain (as the main job's)."""
DEFAULT_SECONDS = 8.0
"""Length of each walk (s): 7 s after the default start-up cut of 1 s."""


random_terrain = seeded
"""Whether a terrain spec is made from a seed (:func:`leglab.terrain.seeded`)."""


@dataclass(frozen=True)
class MachineTerrain:
    """One machine on one terrain: ``walks`` (their names, ``flat`` or ``<terrain>-seed<n>``),
    ``status`` of each, ``values`` (figure -> its value in each walk, SI) and ``stats`` (figure
    -> the mean over the walks with its ``level`` interval; one walk: its exact value, NaN
    bounds; None where a walk's value is not finite: undefined)."""

    machine: str
    terrain: str
    spec: str
    seeds: tuple[int, ...]
    walks: tuple[str, ...]
    status: tuple[str, ...]
    values: dict[str, tuple[float, ...]]
    stats: dict[str, Interval | None]

    def to_dict(self) -> dict[str, Any]:
        """The line ``summary.json`` writes for this machine on this terrain."""
        figures = {k: ({"mean": None, "low": None, "high": None, "half_width": None, "std": None, "n": len(v)}
                       if (i := self.stats[k]) is None else
                       {"mean": i.mean, "low": i.low, "high": i.high, "half_width": i.half_width, "std": i.std, "n": i.n})
                   | {"values": list(v)} for k, v in self.values.items()}
        return {"machine": self.machine, "terrain": self.terrain, "spec": self.spec, "seeds": list(self.seeds),
                "walks": list(self.walks), "status": list(self.status), "level": LEVEL, "figures": figures}


@dataclass(frozen=True)
class PairDifference:
    """Figure ``metric`` of machine ``b`` minus machine ``a`` on ``terrain``: ``difference``,
    the paired difference's mean over the seeds with its interval (``paired``: a random
    terrain), or the exact difference of the two walks (n = 1, NaN bounds); None where either
    machine's figure is undefined. ``separated``: the interval excludes 0 (paired), or the
    exact difference is not 0; None when undefined."""

    metric: str
    terrain: str
    a: str
    b: str
    paired: bool
    difference: Interval | None

    @property
    def separated(self) -> bool | None:
        d = self.difference
        if d is None:
            return None
        if not self.paired:
            return d.mean != 0
        return bool(d.n >= 2 and (d.low > 0 or d.high < 0))

    @property
    def verdict(self) -> str:
        """``separated``, ``not separated`` or ``undefined``."""
        s = self.separated
        return "undefined" if s is None else ("separated" if s else "not separated")

    @property
    def better(self) -> str | None:
        """The better machine's label where separated (:data:`METRICS`' direction), else None."""
        if not self.separated or self.difference is None:
            return None
        up = self.difference.mean > 0
        return self.b if up == (METRICS.get(self.metric, ("", +1))[1] > 0) else self.a

    def sentence(self) -> str:
        """The verdict in words, from the numbers: ``on iso8608-C, heavy's torque continuous
        (RMS) is higher than mini's by +9.8 N·mm [+4.1, +15.5] (95 % interval of the paired
        difference over 4 seeds): separated; mini is better (lower is better)``."""
        name, unit, k = figure_label(self.metric)
        u = f" {unit}" if unit else ""
        d = self.difference
        if d is None:
            return (f"on {self.terrain}, the {name} of {self.b} and {self.a}: undefined (not finite in some walk: "
                    "no electrical power with an ideal motor, or never supported)")
        how = (f"{100 * d.level:g} % interval of the paired difference over {d.n} seeds" if self.paired else
               "one walk each: this terrain has no random part, so the difference is exact")
        if self.paired:
            numbers = f"{k * d.mean:+.3g}{u} [{k * d.low:+.3g}, {k * d.high:+.3g}] ({how})"
        else:
            numbers = f"{k * d.mean:+.3g}{u} ({how})"
        if not self.separated:
            return f"on {self.terrain}, the {name} of {self.b} and {self.a}: not separated (difference {numbers})"
        verb = "higher" if d.mean > 0 else "lower"
        way = "higher" if METRICS.get(self.metric, ("", +1))[1] > 0 else "lower"
        return (f"on {self.terrain}, {self.b}'s {name} is {verb} than {self.a}'s by {numbers}: separated; "
                f"{self.better} is better ({way} is better)")

    def to_dict(self) -> dict[str, Any]:
        """The record ``summary.json`` writes (``b - a``)."""
        d = self.difference
        nums: dict[str, Any] = ({"difference": None, "low": None, "high": None, "half_width": None, "n": None}
                                if d is None else {"difference": d.mean, "low": d.low, "high": d.high,
                                                   "half_width": d.half_width, "n": d.n})
        return {"metric": self.metric, "terrain": self.terrain, "a": self.a, "b": self.b, "of": "b - a",
                "paired": self.paired, **nums, "verdict": self.verdict, "better": self.better,
                "sentence": self.sentence()}


@dataclass(frozen=True)
class CompareSensitivity:
    """Every pair's verdict at each ground setting of the sensitivity check: ``fields`` (label
    -> the (field, value) varied; ``default``: the comparison's own ground, ``("", nan)``),
    ``grounds`` (label -> the ground's name), ``seeds`` (the varied settings' seeds, the first
    of the comparison's) and ``pairs`` (label -> the pairs there, as
    :attr:`ComparisonResult.pairs`; ``default``: the comparison's own, over all its seeds)."""

    fields: dict[str, tuple[str, float]]
    grounds: dict[str, str]
    seeds: tuple[int, ...]
    pairs: dict[str, tuple[PairDifference, ...]]

    def across(self, p: PairDifference) -> dict[str, PairDifference]:
        """The pair ``p`` (its machines, terrain and figure) at every setting, by label."""
        out: dict[str, PairDifference] = {}
        for lab, pairs in self.pairs.items():
            for q in pairs:
                if (q.metric, q.terrain) == (p.metric, p.terrain) and {q.a, q.b} == {p.a, p.b}:
                    out[lab] = q if (q.a, q.b) == (p.a, p.b) else _reversed(q)
        return out

    def holds_across(self, p: PairDifference) -> bool | None:
        """Whether ``p`` is separated with the same sign at every setting; None where it is
        undefined at some setting."""
        rows = list(self.across(p).values())
        if len(rows) != len(self.pairs) or any(q.separated is None for q in rows):
            return None
        signs = {q.difference.mean > 0 for q in rows if q.difference is not None}
        return all(q.separated for q in rows) and len(signs) == 1

    def sentence(self, p: PairDifference) -> str:
        """Where the verdict of ``p`` holds: ``holds across the ground's range (timeconst=0.0005,
        ...)`` or where it does not (not separated, or the other way)."""
        rows = self.across(p)
        varied = [lab for lab in rows if lab != "default"]
        held = self.holds_across(p)
        if held is None:
            return "across the ground's range: undefined at some setting"
        if held:
            return f"holds across the ground's range ({', '.join(varied)}; {len(self.seeds)} seeds each)"
        sign = None if p.difference is None else p.difference.mean > 0
        off = [f"{lab}: {'not separated' if not q.separated else 'the other way'}" for lab, q in rows.items()
               if not q.separated or q.difference is None or (q.difference.mean > 0) != sign]
        return f"does not hold across the ground's range ({'; '.join(off)}; {len(self.seeds)} seeds each)"

    def to_dict(self) -> dict[str, Any]:
        """The record ``summary.json`` writes under ``sensitivity``."""
        return {"method": ("the comparison again at each ground setting (the ends of the main job's sensitivity_range), "
                           "every machine on the same seeds; a verdict holds across the range when the pair is separated "
                           "with the same sign at every setting, the comparison's own ground included"),
                "settings": {lab: {"field": f, "value": None if not f else v, "ground": self.grounds[lab]}
                             for lab, (f, v) in self.fields.items()},
                "seeds": list(self.seeds),
                "pairs": {lab: [q.to_dict() for q in pairs] for lab, pairs in self.pairs.items()}}


def figure_label(key: str) -> tuple[str, str, float]:
    """(name, display unit, factor from SI) of a compared figure (:data:`METRICS`' names, the
    units of :func:`leglab.studies.stats.label`)."""
    name, unit, k = label(key)
    return (METRICS[key][0] if key in METRICS else name), unit, k


@dataclass(frozen=True, eq=False)
class ComparisonResult:
    """The comparison: ``machines`` (label -> walker, in the order given), ``terrains`` (key ->
    spec, in order), ``seeds`` (the random terrains' seeds, the same for every machine),
    ``cells`` ((machine, terrain) -> :class:`MachineTerrain`), ``pairs`` (every pair of
    machines, first before second, on every terrain, per figure: :class:`PairDifference`),
    ``summaries`` ((machine, terrain) -> each walk's summary, by walk name) and the settings."""

    machines: dict[str, Walker]
    terrains: dict[str, str]
    seeds: tuple[int, ...]
    seconds: float
    settle: float
    ground: str
    metrics: tuple[str, ...]
    level: float
    cells: dict[tuple[str, str], MachineTerrain]
    pairs: tuple[PairDifference, ...]
    summaries: dict[tuple[str, str], dict[str, dict[str, Any]]]
    sensitivity: CompareSensitivity | None = None

    def cell(self, machine: str, terrain: str) -> MachineTerrain:
        """One machine on one terrain (its label and the terrain's key)."""
        return self.cells[(machine, terrain)]

    def pair(self, a: str, b: str, terrain: str, metric: str) -> PairDifference:
        """``b - a`` of ``metric`` on ``terrain`` (either order: the one stored, turned if needed)."""
        for p in self.pairs:
            if p.terrain == terrain and p.metric == metric and (p.a, p.b) == (a, b):
                return p
            if p.terrain == terrain and p.metric == metric and (p.a, p.b) == (b, a):
                return _reversed(p)
        raise ModelError(f"compare: no pair {a!r}, {b!r} on {terrain!r} for {metric!r}")

    def verdicts(self) -> list[str]:
        """Every pair's verdict sentence, by terrain, then figure; with the sensitivity check,
        each says whether it holds across the ground's range."""
        sens = self.sensitivity
        return [p.sentence() if sens is None else f"{p.sentence()}; {sens.sentence(p)}" for p in self.pairs]


def _reversed(p: PairDifference) -> PairDifference:
    d = p.difference
    flip = None if d is None else Interval(mean=-d.mean, low=-d.high, high=-d.low, half_width=d.half_width, std=d.std,
                                           n=d.n, level=d.level)
    return PairDifference(metric=p.metric, terrain=p.terrain, a=p.b, b=p.a, paired=p.paired, difference=flip)


def _interval(values: Sequence[float], level: float) -> Interval | None:
    return mean_interval(values, level) if all(math.isfinite(v) for v in values) else None


def compare_summaries_by_seed(summaries: Mapping[str, Mapping[str, Sequence[Mapping[str, Any]]]],
                              paired: Mapping[str, bool], *, metrics: Sequence[str] = tuple(METRICS),
                              level: float = LEVEL) -> tuple[dict[tuple[str, str], dict[str, Interval | None]],
                                                             tuple[PairDifference, ...]]:
    """The statistics of a comparison from the walks' summaries (no walking: the part of
    :func:`compare_machines` that a known case checks).

    Parameters
    ----------
    summaries : machine -> terrain -> the summaries of its walks, in seed order (the same
        seeds for every machine: the ``k``-th of each is on the same ground)
    paired : terrain -> whether it is random (the walks are seeds, paired across machines);
        one walk per machine where it is not
    metrics : the summary keys compared

    Returns
    -------
    (stats, pairs)
        stats: (machine, terrain) -> figure -> :class:`Interval` or None (undefined); pairs:
        every pair of machines (first before second in ``summaries``' order) per terrain and
        figure, ``b - a``
    """
    names = list(summaries)
    stats: dict[tuple[str, str], dict[str, Interval | None]] = {}
    for m in names:
        for t, runs in summaries[m].items():
            stats[(m, t)] = {k: _interval([float(s[k]) for s in runs], level) for k in metrics}
    pairs: list[PairDifference] = []
    for t, is_paired in paired.items():
        for k in metrics:
            for i, a in enumerate(names):
                for b in names[i + 1:]:
                    pairs.append(_pair(k, t, a, b, summaries[a][t], summaries[b][t], is_paired, level))
    return stats, tuple(pairs)


def _pair(key: str, terrain: str, a: str, b: str, ra: Sequence[Mapping[str, Any]], rb: Sequence[Mapping[str, Any]],
          paired: bool, level: float) -> PairDifference:
    """``b - a`` of one figure: per seed (paired), or of the one walk each."""
    if len(ra) != len(rb):
        raise ModelError(f"compare: {a} and {b} walked {len(ra)} and {len(rb)} times on {terrain}: pairs need the same seeds")
    if not paired and len(ra) != 1:
        raise ModelError(f"compare: {terrain} has one profile: one walk per machine, got {len(ra)}")
    diffs = [float(y[key]) - float(x[key]) for x, y in zip(ra, rb, strict=True)]
    return PairDifference(metric=key, terrain=terrain, a=a, b=b, paired=paired, difference=_interval(diffs, level))


def _labels(machines: Mapping[str, Walker] | Sequence[Walker]) -> dict[str, Walker]:
    """Label -> machine: a mapping as given, or each machine by its name (names unique)."""
    if isinstance(machines, Mapping):
        out = {str(k): w for k, w in machines.items()}
    else:
        out = {}
        for w in machines:
            if w.name in out:
                raise ModelError(f"compare: two machines are named {w.name!r}: label them (a mapping label -> machine)")
            out[w.name] = w
    if len(out) < 2:
        raise ModelError(f"compare: need at least two machines, got {len(out)}")
    for k, w in out.items():
        if not isinstance(w, Walker):
            raise ModelError(f"compare: {k!r} is not a walking machine (kind: walker)")
    return out


def _terrain_keys(terrains: Sequence[str]) -> dict[str, str]:
    """The terrains by key (:func:`terrain_key`), each spec read once here: a bad one fails before any walk."""
    if not terrains:
        raise ModelError("compare: give at least one terrain (flat, iso8608:C, ...)")
    keys: dict[str, str] = {}
    for spec in terrains:
        key = terrain_key(spec)
        if key in keys:
            raise ModelError(f"compare: terrain {spec!r} given twice")
        parse(spec, seed=1)
        keys[key] = spec
    return keys


def _check_seeds(terrains: Sequence[str], seeds: int) -> None:
    rough = [s for s in terrains if random_terrain(s)]
    if int(seeds) != seeds or seeds < 1:
        raise ModelError(f"compare: seeds must be a whole number >= 1, got {seeds}")
    if rough and seeds < 2:
        raise ModelError(f"compare: {rough[0]} is random: its interval over seeds needs at least 2 seeds, got {seeds}")


def _check_time(machines: Mapping[str, Walker], seconds: float, settle: float) -> None:
    """The start-up at most half a walk (the summaries cut no more), and each figure over at
    least one crank turn at the motor's no-load speed after it."""
    if not (math.isfinite(settle) and settle >= 0):
        raise ModelError(f"compare: settle must be a time >= 0 s, got {settle}")
    if not (math.isfinite(seconds) and seconds > 0 and settle <= 0.5 * seconds):
        raise ModelError(f"compare: {seconds:g} s walks with a {settle:g} s start-up: the summaries leave out at most "
                         "half a walk (give seconds >= 2 x settle)")
    for name, w in machines.items():
        turn = 60.0 / w.motor.free_crank_rpm
        if seconds - settle < turn * (1 - 1e-9):  # a whole turn, to rounding
            raise ModelError(f"compare: {name}: {seconds:g} s walks leave {seconds - settle:.3g} s after the {settle:g} s "
                             f"start-up, under one crank turn ({turn:.3g} s at the motor's no-load "
                             f"{w.motor.free_crank_rpm:.3g} rpm): give at least {settle + turn:.3g} s")


def _tasks(keys: Mapping[str, str], seeds: tuple[int, ...],
           common: Mapping[str, Any]) -> tuple[dict[str, dict[str, Any]], dict[str, list[str]]]:
    """The walks every machine takes (name -> simulate's arguments) and each terrain's walk names:
    a random terrain once per seed, another once (flat as the main job walks it: no profile)."""
    tasks: dict[str, dict[str, Any]] = {}
    names: dict[str, list[str]] = {}
    for key, spec in keys.items():
        if random_terrain(spec):
            names[key] = [f"{key}-seed{s}" for s in seeds]
            tasks.update({f"{key}-seed{s}": {"terrain": parse(spec, seed=s), **common} for s in seeds})
        else:
            names[key] = [key]
            tasks[key] = {"terrain": None if spec.strip().lower() == "flat" else parse(spec), **common}
    return tasks, names


def _cell(machine: str, terrain: str, spec: str, seeds: tuple[int, ...], runs: Mapping[str, Mapping[str, Any]],
          metrics: Sequence[str], stats: dict[str, Interval | None]) -> MachineTerrain:
    return MachineTerrain(machine=machine, terrain=terrain, spec=spec, seeds=seeds if random_terrain(spec) else (),
                          walks=tuple(runs), status=tuple(str(s["status"]) for s in runs.values()),
                          values={k: tuple(float(s[k]) for s in runs.values()) for k in metrics}, stats=stats)


def _walk_all(named: Mapping[str, Walker], tasks: Mapping[str, Mapping[str, Any]], walk_names: Mapping[str, list[str]],
              nproc: int, progress: Progress | None, share: float = 1.0) -> dict[tuple[str, str], dict[str, dict[str, Any]]]:
    """(machine, terrain) -> walk name -> summary: every machine takes the same tasks (so the
    same seeds), its walks shared by ``nproc`` processes."""
    summaries: dict[tuple[str, str], dict[str, dict[str, Any]]] = {}
    for i, (name, w) in enumerate(named.items()):
        done = run_tasks(w, tasks, workers=nproc, progress=progress, label=name, done0=share * i / len(named),
                         share=share / len(named))
        for key, wn in walk_names.items():
            summaries[(name, key)] = {n: dict(done[n].summary) for n in wn}
    return summaries


def _check_metrics(metrics: Sequence[str]) -> None:
    """Every compared key a number of the walk's summary."""
    from dataclasses import fields

    from ..walker.summary import WalkSummary

    numbers = [f.name for f in fields(WalkSummary) if f.type in ("float", "int")]
    if not metrics:
        raise ModelError("compare: give at least one figure to compare")
    for k in metrics:
        if k not in numbers:
            raise ModelError(f"compare: {k!r} is not a figure of a walk's summary (one of {', '.join(numbers)})")


def compare_machines(machines: Mapping[str, Walker] | Sequence[Walker], terrains: Sequence[str] = ("flat", "iso8608:C"),
                     *, seeds: int = DEFAULT_SEEDS, seed: int = 1, seconds: float = DEFAULT_SECONDS,
                     settle: float = 1.0, ground_preset: str | Ground = "hard_floor",
                     metrics: Sequence[str] = tuple(METRICS), level: float = LEVEL, workers: int | None = None,
                     sensitivity: bool = False, sensitivity_seeds: int = SENSITIVITY_SEEDS,
                     progress: Progress | None = None) -> ComparisonResult:
    """Walk every machine on every terrain (the random ones over ``seeds`` seeds from ``seed``,
    the same for every machine) and compare them.

    Parameters
    ----------
    machines : label -> machine, or machines labelled by their names (at least two)
    terrains : terrain specs (:func:`leglab.terrain.parse`); :func:`random_terrain` ones are
        walked once per seed, the others once
    seeds : seeds per random terrain (at least 2 if there is one: an interval needs 2)
    seconds : length of each walk (s): at least ``settle`` plus one crank turn at each motor's
        no-load speed, and at least twice ``settle``
    settle : the start-up left out of every figure (s)
    ground_preset : the ground's contact (a preset name or a :class:`Ground`), the same for all
    metrics : the summary keys compared (default :data:`METRICS`)
    workers : processes sharing each machine's walks (default ``min(2, os.cpu_count())``; the
        results are the same with 1)
    sensitivity : also compare at each end of the ground's uncertain contact (stiffness and
        friction, :func:`leglab.studies.main_job.sensitivity_range`), every machine on the first
        ``sensitivity_seeds`` seeds (at least 2 where a terrain is random, at most ``seeds``)
    progress : ``progress(description, done)``, ``done`` from 0 to 1

    Returns
    -------
    ComparisonResult
    """
    named = _labels(machines)
    keys = _terrain_keys(terrains)
    _check_seeds(terrains, seeds)
    _check_time(named, seconds, settle)
    _check_metrics(metrics)
    if sensitivity:
        _check_seeds(terrains, sensitivity_seeds)
        if sensitivity_seeds > seeds:
            raise ModelError(f"compare: sensitivity_seeds ({sensitivity_seeds}) must not exceed seeds ({seeds})")
    gnd = ground(ground_preset)
    nproc = default_workers() if workers is None else int(workers)
    seed_list = tuple(range(int(seed), int(seed) + int(seeds)))
    tasks, walk_names = _tasks(keys, seed_list, {"seconds": float(seconds), "settle": float(settle),
                                                 "ground_preset": gnd})
    share = 0.4 if sensitivity else 1.0
    summaries = _walk_all(named, tasks, walk_names, nproc, progress, share)
    paired = {t: random_terrain(s) for t, s in keys.items()}
    by_seed = {m: {t: list(summaries[(m, t)].values()) for t in keys} for m in named}
    stats, pairs = compare_summaries_by_seed(by_seed, paired, metrics=metrics, level=level)
    sens = None
    if sensitivity:
        common = {"seconds": float(seconds), "settle": float(settle)}
        sens = _sensitivity(named, keys, seed_list[:int(sensitivity_seeds)], common, gnd, pairs, nproc, progress,
                            metrics, level, share)
    cells = {(m, t): _cell(m, t, keys[t], seed_list, summaries[(m, t)], metrics, stats[(m, t)])
             for m in named for t in keys}
    if progress is not None:
        progress("done", 1.0)
    return ComparisonResult(machines=named, terrains=keys, seeds=seed_list, seconds=float(seconds), settle=float(settle),
                            ground=gnd.name, metrics=tuple(metrics), level=float(level), cells=cells, pairs=pairs,
                            summaries=summaries, sensitivity=sens)


def _sensitivity(named: Mapping[str, Walker], keys: Mapping[str, str], seeds: tuple[int, ...], common: Mapping[str, Any],
                 gnd: Ground, pairs: tuple[PairDifference, ...], nproc: int, progress: Progress | None,
                 metrics: Sequence[str], level: float, done0: float) -> CompareSensitivity:
    """The pairs at each varied ground (every machine's walks over ``seeds`` in one pool)."""
    grounds, fields = sensitivity_grounds(gnd)
    tasks: dict[str, dict[str, Any]] = {}
    names: dict[str, list[str]] = {}
    for lab, g in list(grounds.items())[1:]:
        base, names = _tasks(keys, seeds, {**common, "ground_preset": g})
        for m, w in named.items():
            tasks.update({f"{lab}/{m}/{n}": {**t, "walker": w} for n, t in base.items()})
    done = run_tasks(None, tasks, workers=nproc, progress=progress, label="sensitivity", done0=done0,
                     share=1.0 - done0)
    paired = {t: random_terrain(s) for t, s in keys.items()}
    out: dict[str, tuple[PairDifference, ...]] = {"default": pairs}
    for lab in list(grounds)[1:]:
        by_seed = {m: {t: [dict(done[f"{lab}/{m}/{n}"].summary) for n in names[t]] for t in keys} for m in named}
        out[lab] = compare_summaries_by_seed(by_seed, paired, metrics=metrics, level=level)[1]
    return CompareSensitivity(fields=fields, grounds={lab: g.name for lab, g in grounds.items()}, seeds=seeds, pairs=out)
