"""Path generation as the literature poses it: the foot passes ordered target points within
one crank turn, optionally at prescribed crank angles (timing).

Error (the literature's): the sum of squared distances between each target and the foot at
its matched crank angle. Without timing the matching is cyclic and monotone (the targets in
order, within one turn, in the crank's sense of rotation or either): a dynamic programme over
the sampled cycle, refined by a parabola per point, and in the local stage the matched angles
become variables of a least-squares problem with the design.

The objective is scale-free: the error is divided by the targets' spread (the mean squared
distance from their centroid) and mapped to [0, 1); a design that cannot assemble over the
whole turn scores 1 + its worst relative circle deficit over the cycle (how far the dyad is
from closing, as a fraction of its two bars), so every infeasible design ranks behind every
feasible one and nearer to assembling ranks better, whatever the units. Dyads driven by the
crank and a ground point are judged in closed form (:mod:`leglab.linkage.locks`), so no lock
window slips between samples.

Design variables: any of ``model.parameter_names``, and ``phase`` (the crank phase, rad),
``rotation`` (the whole mechanism about the crank pivot, rad), ``shift_x`` / ``shift_y`` (the
whole mechanism, m). The model stays frozen; the result is a new linkage.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._types import Array
from ..errors import ConvergenceError, ModelError
from ..linkage.locks import find_locks
from ..linkage.model import Linkage, StepKind
from .result import SynthesisResult
from .search import Budget, BudgetSpent, bounds, differential_evolution, least_squares_stage

__all__ = ["PathProblem", "path_problem", "evaluate", "synthesize_path", "FRAME_VARIABLES"]

FRAME_VARIABLES = ("phase", "rotation", "shift_x", "shift_y")
TWO_PI = 2.0 * np.pi


@dataclass(frozen=True, eq=False)
class PathProblem:
    """A path-generation problem: targets ``(K, 2)`` (m), optional ``timing`` ``(K,)`` (crank
    angles, rad), the design variables ``names`` with bounds ``lo``/``hi`` (SI), the crank's
    ``sense`` for untimed order (+1 counter-clockwise, -1 clockwise, 0 either) and the cycle
    ``samples``."""

    model: Linkage
    targets: Array
    timing: Array | None
    names: tuple[str, ...]
    lo: Array
    hi: Array
    samples: int = 360
    sense: int = 0
    spread2: float = 1.0
    index: tuple[int, ...] = field(default=())

    @property
    def dim(self) -> int:
        return len(self.names)

    @property
    def logscale(self) -> NDArray[np.bool_]:
        """Lengths (positive bounds) are searched on a log scale: a link's ratio to its bounds
        matters, not its difference, so a wide range ([0.005, 50]) is explored evenly per decade."""
        return np.array([k >= 0 and "." not in n for n, k in zip(self.names, self.index, strict=True)], bool) & (self.lo > 0)

    def x_of(self, U: Array) -> Array:
        U = np.clip(U, 0.0, 1.0)
        lin = self.lo + U * (self.hi - self.lo)
        with np.errstate(divide="ignore", invalid="ignore"):
            log = self.lo * (self.hi / self.lo) ** U
        return np.where(self.logscale, log, lin)

    def u_of(self, X: Array) -> Array:
        X = np.asarray(X, float)
        lin = (X - self.lo) / (self.hi - self.lo)
        with np.errstate(divide="ignore", invalid="ignore"):
            log = np.log(X / self.lo) / np.log(self.hi / self.lo)
        return np.where(self.logscale, log, lin)

    def designs(self, X: Array) -> tuple[Array, Array, Array, Array]:
        """Parameter vectors ``(B, P)``, phase ``(B,)``, rotation ``(B,)``, shift ``(B, 2)``."""
        X = np.atleast_2d(X)
        B = len(X)
        P = np.broadcast_to(self.model.params, (B, self.model.params.size)).copy()
        phase = np.full(B, self.model.phase)
        rot = np.zeros(B)
        shift = np.zeros((B, 2))
        for j, (n, k) in enumerate(zip(self.names, self.index, strict=True)):
            if k >= 0:
                P[:, k] = X[:, j]
            elif n == "phase":
                phase = X[:, j].copy()
            elif n == "rotation":
                rot = X[:, j].copy()
            else:
                shift[:, 0 if n == "shift_x" else 1] = X[:, j]
        return P, phase, rot, shift

    def linkage(self, x: Array, *, name: str | None = None) -> Linkage:
        """The design ``x`` as a linkage of its own (rotation and shift folded into the ground
        points and the crank phase)."""
        P, phase, rot, shift = (a[0] for a in self.designs(np.asarray(x, float)[None, :]))
        m = self.model
        o = m.parameter_names.index(f"{m.names[m.crank.refs[0]]}.x")
        O = np.array([P[o], P[o + 1]])
        c, s = np.cos(rot), np.sin(rot)
        for g in m.ground:
            k = m.parameter_names.index(f"{m.names[g]}.x")
            d = np.array([P[k], P[k + 1]]) - O
            P[k], P[k + 1] = O[0] + c * d[0] - s * d[1] + shift[0], O[1] + s * d[0] + c * d[1] + shift[1]
        out = replace(m.with_params(P), phase=float((phase + rot + np.pi) % TWO_PI - np.pi))
        return replace(out, name=name or f"{m.name}_path")


def _dyad_refs(model: Linkage) -> list[int]:
    return [k for k, s in enumerate(model.steps) if s.kind in (StepKind.DYAD, StepKind.SLIDER)]


def chain(model: Linkage, P: Array, ang: Array) -> tuple[list[Array], Array, Array]:
    """Positions of every point ``(B, M, 2)`` at crank directions ``ang`` ``(B, M)`` (rad, the
    phase included), continued through dyads that cannot close (placed on the line of their
    centres), the worst relative circle deficit ``(B, M)`` and which step it is in ``(B, M)``."""
    B, M = ang.shape
    pos: list[Array] = [np.empty(0)] * len(model.names)
    for g in model.ground:
        k = model.parameter_names.index(f"{model.names[g]}.x")
        pos[g] = np.broadcast_to(np.stack([P[:, k], P[:, k + 1]], axis=-1)[:, None, :], (B, M, 2))
    worst = np.zeros((B, M))
    which = np.full((B, M), -1)
    for n, s in enumerate(model.steps):
        prm = [P[:, k][:, None] for k in s.params]
        if s.kind is StepKind.CRANK:
            pos[s.point] = pos[s.refs[0]] + prm[0][..., None] * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
            continue
        if s.kind is StepKind.DYAD:
            P1, P2 = pos[s.refs[0]], pos[s.refs[1]]
            r1, r2 = prm
            d = P2 - P1
            L2 = np.maximum(d[..., 0] ** 2 + d[..., 1] ** 2, 1e-300)
            L = np.sqrt(L2)
            deficit = np.maximum(np.maximum(L - (r1 + r2), np.abs(r1 - r2) - L), 0.0) / (r1 + r2)
            a = (r1 * r1 - r2 * r2 + L2) / (2.0 * L2)
            h = np.sqrt(np.maximum(r1 * r1 / L2 - a * a, 0.0))
            x = P1[..., 0] + a * d[..., 0] - s.sign * h * d[..., 1]
            y = P1[..., 1] + a * d[..., 1] + s.sign * h * d[..., 0]
            pos[s.point] = np.stack([x, y], axis=-1)
        elif s.kind is StepKind.SLIDER:
            A, L1, L2p = (pos[i] for i in s.refs)
            r = prm[0]
            e = L2p - L1
            u = e / np.maximum(np.linalg.norm(e, axis=-1, keepdims=True), 1e-300)
            w = L1 - A
            b = np.einsum("...i,...i->...", u, w)
            c = np.einsum("...i,...i->...", w, w) - r * r
            disc = b * b - c
            dist = np.sqrt(np.maximum(np.einsum("...i,...i->...", w, w) - b * b, 0.0))
            deficit = np.maximum(dist - r, 0.0) / r
            t = -b + s.sign * np.sqrt(np.maximum(disc, 0.0))
            pos[s.point] = L1 + t[..., None] * u
        else:
            A, C = pos[s.refs[0]], pos[s.refs[1]]
            e = C - A
            e = e / np.maximum(np.linalg.norm(e, axis=-1, keepdims=True), 1e-300)
            nrm = np.stack([-e[..., 1], e[..., 0]], axis=-1)
            pos[s.point] = A + prm[0][..., None] * e + prm[1][..., None] * nrm
            continue
        bigger = deficit > worst
        worst = np.where(bigger, deficit, worst)
        which = np.where(bigger, n, which)
    return pos, worst, which


def _exact_crank_deficit(model: Linkage, P: Array) -> tuple[Array, Array]:
    """Worst relative deficit over the whole turn of the dyads on the crank pin and a ground
    point, in closed form (``(B,)``), and which step."""
    crank = model.crank
    o = model.parameter_names.index(f"{model.names[crank.refs[0]]}.x")
    worst = np.zeros(len(P))
    which = np.full(len(P), -1)
    for n, s in enumerate(model.steps):
        if s.kind is not StepKind.DYAD or crank.point not in s.refs:
            continue
        other = s.refs[1] if s.refs[0] == crank.point else s.refs[0]
        if other not in model.ground:
            continue
        b = model.parameter_names.index(f"{model.names[other]}.x")
        g = np.hypot(P[:, o] - P[:, b], P[:, o + 1] - P[:, b + 1])
        r, r1, r2 = P[:, crank.params[0]], P[:, s.params[0]], P[:, s.params[1]]
        d = np.maximum(np.maximum(g + r - (r1 + r2), np.abs(r1 - r2) - np.abs(g - r)), 0.0) / (r1 + r2)
        bigger = d > worst
        worst, which = np.where(bigger, d, worst), np.where(bigger, n, which)
    return worst, which


def _world(problem: PathProblem, P: Array, rot: Array, shift: Array, foot: Array) -> Array:
    m = problem.model
    o = m.parameter_names.index(f"{m.names[m.crank.refs[0]]}.x")
    O = np.stack([P[:, o], P[:, o + 1]], axis=-1)[:, None, :]
    c, s = np.cos(rot)[:, None], np.sin(rot)[:, None]
    d = foot - O
    return O + np.stack([c * d[..., 0] - s * d[..., 1], s * d[..., 0] + c * d[..., 1]], axis=-1) + shift[:, None, :]


def foot_at(problem: PathProblem, X: Array, theta: Array) -> tuple[Array, Array, Array]:
    """World foot positions ``(B, M, 2)`` of designs X at crank angles ``theta`` ``(B, M)``, the
    worst deficit ``(B, M)`` and its step."""
    P, phase, rot, shift = problem.designs(X)
    pos, worst, which = chain(problem.model, P, theta + phase[:, None])
    return _world(problem, P, rot, shift, pos[problem.model.foot]), worst, which


def linear_variables(problem: PathProblem) -> NDArray[np.int64]:
    """Indices (into ``problem.names``) of the design variables the world foot is affine in:
    ``shift_x``, ``shift_y`` and the foot's offsets ``u``, ``v`` in its link's frame (when the foot
    is an attached point on which nothing else hangs). At given crank angles the best values of
    these follow from a linear least-squares problem (:func:`project`)."""
    m = problem.model
    lin: set[int] = set()
    step = next((s for s in m.steps if s.point == m.foot), None)
    if step is not None and step.kind is StepKind.ATTACHED and not any(m.foot in s.refs for s in m.steps):
        lin = set(step.params)
    return np.array([j for j, (n, k) in enumerate(zip(problem.names, problem.index, strict=True))
                     if n in ("shift_x", "shift_y") or (k >= 0 and k in lin)], dtype=np.int64)


def _feet(problem: PathProblem, X: Array, theta: Array) -> Array:
    P, phase, rot, shift = problem.designs(X)
    pos, _, _ = chain(problem.model, P, theta + phase[:, None])
    return _world(problem, P, rot, shift, pos[problem.model.foot])


def project(problem: PathProblem, X: Array, theta: Array) -> Array:
    """Designs ``X`` ``(B, D)`` with their :func:`linear_variables` replaced by the values within
    the bounds that bring the foot at crank angles ``theta`` ``(B, K)`` closest to the targets in
    the least-squares sense. The foot is affine in them, so this is a bounded linear least-squares
    problem of at most four unknowns, solved exactly: every choice of variables held at a bound
    (3^L of them) with the rest from the normal equations, the best that keeps within the bounds.
    Part of evaluating a design (see :func:`synthesize_path`), not an evaluation of its own."""
    J = linear_variables(problem)
    X = np.array(X, float, ndmin=2)
    if J.size == 0:
        return X
    B, D = X.shape
    K, L = len(problem.targets), J.size
    Xs = np.repeat(X[:, None, :], L + 1, axis=1)
    Xs[:, :, J] = 0.0
    Xs[:, np.arange(1, L + 1), J] = 1.0
    feet = _feet(problem, Xs.reshape(-1, D), np.repeat(np.asarray(theta, float), L + 1, axis=0)).reshape(B, L + 1, K, 2)
    A = (feet[:, 1:] - feet[:, :1]).reshape(B, L, 2 * K).transpose(0, 2, 1)  # (B, 2K, L): exact, the foot is affine
    b = problem.targets.reshape(-1)[None, :] - feet[:, 0].reshape(B, 2 * K)
    lo, hi = problem.lo[J], problem.hi[J]
    state = np.array(np.meshgrid(*([np.arange(3)] * L), indexing="ij")).reshape(L, -1).T  # (C, L): free, lower, upper
    free = state == 0
    fixed = np.where(state == 1, lo, hi) * ~free  # (C, L)
    rhs = b[:, None, :] - np.einsum("bml,cl->bcm", A, fixed)  # (B, C, 2K)
    Af = A[:, None, :, :] * free[None, :, None, :]  # (B, C, 2K, L)
    M = np.einsum("bcml,bcmn->bcln", Af, Af)
    scale = np.maximum(np.trace(M, axis1=-2, axis2=-1), 1e-300)[..., None, None]
    M = M + (~free)[None, :, :, None] * np.eye(L) * scale + 1e-13 * scale * np.eye(L)
    y = np.linalg.solve(M, np.einsum("bcml,bcm->bcl", Af, rhs)[..., None])[..., 0]
    y = np.where(free[None], y, fixed[None])
    tol = 1e-12 * (hi - lo)
    ok = np.all((y >= lo - tol) & (y <= hi + tol), axis=-1) & np.all(np.isfinite(y), axis=-1)
    cost = np.sum((np.einsum("bml,bcl->bcm", A, y) - b[:, None, :]) ** 2, axis=-1)
    best = np.argmin(np.where(ok, cost, np.inf), axis=-1)  # the all-free or all-at-a-bound choices: one is within
    X[:, J] = np.clip(y[np.arange(B), best], lo, hi)
    return X


@dataclass(frozen=True)
class Evaluation:
    """Per design ``(B,)``: the literature's ``error`` (m^2), ``violation`` (worst relative
    deficit, 0 where it assembles over the whole turn), the failing step (-1 if none), the matched
    crank angles ``theta`` ``(B, K)`` and the crank ``sense`` used (+1/-1)."""

    error: Array
    violation: Array
    failing: Array
    theta: Array
    sense: Array


def _match(D2: Array, cuts: int = 3) -> tuple[Array, Array]:
    """Cyclic monotone matching (targets in order, non-decreasing sample index within one turn)
    minimising the summed squared distance: cost ``(B,)`` and sample index per target ``(B, K)``.
    The cycle is cut at the ``cuts`` best local minima of the first target's distance."""
    B, K, N = D2.shape
    starts = _cuts(D2, cuts)  # (B, C)
    C = starts.shape[1]
    idx = (starts[..., None] + np.arange(N)) % N  # (B, C, N)
    R = np.take_along_axis(D2[:, None, :, :], np.broadcast_to(idx[:, :, None, :], (B, C, K, N)), axis=-1)
    cost = np.full((B, C, N), np.inf)
    cost[..., 0] = R[:, :, 0, 0]
    backs = []
    ar = np.arange(N)
    for k in range(1, K):
        pm = np.minimum.accumulate(cost, axis=-1)
        backs.append(np.maximum.accumulate(np.where(cost <= pm, ar, 0), axis=-1))
        cost = R[:, :, k, :] + pm
    end = np.argmin(cost, axis=-1)  # (B, C)
    total = np.take_along_axis(cost, end[..., None], -1)[..., 0]
    c_best = np.argmin(total, axis=-1)
    m = np.take_along_axis(end, c_best[:, None], -1)[:, 0]
    path = np.zeros((B, K), int)
    path[:, K - 1] = m
    rows = np.arange(B)
    for k in range(K - 1, 0, -1):
        m = backs[k - 1][rows, c_best, m]
        path[:, k - 1] = m
    samples = (starts[rows, c_best][:, None] + path) % N
    return total[rows, c_best], samples


