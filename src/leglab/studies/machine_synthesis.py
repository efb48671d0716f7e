"""Multi-fidelity synthesis of a walking machine: what ``leglab synth WALKER --objective ...`` runs.

The leg that every leg of the machine shares is varied within a box of its dimensions
(``vary``: the leg's parameter names, as the linkage synthesis names them). Two fidelities:

1. **Screen** (quasi-static, :func:`leglab.walker.quasistatic.walker_metrics`, batched): a
   design is rejected before any walk when its leg *locks* (does not turn a full revolution),
   the machine *cannot stand* (no resting pose within the tilt limit at some shaft angle) or it
   *tips* (its smallest quasi-static stability margin over a turn on flat ground is below zero,
   or below the ``stability_margin`` constraint). A Sobol set over the box is screened first
   (``screen`` designs, :mod:`scipy.stats.qmc`), and so is every design the search proposes.
2. **Walk** (MuJoCo): each survivor is walked on the training terrains (the spec ``terrain``
   made with seeds ``1 .. seeds``), one MuJoCo model per design, several designs and seeds at
   once over ``workers`` processes; the objectives and constraints are the walk summary's
   figures (:class:`~leglab.walker.summary.WalkSummary` keys) averaged over the seeds. Every
   design sees the same seeds, so two designs are compared on the same ground.

The search proposes designs: the project's differential evolution
(:func:`leglab.synthesis.search.differential_evolution`) for one objective, pymoo's NSGA-II
for several (the design chosen is the front's compromise: nearest the ideal point in the
front's own normalised objectives). ``budget`` is a hard cap on the designs walked.

The chosen design and the stock one are then walked on **held-out** seeds
(:data:`HELD_OUT_FROM` on, never used in the search), paired seed by seed: the difference
chosen - stock has a 95 % Student t interval (:func:`leglab.studies.stats.mean_interval`), and
the chosen design *beats* the stock on an objective when that difference is below zero by more
than its half-width. A design picked as the best of many on a few training seeds is favoured
by the seeds it was picked on; the held-out walks are what say whether it is better.

Everything is counted: designs screened (and why rejected), designs walked, walks, repeats
(a design proposed again is not walked again) and wall time per stage. All walking goes
through one function, :func:`walk_summaries`. Pure: no printing, no files.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._types import Array
from ..errors import ModelError
from ..linkage import assemble
from ..linkage.model import Linkage
from ..synthesis.search import compromise, non_dominated, sobol
from ..terrain import SEEDED_KINDS, parse, seeded
from ..walker import Walker
from ..walker.model import walker as build_walker
from ..walker.quasistatic import walker_fields
from .base import Progress, default_workers
from .stats import Interval, mean_interval

__all__ = ["MachineSynthesisResult", "ScreenCounts", "WalkCounts", "StageTimes", "machine_synthesis", "walk_summaries",
           "figure_key", "FIGURES_MINIMISED", "CONSTRAINT_FIGURES", "HELD_OUT_FROM", "WALKED", "LENGTH_STEP"]

FIGURES_MINIMISED = ("cost_of_transport", "energy_per_metre_J", "mean_electrical_power_W", "torque_rms_Nm",
                     "torque_band_peak_Nm", "torque_peak_Nm", "torque_p99_Nm", "body_heave_rms_m", "body_pitch_rms_rad",
                     "slip_fraction")
"""The walk summary's figures an objective may minimise (their :class:`~leglab.walker.summary.WalkSummary` keys)."""

CONSTRAINT_FIGURES = ("min_stability_margin_m", "mean_forward_speed_mps") + FIGURES_MINIMISED
"""The figures a constraint may bound (``(">=", x)`` or ``("<=", x)``, SI), mean over the seeds."""

_SHORT = {"stability_margin": "min_stability_margin_m", "mean_forward_speed": "mean_forward_speed_mps"}

HELD_OUT_FROM = 1001
"""The first held-out terrain seed; the training seeds are ``1 .. seeds`` (at most 1000), so
the two sets never meet."""

WALKED = ("ok", "tipping")
"""The walk statuses that count as walked (``tipping``: ran to the end, the margin went below
zero on the way; its margin says so); ``fell``, ``stalled`` or ``diverged`` is a failed walk and
makes the design infeasible."""

LENGTH_STEP = 1e-9
"""m: every design is rounded to this before it is screened or walked, so the design saved is
the one evaluated (the linkage synthesis rounds to the same step)."""

_TURN = 360  # shaft angles of the screen's turn


