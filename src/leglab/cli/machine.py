"""The main job and the machine: analyze (rig + walk), walk on MuJoCo, the hip-dragging study, machines compared."""

from __future__ import annotations

import math
from typing import Annotated, Any

import typer
from rich.table import Table

from ..errors import ModelError
from ._common import (
    JsonOpt,
    ModelArg,
    _dump,
    _linkage,
    _numbers,
    _walker,
    app,
    err,
    out,
    unit_parser,
    warn,
)
from ._progress import Reporter


def _motors(spec: str, rpm: float | None) -> list[tuple[str, Any]]:
    from ..drive import DCMotor, IdealMotor

    out: list[tuple[str, Any]] = []
    for part in spec.split(","):
        part = part.strip()
        if part == "ideal":
            out.append(("ideal", IdealMotor(rpm=60.0 if rpm is None else rpm)))
        elif part == "dc" or part.startswith("dc:"):
            spec = part[3:].replace(":", ",")
            vals = [] if part == "dc" else list(_numbers(spec, "--motor dc:STALL_NM:NO_LOAD_RPM:GEAR[:EFF[:ROTOR]]"))
            if len(vals) not in (0, 3, 4, 5):
                raise ModelError("--motor dc: give dc or dc:STALL_NM:NO_LOAD_RPM:GEAR[:EFFICIENCY[:ROTOR_KGM2]]")
            keys = ["stall_torque", "no_load_rpm", "gear_ratio", "efficiency", "rotor_inertia"]
            given: dict[str, Any] = dict(zip(keys, (float(v) for v in vals), strict=False))
            out.append(("dc", DCMotor(**given)))
        else:
            raise ModelError(f"--motor: unknown motor {part!r} (expected ideal, dc or dc:STALL:RPM:GEAR[:EFF[:ROTOR]])")
    return out


def _walk_motor(spec: str | None, default: Any) -> Any:
    if spec is None:
        return default
    motors = _motors(spec, None)
    if len(motors) != 1:
        raise ModelError("--motor: give one motor for a walk (ideal, dc or dc:STALL_NM:NO_LOAD_RPM:GEAR[:EFF[:ROTOR]])")
    return motors[0][1]


def _walk_table(title: str, rows: dict[str, dict[str, Any]]) -> Table:
    import numpy as np
    t = Table(title=title, caption="v: mean speed; CoT: cost of transport; τ: motor torque peak; rpm: crank min-max; "
              "heave and pitch: RMS", box=None, padding=(0, 1))
    for c in ("run", "status", "v mm/s", "CoT", "τ N·mm", "rpm", "heave mm", "pitch°"):
        t.add_column(c, justify="right", no_wrap=True)
    for name, s in rows.items():
        t.add_row(name[:14], s["status"], f"{1000 * s['mean_forward_speed_mps']:.1f}", f"{s['cost_of_transport']:.3g}",
                  f"{1000 * s['torque_peak_Nm']:.1f}", f"{s['crank_speed_min_rpm']:.0f}-{s['crank_speed_max_rpm']:.0f}",
                  f"{1000 * s['body_heave_rms_m']:.2f}", f"{np.degrees(s['body_pitch_rms_rad']):.2f}")
    return t


def _fmt(x: float, k: float, sign: bool = False) -> str:
    import math

    return "-" if not math.isfinite(x) else (f"{k * x:+.3g}" if sign else f"{k * x:.3g}")


def _stats_row(key: str, c: Any, sens: Any) -> list[str]:
    from ..studies.stats import label

    name, unit, k = label(key)
    r, d = c.rough, c.difference
    half = "" if r.n < 2 else f" ± {k * r.half_width:.2g}"
    row = [f"{name}{f', {unit}' if unit else ''}", _fmt(c.flat, k), f"{_fmt(r.mean, k)}{half}", _fmt(d.mean, k, True),
           _fmt(c.ratio, 1.0), "yes" if c.holds else "no"]
    return row + ([] if sens is None else ["yes" if sens.holds_across(key) else "no"])