def _cuts(D2: Array, cuts: int = 3) -> NDArray[np.int64]:
    d0 = D2[:, 0, :]
    locmin = (d0 <= np.roll(d0, 1, -1)) & (d0 <= np.roll(d0, -1, -1))
    return np.ascontiguousarray(np.argsort(np.where(locmin, d0, np.inf), axis=-1)[:, : min(cuts, D2.shape[-1])])


def _match_fast(D2: Array) -> tuple[Array, NDArray[np.int64]]:
    """:func:`_match` by the compiled kernel."""
    from ._match import match

    return match(np.ascontiguousarray(D2), _cuts(D2))


def evaluate(problem: PathProblem, X: Array) -> Evaluation:
    """Evaluate designs ``X`` ``(B, D)`` (SI): one batched pass over the cycle (and the targets'
    crank angles when timed). Every design passed here is one evaluation of the budget."""
    X = np.atleast_2d(np.asarray(X, float))
    B, K, N = len(X), len(problem.targets), problem.samples
    P, phase, rot, shift = problem.designs(X)
    th = np.linspace(0.0, TWO_PI, N, endpoint=False)
    pos, worst, which = chain(problem.model, P, np.broadcast_to(th, (B, N)) + phase[:, None])
    i = np.argmax(worst, axis=-1)
    viol = worst[np.arange(B), i]
    fail = np.where(viol > 0, which[np.arange(B), i], -1)
    ex, exw = _exact_crank_deficit(problem.model, P)
    fail = np.where(ex > viol, exw, fail)
    viol = np.maximum(viol, ex)
    T = problem.targets
    if problem.timing is not None:
        theta = np.broadcast_to(problem.timing, (B, K)).copy()
        foot = _feet(problem, X, theta)  # part of this evaluation (not the counted foot_at)
        err = np.sum((foot - T) ** 2, axis=(-1, -2))
        return Evaluation(err, viol, fail, theta, np.ones(B))
    foot = _world(problem, P, rot, shift, pos[problem.model.foot])  # (B, N, 2)
    D2 = np.sum((foot[:, None, :, :] - T[None, :, None, :]) ** 2, axis=-1)  # (B, K, N)
    best = np.full(B, np.inf)
    theta = np.zeros((B, K))
    sense = np.ones(B)
    for sg in ((1, -1) if problem.sense == 0 else (problem.sense,)):
        Dm = D2 if sg > 0 else np.ascontiguousarray(D2[..., ::-1])
        cost, n = _match_fast(Dm)
        n = n if sg > 0 else N - 1 - n
        # a parabola through each match and its neighbours: the distance between samples
        dm = np.take_along_axis(D2, ((n - 1) % N)[..., None], -1)[..., 0]
        d0 = np.take_along_axis(D2, n[..., None], -1)[..., 0]
        dp = np.take_along_axis(D2, ((n + 1) % N)[..., None], -1)[..., 0]
        curv = dp + dm - 2 * d0
        with np.errstate(invalid="ignore", divide="ignore"):
            off = np.where(curv > 0, np.clip(0.5 * (dm - dp) / curv, -0.5, 0.5), 0.0)
        # the angles refined, kept in order (two targets on one sample may not swap), then one
        # Gauss-Newton step of each target's distance along the path; the error is the distance
        # computed at the angles reported, never an estimate (a parabola's can undershoot, to 0)
        first = th[n[:, :1]]
        ang = _in_order(th[n] + off * TWO_PI / N, first, sg)
        h = 1e-4 * TWO_PI / N
        F0, F1 = np.split(_feet(problem, X, np.concatenate([ang, ang + h], axis=-1)), 2, axis=1)  # one chain solve
        dF = (F1 - F0) / h
        with np.errstate(invalid="ignore", divide="ignore"):
            delta = -np.sum((F0 - T) * dF, axis=-1) / np.sum(dF * dF, axis=-1)
        ang2 = _in_order(ang + np.clip(np.nan_to_num(delta), -TWO_PI / N, TWO_PI / N), first, sg)
        e0 = np.sum((F0 - T) ** 2, axis=(-1, -2))
        e2 = np.sum((_feet(problem, X, ang2) - T) ** 2, axis=(-1, -2))
        cost = np.sum(d0, axis=-1)  # at the samples themselves: exact too, and in order
        ang_best = np.broadcast_to(th[n], ang.shape)
        for e, a in ((e0, ang), (e2, ang2)):
            use = e < cost
            cost = np.where(use, e, cost)
            ang_best = np.where(use[:, None], a, ang_best)
        pick = cost < best
        best = np.where(pick, cost, best)
        theta = np.where(pick[:, None], ang_best, theta)
        sense = np.where(pick, float(sg), sense)
    return Evaluation(best, viol, fail, theta, sense)