def figure_key(name: str, *, constraint: bool = False) -> str:
    """The summary key a name means: the key itself, or the key without its unit suffix
    (``torque_rms`` -> ``torque_rms_Nm``), ``stability_margin`` for ``min_stability_margin_m``."""
    known = CONSTRAINT_FIGURES if constraint else FIGURES_MINIMISED
    key = _SHORT.get(name, name)
    if key not in known:
        key = next((k for k in known if k.rsplit("_", 1)[0] == name and k.rsplit("_", 1)[1] in ("Nm", "m", "J", "W", "rad", "mps")),
                   name)
    if key not in known:
        what = "constraint" if constraint else "objective"
        raise ModelError(f"{what} {name!r}: not a walk figure{' one can bound' if constraint else ' to minimise'} "
                         f"(known: {', '.join(known)}; the unit suffix may be left out)")
    return key


@dataclass(frozen=True)
class ScreenCounts:
    """Designs the quasi-static screen saw (``screened`` = ``locks + cannot_stand + tips + passed``):
    the leg does not turn fully, the machine finds no resting pose, its quasi-static margin is
    below zero or the constraint, or it passed."""

    screened: int = 0
    locks: int = 0
    cannot_stand: int = 0
    tips: int = 0
    passed: int = 0

    def __add__(self, other: ScreenCounts) -> ScreenCounts:
        return ScreenCounts(*(a + b for a, b in zip(self.as_tuple(), other.as_tuple(), strict=True)))

    def as_tuple(self) -> tuple[int, int, int, int, int]:
        return self.screened, self.locks, self.cannot_stand, self.tips, self.passed


@dataclass(frozen=True)
class WalkCounts:
    """Dynamic evaluations: ``designs`` walked in the search (each on every training seed:
    ``walks`` = designs x seeds), ``failed_walks`` (fell, stalled, diverged), ``repeats`` (a
    design proposed again, answered from its first walks), ``reference_walks`` (the stock
    design on the training seeds) and ``held_out_walks`` (chosen and stock on the held-out seeds)."""

    designs: int
    walks: int
    failed_walks: int
    repeats: int
    reference_walks: int
    held_out_walks: int

    @property
    def total_walks(self) -> int:
        return self.walks + self.reference_walks + self.held_out_walks


@dataclass(frozen=True)
class StageTimes:
    """Wall time (s) of the screen (the Sobol set), the search (its proposals' screens and walks,
    the stock's training walks included), the held-out walks, and the whole."""

    screen_s: float
    search_s: float
    held_out_s: float
    total_s: float


@dataclass(frozen=True, eq=False)
class MachineSynthesisResult:
    """A machine synthesis (see the module docstring).

    ``start`` and ``machine`` the stock and chosen walkers, ``leg`` the chosen leg (its
    description says how it was made), ``names`` / ``x`` / ``x_start`` the varied dimensions
    ``(D,)`` (m) chosen and stock; ``objectives`` and ``constraints`` (summary key -> (op, SI
    value)); ``training`` / ``stock_training`` / ``held_out`` / ``stock_held_out``: summary
    key -> :class:`~leglab.studies.stats.Interval` over the seeds; ``difference`` (held out) and
    ``training_difference``: chosen - stock paired by seed; ``beats``: objective -> the held-out
    difference is below zero by more than its half-width; ``met``: constraint -> held by the
    chosen design's held-out mean; ``feasible``: the chosen design met every constraint and
    every training walk; ``designs`` ``(M, D)`` and ``scores`` ``(M, K)`` (training means of
    the objectives), ``feasible_mask`` ``(M,)``: every design walked; ``pareto``: the indices
    of the feasible front (several objectives) or None.
    """

    start: Walker
    machine: Walker
    leg: Linkage
    names: tuple[str, ...]
    x: Array
    x_start: Array
    objectives: tuple[str, ...]
    constraints: dict[str, tuple[str, float]]
    terrain: str
    method: str
    seconds: float
    training_seeds: tuple[int, ...]
    held_out_seeds: tuple[int, ...]
    training: dict[str, Interval]
    stock_training: dict[str, Interval]
    held_out: dict[str, Interval]
    stock_held_out: dict[str, Interval]
    difference: dict[str, Interval]
    training_difference: dict[str, Interval]
    beats: dict[str, bool]
    met: dict[str, bool]
    feasible: bool
    is_stock: bool
    screen: ScreenCounts
    search_screen: ScreenCounts
    walks: WalkCounts
    times: StageTimes
    designs: Array
    scores: Array
    feasible_mask: NDArray[np.bool_]
    pareto: tuple[int, ...] | None = None
    held_out_failures: dict[str, int] = field(default_factory=dict)