def _stats_table(title: str, job: Any) -> Table:
    """The analyze table: per headline figure flat, the rough mean ± the half-width of its
    95 % interval, the difference (whose interval has the same half-width), the ratio, whether
    it holds (and across the sensitivity range)."""
    from ..studies.stats import headline

    sens = job.sensitivity
    across = "" if sens is None else "; across: holds at every stiffness and friction setting, one sign"
    t = Table(title=title, caption=f"±: half-width of the 95 % Student t interval over {len(job.seeds)} seeds, the "
              f"same for Δ = rough - flat; ×: rough / flat; holds: its interval excludes 0{across}", box=None, padding=(0, 1))
    for col in ("figure", "flat", "rough ± 95 %", "Δ", "×", "holds", *(("across",) if sens is not None else ())):
        t.add_column(col, justify="left" if col == "figure" else "right", no_wrap=col != "figure",
                     min_width=10 if col == "figure" else None)
    for key, c in job.stats.items():
        if headline(key):
            t.add_row(*_stats_row(key, c, sens))
    return t


def _rig_table(job: Any, w: Any, rpm: float) -> Table:
    t = Table(title=f"{job.rig_leg.name} on the test rig at {rpm:g} rpm (hip fixed): crank torque in N·mm", box=None,
              padding=(0, 1))
    for c in ("scenario", "τ peak", "τ RMS", "load work/turn (mJ)", "ground input"):
        t.add_column(c, justify="right" if c != "ground input" else "left")
    for name, r in job.rig.items():
        work = r.summary.get("load_work_per_cycle_J", 0.0)
        t.add_row(name, f"{1000 * r.summary['torque_peak_Nm']:.2f}", f"{1000 * r.summary['torque_rms_Nm']:.2f}",
                  f"{1000 * work:+.3f}", r.load)
    return t


def _check_analyze(seconds: float, rpm: float, seeds: int, sensitivity_seeds: int) -> None:
    import math

    if not (math.isfinite(seconds) and 0.5 <= seconds <= 600):
        raise ModelError(f"--seconds: expected 0.5 to 600 s, got {seconds}")
    if not (math.isfinite(rpm) and rpm > 0):
        raise ModelError(f"--rpm: the crank speed must be positive, got {rpm}")
    for opt, v in (("--seeds", seeds), ("--sensitivity-seeds", sensitivity_seeds)):
        if not 1 <= v <= 1000:
            raise ModelError(f"{opt}: expected 1 to 1000, got {v}")


def _print_analyze(job: Any, w: Any, rough: str, seconds: float, rpm: float) -> None:
    """The tables and conclusions of ``leglab analyze``."""
    from ..studies.stats import sentence

    walks = job.walks
    rkey = next(iter(job.rough_walks), "").rpartition("-seed")[0]
    out.print(_walk_table(f"{w.name}: the machine walking on flat and {rkey} ({next(iter(walks.values())).motor})",
                          {k.replace(f"{rkey}-", ""): r.summary for k, r in walks.items()}))
    out.print(_stats_table(f"{w.name}: flat against {rough} ({len(job.seeds)} seeds of {seconds:g} s, the first "
                           f"{job.settle:g} s cut)", job))
    sens = job.sensitivity
    for k in ("torque_band_peak_Nm", "torque_peak_Nm", "cost_of_transport"):  # the motor's figure first
        if k in job.stats:
            out.print(sentence(k, job.stats[k], None if sens is None else sens.holds_across(k)))
    if sens is not None:
        out.print("sensitivity settings: " + "; ".join(
            f"{lab} ({len(job.seeds) if lab == 'default' else len(sens.seeds)} seeds)" for lab in sens.grounds))
    out.print(_rig_table(job, w, rpm))
    from ..report import motor_requirements

    for k, need in motor_requirements(job).items():  # what the motor must give, from every step
        out.print(f"motor on {k}: {need}")
    _warn_walks({k: wr.summary for k, wr in walks.items()}, "every walk's status and detail in summary.json")