def _in_order(ang: Array, first: Array, sense: float) -> Array:
    """Crank angles ``(B, K)`` made to pass in order in ``sense`` within one turn from ``first``
    ``(B, 1)`` (the first may lie a little before it): each at least its predecessor."""
    step = (sense * (ang - first)) % TWO_PI
    step[:, 0] = np.where(step[:, 0] > np.pi, step[:, 0] - TWO_PI, step[:, 0])
    return (first + sense * np.maximum.accumulate(step, axis=-1)) % TWO_PI


def objective(problem: PathProblem, ev: Evaluation) -> Array:
    """Scale-free ranking value: feasible designs in [0, 1), infeasible in [1, 2)."""
    e = ev.error / (len(problem.targets) * problem.spread2)
    return np.where(ev.violation > 0, 1.0 + np.minimum(ev.violation, 1.0), e / (1.0 + e))


def path_problem(
    model: Linkage,
    points: ArrayLike,
    *,
    vary: Mapping[str, tuple[float, float]],
    timing: ArrayLike | None = None,
    samples: int = 360,
    sense: int = 0,
) -> PathProblem:
    """Check and build a :class:`PathProblem` (see :func:`synthesize_path`)."""
    if not isinstance(model, Linkage):
        raise ModelError(f"path synthesis takes a linkage, got {type(model).__name__}")
    T = np.asarray(points, float)
    if T.ndim != 2 or T.shape[1] != 2 or len(T) < 2 or not np.all(np.isfinite(T)):
        raise ModelError(f"points: expected at least two finite (x, y) points, shape (K, 2), got shape {T.shape}")
    spread2 = float(np.mean(np.sum((T - T.mean(axis=0)) ** 2, axis=-1)))
    if not spread2 > 0:
        raise ModelError("points: the target points all coincide")
    tm = None
    if timing is not None:
        tm = np.asarray(timing, float)
        if tm.shape != (len(T),) or not np.all(np.isfinite(tm)):
            raise ModelError(f"timing: expected {len(T)} finite crank angles (rad), one per point, got shape {tm.shape}")
    if sense not in (-1, 0, 1):
        raise ModelError(f"sense: expected +1 (counter-clockwise), -1 or 0 (either), got {sense!r}")
    if not isinstance(samples, (int, np.integer)) or samples < 36:
        raise ModelError(f"samples: at least 36 crank angles per turn, got {samples!r}")
    if not vary:
        raise ModelError("vary: give at least one design variable with bounds, e.g. {'AC': (0.05, 0.06)}")
    names, index, lo, hi = [], [], [], []
    for k, b in vary.items():
        if k in FRAME_VARIABLES:
            if k in model.parameter_names:
                raise ModelError(f"vary[{k!r}]: the model has a dimension of this name; rename its points")
            index.append(-1)
        else:
            index.append(model.param_index(k))
        a, c = bounds(k, b)
        if index[-1] >= 0 and "." not in k:  # a length
            if a < 0:
                raise ModelError(f"vary[{k!r}]: a length's lower bound must be positive (or 0), got {a}")
            if a == 0:
                a = 1e-6 * c  # "from 0", as the literature bounds its bars: a bar of no length is no mechanism
        names.append(k)
        lo.append(a)
        hi.append(c)
    return PathProblem(model, T, tm, tuple(names), np.array(lo), np.array(hi), int(samples), int(sense), spread2,
                       tuple(index))


