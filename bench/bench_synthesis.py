"""Synthesis and sweeps.

1. The classic four-bar path-generation problems of the literature (``path_problems.py``: five
   cases as the comparison papers pose them, with the published designs): leglab's error (the
   literature's: the sum of squared distances between each target and the coupler point at its
   matched crank angle) and time against the best published design, with a budget of 1e5 design
   evaluations (``LEGLAB_SYNTH_BUDGET`` to change it) over seeds; and error against budget (a
   larger budget must help). Every published design is re-evaluated here by the papers' closed
   form and by leglab (the two must agree), and leglab's exact lock check says whether its crank
   turns fully, as leglab's results always do.
2. Candidate evaluations per second against pylinkage's optimiser evaluation (its
   ``kinematic_default_test`` decorator) on the same Jansen variants, and a 1,000,000-variant
   Jansen sweep at 360 steps, locally and on a 2-worker Dask LocalCluster.

leglab poses each problem with the same variables and bounds (a bar's lower bound is 0.1 % of its
upper one: a zero-length bar is no mechanism), and requires what the problems require and a little
more: the crank turns fully (exact, for a four-bar: Grashof with the crank or the ground shortest,
a change point s + l = p + q excluded, where the papers' Grashof test admits it); without timing
the targets are passed in order within one turn (either sense, the cycle cut anywhere); both
assembly branches are tried, half the budget each.
"""

from __future__ import annotations

import os
import time
from typing import Any

import numpy as np
from common import table
from path_problems import PROBLEMS, closed_form

import leglab
from leglab import sweep
from leglab.linkage.gait import gait_metrics

FOURBAR = """
kind: linkage
name: fourbar_bench
ground: {{O: [0, 0], B: [{r1!r}, 0]}}
crank: {{name: A, pivot: O, length: {r2!r}}}
joints:
  - {{name: C, from: [A, B], lengths: [{r3!r}, {r4!r}], side: {side}}}
  - {{name: P, frame: [A, C], at: [{u!r}, {v!r}]}}
foot: P
"""


def fourbar(x: tuple[float, ...], side: str) -> Any:
    from leglab.io import loads

    return loads(FOURBAR.format(r1=float(x[0]), r2=float(x[1]), r3=float(x[2]), r4=float(x[3]), u=float(x[4]),
                                v=float(x[5]), side=side))


def published(name: str) -> list[tuple[str, float, bool]]:
    """Each published design of a problem: (who, error, crank turns fully), re-evaluated by the
    papers' closed form and by leglab's own error (``path.evaluate`` at the design's crank angles,
    its frame as leglab's ``rotation`` and shift) on the papers' branch (the left one); the two
    must agree."""
    from leglab.linkage.locks import full_turn
    from leglab.synthesis import path

    pr = PROBLEMS[name]
    T = np.array(pr.points)
    out = []
    for d in pr.published:
        m = fourbar(d.x, "left")
        frame = {"rotation": (-10.0, 10.0), "shift_x": (-1e3, 1e3), "shift_y": (-1e3, 1e3)} if len(d.x) > 6 else {}
        # the crank's own length a variable at its value (a problem needs one), the frame leglab's
        pb = path.path_problem(m, T, vary={"OA": (0.5 * d.x[1], 2 * d.x[1]), **frame}, timing=d.theta)
        e_ours = float(path.evaluate(pb, [[d.x[1], d.x[8], d.x[6], d.x[7]] if frame else [d.x[1]]]).error[0])
        e_paper = float(np.sum((closed_form(d.x, d.theta) - T) ** 2))
        assert abs(e_ours - e_paper) <= 1e-9 * max(e_paper, 1e-12) + 1e-18, (name, d.who, e_ours, e_paper)
        out.append((d.who, e_ours, bool(full_turn(m))))
    return out