@app.command()
def analyze(
    model: ModelArg = "paper_walker",
    rough: Annotated[str, typer.Option("--rough", help="The rough ground: iso8608:C (default), sinusoid:A_mm:L_mm, ...")]
    = "iso8608:C",
    seconds: Annotated[float, typer.Option(
        "--seconds", parser=unit_parser("--seconds", "time", "s"), help="Length of each walk (s); the start-up (--settle) is cut.")] = 8.0,
    settle: Annotated[float, typer.Option(
        "--settle", parser=unit_parser("--settle", "time", "s"), help="Start-up left out of every figure and of the rig's "
                                          "replay (s).")] = 1.0,
    seeds: Annotated[int, typer.Option("--seeds", help="Rough-ground seeds (the interval needs 2).")] = 8,
    rpm: Annotated[float, typer.Option(
        "--rpm", parser=unit_parser("--rpm", "angular_speed", "rpm"), help="Crank speed on the test rig (rpm).")] = 60.0,
    seed: Annotated[int, typer.Option("--seed", help="First seed of the rough ground.")] = 1,
    sensitivity: Annotated[bool, typer.Option("--sensitivity", help="Check each difference over the ground's stiffness "
                                              "and friction range (slow).")] = False,
    sensitivity_seeds: Annotated[int, typer.Option("--sensitivity-seeds", help="Rough seeds per varied setting.")] = 4,
    out_dir: Annotated[str | None, typer.Option("--out", help="Report folder (default out/<model>).")] = None,
    figures: Annotated[str, typer.Option("--figures", help="Format of the report's figures: png, svg or pdf.")] = "png",
    yes: Annotated[bool, typer.Option("--yes", help="Run walks estimated to take over an hour.")] = False,
    json_out: JsonOpt = False,
) -> None:
    """The main job: the leg on its test rig and the machine walking, in one report folder.

    The rig is the paper's study (Figures 2-4: hip fixed, constant crank speed, flat and rough
    ground input); the machine walks in MuJoCo on flat ground and on the rough ground of each
    seed, and every figure is compared: the rough mean with its 95 % interval over the seeds."""
    from ..report import flat_against_rough, write_main_job_report
    from ..safefile import check_folder_target
    from ..studies import main_job

    fmt = _figure_format(figures)

    from ..io import load

    w = _walker(load(model), "analyze")
    target = out_dir or f"out/{w.name}"
    check_folder_target(target, parents=out_dir is None)  # refuse a user's folder before any work
    _check_analyze(seconds, rpm, seeds, sensitivity_seeds)
    from ..studies.main_job import sensitivity_range
    from ..sweep import check_walk_cost

    varied = sum(len(v) for v in sensitivity_range().values()) if sensitivity else 0  # the ground's settings
    nwalks = (1 + seeds) + varied * (1 + sensitivity_seeds)
    check_walk_cost(w, seconds, walks=nwalks, yes=yes)  # over an hour: refused with the estimate unless --yes
    with Reporter(err, f"{w.name}: walking") as bar:
        job = main_job(w, rough=rough, seconds=seconds, settle=settle, rpm=rpm, seed=seed, seeds=seeds,
                       sensitivity=sensitivity,
                       sensitivity_seeds=sensitivity_seeds,
                       progress=lambda what, done: bar(what, 0.9 * done))
        bar.stage("writing the report", 0.9)
        folder = write_main_job_report(job, target, parents=out_dir is None, fmt=fmt)
        bar.stage("report written", 1.0)
    if json_out:
        _dump({"report": str(folder), "machine": {k: r.summary for k, r in job.walks.items()},
               "rig": {k: r.summary for k, r in job.rig.items()}, "flat_against_rough": flat_against_rough(job)})
        return
    _print_analyze(job, w, rough, seconds, rpm)
    out.print(f"report: {folder}/ (report.html, summary.json, CSV, figures, side-view GIFs)")