# ---------------------------------------------------------------------------------------------
# the one place that walks


@dataclass(frozen=True, eq=False)
class WalkJob:
    """One walk: ``machine`` on ``terrain`` made with ``seed`` for ``seconds`` (``settle`` left out)."""

    machine: Walker
    terrain: str
    seed: int
    seconds: float
    settle: float


def _walk_job(job: WalkJob) -> dict[str, Any]:
    """One walk's summary (a plain dict), in this process or a worker."""
    from ..walker.simulate import simulate

    r = simulate(job.machine, terrain=parse(job.terrain, seed=job.seed), seconds=job.seconds, settle=job.settle)
    return dict(r.summary_typed.to_dict())


def walk_summaries(jobs: Sequence[WalkJob], pool: Any = None) -> list[dict[str, Any]]:
    """The summaries of ``jobs``, in order: every walk of a machine synthesis goes through here
    (one MuJoCo model per job; ``pool`` an executor whose ``map`` runs them several at once,
    None: one after the other here). The one place to switch how walks are run."""
    if pool is None or len(jobs) < 2:
        return [_walk_job(j) for j in jobs]
    return list(pool.map(_walk_job, jobs))


class _Pool:
    """``workers`` spawned processes for the walks (None inside for one worker, or where a fresh
    process cannot import the caller's main module); closed on leaving."""

    def __init__(self, workers: int) -> None:
        from .base import main_importable

        self.workers, self.pool = workers, None
        if workers > 1 and main_importable():
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            self.pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))

    def __enter__(self) -> Any:
        return self.pool

    def __exit__(self, *exc: Any) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)


# ---------------------------------------------------------------------------------------------
# the problem


@dataclass(frozen=True, eq=False)
class _Problem:
    start: Walker
    leg: Linkage
    idx: tuple[int, ...]
    lo: Array
    hi: Array
    objectives: tuple[str, ...]
    constraints: dict[str, tuple[str, float]]
    terrain: str
    seeds: tuple[int, ...]
    seconds: float
    settle: float

    def x_of(self, U: Array) -> Array:
        """Designs (B, D) in m from the unit cube, rounded to :data:`LENGTH_STEP`."""
        x = self.lo + np.clip(U, 0.0, 1.0) * (self.hi - self.lo)
        return np.clip(np.round(x / LENGTH_STEP) * LENGTH_STEP, self.lo, self.hi)

    def params(self, x: Array) -> Array:
        P = np.broadcast_to(self.leg.params, x.shape[:-1] + self.leg.params.shape).copy()
        P[..., list(self.idx)] = x
        return P

    def machine(self, x: Array) -> Walker:
        """The walker with the leg design ``x`` (D,) on every leg (its walking direction derived again)."""
        link = self.leg.with_params(self.params(np.asarray(x, float)))
        w = self.start
        legs = [replace(lg, linkage=link) for lg in w.legs]
        return build_walker(w.name, legs, w.chassis, motor=w.motor, foot_radius=w.foot_radius, gravity=w.gravity,
                            description=w.description, source=w.source, foot_material=w.foot_material)

    @property
    def qs_margin(self) -> float:
        op_v = self.constraints.get("min_stability_margin_m")
        return max(0.0, op_v[1]) if op_v is not None and op_v[0] == ">=" else 0.0


def screen(pb: _Problem, x: Array) -> tuple[NDArray[np.bool_], Array, ScreenCounts]:
    """Quasi-static screen of designs ``x`` (B, D): which pass, a shortfall per design (0 where
    it passes; larger is worse: locks > cannot stand > tips by the margin missing, m) and the counts."""
    P = pb.params(x)
    th = np.linspace(0.0, 2 * np.pi, _TURN, endpoint=False)
    turns: NDArray[np.bool_] = np.asarray(np.asarray(assemble(pb.leg, th, params=P).ok, bool).all(axis=-1), bool)
    wf = walker_fields(pb.start, P, turns, samples=_TURN)
    stands = turns & np.isfinite(wf["stability_margin"])
    margin = np.where(stands, wf["stability_margin"], -np.inf)
    ok_turn = np.asarray(wf["walker_ok"], bool)  # stable over the whole turn (margin >= 0 at every angle)
    passed = stands & ok_turn & (margin >= pb.qs_margin)
    locks, cannot = ~turns, turns & ~stands
    tips = stands & ~passed
    short = np.where(locks, 3.0, np.where(cannot, 2.0, np.where(tips, 1.0 + np.minimum(pb.qs_margin - margin, 1.0), 0.0)))
    counts = ScreenCounts(len(x), int(locks.sum()), int(cannot.sum()), int(tips.sum()), int(passed.sum()))
    return passed, short, counts