def _ordered(theta: Array, sense: float) -> bool:
    """The crank angles pass in order (in ``sense``) within one turn."""
    steps = (sense * np.diff(theta)) % TWO_PI
    return bool(np.sum(steps) < TWO_PI - 1e-12)


def synthesize_path(
    model: Linkage,
    points: ArrayLike,
    *,
    vary: Mapping[str, tuple[float, float]],
    timing: ArrayLike | None = None,
    budget: int = 20_000,
    seed: int | None = 0,
    samples: int = 360,
    sense: int = 0,
    tolerance: float | None = None,
    start: Mapping[str, float] | None = None,
    evaluate: Callable[[PathProblem, Array], Evaluation] = evaluate,
    foot_at: Callable[[PathProblem, Array, Array], tuple[Array, Array, Array]] = foot_at,
) -> SynthesisResult:
    """The design whose foot passes the ordered ``points`` ``(K, 2)`` (m), at the crank angles
    ``timing`` ``(K,)`` (rad) when given, with the least sum of squared distances.

    Parameters
    ----------
    vary
        Design variables with (lower, upper) bounds in SI: parameter names, ``phase``,
        ``rotation``, ``shift_x``, ``shift_y``.
    budget
        Designs evaluated, a hard cap (differential evolution with restarts, each run ending in
        a least-squares stage over the design and the matched angles).
    sense
        Untimed order: +1 the points pass as the crank turns counter-clockwise, -1 clockwise,
        0 either.
    tolerance
        Distance (m) within which a point is met; default 0.1 % of the targets' spread.
    start
        An initial design (variable -> value) put in the first population; the model's own
        values (within the bounds) by default.
    evaluate, foot_at
        The design evaluations the search calls (:func:`evaluate`: designs ``(B, D)`` over the
        whole cycle; :func:`foot_at`: the foot at given crank angles); every design passed to
        either counts against the budget. Replaced only to observe them (a test counts them).

    Returns
    -------
    SynthesisResult
        ``model`` (a full linkage; it assembles over the whole turn), ``x`` / ``design`` (the
        design variables, SI), ``fun`` = ``error`` (sum of squared distances, m^2), ``theta``
        ``(K,)`` (matched crank angles of the saved model, rad), ``targets``, ``reached`` ``(K, 2)``,
        ``distance`` and ``met`` ``(K,)``, ``tolerance``, ``sense`` (+1 counter-clockwise), ``nfev``
        (every design evaluated, at most the budget), ``history``, ``restarts``.

    Raises
    ------
    ConvergenceError
        No design found that assembles over the whole turn, naming the dyad that failed most.
    """
    pb = path_problem(model, points, vary=vary, timing=timing, samples=samples, sense=sense)
    if int(budget) < 100:
        raise ModelError(f"budget: at least 100 evaluations, got {budget}")
    K, D = len(pb.targets), pb.dim
    fails: dict[int, int] = {}
    # with timing, the variables the foot is affine in (frame shift, foot offsets) are solved for
    # each design in closed form (least squares within their bounds): the search is over the rest.
    # (Without timing, the same at each design's matched angles was tried: worse on the benchmark.)
    repair = pb.timing is not None and linear_variables(pb).size > 0

    def f(U: Array) -> Array | tuple[Array, Array]:
        X = pb.x_of(U)
        if repair:
            assert pb.timing is not None
            X = project(pb, X, np.broadcast_to(pb.timing, (len(X), K)))
            U = np.clip(pb.u_of(X), 0.0, 1.0)
            X = pb.x_of(U)
        ev = evaluate(pb, X)
        for k in ev.failing[ev.failing >= 0]:
            fails[int(k)] = fails.get(int(k), 0) + 1
        return (objective(pb, ev), U) if repair else objective(pb, ev)

    reserve = min(int(budget) // 10, 20 * (K + 1)) + 1  # kept for the report: the best's matched angles refined
    bud = Budget(f, int(budget) - reserve)
    rng = np.random.default_rng(seed)
    x_start = _start_vector(pb, start)
    lsq_best: dict[str, Any] = {"u": None, "theta": None, "f": np.inf}

    def count(n: int) -> None:
        if n > bud.remaining:
            raise BudgetSpent
        bud.evaluations += n

    local = _local_stage(pb, bud, count, evaluate, foot_at, lsq_best)

    u0 = pb.u_of(x_start) if x_start is not None else None
    # settings chosen on bench/bench_synthesis.py: short stalls restart, a least-squares stage every
    # 10 generations from the best or one of the best fifth
    res = differential_evolution(bud, D, rng=rng, x0=u0, local=local, pop=max(20, min(40, 8 * D)), stall=30,
                                 local_every=10, rel_tol=1e-6, local_pick=True,
                                 final_reserve=min(int(budget) // 5, 30 * (D + K + 1) + 3))
    if res.f >= 1.0:
        worst = max(fails, key=lambda k: fails[k]) if fails else -1
        what = (f"dyad {model.names[model.steps[worst].point]} could not close ({fails[worst]} of {bud.evaluations} designs)"
                if worst >= 0 else "no design assembled")
        raise ConvergenceError(f"no design that assembles over the whole turn found in {bud.evaluations} evaluations; "
                               f"the constraint that failed most: {what}. Widen or move the bounds.")
    # the reported design: the local stage's (exact matched angles) or the search's best
    bud.limit = int(budget)  # the reserve is for the report
    if lsq_best["u"] is not None and lsq_best["f"] <= res.f:
        u, theta, sg = lsq_best["u"], lsq_best["theta"], lsq_best["sense"]
    else:
        u = res.u
        count(1)
        ev = evaluate(pb, pb.x_of(u[None, :]))
        theta, sg = ev.theta[0], float(ev.sense[0])
    x = pb.x_of(u[None, :])[0]
    theta = _refine_theta(pb, x, theta, sg, bud, count, foot_at)
    return _finish(pb, x, theta, int(sg), bud, res.restarts, tolerance)


def _local_stage(pb: PathProblem, bud: Budget, count: Callable[[int], None],
                 evaluate: Callable[[PathProblem, Array], Evaluation],
                 foot_at: Callable[[PathProblem, Array, Array], tuple[Array, Array, Array]],
                 lsq_best: dict[str, Any]) -> Callable[[Array, float], tuple[Array, float] | None]:
    """The local stage differential evolution hands a run's best to: least squares over the design
    and (untimed) the matched angles, through the budget (``count``), then the full check of the
    design over the whole turn; the best it finds is kept in ``lsq_best`` (with its exact angles)."""
    K, D = len(pb.targets), pb.dim

    def local(u: Array, fu: float) -> tuple[Array, float] | None:
        if fu >= 1.0 or bud.remaining < 3:
            return None  # no feasible design in this run
        count(1)
        ev = evaluate(pb, pb.x_of(u[None, :]))
        theta0, sg = ev.theta[0], float(ev.sense[0])
        timed = pb.timing is not None
        timing = np.zeros(K) if pb.timing is None else pb.timing

        def residuals(Z: Array) -> Array:
            X = pb.x_of(Z[:, :D])
            th = np.broadcast_to(timing, (len(Z), K)) if timed else Z[:, D:]
            foot, worst, _ = foot_at(pb, X, th)
            r = (foot - pb.targets).reshape(len(Z), -1) / np.sqrt(K * pb.spread2)
            return np.concatenate([r, 10.0 * worst], axis=-1)

        z0 = u if timed else np.concatenate([u, theta0])
        lo = np.zeros(D) if timed else np.concatenate([np.zeros(D), theta0 - np.pi])
        hi = np.ones(D) if timed else np.concatenate([np.ones(D), theta0 + np.pi])

        z, _ = least_squares_stage(residuals, z0, lo, hi, max_evals=min(bud.remaining - 2, 30 * (D + K + 1)), count=count)
        if bud.remaining < 2:
            return None
        uz = z[:D]
        ev2 = bud(uz[None, :])  # the full check: assembles over the whole turn (counted, tracked)
        uz = np.array(bud.last, float)[0]  # as evaluated (repaired, with timing)
        if ev2[0] < 1.0:
            th = timing if timed else z[D:] % TWO_PI
            if timed or _ordered(th, sg):
                count(1)
                err = float(np.sum((foot_at(pb, pb.x_of(uz[None, :]), np.asarray(th)[None, :])[0][0] - pb.targets) ** 2))
                e = err / (K * pb.spread2)
                val = e / (1 + e)
                if val < lsq_best["f"]:
                    lsq_best.update(u=uz.copy(), theta=np.asarray(th, float).copy(), f=val, sense=sg)
                    if val < bud.best_f:
                        bud.best_f, bud.best_u = val, uz.copy()
                        bud.history.append((bud.evaluations, val))
                return uz, min(val, float(ev2[0]))
        return None

    return local


def _refine_theta(pb: PathProblem, x: Array, theta: Array, sg: float, bud: Budget, count: Callable[[int], None],
                  foot_at: Callable[[PathProblem, Array, Array], tuple[Array, Array, Array]]) -> Array:
    """Untimed, the matched angles of the design ``x`` to the last digit, the design held (when
    the budget has room); otherwise ``theta`` as it is."""
    K = len(pb.targets)
    if pb.timing is None and bud.remaining > K + 3:  # the matched angles to the last digit, the design held
        X1 = x[None, :]

        def res_theta(Z: Array) -> Array:
            foot, _, _ = foot_at(pb, np.repeat(X1, len(Z), axis=0), Z)
            return (foot - pb.targets).reshape(len(Z), -1)

        count(1)
        c1 = float(np.sum(res_theta(theta[None, :]) ** 2))
        th2, c2 = least_squares_stage(res_theta, theta, theta - np.pi, theta + np.pi, max_evals=bud.remaining, count=count)
        if c2 < c1 and _ordered(th2 % TWO_PI, sg):
            theta = th2 % TWO_PI
    return theta


def _start_vector(pb: PathProblem, start: Mapping[str, float] | None) -> Array | None:
    vals = []
    for n, k in zip(pb.names, pb.index, strict=True):
        if start is not None and n in start:
            vals.append(float(start[n]))
        elif k >= 0:
            vals.append(float(pb.model.params[k]))
        elif n == "phase":
            vals.append(pb.model.phase)
        else:
            vals.append(0.0)
    x = np.array(vals)
    return x if np.all((x >= pb.lo) & (x <= pb.hi)) else None


def _finish(pb: PathProblem, x: Array, theta: Array, sense: int, bud: Budget, restarts: int,
            tolerance: float | None) -> SynthesisResult:
    K = len(pb.targets)
    model = pb.linkage(x)
    locks = find_locks(model)
    if not locks.ok:  # between samples, a downstream dyad's narrow window: say so rather than return it
        raise ConvergenceError(f"the best design found does not turn fully: {locks.describe()}")
    model, theta = _rounded(pb, model, theta)
    from ..linkage import assemble

    reached = assemble(model, theta).point(model.names[model.foot])
    dist = np.linalg.norm(reached - pb.targets, axis=-1)
    err = float(np.sum(dist**2))
    tol = 1e-3 * np.sqrt(pb.spread2) if tolerance is None else float(tolerance)
    desc = (f"{pb.model.description + '; ' if pb.model.description else ''}synthesised by leglab: foot path through "
            f"{K} {'timed ' if pb.timing is not None else ''}points, sum of squared distances {err:.4g} m^2")
    # untimed, the points are passed in order as the crank turns in ``sense``: the design's motor turns it so
    model = replace(model, description=desc, sense=float(sense) if pb.timing is None else model.sense)
    return SynthesisResult(x=x, fun=err, nfev=bud.evaluations, success=True,
                           message=f"{bud.evaluations} evaluations, {restarts} restarts", history=list(bud.history),
                           model=model, names=pb.names, restarts=restarts, error=err, theta=theta, targets=pb.targets,
                           reached=reached, distance=dist, met=dist <= tol, tolerance=tol, sense=sense)


def _rounded(pb: PathProblem, model: Linkage, theta: Array) -> tuple[Linkage, Array]:
    """The design with its dimensions and phase at the fewest significant digits (4 to 15)
    that keep the error (and the full turn) as it was; the matched angles likewise."""
    from ..linkage import assemble

    def err(m: Linkage, th: Array) -> float:
        a = assemble(m, th)
        if not a.ok.all():
            return np.inf
        return float(np.sum((a.point(m.names[m.foot]) - pb.targets) ** 2))

    e0 = err(model, theta)
    floor = 1e-26 * len(pb.targets) * pb.spread2  # distances of 1e-13 of the targets' spread
    for digits in range(4, 16):
        P = _sig(model.params, digits)
        m = replace(model.with_params(P), phase=float(_sig(np.array([model.phase]), digits)[0]))
        th = _sig(theta, digits)
        e = err(m, th)
        if e <= e0 * (1 + 1e-6) + floor and find_locks(m).ok:
            return m, th
    return model, theta


def _sig(a: Array, digits: int) -> Array:
    a = np.asarray(a, float)
    out = np.zeros_like(a)
    nz = a != 0
    mag = np.floor(np.log10(np.abs(a[nz])))
    f = 10.0 ** (digits - 1 - mag)
    out[nz] = np.round(a[nz] * f) / f
    return out


def __getattr__(name: str) -> Any:
    if name == "PathResult":  # deprecated for one release: the one result type
        import warnings

        warnings.warn("leglab.synthesis.path.PathResult is deprecated; use leglab.synthesis.SynthesisResult",
                      DeprecationWarning, stacklevel=2)
        return SynthesisResult
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