@app.command(name="drag-leg")
def drag_leg(
    model: ModelArg = "paper_leg",
    terrain: Annotated[str, typer.Option("--terrain", help="Comma-separated: flat, rough, iso8608:E, sinusoid:A_mm:L_mm, "
                                         "step:H_mm[:X_m], slope:DEG, random:A_mm, fractal:RMS_mm[:H], csv:FILE.")] = "flat,rough",
    rpm: Annotated[float | None, typer.Option(
        "--rpm", parser=unit_parser("--rpm", "angular_speed", "rpm"), help="Crank speed of the ideal motor (rpm, > 0).")] = None,
    motor: Annotated[str, typer.Option("--motor", help="Comma-separated: ideal, dc or dc:STALL_NM:NO_LOAD_RPM:GEAR[:EFF[:ROTOR]].")]
    = "ideal,dc",
    cycles: Annotated[int, typer.Option("--cycles", help="Crank revolutions per scenario.")] = 5,
    steps: Annotated[int, typer.Option("--steps", help="Samples per revolution.")] = 720,
    weight: Annotated[float, typer.Option(
        "--weight", parser=unit_parser("--weight", "force", "N"), help="Body weight carried by the leg (N).")] = 2.0,
    seed: Annotated[int, typer.Option("--seed", help="Seed of random terrains.")] = 1,
    out_dir: Annotated[str | None, typer.Option("--out", help="Report folder (default out/<model>).")] = None,
    figures: Annotated[str, typer.Option("--figures", help="Format of the report's figures: png, svg or pdf.")] = "png",
) -> None:
    """One leg with its hip dragged over the ground (an imposed motion, kept for comparison).

    The hip moves at a fixed height and speed: the stance foot slides and the imposed motion
    does work (ground_work_J in the summary). The machine's walk is `leglab walk` / `leglab analyze`."""
    import numpy as np

    from ..report import write_report
    from ..safefile import check_folder_target
    from ..studies import drag_leg as drag_leg_study

    fmt = _figure_format(figures)

    from ..io import load
    from ..linkage import check_full_rotation

    m = _linkage(load(model), "drag-leg")
    check_folder_target(out_dir or f"out/{m.name}", parents=out_dir is None)
    check_full_rotation(m)
    if rpm is not None and not (np.isfinite(rpm) and rpm > 0):
        raise ModelError(f"--rpm: the crank speed must be positive, got {rpm}")
    motors = _motors(motor, rpm)
    with Reporter(err, f"{m.name}: analysing") as bar:
        study = drag_leg_study(m, terrain, motors, weight=weight, cycles=cycles, steps=steps, seed=seed, progress=bar)
        results = study.results
        bar.stage("writing the report")
        folder = write_report(results, out_dir or f"out/{m.name}", parents=out_dir is None, fmt=fmt)
    t = Table(title=f"{m.name}: torque in N·mm, energy per cycle in mJ, speeds in rpm and mm/s")
    for c in ("scenario", "τ peak", "τ RMS", "E/cycle", "crank", "body"):
        t.add_column(c, justify="right", no_wrap=True)
    for name, r in results.items():
        s = r.summary
        t.add_row(name, f"{1000 * s['torque_peak_Nm']:.1f}", f"{1000 * s['torque_rms_Nm']:.1f}",
                  f"{1000 * s['energy_per_cycle_J']:.2f}", f"{s['crank_speed_mean_rpm']:.2f}",
                  f"{1000 * s['mean_forward_speed_mps']:.1f}")
    out.print(t)
    s0 = next(iter(results.values())).summary
    out.print(f"gait: stroke {1000 * s0['stroke_m']:.1f} mm, step height {1000 * s0['step_height_m']:.1f} mm, "
              f"duty factor {s0['duty_factor']:.2f} ({s0['stance_definition']})")
    for name, r in results.items():
        if r.summary["stalled"]:
            err.print(f"warning: {name}: the motor stalls at crank angle {r.summary['stalled_at_deg']:.1f} deg "
                      f"after {r.summary['duration_s']:.3f} s ({r.motor})")
    out.print(f"report: {folder}/ (summary.json, {len(results)} CSV files, figures)")