@dataclass
class _Archive:
    """Every design walked in the search (its training summaries' means), and the counts."""

    pb: _Problem
    budget: int
    pool: Any
    progress: Progress | None
    rows: dict[tuple[float, ...], list[dict[str, Any]]] = field(default_factory=dict)
    order: list[tuple[float, ...]] = field(default_factory=list)
    screen: ScreenCounts = field(default_factory=ScreenCounts)
    walked: int = 0
    walks: int = 0
    failed: int = 0
    repeats: int = 0

    @property
    def remaining(self) -> int:
        return self.budget - self.walked

    def known(self, x: Array, summaries: list[dict[str, Any]]) -> None:
        """The stock design's reference walks, so that the search does not walk it again (not counted as walked)."""
        key = tuple(self.pb.x_of(((x - self.pb.lo) / (self.pb.hi - self.pb.lo))[None, :])[0].tolist())
        self.rows[key] = summaries
        self.order.append(key)

    def walk(self, X: Array) -> list[list[dict[str, Any]]]:
        """The training walks' summaries of designs ``X`` (B, D), one list per design in seed order."""
        jobs = [WalkJob(self.pb.machine(x), self.pb.terrain, s, self.pb.seconds, self.pb.settle) for x in X for s in self.pb.seeds]
        sums = walk_summaries(jobs, self.pool)
        n = len(self.pb.seeds)
        return [sums[i * n:(i + 1) * n] for i in range(len(X))]

    def evaluate(self, U: Array) -> tuple[Array, Array, NDArray[np.bool_]]:
        """Designs ``U`` (B, D) in the unit cube: screened, the survivors walked while the budget
        lasts. Returns the objectives' training means (B, K) (NaN where not walked), the
        constraint violations (B, C + 1) (<= 0 where met; the last column the screen's and the
        walks' failures) and which were walked (or were walked before)."""
        x = self.pb.x_of(np.atleast_2d(U))
        passed, short, counts = screen(self.pb, x)
        self.screen = self.screen + counts
        K, C = len(self.pb.objectives), len(self.pb.constraints)
        F = np.full((len(x), K), np.nan)
        G = np.zeros((len(x), C + 1))
        G[:, -1] = short
        walked = np.zeros(len(x), bool)
        fresh: list[int] = []
        pending: set[tuple[float, ...]] = set()
        for j in np.flatnonzero(passed).tolist():
            key = tuple(x[j].tolist())
            if key in self.rows or key in pending:
                self.repeats += 1
            elif len(fresh) < self.remaining:
                fresh.append(j)
                pending.add(key)
        if fresh:
            for i, got in zip(fresh, self.walk(x[fresh]), strict=True):
                key = tuple(x[i].tolist())
                self.rows[key] = got
                self.order.append(key)
                self.walked += 1
                self.walks += len(got)
                self.failed += _means(got, self.pb)[1]
            if self.progress is not None:
                self.progress(f"{self.pb.start.name}: {self.walked} of {self.budget} designs walked",
                              min(self.walked / max(self.budget, 1), 1.0))
        for k in np.flatnonzero(passed).tolist():
            seen = self.rows.get(tuple(x[k].tolist()))
            if seen is not None:
                F[k], G[k] = _row(_means(seen, self.pb), self.pb)
                walked[k] = True
        return F, G, walked


def _means(summaries: Sequence[Mapping[str, Any]], pb: _Problem) -> tuple[dict[str, float], int]:
    """The mean of every objective and constraint figure over the walks that walked, and the
    number that failed (any failure, or a figure not finite, makes the design infeasible)."""
    keys = pb.objectives + tuple(k for k in pb.constraints if k not in pb.objectives)
    good = [s for s in summaries if s["status"] in WALKED and all(math.isfinite(float(s[k])) for k in keys)]
    means = {k: (float(np.mean([float(s[k]) for s in good])) if good else float("nan")) for k in keys}
    return means, len(summaries) - len(good)


def _row(got: tuple[dict[str, float], int], pb: _Problem) -> tuple[Array, Array]:
    """Objectives (K,) and constraint violations (C + 1,) of a walked design (relative to each bound)."""
    means, failed = got
    F = np.array([means[k] for k in pb.objectives])
    G = []
    for k, (op, v) in pb.constraints.items():
        scale = max(abs(v), 1e-3 if k == "min_stability_margin_m" else 1e-9)
        d = (v - means[k]) if op == ">=" else (means[k] - v)
        G.append(d / scale if math.isfinite(means[k]) else 1e3)
    G.append(float(failed))
    return F, np.array(G)