def solve(name: str, budget: int, seed: int) -> tuple[float, float, Any, int]:
    """leglab on one problem: both branches, half the budget each; (error, seconds, best result,
    evaluations of both)."""
    from leglab.synthesis import synthesize_path

    pr = PROBLEMS[name]
    L, c = pr.length_max, pr.coord_max
    vary = {k: (1e-3 * L, L) for k in ("B.x", "OA", "AC", "BC")} | {"P.u": (-c, c), "P.v": (-c, c)}
    if pr.frame:
        vary |= {"rotation": (0.0, 2 * np.pi), "shift_x": (-c, c), "shift_y": (-c, c)}
    if pr.phase:
        vary["phase"] = (0.0, 2 * np.pi)
    best = None
    used = 0
    t0 = time.perf_counter()
    for k, side in enumerate(("left", "right")):
        m = fourbar((L / 2, L / 6, L / 2, L / 2, 0.0, 0.0), side)
        try:
            r = synthesize_path(m, list(pr.points), vary=vary, timing=None if pr.timing is None else list(pr.timing),
                                budget=budget // 2, seed=seed * 2 + k)
        except leglab.errors.ConvergenceError:
            used += budget // 2
            continue
        used += r.nfev
        if best is None or r.error < best.error:
            best = r
    dt = time.perf_counter() - t0
    return (float("nan") if best is None else best.error), dt, best, used


def grashof_margin(r: Any) -> float:
    """(p + q - s - l) / sum of the four bars of a result: how far from a change point."""
    L = [abs(r.model.param(k)) for k in ("OA", "AC", "BC")]
    g = float(np.hypot(r.model.param("B.x") - r.model.param("O.x"), r.model.param("B.y") - r.model.param("O.y")))
    bars = sorted(L + [g])
    return (bars[1] + bars[2] - bars[0] - bars[3]) / sum(bars)


def path_problems() -> None:
    import numba

    numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
    budget = int(os.environ.get("LEGLAB_SYNTH_BUDGET", "100000"))
    seeds = int(os.environ.get("LEGLAB_SYNTH_SEEDS", "3"))
    pubs_of = {name: published(name) for name in PROBLEMS}
    rows = []
    for name in PROBLEMS:
        for who, e, turns in pubs_of[name]:
            rows.append([name, who, f"{e:.6g}", "yes" if turns else "no (locks or a change point)"])
    table("Published designs, re-evaluated (papers' closed form = leglab to 1e-9)", ["problem", "design", "error", "crank turns fully"],
          rows)
    rows = []
    full: dict[str, list[float]] = {}
    for name, pr in PROBLEMS.items():
        errs, times, evals, margin = [], [], [], []
        for seed in range(seeds):
            e, dt, r, used = solve(name, budget, seed)
            errs.append(e)
            times.append(dt)
            evals.append(used)
            margin.append(grashof_margin(r) if r is not None else float("nan"))
        full[name] = errs
        pubs = pubs_of[name]
        turning = [p for p in pubs if p[2]]
        b = int(np.nanargmin(errs))
        row = [f"{name}: {pr.title}", f"{np.nanmin(errs):.5g}", f"{np.nanmedian(errs):.5g}", f"{np.nanmax(errs):.5g}",
               f"{int(np.median(evals)):,}", f"{np.median(times):.1f} s", f"{margin[b]:.1e}"]
        if pubs:
            pb = min(pubs, key=lambda p: p[1])
            pt = min(turning, key=lambda p: p[1]) if turning else None
            ref = pt[1] if pt is not None else pb[1]
            row += [f"{pb[1]:.5g} ({pb[0]}{'' if pb[2] else ', does not turn fully'})",
                    "none" if pt is None else "the same" if pt is pb else f"{pt[1]:.5g} ({pt[0]})",
                    f"{np.nanmedian(errs) / ref:.3g}"]
        else:
            row += ["- (" + pr.note + ")", "-", "-"]
        rows.append(row)
    table(f"Four-bar path generation, {budget:,} evaluations, {seeds} seeds, 2 branches x half the budget "
          "(error: sum of squared distances)",
          ["problem", "leglab best", "median", "worst", "evaluations", "time / run", "Grashof margin of best",
           "best published", "best published that turns fully", "median / published"], rows)
    # a larger budget helps: median error over seeds against the budget, beside a published
    # method's own record over its runs at the budget it used
    rows = []
    for name, pr in PROBLEMS.items():
        if not pr.published:
            continue
        for b in sorted(x for x in {budget // 20, budget // 5, budget // 2, budget} if x >= 200):  # 100 a branch at least
            errs = full[name] if b == budget else [solve(name, b, s)[0] for s in range(seeds)]
            rec = "-"
            if pr.runs is not None and pr.runs[1] == b:
                rec = f"best {pr.runs[2]:.4g}, median {pr.runs[3]:.4g} over {pr.runs[0]} runs"
            rows.append([name, f"{b:,}", f"{np.nanmin(errs):.5g}", f"{np.nanmedian(errs):.5g}", f"{np.nanmax(errs):.5g}", rec])
    table("Error against budget over seeds, and Nguyen-Van et al. 2022 (HCDJ) at the budget of its runs",
          ["problem", "budget", "best", "median", "worst", "HCDJ's record at this budget"], rows)


def main() -> None:
    path_problems()
    if os.environ.get("LEGLAB_SYNTH_ONLY_PATH"):
        return
    from bench_linkage import pylinkage_jansen
    from pylinkage.linkage.analysis import kinematic_default_test

    jansen = leglab.load("jansen")
    rng = np.random.default_rng(0)
    lengths = [k for k in jansen.parameter_names if "." not in k]
    idx = [jansen.param_index(k) for k in lengths]
    M = 300
    P = np.broadcast_to(jansen.params, (M, jansen.params.size)).copy()
    P[:, idx] *= rng.uniform(0.95, 1.05, (M, len(idx)))

    # pylinkage: one candidate at a time, as its optimisers evaluate them
    lk = pylinkage_jansen(jansen, 360)
    init = lk.get_coords()

    def fitness(linkage, params, init_pos, loci):
        foot = np.array([frame[-1] for frame in loci], dtype=float)
        return float(np.ptp(foot[:, 0]))

    evaluate = kinematic_default_test(fitness, error_penalty=float("nan"))
    cons = []
    for row in P:
        c = [row[jansen.param_index("OA")]]
        for s in jansen.steps[1:]:
            c += [row[s.params[0]], row[s.params[1]]]
        cons.append(c)
    t0 = time.perf_counter()
    for c in cons:
        evaluate(lk, c, init)
    t_py = (time.perf_counter() - t0) / M

    gait_metrics(jansen, samples=360, params=P[:10])
    big = np.broadcast_to(jansen.params, (20_000, jansen.params.size)).copy()
    big[:, idx] *= rng.uniform(0.95, 1.05, (20_000, len(idx)))
    t0 = time.perf_counter()
    gait_metrics(jansen, samples=360, params=big)
    t_ours = (time.perf_counter() - t0) / len(big)
    t0 = time.perf_counter()
    names, pts = sweep.design_points(jansen, {k: (0.95 * jansen.param(k), 1.05 * jansen.param(k)) for k in lengths},
                                     samples=20_000, seed=0)
    sweep.evaluate(jansen, names, pts, ["stroke", "step_height", "path_width"], 360, "band")
    t_fused = (time.perf_counter() - t0) / 20_000
    rows = [
        ["leglab gait_metrics, every metric, batched", f"{1 / t_ours:,.0f}", f"{t_ours * 1e6:.1f} us", f"{t_py / t_ours:.0f}x"],
        ["leglab sweep kernel (stroke, step height, width)", f"{1 / t_fused:,.0f}", f"{t_fused * 1e6:.2f} us", f"{t_py / t_fused:.0f}x"],
        ["pylinkage kinematic_default_test (x extent only)", f"{1 / t_py:,.0f}", f"{t_py * 1e6:.0f} us", "1"],
    ]
    table("Candidate evaluation, Jansen variants (lengths x U(0.95, 1.05)), 360 steps",
          ["who", "evaluations / s", "per candidate", "speed-up"], rows)

    vary = {k: (0.95 * jansen.param(k), 1.05 * jansen.param(k)) for k in lengths}
    mets = ["stroke", "step_height", "path_width"]
    t0 = time.perf_counter()
    df = sweep.run(jansen, vary=vary, samples=1_000_000, metrics=mets, seed=0, chunk_size=50_000)
    t_local = time.perf_counter() - t0
    t0 = time.perf_counter()
    df2 = sweep.run(jansen, vary=vary, samples=1_000_000, metrics=mets, seed=0, chunk_size=50_000, backend="dask")
    t_dask = time.perf_counter() - t0
    same = df.equals(df2)
    rows = [
        ["local (batched, compiled kernel, 2 threads)", f"{t_local:.1f} s", f"{1e6 / t_local:,.0f}", f"{df.ok.mean():.1%}"],
        ["Dask LocalCluster, 2 workers x 1 thread", f"{t_dask:.1f} s", f"{1e6 / t_dask:,.0f}", f"tables identical: {same}"],
    ]
    table("1,000,000-variant Jansen sweep at 360 steps (target < 60 s locally)", ["backend", "time", "designs / s", "note"], rows)


if __name__ == "__main__":
    main()