@app.command()
def walk(
    model: ModelArg = "paper_walker",
    terrain: Annotated[str, typer.Option("--terrain", help="flat, rough, iso8608:C, sinusoid:A_mm:L_mm, step:H_mm[:X_m], "
                                         "slope:DEG, random:A_mm, fractal:RMS_mm[:H], csv:FILE.")] = "flat",
    motor: Annotated[str | None, typer.Option("--motor", help="ideal, dc or dc:STALL_NM:NO_LOAD_RPM:GEAR[:EFF[:ROTOR]] "
                                              "(default: the model's).")] = None,
    rpm: Annotated[float | None, typer.Option(
        "--rpm", parser=unit_parser("--rpm", "angular_speed", "rpm"), help="Crank speed of the ideal motor (rpm).")] = None,
    seconds: Annotated[float, typer.Option(
        "--seconds", parser=unit_parser("--seconds", "time", "s"), help="Simulated time (s).")] = 10.0,
    dt: Annotated[float, typer.Option(
        "--dt", parser=unit_parser("--dt", "time", "s"), help="Time step (s).")] = 2.5e-4,
    right: Annotated[str | None, typer.Option("--right", help="A second profile for the right track (y < 0); "
                                              "--terrain is then the left one.")] = None,
    ground_preset: Annotated[str, typer.Option("--ground", help="hard_floor, grass, loose_soil, or MU:TIMECONST_S[:DAMPRATIO] "
                                               "(friction and MuJoCo's contact time constant).")] = "hard_floor",
    seed: Annotated[int, typer.Option("--seed", help="Seed of a random terrain (the first, with --seeds).")] = 1,
    seeds: Annotated[int, typer.Option("--seeds", help="Monte Carlo over this many terrain seeds.")] = 1,
    dask: Annotated[str | None, typer.Option("--dask", help="Run the seeds on Dask: 'local' or a scheduler address.")] = None,
    out_dir: Annotated[str | None, typer.Option("--out", help="Write walk CSV, summary.json and figures here.")] = None,
    figures: Annotated[str, typer.Option("--figures", help="Format of the report's figures: png, svg or pdf.")] = "png",
    yes: Annotated[bool, typer.Option("--yes", help="Run walks estimated to take over an hour.")] = False,
    json_out: JsonOpt = False,
) -> None:
    """A walking machine on MuJoCo: body motion, foot forces, stability, torque and energy."""
    from ..studies import walks
    from ..studies.base import default_workers

    fmt = _figure_format(figures)

    from ..io import load

    w = _walker(load(model), "walk")
    if int(seeds) != seeds or not 1 <= seeds <= 10000:
        raise ModelError(f"--seeds: expected 1 to 10000, got {seeds}")
    mot = _walk_motor(motor, w.motor)
    if rpm is not None:
        from ..drive import IdealMotor

        if motor not in (None, "ideal"):
            raise ModelError("--rpm sets the ideal motor's speed; use it with --motor ideal")
        mot = IdealMotor(rpm=rpm)
    if out_dir is not None:
        from ..safefile import check_folder_target

        check_folder_target(out_dir)
    gnd = _ground(ground_preset)
    from ..sweep import check_walk_cost

    check_walk_cost(w, seconds, dt, walks=seeds, yes=yes)  # over an hour: refused with the estimate unless --yes
    with Reporter(err, f"{w.name}: walking") as bar:
        study = walks(w, terrain, right=right, seeds=seeds, seed=seed, motor=mot, seconds=seconds, dt=dt,
                      ground_preset=gnd, dask=dask, workers=default_workers(), progress=bar)
    results = study.results
    rows = {(f"seed {seed + k}" if seeds > 1 else "walk"): r.summary for k, r in enumerate(results)}
    if out_dir is not None:
        from ..report import write_walk_report

        folder = write_walk_report(study.walks, study.terrains, out_dir, machine=w, fmt=fmt)
        out.print(f"wrote {folder}/")
    if json_out:
        _dump(rows if seeds > 1 else rows["walk"])
        return
    out.print(_walk_table(f"{w.name} on {results[0].terrain} ({results[0].motor}, ground {results[0].ground})", rows))
    if seeds > 1:
        _print_intervals([r.summary for r in results])
    _warn_walks({f"run {k + 1}": r.summary for k, r in enumerate(results)}, "each run's status and detail with --json")