def _score(F: Array, G: Array) -> Array:
    """One ranking value for differential evolution: feasible designs by their objective, then
    those whose walks broke a constraint (by how much), then failed walks, then screened out."""
    viol = np.sum(np.maximum(G[:, :-1], 0.0), axis=-1)
    f = np.nan_to_num(F[:, 0], nan=0.0)
    fail = G[:, -1]
    walked = np.isfinite(F[:, 0])
    out = np.where(viol > 0, 1e3 + np.minimum(viol, 1e3), f)
    out = np.where(walked & (fail > 0), 1e6 + fail, out)
    return np.where(~walked, 1e8 * (1.0 + fail), out)


# ---------------------------------------------------------------------------------------------
# the searches


def _search_de(ar: _Archive, D: int, rng: np.random.Generator, u0: Array | None, qs_cap: int, pop: int) -> str:
    from ..synthesis.search import Budget, BudgetSpent, differential_evolution

    def f(U: Array) -> Array:
        if ar.remaining <= 0:
            raise BudgetSpent
        F, G, _ = ar.evaluate(U)
        return _score(F, G)

    bud = Budget(f, qs_cap)
    differential_evolution(bud, D, rng=rng, pop=pop, x0=u0, stall=10 ** 6)
    return "budget spent" if ar.remaining <= 0 else f"screen cap of {qs_cap} proposals spent"


def _search_nsga2(ar: _Archive, D: int, seed: int, initial: Array, qs_cap: int, pop: int) -> str:
    from .._extras import missing, require

    require("synth", "NSGA-II search")
    try:
        from pymoo.algorithms.moo.nsga2 import NSGA2
        from pymoo.core.evaluator import Evaluator
        from pymoo.core.problem import Problem
        from pymoo.problems.static import StaticProblem
    except ImportError as exc:
        raise missing("synth", "NSGA-II search", exc) from None

    K, C = len(ar.pb.objectives), len(ar.pb.constraints) + 1
    problem = Problem(n_var=D, n_obj=K, n_ieq_constr=C, xl=0.0, xu=1.0)
    algo = NSGA2(pop_size=pop, sampling=initial if len(initial) >= pop else _fill(initial, pop, D, seed))
    algo.setup(problem, termination=("n_gen", 10 ** 6), seed=seed, verbose=False)
    proposed = 0
    while ar.remaining > 0 and proposed < qs_cap:
        pop_ = algo.ask()
        U = np.asarray(pop_.get("X"), float)
        proposed += len(U)
        F, G, walked = ar.evaluate(U)
        F = np.where(np.isfinite(F), F, 1e9)
        G = np.where(walked[:, None] | (np.arange(G.shape[1]) == G.shape[1] - 1), G, 1e9)
        Evaluator().eval(StaticProblem(problem, F=F, G=G), pop_)
        algo.tell(infills=pop_)
    return "budget spent" if ar.remaining <= 0 else f"screen cap of {qs_cap} proposals spent"


def _fill(initial: Array, pop: int, D: int, seed: int) -> Array:
    """``initial`` topped up to ``pop`` rows with uniform draws (they are screened like any)."""
    rng = np.random.default_rng(seed)
    return np.vstack([initial, rng.random((pop - len(initial), D))])


def _choose(F: Array, G: Array) -> tuple[int, tuple[int, ...] | None]:
    """The chosen design's row among the walked ones, and the feasible front for several
    objectives: the lowest objective (one), the front's compromise (several); with no feasible
    design, the least violating one."""
    viol = np.sum(np.maximum(G[:, :-1], 0.0), axis=-1) + 1e3 * G[:, -1]
    feas = np.flatnonzero(viol <= 0)
    if feas.size == 0:
        return int(np.argmin(viol)), None
    if F.shape[1] == 1:
        return int(feas[np.argmin(F[feas, 0])]), None
    front = feas[non_dominated(F[feas])]
    return int(front[compromise(F[front])]), tuple(int(i) for i in front)


# ---------------------------------------------------------------------------------------------
# the study


def _check_vary(walker: Walker, vary: Mapping[str, tuple[float, float]]) -> tuple[tuple[int, ...], Array, Array]:
    """The varied dimensions' indices in the shared leg and their bounds (m), or a one-line error."""
    from ..synthesis.search import bounds

    leg = walker.legs[0].linkage
    if any(lg.linkage is not leg for lg in walker.legs):
        raise ModelError(f"{walker.name}: machine synthesis varies the one leg design that every leg shares")
    if not vary:
        raise ModelError("vary: give at least one of the leg's dimensions with bounds, e.g. {'BC': (0.040, 0.043)} "
                         f"(the leg's dimensions: {', '.join(leg.parameter_names)})")
    idx = tuple(leg.param_index(k) for k in vary)
    lo, hi = np.array([bounds(k, b) for k, b in vary.items()]).T
    return idx, lo, hi


