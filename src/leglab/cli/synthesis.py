"""Design commands: dimensional synthesis and sweeps. The synthesis itself is a study
(:mod:`leglab.studies.synthesis`); here the options are parsed, the design saved, drawn and printed."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.table import Table

from ..errors import ModelError
from ._common import (
    JsonOpt,
    ModelArg,
    _dump,
    _linkage,
    _quantity,
    _targets,
    _vary,
    _version_string,
    _walker,
    app,
    err,
    out,
)
from ._progress import Reporter

if TYPE_CHECKING:
    from ..studies.synthesis import SynthesisStudyResult


def _model_file(model: str) -> tuple[str | None, str]:
    """The text of the model's file (None for a URDF or the like) and the length unit it declares
    (m by default): the synthesised design is saved in that unit, its comments kept."""
    from .. import yamlread
    from ..io import list_models, zoo_path

    p = Path(model)
    if p.suffix.lower() in (".yaml", ".yml") and p.is_file():
        text, where = p.read_text(encoding="utf-8"), str(p)
    elif model in list_models():
        zp = zoo_path(model)
        text, where = zp.read_text(encoding="utf-8"), zp.name
    else:
        return None, "m"
    data = yamlread.read(text, where)
    units = data.get("units") if isinstance(data, dict) else None
    unit = units.get("length", "m") if isinstance(units, dict) else "m"
    return text, (unit if unit in ("m", "cm", "mm") else "m")


def _read_points(path: str, unit: str) -> tuple[Any, Any]:
    """Targets (K, 2) in m and crank angles (K,) in rad or None, from a CSV with the header
    x,y or x,y,theta (lengths in the model file's units, angles in degrees)."""
    import csv

    import numpy as np

    from ..studies.synthesis import LENGTH_SCALE

    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ModelError(f"--through {path}: cannot read: {exc}") from None
    if len(text) > 10_000_000:
        raise ModelError(f"--through {path}: too large for a list of target points")
    rows = [r for r in csv.reader(text.splitlines()) if r and any(c.strip() for c in r)]
    if not rows:
        raise ModelError(f"--through {path}: empty; expected a header x,y or x,y,theta and one point per line")
    head = [c.strip().lower() for c in rows[0]]
    if head not in (["x", "y"], ["x", "y", "theta"]):
        raise ModelError(f"--through {path}: the header must be x,y or x,y,theta (theta in degrees), got {','.join(rows[0])[:80]!r}")
    vals = []
    for n, r in enumerate(rows[1:], start=2):
        if len(r) != len(head):
            raise ModelError(f"--through {path}: line {n} has {len(r)} values, expected {len(head)}")
        try:
            v = [float(c) for c in r]
        except ValueError:
            raise ModelError(f"--through {path}: line {n}: not a number in {','.join(r)[:80]!r}") from None
        if not all(np.isfinite(v)):
            raise ModelError(f"--through {path}: line {n}: not a finite number")
        vals.append(v)
    if len(vals) < 2:
        raise ModelError(f"--through {path}: give at least two points")
    a = np.array(vals)
    pts = a[:, :2] / LENGTH_SCALE[unit]
    return pts, (np.radians(a[:, 2]) if a.shape[1] == 3 else None)


@app.command()
def synth(
    model: ModelArg,
    vary: Annotated[list[str], typer.Option("--vary", help="NAME=LOW:HIGH, e.g. BC=38mm:45mm; for --through also "
                                            "phase, rotation (angles, e.g. -30deg:30deg), shift_x, shift_y (repeat).")],
    target: Annotated[list[str] | None, typer.Option("--target", help="stroke=60mm, step_height>=20mm, torque_peak=min, "
                                                     "... (repeat).")] = None,
    through: Annotated[str | None, typer.Option("--through", help="CSV of target points, header x,y or x,y,theta "
                                                "(the model file's length unit, theta in degrees): path generation.")] = None,
    constraint: Annotated[list[str] | None, typer.Option("--constraint", help="min_transmission_angle=20deg, "
                                                         "max_foot_speed_ratio=3, full_rotation=1.")] = None,
    budget: Annotated[int | None, typer.Option("--budget", help="Design evaluations, a hard cap (default 5000); for a "
                                               "machine (--objective) the designs walked (default 32).")] = None,
    tolerance: Annotated[str | None, typer.Option("--tolerance", help="With --through: a point is met within this "
                                                  "distance (e.g. 0.5mm; default 0.1 % of the points' spread).")] = None,
    seed: Annotated[int, typer.Option("--seed")] = 0,
    method: Annotated[str | None, typer.Option("--method", help="de (differential evolution) or nsga2 (a Pareto front); "
                                               "default de, for a machine nsga2 with several objectives.")] = None,
    pareto: Annotated[bool, typer.Option("--pareto", help="Same as --method nsga2.")] = False,
    output: Annotated[str, typer.Option("-o", "--output", "--out", help="The best design, YAML (a machine: the walker "
                                        "file, its leg beside it as NAME_leg.yaml).")] = "best.yaml",
    plot_to: Annotated[str | None, typer.Option("--plot", help="The figure (before and after): .png, .svg or .pdf "
                                                "(default: beside the design, as .png).")] = None,
    json_out: JsonOpt = False,
    force: Annotated[bool, typer.Option("--force", help="Replace an existing file leglab did not write.")] = False,
    objective: Annotated[list[str] | None, typer.Option("--objective", help="A walker: a walk figure to minimise over "
                                                        "the terrain's seeds (cost_of_transport, torque_rms, "
                                                        "torque_band_peak, ...; repeat): machine synthesis.")] = None,
    terrain: Annotated[str, typer.Option("--terrain", help="Machine synthesis: the ground the walks are on.")] = "iso8608:C",
    seeds: Annotated[int, typer.Option("--seeds", help="Machine synthesis: training terrain seeds 1..N.")] = 8,
    held_out: Annotated[int | None, typer.Option("--held-out", help="Machine synthesis: held-out seeds from 1001 "
                                                 "(default as many as --seeds).")] = None,
    seconds: Annotated[float, typer.Option("--seconds", help="Machine synthesis: each walk's length (s).")] = 4.0,
    settle: Annotated[float, typer.Option("--settle", help="Machine synthesis: start-up left out of each walk's "
                                          "figures (s).")] = 1.0,
    screen: Annotated[int, typer.Option("--screen", help="Machine synthesis: designs of the quasi-static Sobol "
                                        "screen.")] = 1024,
    workers: Annotated[int | None, typer.Option("--workers", help="Machine synthesis: processes walking at once "
                                                "(default 2).")] = None,
) -> None:
    """Dimensional synthesis: link lengths for the wanted gait and torque (--target), or a foot
    path through ordered points (--through); for a walker with --objective, the machine's leg for
    walk figures on rough ground (quasi-static screen, MuJoCo walks, held-out seeds)."""
    from ..walker import Walker

    if objective:
        _synth_machine(model, vary, objective, constraint, terrain, seeds, held_out, budget, seconds, settle, screen,
                       _machine_method(method, pareto, target, through), seed, workers, output, plot_to, json_out, force)
        return
    budget, method = _gait_defaults(budget, method, pareto)
    if Path(output).suffix.lower() not in (".yaml", ".yml"):
        raise ModelError(f"-o {output}: the design is written as YAML; give a .yaml file (the figure goes beside it, or to --plot)")
    if (through is None) == (not target):
        raise ModelError("synth: give --target (gait and torque) or --through points.csv (a foot path), not both; for a "
                         "walker, --objective (walk figures, machine synthesis)")
    if method not in ("de", "nsga2"):
        raise ModelError(f"--method: expected de or nsga2, got {method!r}")
    if through is not None and method != "de":
        raise ModelError("--method nsga2 takes --target metrics (several objectives); a path has one error: use de")
    from ..plot import check_figure_path

    fig_path = Path(output).with_suffix(".png") if plot_to is None else Path(plot_to)
    check_figure_path(fig_path)
    if fig_path.resolve() == Path(output).resolve():
        raise ModelError(f"--plot {plot_to}: the figure would replace the design; give another file")
    for p, opt in ((Path(output), "-o"), (fig_path, "--plot")):
        _new_output(p, opt, force)

    from ..io import load

    loaded = load(model)
    source, unit = _model_file(model)
    if through is not None:
        m = _linkage(loaded, "synth --through")
        tol = None if tolerance is None else _quantity(tolerance, "--tolerance")
        _synth_path(m, through, vary, budget, seed, output, fig_path, unit, json_out, tol, source)
        return
    machine = loaded if isinstance(loaded, Walker) else None
    m = machine.legs[0].linkage if machine is not None else _linkage(loaded, "synth")
    _synth_gait(machine, m, vary, target or [], constraint, budget, seed, method, output, fig_path, unit, json_out,
                None if machine is not None else source)


NOT_MET = 1
"""Exit code of ``leglab synth`` when a target is not met (a gait target, or a point of
``--through`` farther than the tolerance): the best design found is saved and reported all
the same (bad input exits 2, as everywhere)."""


def _new_output(path: Path, opt: str, force: bool) -> None:
    """A synthesised design (or its figure) is a result: an existing file at ``path`` is
    replaced only with ``--force``, even one leglab wrote (then the usual checks of
    :func:`~leglab.safefile.check_file_target`)."""
    from ..safefile import check_file_target

    if not force and (path.exists() or path.is_symlink()):
        raise ModelError(f"{opt} {path}: exists; synth never replaces a file without --force (give another name or --force)")
    check_file_target(path, force=force)


def _synth_path(m: Any, through: str, vary: list[str], budget: int, seed: int, output: str, fig_path: Path, unit: str,
                json_out: bool, tolerance: float | None = None, source: str | None = None) -> None:
    from ..io import save
    from ..studies.synthesis import LENGTH_SCALE, path_synthesis

    pts, timing = _read_points(through, unit)
    bounds = _vary(vary, angles=("phase", "rotation"))
    with Reporter(err, f"{m.name}: path synthesis") as bar:
        bar.note(f"{m.name}: path synthesis ({budget:,} evaluations)")
        study = path_synthesis(m, pts, vary=bounds, timing=timing, budget=budget, seed=seed, tolerance=tolerance, unit=unit)
    res, k = study.result, LENGTH_SCALE[unit]
    assert res.error is not None and res.targets is not None and res.reached is not None
    assert res.met is not None and res.tolerance is not None
    path_out = save(study.model, output, length=unit, like=source)  # a new file, or --force given
    _figure(study, fig_path, k, unit, targets=res.targets, reached=res.reached,
            title=f"{m.name}: through {len(pts)} points, error {res.error * k * k:.3g} {unit}^2")
    if json_out:
        _path_json(study, path_out, fig_path, unit, timed=timing is not None)
    else:
        _path_table(study, unit)
        out.print(f"wrote {path_out} and {fig_path}")
    missed = int((~res.met).sum())
    if missed:
        err.print(f"not met: {missed} of {len(pts)} points farther than {res.tolerance * k:.3g} {unit} "
                  f"(exit code {NOT_MET}; the design is saved all the same)")
        raise typer.Exit(NOT_MET)


def _path_json(study: SynthesisStudyResult, path_out: Path, fig_path: Path, unit: str, *, timed: bool) -> None:
    """The path study as JSON: lengths in the model file's unit (and the error in m^2), angles both ways."""
    import numpy as np

    from ..studies.synthesis import LENGTH_SCALE

    res, k = study.result, LENGTH_SCALE[unit]
    assert res.error is not None and res.theta is not None and res.targets is not None and res.reached is not None
    assert res.distance is not None and res.met is not None and res.tolerance is not None
    _dump({"model": str(path_out), "figure": str(fig_path), "unit": unit,
           f"error_{unit}2": res.error * k * k, "error_m2": res.error,
           "matched_crank_angles_deg": np.degrees(res.theta).tolist(), "matched_crank_angles_rad": res.theta.tolist(),
           "timed": timed, "crank_sense": res.sense,
           f"targets_{unit}": (res.targets * k).tolist(), f"reached_{unit}": (res.reached * k).tolist(),
           f"distance_{unit}": (res.distance * k).tolist(), "met": [bool(v) for v in res.met],
           f"tolerance_{unit}": res.tolerance * k, "design": res.design, "evaluations": res.nfev})


def _path_table(study: SynthesisStudyResult, unit: str) -> None:
    """The path study as a table: each point, its crank angle, where the foot is, met or not; the
    design variables before and after."""
    import numpy as np

    from ..studies.synthesis import LENGTH_SCALE

    res, m, k = study.result, study.start, LENGTH_SCALE[unit]
    assert res.error is not None and res.theta is not None and res.targets is not None and res.reached is not None
    assert res.distance is not None and res.met is not None and res.tolerance is not None
    pts = res.targets
    t = Table(title=f"{m.name}: foot path through {len(pts)} points ({res.nfev:,} evaluations); error "
                    f"{res.error * k * k:.4g} {unit}^2")
    for c in ("#", f"target ({unit})", "crank (deg)", f"reached ({unit})", f"distance ({unit})", "met"):
        t.add_column(c, justify="right")
    for i in range(len(pts)):
        t.add_row(str(i + 1), f"{pts[i, 0] * k:.4g}, {pts[i, 1] * k:.4g}", f"{np.degrees(res.theta[i]):.2f}",
                  f"{res.reached[i, 0] * k:.4g}, {res.reached[i, 1] * k:.4g}", f"{res.distance[i] * k:.3g}",
                  "yes" if res.met[i] else "no")
    out.print(t)
    for name, v in res.design.items():
        before_v = m.phase if name == "phase" else (0.0 if name in ("rotation", "shift_x", "shift_y") else m.param(name))
        if name in ("phase", "rotation"):
            out.print(f"  {name}: {np.degrees(before_v):.6g} -> {np.degrees(v):.6g} deg")
        else:
            out.print(f"  {name}: {before_v * k:.6g} -> {v * k:.6g} {unit}")
    missed = int((~res.met).sum())
    if missed:
        out.print(f"{missed} of {len(pts)} points missed by more than {res.tolerance * k:.3g} {unit}")


def _figure(study: SynthesisStudyResult, fig_path: Path, k: float, unit: str, **kw: Any) -> None:
    """The before-and-after figure of a synthesis study, written to ``fig_path``."""
    import matplotlib.pyplot as plt

    from .. import plot
    from ..plot import plot_before_after

    fig, ax = plt.subplots(figsize=(6, 4.5))
    plot_before_after(study.before, study.after, scale=k, unit=unit, ax=ax, **kw)
    plot.save_figure(fig, str(fig_path))
    plt.close(fig)


def _constraints(constraint: list[str] | None) -> dict[str, Any]:
    """--constraint NAME=VALUE options: full_rotation a yes/no, the others quantities (SI)."""
    from ..units import DIMENSION_OF

    cons: dict[str, Any] = {}
    for c in constraint or []:
        name, _, v = c.partition("=")
        key = name.strip()
        if key == "full_rotation":
            cons[key] = v.strip() not in ("0", "false")
        else:
            cons[key] = _quantity(v, f"--constraint {key}", DIMENSION_OF.get(key, "length"))
    return cons


def _synth_gait(machine: Any, m: Any, vary: list[str], target: list[str], constraint: list[str] | None, budget: int,
                seed: int, method: str, output: str, fig_path: Path, unit: str, json_out: bool, source: str | None = None) -> None:
    from ..io import save
    from ..studies.synthesis import LENGTH_SCALE, gait_synthesis

    bounds = _vary(vary)
    cons = _constraints(constraint)
    targets = _targets(target)
    with Reporter(err, f"{m.name}: synthesis") as bar:

        def cb(evals: int, val: float) -> bool:
            bar(f"{m.name}: synthesis ({evals:,} evaluations, score {val:.3g})", min(evals / max(budget, 1), 1.0))
            return False

        study = gait_synthesis(machine if machine is not None else m, vary=bounds, targets=targets, constraints=cons,
                               budget=budget, seed=seed, method=method, callback=cb, purpose=", ".join(target))
    k = LENGTH_SCALE[unit]
    path_out = save(study.model, output, length=unit, like=source)  # a new file, or --force given
    _figure(study, fig_path, k, unit)
    if json_out:
        _gait_json(study, path_out, fig_path)
    else:
        _gait_table(study, targets, bounds, k, unit)
        out.print(f"wrote {path_out} and {fig_path}")
    missed = [key for key, ok in study.met.items() if ok is False]
    if missed:
        err.print(f"not met: {', '.join(missed)} (exit code {NOT_MET}; the best design found is saved all the same)")
        raise typer.Exit(NOT_MET)


def _gait_json(study: SynthesisStudyResult, path_out: Path, fig_path: Path) -> None:
    """The gait study as JSON: SI values, the unit in every key (ok is a yes/no)."""
    from ..units import DIMENSION_OF

    res = study.result
    sfx = {"length": "_m", "angle": "_rad", "torque": "_Nm", "dimensionless": "", "count": ""}

    def keyed(metrics: dict[str, Any]) -> dict[str, Any]:
        suffix = {n: sfx[DIMENSION_OF.get(n, "dimensionless")] for n in metrics} | {"max_foot_speed": "_m_per_rad", "ok": ""}
        return {f"{n}{suffix[n]}": (bool(v) if n == "ok" else v) for n, v in metrics.items()}

    _dump({"model": str(path_out), "figure": str(fig_path), "metrics": keyed(res.metrics), "start": keyed(res.start_metrics),
           "parameters_m": dict(zip(res.model.parameter_names, res.model.params.tolist(), strict=True)),
           "evaluations": res.nfev, "objective": res.fun, "met": study.met,
           "pareto": None if res.pareto is None else res.pareto.to_dict(orient="list")})


def _gait_table(study: SynthesisStudyResult, targets: dict[str, Any], bounds: dict[str, Any], k: float, unit: str) -> None:
    """The gait study as a table: each target before and after, and the varied dimensions."""
    import numpy as np

    from ..units import DIMENSION_OF

    res, m = study.result, study.start

    def shown(key: str, v: float | None) -> str:
        if v is None:
            return "-"
        d = DIMENSION_OF.get(key, "dimensionless")
        if d == "length":
            return f"{v * k:.5g} {unit}"
        if d == "angle":
            return f"{np.degrees(v):.4g} deg"
        return f"{v:.5g}" + (" N m" if d == "torque" else "")

    assert res.feasible_fraction is not None
    t = Table(title=f"{m.name}: before and after ({res.nfev:,} evaluations, {res.feasible_fraction:.0%} feasible)")
    for c in ("metric", "target", "before", "after", "met"):
        t.add_column(c, justify="right")
    for key, want in targets.items():
        wtxt = want if isinstance(want, str) else (f"{want[0]} {shown(key, want[1])}" if isinstance(want, tuple)
                                                   else shown(key, want))
        met = study.met[key]
        t.add_row(key, wtxt, shown(key, res.start_metrics.get(key)), shown(key, res.metrics.get(key)),
                  "-" if met is None else ("yes" if met else "no"))
    for name in bounds:
        t.add_row(name, "", f"{m.param(name) * k:.6g} {unit}", f"{res.model.param(name) * k:.10g} {unit}", "")
    out.print(t)
    if res.pareto is not None:
        feasible = round(res.feasible_fraction * res.nfev)
        out.print(f"Pareto front: {len(res.pareto):,} of the {feasible:,} feasible designs evaluated "
                  "(the design saved is the front's compromise)")


def _gait_defaults(budget: int | None, method: str | None, pareto: bool) -> tuple[int, str]:
    """The budget (5000) and method (de; nsga2 with --pareto) of a linkage synthesis."""
    return 5000 if budget is None else budget, "nsga2" if pareto else (method or "de")


def _machine_method(method: str | None, pareto: bool, target: list[str] | None, through: str | None) -> str | None:
    """The search of a machine synthesis (None: by the number of objectives); --target and --through are not its options."""
    if target or through is not None:
        raise ModelError("synth: --objective (a machine's walk figures) takes neither --target nor --through")
    return "nsga2" if pareto else method


def _machine_constraints(items: list[str] | None) -> dict[str, tuple[str, float]]:
    """``--constraint NAME>=VALUE`` / ``NAME<=VALUE`` of a machine synthesis, the value in SI (a
    length for a margin, a torque for a torque, else a bare number in SI)."""
    import re

    from ..studies.machine_synthesis import figure_key

    out: dict[str, tuple[str, float]] = {}
    for it in items or []:
        m = re.fullmatch(r"\s*([A-Za-z_]+)\s*(<=|>=)\s*(.+)", it)
        if not m:
            raise ModelError(f"--constraint: expected NAME>=VALUE or NAME<=VALUE (e.g. stability_margin>=10mm), got {it!r}")
        name, op, val = m.groups()
        key = figure_key(name, constraint=True)
        dim = "length" if key.endswith("_m") else "torque" if key.endswith("_Nm") else "angle" if key.endswith("_rad") \
            else "dimensionless"
        out[key] = (op, _quantity(val, f"--constraint {name}", dim))
    return out


def _synth_machine(model: str, vary: list[str], objective: list[str], constraint: list[str] | None, terrain: str,
                   seeds: int, held_out: int | None, budget: int | None, seconds: float, settle: float, screen: int,
                   method: str | None, seed: int, workers: int | None, output: str, plot_to: str | None, json_out: bool,
                   force: bool) -> None:
    """``synth WALKER --objective ...``: the machine synthesis study, its walker file (and leg
    file beside it) saved, the table or JSON printed; exit :data:`NOT_MET` when a constraint is
    not met on the held-out seeds (or no design walked met them all in training)."""
    from ..io import load
    from ..studies.machine_synthesis import figure_key, machine_synthesis

    if Path(output).suffix.lower() not in (".yaml", ".yml"):
        raise ModelError(f"-o {output}: the machine is written as a YAML walker file; give a .yaml file")
    if plot_to is not None:
        raise ModelError("--plot: a machine synthesis draws no figure (its result is the table, or --json)")
    leg_path = Path(output).with_name(Path(output).stem + "_leg.yaml")
    for p in (Path(output), leg_path):
        _new_output(p, "-o", force)
    machine = _walker(load(model), "synth --objective")
    objectives = [figure_key(o) for o in objective]
    cons = _machine_constraints(constraint)
    source, _ = _model_file(model)
    if source is None:
        raise ModelError(f"{model}: a machine synthesis saves a walker file made from the walker's own file; give a .yaml walker")
    with Reporter(err, f"{machine.name}: machine synthesis") as bar:
        study = machine_synthesis(machine, vary=_vary(vary), objectives=objectives, constraints=cons, terrain=terrain,
                                  seeds=seeds, held_out=held_out, budget=32 if budget is None else budget,
                                  seconds=seconds, settle=settle, screen_size=screen, method=method, seed=seed,
                                  workers=workers, progress=bar)
    _machine_output(study, model, source, Path(output), leg_path, force, json_out)


def _machine_output(study: Any, model: str, source: str, walker_path: Path, leg_path: Path, force: bool,
                    json_out: bool) -> None:
    """The machine synthesis saved and printed; exit :data:`NOT_MET` when a constraint is not met."""
    walker_out, leg_out = _save_machine(study, model, source, walker_path, leg_path, force)
    if json_out:
        _dump(_machine_json(study, walker_out, leg_out))
    else:
        _machine_table(study)
        out.print(f"wrote {walker_out} (its leg: {leg_out})")
    missed = [k for k, ok in study.met.items() if not ok] + ([] if study.feasible else ["training"])
    if missed:
        err.print(f"not met: {', '.join(missed)} (exit code {NOT_MET}; the design chosen is saved all the same)")
        raise typer.Exit(NOT_MET)


def _leg_source(model: str, walker_text: str) -> tuple[str | None, str]:
    """The text of the walker's leg file (a zoo name or a file beside the walker file) and its length unit."""
    from .. import yamlread
    from ..io import list_models

    data = yamlread.read(walker_text, model)
    ref = data.get("leg") if isinstance(data, dict) else None
    if not isinstance(ref, str):
        entries = data.get("legs", []) if isinstance(data, dict) else []
        ref = next((e.get("leg") for e in entries if isinstance(e, dict) and isinstance(e.get("leg"), str)), None)
    if ref is None:
        return None, "m"
    if ref in list_models():
        return _model_file(ref)
    beside = Path(model).parent / ref
    return _model_file(str(beside)) if beside.is_file() else (None, "m")


def _save_machine(study: Any, model: str, source: str, walker_path: Path, leg_path: Path, force: bool) -> tuple[Path, Path]:
    """The chosen leg saved (:func:`leglab.io.save`, its file's comments kept) and the walker file
    beside it naming it; both read back and checked against the design, or neither is kept."""
    import numpy as np

    from ..io import load, save
    from ..io.walker import dumps_walker_in_place
    from ..safefile import atomic_write

    leg_text, unit = _leg_source(model, source)
    leg_out = save(study.leg, leg_path, length=unit, like=leg_text, force=force)
    m = study.machine
    text = dumps_walker_in_place(source, name=m.name, leg=leg_out.name,
                                 description=f"{study.start.description}; its leg synthesised by leglab ({leg_out.name})")
    try:
        walker_out = atomic_write(walker_path, text, force=force)
        back = load(walker_out)
        if [lg.name for lg in back.legs] != [lg.name for lg in m.legs] or not all(
                np.allclose(lg.linkage.params, study.leg.params, rtol=1e-12, atol=0.0) for lg in back.legs):
            walker_out.unlink(missing_ok=True)
            raise ModelError(f"{walker_path}: the walker read back differs from the design chosen; the files are not kept")
    except ModelError:
        leg_out.unlink(missing_ok=True)
        raise
    return walker_out, leg_out


def _shown(key: str, iv: Any, sign: bool = False) -> str:
    """An interval as the table shows it: mean [low, high] in the figure's display unit."""
    import math

    from ..studies.stats import label

    if iv is None:
        return "-"
    _, unit, k = label(key)
    f = "+.4g" if sign else ".4g"
    u = f" {unit}" if unit else ""
    if not math.isfinite(iv.half_width):
        return f"{k * iv.mean:{f}}{u}"
    return f"{k * iv.mean:{f}} [{k * iv.low:{f}}, {k * iv.high:{f}}]{u}"


def _machine_verdict(r: Any, key: str) -> str:
    """An objective beaten on the held-out seeds (by more than the half-width) or not; a constraint met or not."""
    from ..studies.stats import label

    if key in r.beats:
        return "beats the stock" if r.beats[key] else "not better by more than the half-width"
    op, v = r.constraints[key]
    _, unit, k = label(key)
    return f"{op} {k * v:.4g}{' ' + unit if unit else ''}: " + ("met" if r.met[key] else "not met")


def _machine_table(study: Any) -> None:
    """The machine synthesis as tables: each figure of the stock and chosen designs on the
    training and held-out seeds (95 % intervals), the paired difference, the counts and times."""
    from ..studies.stats import label

    r = study
    t = Table(title=f"{r.start.name} on {r.terrain}: stock against chosen ({r.method}, {r.walks.designs} designs walked; "
                    f"training seeds {r.training_seeds[0]}-{r.training_seeds[-1]}, held out "
                    f"{r.held_out_seeds[0]}-{r.held_out_seeds[-1]}; 95 % intervals)")
    for c in ("figure", "stock, training", "chosen, training", "stock, held out", "chosen, held out",
              "chosen - stock, held out", "verdict"):
        t.add_column(c, justify="right")
    for key in list(r.objectives) + [k for k in r.constraints if k not in r.objectives]:
        t.add_row(label(key)[0], _shown(key, r.stock_training.get(key)), _shown(key, r.training.get(key)),
                  _shown(key, r.stock_held_out.get(key)), _shown(key, r.held_out.get(key)),
                  _shown(key, r.difference.get(key), sign=True), _machine_verdict(r, key))
    out.print(t)
    for name, a, b in zip(r.names, r.x_start, r.x, strict=True):
        out.print(f"  {name}: {a * 1e3:.6g} -> {b * 1e3:.6g} mm")
    if r.is_stock:
        out.print("  the stock design was chosen: no other design walked did better in training")
    s0, s1, w = r.screen, r.search_screen, r.walks
    out.print(f"screen: {s0.screened} Sobol designs ({s0.locks} lock, {s0.cannot_stand} cannot stand, {s0.tips} tip, "
              f"{s0.passed} pass); the search's {s1.screened} proposals ({s1.locks} lock, {s1.cannot_stand} cannot stand, "
              f"{s1.tips} tip, {s1.passed} pass, {w.repeats} repeats not walked again)")
    out.print(f"walks: {w.designs} designs x {len(r.training_seeds)} seeds = {w.walks} ({w.failed_walks} failed), the "
              f"stock's {w.reference_walks} training walks, {w.held_out_walks} held-out: {w.total_walks} walks of "
              f"{r.seconds:g} s; wall time {r.times.total_s:.1f} s (screen {r.times.screen_s:.1f}, search "
              f"{r.times.search_s:.1f}, held out {r.times.held_out_s:.1f})")


def _machine_json(study: Any, walker_out: Path, leg_out: Path) -> dict[str, Any]:
    """The machine synthesis as JSON (SI, every interval a dict)."""
    from dataclasses import asdict

    from ..studies.stats import interval_dict

    r = study

    def ivs(d: dict[str, Any]) -> dict[str, Any]:
        return {k: interval_dict(v) for k, v in d.items()}

    return {"model": str(walker_out), "leg": str(leg_out), "terrain": r.terrain, "method": r.method,
            "seconds_per_walk": r.seconds, "training_seeds": list(r.training_seeds),
            "held_out_seeds": list(r.held_out_seeds), "objectives": list(r.objectives),
            "constraints": {k: list(v) for k, v in r.constraints.items()},
            "design_m": dict(zip(r.names, r.x.tolist(), strict=True)),
            "stock_m": dict(zip(r.names, r.x_start.tolist(), strict=True)), "is_stock": r.is_stock,
            "training": ivs(r.training), "stock_training": ivs(r.stock_training), "held_out": ivs(r.held_out),
            "stock_held_out": ivs(r.stock_held_out), "difference_held_out": ivs(r.difference),
            "difference_training": ivs(r.training_difference), "beats": r.beats, "met": r.met, "feasible": r.feasible,
            "screen": asdict(r.screen), "search_screen": asdict(r.search_screen),
            "walks": asdict(r.walks) | {"total_walks": r.walks.total_walks}, "wall_time_s": asdict(r.times),
            "held_out_failures": r.held_out_failures}


@app.command()
def sweep(
    model: ModelArg,
    vary: Annotated[list[str], typer.Option("--vary", help="NAME=LOW:HIGH (repeat).")],
    samples: Annotated[int | None, typer.Option("--samples", help="Random designs within the bounds.")] = None,
    grid: Annotated[int | None, typer.Option("--grid", help="Grid points per parameter.")] = None,
    metrics: Annotated[str | None, typer.Option("--metrics", help="Comma-separated metric names (default all).")] = None,
    dask: Annotated[str | None, typer.Option("--dask", help="Run on Dask: 'local' (a LocalCluster) or a scheduler address.")] = None,
    chunk: Annotated[int, typer.Option("--chunk", help="Designs per batch / task.")] = 20000,
    steps: Annotated[int, typer.Option("--steps", help="Crank angles per revolution.")] = 360,
    seed: Annotated[int | None, typer.Option("--seed")] = 0,
    sampler: Annotated[str, typer.Option("--sampler", help="How --samples are drawn: uniform, sobol or lhs "
                                         "(space-filling).")] = "uniform",
    output: Annotated[str, typer.Option("-o", "--output", help="sweep.csv or .parquet (needs pyarrow)")] = "sweep.csv",
    force: Annotated[bool, typer.Option("--force", help="Replace an existing file leglab did not write.")] = False,
    yes: Annotated[bool, typer.Option("--yes", help="Run a sweep estimated to take over an hour.")] = False,
) -> None:
    """Evaluate many design variants (batched; Dask when asked) into a table."""
    import time

    from ..safefile import check_file_target

    suffix = Path(output).suffix.lower()
    if suffix not in (".csv", ".parquet"):
        raise ModelError(f"-o {output}: a sweep table is .csv or .parquet")
    if suffix == ".parquet":
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise ModelError("-o *.parquet needs pyarrow (pip install 'leglab[dask]'); or write .csv") from None
    check_file_target(output, force=force)  # before the work: a directory or a missing folder fails now
    if suffix == ".csv":
        from ..sweep import check_sidecar

        check_sidecar(output)
    if dask is not None:
        from .._extras import require

        require("dask", "--dask")
    if dask is not None:
        from ..sweep import check_dask_address

        check_dask_address(dask)

    from .. import sweep as sw
    from ..io import load
    from ..walker import Walker

    loaded = load(model)
    m = loaded if isinstance(loaded, Walker) else _linkage(loaded, "sweep")
    mets = None if metrics is None else [x.strip() for x in metrics.split(",") if x.strip()]
    t0 = time.perf_counter()
    with Reporter(err, f"{m.name}: sweep") as bar:
        df = sw.run(m, vary=_vary(vary), samples=samples, grid=grid, metrics=mets, seed=seed, steps=steps, chunk_size=chunk,
                    sampler=sampler, max_hours=float("inf") if yes else 1.0,
                    backend="local" if dask is None else "dask", scheduler=None if dask in (None, "local") else dask,
                    progress=bar.count)
    dt = time.perf_counter() - t0
    meta = {"model": m.name, "vary_m": _vary(vary), "samples": samples, "sampler": sampler, "grid": grid, "seed": seed,
            "steps": steps,
            "metrics": mets or "all", "leglab": _version_string()}
    p = sw.write(df, output, meta=meta)
    out.print(f"{len(df):,} designs in {dt:.2f} s ({len(df) / max(dt, 1e-9):,.0f} per second), "
              f"{df['ok'].mean():.1%} turn fully; wrote {p}")