def _warn_walks(summaries: dict[str, Any], where: str) -> None:
    """One warning line per status some walks ended in (not ``ok``): the walk and its detail,
    or, for several, how many, which, the first's detail and ``where`` the rest are."""
    by: dict[str, list[str]] = {}
    for k, s in summaries.items():
        if s["status"] != "ok":
            by.setdefault(str(s["status"]), []).append(k)
    for status, names in by.items():
        first = summaries[names[0]]["status_detail"]
        if len(names) == 1:
            err.print(f"warning: {names[0]}: {status}: {first}", markup=False, highlight=False, soft_wrap=True)
            continue
        which = ", ".join(names) if len(names) <= 4 else f"{', '.join(names[:3])}, ... {names[-1]}"
        err.print(f"warning: {len(names)} of {len(summaries)} walks {status} ({which}); {names[0]}: {first}; {where}",
                  markup=False, highlight=False, soft_wrap=True)


def _print_intervals(summaries: list[Any]) -> None:
    """Per headline figure the mean over the seeds ± the half-width of its 95 % interval, as
    ``leglab analyze`` quotes the rough ground (a figure not finite in every walk is left out)."""
    import math

    from ..studies.stats import flat_numbers, headline, label, mean_interval

    rows = [flat_numbers(s) for s in summaries]
    for key in rows[0]:
        vals = [r.get(key, math.nan) for r in rows]
        if not headline(key) or not all(math.isfinite(v) for v in vals):
            continue
        name, unit, k = label(key)
        i = mean_interval(vals)
        out.print(f"{name}: {k * i.mean:.4g} ± {k * i.half_width:.3g}{f' {unit}' if unit else ''} (mean ± 95 % interval "
                  f"over {i.n} seeds; min {k * min(vals):.4g}, max {k * max(vals):.4g})")


def _figure_format(name: str) -> str:
    from ..plot import FIGURE_FORMATS

    fmt = name.lower().lstrip(".")
    if f".{fmt}" not in FIGURE_FORMATS:
        raise ModelError(f"--figures: expected one of {', '.join(f[1:] for f in FIGURE_FORMATS)}, got {name!r}")
    return fmt


def _ground(spec: str) -> Any:
    """A ground preset name, or MU:TIMECONST[:DAMPRATIO]."""
    from ..walker.ground import Ground, ground

    if ":" not in spec:
        return ground(spec)
    vals = _numbers(spec.replace(":", ","), "--ground MU:TIMECONST[:DAMPRATIO]")
    if len(vals) not in (2, 3):
        raise ModelError("--ground: give a preset (hard_floor, grass, loose_soil) or MU:TIMECONST_S[:DAMPRATIO]")
    return Ground("custom", mu=float(vals[0]), timeconst=float(vals[1]), dampratio=float(vals[2]) if len(vals) == 3 else 1.0)


def _compare_labels(args: list[str], walkers: list[Any]) -> dict[str, Any]:
    """Label -> machine: each by its name; machines that share a name by the argument as typed."""
    if len(args) < 2:
        raise ModelError(f"compare: give at least two machines (built-in names or walker YAML files), got {len(args)}")
    labels: dict[str, Any] = {}
    names = [w.name for w in walkers]
    for arg, w in zip(args, walkers, strict=True):
        lab = w.name if names.count(w.name) == 1 else arg
        if lab in labels:
            raise ModelError(f"compare: {arg!r} is given twice")
        labels[lab] = w
    return labels