def _check_figures(objectives: Sequence[str], constraints: Mapping[str, tuple[str, float]] | None,
                   ) -> tuple[tuple[str, ...], dict[str, tuple[str, float]]]:
    """The objectives' and constraints' summary keys (constraints with their bound), or a one-line error."""
    objs = tuple(dict.fromkeys(figure_key(o) for o in objectives))
    if not objs:
        raise ModelError(f"objectives: give at least one (of {', '.join(FIGURES_MINIMISED)})")
    cons: dict[str, tuple[str, float]] = {}
    for k, want in (constraints or {}).items():
        key = figure_key(k, constraint=True)
        ok = isinstance(want, tuple) and len(want) == 2 and want[0] in ("<=", ">=")
        if not (ok and math.isfinite(float(want[1]))):
            raise ModelError(f"constraint {k}: expected ('>=', value) or ('<=', value) in SI units, got {want!r}")
        cons[key] = (want[0], float(want[1]))
    return objs, cons


def _check_method(method: str | None, n_objectives: int) -> str:
    """The search method (by default de for one objective, nsga2 for several), or a one-line error."""
    method = method or ("de" if n_objectives == 1 else "nsga2")
    if method not in ("de", "nsga2"):
        raise ModelError(f"method: expected 'de' or 'nsga2', got {method!r}")
    if method == "de" and n_objectives > 1:
        raise ModelError("method de minimises one objective; several objectives take nsga2 (a Pareto front)")
    return method


def _check_walk(seconds: float, settle: float) -> None:
    """A walk longer than its settling time, or a one-line error."""
    if not (math.isfinite(seconds) and math.isfinite(settle) and 0 <= settle < seconds):
        raise ModelError(f"seconds: a walk must last longer than its settling time ({settle} s), got {seconds}")


def _check_run(seeds: int, held_out: int | None, budget: int) -> None:
    """The seeds and the budget checked (one-line errors)."""
    if int(seeds) != seeds or not 1 <= seeds < HELD_OUT_FROM:
        raise ModelError(f"seeds: expected a whole number of training seeds from 1 to {HELD_OUT_FROM - 1}, got {seeds}")
    if held_out is not None and (int(held_out) != held_out or held_out < 2):
        raise ModelError(f"held_out: expected at least 2 held-out seeds (an interval needs two), got {held_out}")
    if int(budget) != budget or budget < 1:
        raise ModelError(f"budget: expected at least one design to walk, got {budget}")