def _check_compare_cost(machines: dict[str, Any], terrains: list[str], seeds: int, seconds: float, yes: bool,
                        sensitivity_seeds: int | None = None) -> None:
    """Refuse a comparison estimated at over an hour (the walks one after the other) unless
    ``--yes``; ``sensitivity_seeds``: the sensitivity check's seeds, its walks counted too."""
    from ..studies.compare import random_terrain
    from ..studies.main_job import sensitivity_range
    from ..sweep import estimate_walk_seconds

    if not (math.isfinite(seconds) and seconds > 0):
        raise ModelError(f"--seconds: expected a positive time, got {seconds:g} s")
    if not 1 <= seeds <= 1000:
        raise ModelError(f"--seeds: expected 1 to 1000, got {seeds}")
    per = sum(seeds if random_terrain(t) else 1 for t in terrains)
    if sensitivity_seeds is not None:
        settings = sum(len(v) for v in sensitivity_range().values())
        per += settings * sum(min(sensitivity_seeds, seeds) if random_terrain(t) else 1 for t in terrains)
    est = sum(estimate_walk_seconds(len(w.legs), seconds, 2.5e-4, per) for w in machines.values())
    if est > 3600 and not yes:
        raise ModelError(f"compare: {per * len(machines)} walks of {seconds:g} s: about {est / 3600:.1f} h of computing "
                         "on this machine (more than 1 h); fewer seeds, shorter walks, or --yes to run it")


def _compare_table(r: Any) -> Table:
    """A row per machine x terrain: each figure's mean ± the half-width of its 95 % interval (one
    walk on a terrain with no random part: its value, exact)."""
    from ..studies.compare import figure_label

    t = Table(title=f"{', '.join(r.machines)}: {len(r.seeds)} seeds of {r.seconds:g} s on the random terrains, the first "
              f"{r.settle:g} s cut", caption="±: half-width of the 95 % Student t interval over the seeds (no ±: one walk, "
              "the terrain has no random part); n/a: not finite in some walk", box=None, padding=(0, 1))
    t.add_column("machine", no_wrap=True)
    t.add_column("terrain", no_wrap=True)
    for k in r.metrics:
        name, unit, _ = figure_label(k)
        t.add_column(f"{name}{f', {unit}' if unit else ''}", justify="right")
    for c in r.cells.values():
        cells = []
        for k in r.metrics:
            i, f = c.stats[k], figure_label(k)[2]
            cells.append("n/a" if i is None else f"{f * i.mean:.3g}" + ("" if i.n < 2 else f" ± {f * i.half_width:.2g}"))
        t.add_row(c.machine, c.terrain, *cells)
    return t


@app.command()
def compare(
    models: Annotated[list[str], typer.Argument(help="Two or more machines: built-in walker names or walker YAML files.")],
    terrain: Annotated[list[str] | None, typer.Option("--terrain", help="A terrain (repeat): flat, iso8608:C, rough, "
                                                      "sinusoid:A_mm:L_mm, ... (default: flat and iso8608:C).")] = None,
    seeds: Annotated[int, typer.Option("--seeds", help="Seeds per random terrain, the same for every machine (>= 2).")] = 8,
    seed: Annotated[int, typer.Option("--seed", help="First terrain seed.")] = 1,
    seconds: Annotated[float, typer.Option(
        "--seconds", parser=unit_parser("--seconds", "time", "s"), help="Length of each walk (s); the start-up (--settle) "
                                                                        "is cut.")] = 8.0,
    settle: Annotated[float, typer.Option(
        "--settle", parser=unit_parser("--settle", "time", "s"), help="Start-up left out of every figure (s).")] = 1.0,
    ground_preset: Annotated[str, typer.Option("--ground", help="hard_floor, grass, loose_soil, or MU:TIMECONST_S[:DAMPRATIO] "
                                               "(the same for every machine).")] = "hard_floor",
    out_dir: Annotated[str | None, typer.Option("--out", help="Report folder (default out/compare_<machines>).")] = None,
    figures: Annotated[str, typer.Option("--figures", help="Format of the figure: png, svg or pdf.")] = "png",
    sensitivity: Annotated[bool, typer.Option(
        "--sensitivity", help="Also compare at each end of the ground's contact stiffness (2 and 50 time steps) and "
                              "friction (0.3, 0.6): does each verdict hold across that range?")] = False,
    sensitivity_seeds: Annotated[int | None, typer.Option(
        "--sensitivity-seeds", help="Seeds per random terrain at each varied setting (>= 2, at most --seeds; "
                                    "default 4).")] = None,
    yes: Annotated[bool, typer.Option("--yes", help="Run walks estimated to take over an hour.")] = False,
    json_out: JsonOpt = False,
) -> None:
    """Machines compared on the same ground: speed, cost of transport, torque, stability, heave, pitch.

    Each machine walks once on each terrain with no random part (flat) and once per seed on each
    random one (the same seeds for every machine); every figure is the mean with its 95 %
    interval over the seeds, and every pair of machines gets a verdict from the interval of
    their paired difference (separated when it excludes 0)."""
    from ..io import load
    from ..report import write_comparison_report
    from ..safefile import check_folder_target
    from ..studies.compare import compare_machines
    from ..studies.main_job import SENSITIVITY_SEEDS

    fmt = _figure_format(figures)
    machines = _compare_labels(list(models), [_walker(load(m), "compare") for m in models])
    target = out_dir or f"out/compare_{'_'.join(w.name for w in machines.values())}"[:120]
    check_folder_target(target, parents=out_dir is None)  # refuse a user's folder before any work
    terrains = list(terrain) if terrain else ["flat", "iso8608:C"]
    if sensitivity_seeds is not None and not sensitivity:
        warn("--sensitivity-seeds does nothing without --sensitivity")
    sens_seeds = SENSITIVITY_SEEDS if sensitivity_seeds is None else sensitivity_seeds
    _check_compare_cost(machines, terrains, seeds, seconds, yes, sens_seeds if sensitivity else None)
    gnd = _ground(ground_preset)
    with Reporter(err, "comparing: walking") as bar:
        result = compare_machines(machines, terrains, seeds=seeds, seed=seed, seconds=seconds, settle=settle,
                                  ground_preset=gnd, sensitivity=sensitivity, sensitivity_seeds=sens_seeds,
                                  progress=lambda what, done: bar(what, 0.95 * done))
        bar.stage("writing the report", 0.95)
        folder = write_comparison_report(result, target, parents=out_dir is None, fmt=fmt)
        bar.stage("report written", 1.0)
    if json_out:
        _dump({"report": str(folder), "rows": [c.to_dict() for c in result.cells.values()],
               "pairs": [p.to_dict() for p in result.pairs],
               "sensitivity": None if result.sensitivity is None else result.sensitivity.to_dict()})
        return
    out.print(_compare_table(result))
    for line in result.verdicts():
        out.print(line, markup=False, highlight=False)
    _warn_status(result)
    out.print(f"report: {folder}/ (summary.json, compare.csv, compare.{fmt})")


def _warn_status(result: Any) -> None:
    """One warning per machine x terrain whose walks did not all end ``ok`` (counts by status)."""
    from collections import Counter

    for c in result.cells.values():
        bad = Counter(s for s in c.status if s != "ok")
        if bad:
            what = ", ".join(f"{n} {s}" for s, n in bad.items())
            err.print(f"warning: {c.machine} on {c.terrain}: {what} of {len(c.status)} walks (see summary.json)",
                      markup=False, highlight=False)