def machine_synthesis(
    walker: Walker,
    *,
    vary: Mapping[str, tuple[float, float]],
    objectives: Sequence[str] = ("cost_of_transport",),
    constraints: Mapping[str, tuple[str, float]] | None = None,
    terrain: str = "iso8608:C",
    seeds: int = 8,
    held_out: int | None = None,
    budget: int = 32,
    seconds: float = 4.0,
    settle: float = 1.0,
    screen_size: int = 1024,
    method: str | None = None,
    seed: int = 0,
    workers: int | None = None,
    progress: Progress | None = None,
) -> MachineSynthesisResult:
    """Synthesise the shared leg of ``walker`` for walk figures on ``terrain`` (see the module docstring).

    Parameters
    ----------
    vary : the leg's parameter names (``walker.legs[0].linkage.parameter_names``) -> (low, high), m
    objectives : summary figures to minimise (:data:`FIGURES_MINIMISED`; ``torque_rms`` for
        ``torque_rms_Nm``): one takes differential evolution, several NSGA-II
    constraints : figure -> (">=" or "<=", SI value), means over the training seeds
        (:data:`CONSTRAINT_FIGURES`); ``stability_margin`` (``min_stability_margin_m``) also
        screens: a design whose quasi-static margin is below it is not walked
    terrain : a terrain spec (:func:`leglab.terrain.parse`); training seeds ``1 .. seeds``,
        held-out seeds :data:`HELD_OUT_FROM` ``.. + held_out - 1`` (default as many as ``seeds``, at least 2)
    budget : designs walked in the search, a hard cap (the stock's reference walks and the
        held-out walks are counted apart)
    seconds, settle : each walk's length and the start-up left out of its figures (s)
    screen_size : designs of the Sobol screen over the box
    method : "de" or "nsga2" (default by the number of objectives)
    seed : the Sobol set's and the search's random seed
    workers : processes walking at once (default two, or one on one core)
    progress : ``progress(description, done)``

    Returns
    -------
    MachineSynthesisResult
    """
    t0 = time.perf_counter()
    idx, lo, hi = _check_vary(walker, vary)
    objs, cons = _check_figures(objectives, constraints)
    _check_run(seeds, held_out, budget)
    _check_walk(seconds, settle)
    method = _check_method(method, len(objs))
    leg = walker.legs[0].linkage
    parse(terrain, seed=1)  # a bad spec fails before any work
    if not seeded(terrain):
        raise ModelError(f"machine synthesis: terrain {terrain!r} has no random part, so every seed is the same ground and "
                         "there is no held-out ground to judge the chosen design on; give a random terrain "
                         f"({', '.join(SEEDED_KINDS)}), or use `leglab walk` to compare designs on it")
    pb = _Problem(walker, leg, idx, lo, hi, objs, cons, terrain, tuple(range(1, int(seeds) + 1)), float(seconds),
                  float(settle))
    D = len(idx)
    x0 = leg.params[list(idx)]
    inside = bool(np.all((x0 >= lo) & (x0 <= hi)))
    u0 = np.clip((x0 - lo) / (hi - lo), 0.0, 1.0)
    U = sobol(int(screen_size), D, seed)
    passed, _, screen0 = screen(pb, pb.x_of(U))
    t1 = time.perf_counter()
    if not passed.any():
        raise ModelError(f"vary: none of the {screen0.screened} designs screened over the box can walk ({screen0.locks} lock, "
                         f"{screen0.cannot_stand} cannot stand, {screen0.tips} tip); widen or move the bounds")
    workers = default_workers() if workers is None else max(1, int(workers))
    pop = int(max(4, min(20, budget // 3)))
    with _Pool(workers) as pool:
        ar = _Archive(pb, int(budget), pool, progress)
        stock_train = walk_summaries([WalkJob(walker, terrain, s, pb.seconds, pb.settle) for s in pb.seeds], pool)
        if inside:
            ar.known(x0, stock_train)
        qs_cap = max(50 * int(budget), 2000)
        if method == "de":
            _search_de(ar, D, np.random.default_rng(seed), u0 if inside else None, qs_cap, pop)
        else:
            initial = U[passed][:pop]
            if inside:
                initial = np.vstack([u0[None, :], initial])[:pop]
            _search_nsga2(ar, D, seed, initial, qs_cap, pop)
        t2 = time.perf_counter()
        if not ar.order:
            raise ModelError(f"no design the search proposed passed the screen ({ar.screen.screened} screened: "
                             f"{ar.screen.locks} lock, {ar.screen.cannot_stand} cannot stand, {ar.screen.tips} tip)")
        res = _held_out(pb, ar, walker, stock_train, seeds if held_out is None else held_out, pool, progress)
    t3 = time.perf_counter()
    times = StageTimes(screen_s=t1 - t0, search_s=t2 - t1, held_out_s=t3 - t2, total_s=t3 - t0)
    return replace(res, x_start=x0, method=method, times=times, screen=screen0)


def _intervals(summaries: Sequence[Mapping[str, Any]], keys: Sequence[str]) -> dict[str, Interval]:
    out = {}
    for k in keys:
        v = [float(s[k]) for s in summaries if s["status"] in WALKED and math.isfinite(float(s[k]))]
        if v:
            out[k] = mean_interval(v)
    return out


def _paired(a: Sequence[Mapping[str, Any]], b: Sequence[Mapping[str, Any]], keys: Sequence[str]) -> dict[str, Interval]:
    """``a - b`` seed by seed over the seeds where both walked and the figure is finite."""
    out = {}
    for k in keys:
        d = [float(s[k]) - float(t[k]) for s, t in zip(a, b, strict=True)
             if s["status"] in WALKED and t["status"] in WALKED and math.isfinite(float(s[k])) and math.isfinite(float(t[k]))]
        if d:
            out[k] = mean_interval(d)
    return out


def _feasible(g: Array) -> bool:
    """A walked design's violations ``g`` (C + 1,): every constraint held, no walk failed."""
    return bool(np.sum(np.maximum(g[:-1], 0.0)) <= 0 and g[-1] == 0)


def _verdicts(pb: _Problem, ho: dict[str, Interval], diff: dict[str, Interval]) -> tuple[dict[str, bool], dict[str, bool]]:
    """Each constraint met by the chosen design's held-out mean; each objective beaten: the
    paired held-out difference below zero by more than its half-width."""
    met = {}
    for k, (op, v) in pb.constraints.items():
        m = ho[k].mean if k in ho else float("nan")
        met[k] = bool(m >= v) if op == ">=" else bool(m <= v)
    beats = {}
    for k in pb.objectives:
        d = diff.get(k)
        beats[k] = d is not None and math.isfinite(d.half_width) and d.mean < -d.half_width
    return met, beats


def _named(pb: _Problem, chosen: Walker) -> tuple[Linkage, Walker]:
    """The chosen leg named and described (what it was synthesised for), and its machine."""
    leg = pb.leg
    spelled = ", ".join(pb.objectives) + "".join(f", {k}{op}{v:g}" for k, (op, v) in pb.constraints.items())
    before = f"{leg.description}; " if leg.description else ""
    link = replace(chosen.legs[0].linkage, name=f"{leg.name}_synth",
                   description=f"{before}synthesised by leglab as the leg of {pb.start.name} for {spelled} on "
                   f"{pb.terrain} (training seeds 1-{len(pb.seeds)}, {pb.seconds:g} s walks)")
    machine = replace(chosen, name=f"{pb.start.name}_synth", legs=tuple(replace(lg, linkage=link) for lg in chosen.legs))
    return link, machine


def _walked(ar: _Archive) -> tuple[Array, Array, Array]:
    """Every design walked (M, D), its objectives' training means (M, K) and violations (M, C + 1)."""
    rows = [_row(_means(ar.rows[k], ar.pb), ar.pb) for k in ar.order]
    return np.array(ar.order), np.array([r[0] for r in rows]), np.array([r[1] for r in rows])


def _failures(summaries: Sequence[Mapping[str, Any]]) -> int:
    """The walks that fell, stalled or diverged."""
    return sum(s["status"] not in WALKED for s in summaries)


def _held_out(pb: _Problem, ar: _Archive, stock: Walker, stock_train: list[dict[str, Any]], n_held: int, pool: Any,
              progress: Progress | None) -> MachineSynthesisResult:
    """The chosen design (and the stock) on the held-out seeds, paired; the result but its
    method, times and Sobol screen counts (the caller's)."""
    X, F, G = _walked(ar)
    best, front = _choose(F, G)
    x, x0 = X[best], pb.leg.params[list(pb.idx)]
    chosen = pb.machine(x)
    held = tuple(range(HELD_OUT_FROM, HELD_OUT_FROM + max(2, int(n_held))))
    if progress is not None:
        progress(f"{pb.start.name}: the chosen design and the stock on {len(held)} held-out seeds", 1.0)
    jobs = [WalkJob(m, pb.terrain, s, pb.seconds, pb.settle) for m in (chosen, stock) for s in held]
    got = walk_summaries(jobs, pool)
    mine, theirs = got[:len(held)], got[len(held):]
    keys = pb.objectives + tuple(k for k in pb.constraints if k not in pb.objectives)
    train_mine = ar.rows[ar.order[best]]
    ho, diff = _intervals(mine, keys), _paired(mine, theirs, keys)
    met, beats = _verdicts(pb, ho, diff)
    link, machine = _named(pb, chosen)
    counts = WalkCounts(designs=ar.walked, walks=ar.walks, failed_walks=ar.failed, repeats=ar.repeats,
                        reference_walks=len(stock_train), held_out_walks=len(jobs))
    fails = {"chosen": _failures(mine), "stock": _failures(theirs)}
    return MachineSynthesisResult(
        start=stock, machine=machine, leg=link, names=tuple(pb.leg.parameter_names[i] for i in pb.idx), x=x, x_start=x0,
        objectives=pb.objectives, constraints=dict(pb.constraints), terrain=pb.terrain, method="", seconds=pb.seconds,
        training_seeds=pb.seeds, held_out_seeds=held, training=_intervals(train_mine, keys),
        stock_training=_intervals(stock_train, keys), held_out=ho, stock_held_out=_intervals(theirs, keys),
        difference=diff, training_difference=_paired(train_mine, stock_train, keys), beats=beats, met=met,
        feasible=_feasible(G[best]), is_stock=bool(np.allclose(x, x0, rtol=0.0, atol=LENGTH_STEP)),
        screen=ScreenCounts(), search_screen=ar.screen, walks=counts, times=StageTimes(0.0, 0.0, 0.0, 0.0), designs=X,
        scores=F, feasible_mask=np.apply_along_axis(_feasible, 1, G).astype(bool), pareto=front, held_out_failures=fails)
