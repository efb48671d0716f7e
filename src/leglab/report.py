"""Report folders: the leg on its test rig (the paper's Figures 2-4) and the machine walking.

The main job's folder also gets ``report.html`` (:mod:`leglab.report_html`), one page that holds
its figures, tables, conclusions and settings and opens offline.

A folder is built beside its destination and swapped in whole (:func:`leglab.safefile.write_folder`):
an existing report is replaced whole or not at all, and a folder that leglab did not write is
never replaced or emptied. The results come from :mod:`leglab.studies` and the analyses;
this module only writes them (CSV, JSON, figures): no physics here.
"""

from __future__ import annotations

import json
import os
import warnings
from collections.abc import Callable, Collection, Mapping
from pathlib import Path
from typing import Any

from ._json import jsonable
from .rig import MotionResult
from .safefile import atomic_write, write_folder
from .walker import Walker

__all__ = ["write_report", "write_machine_report", "write_main_job_report", "write_walk_report",
           "write_comparison_report", "flat_against_rough",
           "motor_requirements", "main_job_settings", "walk_stem", "gif_timing", "version"]


def _write_summary(folder: Path, summary: Mapping[str, Any]) -> None:
    atomic_write(folder / "summary.json", json.dumps(jsonable(summary), indent=2) + "\n")


def _rig_files(results: Mapping[str, MotionResult], folder: Path, prefix: str = "", fmt: str = "png") -> dict[str, Any]:
    """CSV per scenario and the paper's figures: ``flat_<motor>`` makes Figure 2, every other
    terrain Figure 3 and, against ``flat_<motor>``, Figure 4 (``unloaded_*``, the leg in the
    air, only its CSV)."""
    from . import plot

    summary: dict[str, Any] = {}
    for name, r in results.items():
        frame = r.to_frame()  # column names carry their units
        atomic_write(folder / f"{prefix}{name}.csv", frame.to_csv(index=False, float_format="%.9g"))
        summary[name] = {"terrain": r.terrain, "motor": r.motor, "load": r.load, **r.summary}
    for name, r in results.items():
        terrain, _, motor = name.rpartition("_")
        if terrain == "unloaded":  # the leg in the air: a reference, its CSV only
            continue
        label = "ideal speed source" if motor == "ideal" else r.motor
        if terrain == "flat":
            plot.save_figure(plot.response([r], ["flat"], title=f"Figure 2: flat ground, constant input ({label})"),
                             str(folder / f"{prefix}fig2_flat_{motor}.{fmt}"))
            continue
        plot.save_figure(plot.response([r], [terrain], title=f"Figure 3: {r.load}, constant input ({label})"),
                         str(folder / f"{prefix}fig3_{terrain}_{motor}.{fmt}"))
        flat = results.get(f"flat_{motor}")
        if flat is not None:
            plot.save_figure(plot.response([flat, r], ["flat", terrain], styles=["-", "--"],
                                           title=f"Figure 4: flat against {terrain} ({label})"),
                             str(folder / f"{prefix}fig4_{terrain}_{motor}.{fmt}"))
    return summary


def write_report(results: Mapping[str, MotionResult], out_dir: str | os.PathLike[str], *, parents: bool = False,
                 fmt: str = "png") -> Path:
    """A leg-only report: ``<out_dir>/{<scenario>.csv, summary.json, fig2_*, fig3_*, fig4_*,
    foot_path_terrain}`` with figures in ``fmt`` (png, svg or pdf); returns the folder."""
    from . import plot

    def fill(tmp: Path) -> None:
        summary = _rig_files(results, tmp, fmt=fmt)
        _write_summary(tmp, summary)
        plot.save_figure(plot.foot_over_terrain(list(results.values()), list(results.keys())), str(tmp / f"foot_path_terrain.{fmt}"))

    return write_folder(out_dir, fill, parents=parents)


GIF_FRAMES = 60
"""About how many frames a walk's GIF has (each is drawn: they set the report's time)."""
GIF_MAX_FPS = 50
"""The fastest GIF frame rate written: browsers play a frame delay under 20 ms as 100 ms."""


def walk_stem(name: str) -> str:
    """The file stem of walk ``name``: ``walk_<name>``, or ``walk`` for the walk named ``walk``
    (``leglab walk --out`` of one walk: ``walk.csv``, ``walk.gif``, not ``walk_walk.*``)."""
    return "walk" if name == "walk" else f"walk_{name}"


def gif_timing(walk: Any) -> tuple[int, int]:
    """``(frames, fps)`` of a walk's GIF that plays in real time: ``fps`` (whole, 1 to
    :data:`GIF_MAX_FPS`) nearest to :data:`GIF_FRAMES` over the seconds walked, and
    ``fps * seconds + 1`` frames, spaced ``1 / fps`` s of the walk apart (its records with a
    finite pose, as the GIF draws; a GIF's delays are whole hundredths of a second, so the
    speed is real to within that rounding)."""
    import numpy as np

    s = walk.series
    ok = np.isfinite(s["t"]) & np.isfinite(s["x"]) & np.isfinite(s["z"])
    t = np.asarray(s["t"])[ok]
    span = float(t[-1] - t[0]) if t.size > 1 else 0.0
    if not span > 0:
        return 1, 1
    fps = int(min(GIF_MAX_FPS, max(1, round((GIF_FRAMES - 1) / span))))
    return int(round(fps * span)) + 1, fps


def _walk_files(walks: Mapping[str, Any], terrains: Mapping[str, Any], folder: Path, *, title: str,
                gifs: bool | Collection[str], machine: Walker | None, fmt: str = "png", settle: float = 1.0
                ) -> dict[str, Any]:
    """:func:`walk_stem` ``.csv`` per walk (``walk_<name>.csv``), ``walk.png`` (the first five
    overlaid, the first ``settle`` s shaded: the start-up the summaries leave out) and, if
    asked, a side-view GIF per walk in real time (``walk_<name>.gif``, :func:`gif_timing`;
    ``gifs``: all, none, or the names given); returns the walks' summaries by name."""
    from . import plot

    summary: dict[str, Any] = {}
    for name, wr in walks.items():
        atomic_write(folder / f"{walk_stem(name)}.csv", wr.to_frame().to_csv(index=False, float_format="%.7g"))
        summary[name] = {"terrain": wr.terrain, "motor": wr.motor, "ground": wr.ground, **wr.summary}
    shown = list(walks)[:5]
    if shown:
        plot.save_figure(plot.walk_series([walks[k] for k in shown], shown, title=title,
                                          terrains=[terrains.get(k) for k in shown], walker=machine, settle=settle),
                         str(folder / f"walk.{fmt}"))
    animated = _animated(walks, gifs)
    if animated:
        chassis = None if machine is None else machine.chassis
        for name in animated:
            wr = walks[name]
            frames, fps = gif_timing(wr)
            plot.animate_walk(wr, terrains.get(name), str(folder / f"{walk_stem(name)}.gif"), chassis=chassis,
                              walker=machine, frames=frames, fps=fps)
    return summary


def _animated(walks: Mapping[str, Any], gifs: bool | Collection[str]) -> list[str]:
    """The walks that get a GIF: all, none, or those named (in the walks' order)."""
    if isinstance(gifs, bool):
        return list(walks) if gifs else []
    return [k for k in walks if k in gifs]


def _beside(here: Callable[[], Any], there: Callable[..., Any], *args: Any, **kwargs: Any) -> tuple[Any, Any]:
    """``(here(), there(*args, **kwargs))``, the second in a spawned process at the same time
    where there is a second core and a worker can start (a script without the ``__main__``
    guard, or read from standard input, cannot: then one after the other here). The files
    written are the same either way: each part writes its own."""
    from .studies.base import main_importable

    done: list[Any] = []  # here()'s result, once: a worker lost after it must not make it write twice
    if (os.cpu_count() or 1) > 1 and main_importable():
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor
        from concurrent.futures.process import BrokenProcessPool

        try:
            with ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn")) as pool:
                future = pool.submit(there, *args, **kwargs)
                done.append(here())
                return done[0], future.result()
        except BrokenProcessPool:
            pass  # the worker could not start, or died: the second part runs here
    return (done[0] if done else here()), there(*args, **kwargs)


def write_machine_report(rig: Mapping[str, MotionResult], walks: Mapping[str, Any], terrains: Mapping[str, Any],
                         out_dir: str | os.PathLike[str], *, machine: Walker | None = None, parents: bool = False,
                         gif: bool | Collection[str] = True, fmt: str = "png",
                         comparison: Mapping[str, Any] | None = None, settings: Mapping[str, Any] | None = None,
                         settle: float = 1.0) -> Path:
    """The main job's folder: ``rig_*`` (the leg on its test rig: CSV and Figures 2-4),
    ``walk_<terrain>.csv``, ``walk.png`` (flat against rough), ``walk_<terrain>.gif`` (side
    view; ``gif``: every walk, none, or the names given) and ``summary.json`` with both parts
    and, if given, ``comparison`` as its ``flat_against_rough`` (:func:`flat_against_rough`);
    figures in ``fmt`` (png, svg or pdf); ``settle``: the start-up (s) the walks' summaries
    leave out, shaded in ``walk.png``. With ``comparison`` and ``settings`` (label ->
    value: the model and the settings), also ``report.html``, the page that holds it all
    (:func:`leglab.report_html.main_job_page`)."""

    def fill(tmp: Path) -> None:
        first = next(iter(walks.values()), None)
        title = "" if first is None else f"{first.walker} walking: flat against rough ({first.motor})"
        # the walk's files (CSV, figure, GIFs) in a second process while this one writes the rig's
        rig_summary, walk_summary = _beside(lambda: _rig_files(rig, tmp, prefix="rig_", fmt=fmt), _walk_files,
                                            walks, terrains, tmp, title=title, gifs=gif, machine=machine, fmt=fmt,
                                            settle=settle)
        extra = {} if comparison is None else {"flat_against_rough": comparison}
        _write_summary(tmp, {"rig": rig_summary, "machine": walk_summary, **extra})
        if comparison is not None and settings is not None:
            from .report_html import PAGE, main_job_page

            name = "" if first is None else f"{first.walker}: "
            text = main_job_page(tmp, title=f"{name}the main job, flat against rough", comparison=jsonable(comparison),
                                 walks=jsonable(walk_summary), rig=jsonable(rig_summary), settings=settings,
                                 version=version())
            atomic_write(tmp / PAGE, text)

    return write_folder(out_dir, fill, parents=parents)


def version() -> str:
    """The installed leglab's version (as the folder's manifest records it), else the package's."""
    from importlib import metadata

    try:
        return metadata.version("leglab")
    except metadata.PackageNotFoundError:
        from . import __version__

        return __version__


def flat_against_rough(job: Any) -> dict[str, Any]:
    """The main job's comparison as ``summary.json`` writes it: the settings, per figure the
    flat value, the rough mean with its interval, the difference with its interval, the ratio,
    ``holds`` (and ``holds_across_range`` with a sensitivity check), the conclusions
    (:func:`leglab.studies.stats.sentence`) and the sensitivity settings.

    ``job``: a :class:`leglab.studies.MainJobResult`."""
    from .studies.stats import LEVEL, headline, sentence

    table = job.table()
    sens = job.sensitivity
    rough_names = list(job.rough_walks)
    out: dict[str, Any] = {
        "method": (f"flat: one walk (flat ground has no random part); rough: the mean over {len(job.seeds)} terrain "
                   f"seeds with its two-sided {100 * LEVEL:g} % Student t interval; difference = rough - flat, "
                   "ratio = rough / flat, with the same interval; holds: the difference's interval excludes 0"),
        "rough": job.rough, "seeds": list(job.seeds), "seconds": job.seconds, "settle_s": job.settle,
        "level": LEVEL, "ground": job.walks["flat"].ground,
        "status": {k: job.walks[k].summary["status"] for k in ["flat", *rough_names]},
        "figures": table,
        "conclusions": [sentence(k, c, None if sens is None else sens.holds_across(k))
                        for k, c in job.stats.items() if headline(k)],
        "motor_requirement": motor_requirements(job),
    }
    out["conclusions"] += [f"the motor, walking on {k}, {s}" for k, s in out["motor_requirement"].items()]
    if sens is not None:
        out["sensitivity"] = _sensitivity_record(job)
    return out


def motor_requirements(job: Any) -> dict[str, str]:
    """What the motor must give (:func:`leglab.walker.summary.motor_requirement`, from every
    step) on the flat walk and on the rough walk of the largest band-limited torque peak."""
    from .walker.summary import motor_requirement

    rough = job.rough_walks
    out = {"flat ground": motor_requirement(job.walks["flat"].summary)}
    if rough:
        k = max(rough, key=lambda n: rough[n].summary.get("torque_band_peak_Nm", float("-inf")))
        out[f"rough ground (its hardest seed, {k})"] = motor_requirement(rough[k].summary)
    return out


def _sensitivity_record(job: Any) -> dict[str, Any]:
    """The sensitivity part of :func:`flat_against_rough`: the settings, and per figure whether
    its difference holds across them, with its comparison at each."""
    sens = job.sensitivity
    return {
        "method": ("the same comparison with the ground's stiffness and friction each at the low and high ends of "
                   f"a plausible range ({len(sens.seeds)} rough seeds per varied setting; default: the main run); "
                   "holds across the range: the difference's interval excludes 0 at every setting, one sign"),
        "settings": {lab: {"field": f, "value": v, "ground": sens.grounds[lab].name,
                           "n_seeds": len(job.seeds) if lab == "default" else len(sens.seeds)}
                     for lab, (f, v) in sens.fields.items()},
        "figures": {k: {"holds_across_range": sens.holds_across(k), "same_sign_across_range": sens.same_sign(k),
                        "by_setting": {lab: st[k].to_dict() for lab, st in sens.stats.items() if k in st}}
                    for k in job.stats},
    }


def write_main_job_report(job: Any, out_dir: str | os.PathLike[str], *, parents: bool = False, gif: bool = True,
                          fmt: str = "png") -> Path:
    """:func:`write_machine_report` for a :class:`leglab.studies.MainJobResult`: every walk's
    CSV, side-view GIFs of the flat walk and of the first rough one (``gif``), and
    :func:`flat_against_rough` in ``summary.json``."""
    gifs: list[str] = ["flat", *list(job.rough_walks)[:1]] if gif else []
    return write_machine_report(job.rig, job.walks, job.terrains, out_dir, machine=job.machine, parents=parents,
                                gif=gifs, fmt=fmt, comparison=flat_against_rough(job), settings=main_job_settings(job),
                                settle=job.settle)


def main_job_settings(job: Any) -> dict[str, str]:
    """The model and the settings of a :class:`leglab.studies.MainJobResult`, label -> text, as
    ``report.html`` shows them."""
    import inspect

    import numpy as np

    from .walker.mujoco import simulate

    w, flat = job.machine, job.walks["flat"]
    t = np.asarray(flat.series["t"], float)
    sens = job.sensitivity
    dt = inspect.signature(simulate).parameters["dt"].default  # the main job walks at simulate's step
    out = {
        "machine": w.name,
        "description": w.description or "-",
        "legs": f"{len(w.legs)} ({', '.join(leg.name for leg in w.legs)})",
        "mass": f"{w.total_mass:.4g} kg (legs {w.leg_mass:.4g} kg)",
        "motor": w.motor.describe(),
        "ground": str(flat.ground),
        "rough ground": f"{job.rough} (seeds {', '.join(str(s) for s in job.seeds)})",
        "walk length": f"{job.seconds:g} s each, the first {job.settle:g} s (the start-up) left out of every figure",
        "time step": f"{1e3 * dt:g} ms (records every {1e3 * float(np.median(np.diff(t))):.3g} ms)" if t.size > 1
        else f"{1e3 * dt:g} ms",
        "test rig": f"leg {job.rig_leg.name}, hip fixed, ideal motor at {job.rpm:g} rpm, replaying the foot force of "
                    f"the flat walk and of the first rough one",
        "sensitivity": "not run" if sens is None else "; ".join(sens.grounds),
    }
    if w.source:
        out["model file"] = str(w.source)
    return out


def write_walk_report(walks: Mapping[str, Any], terrains: Mapping[str, Any], out_dir: str | os.PathLike[str], *,
                      machine: Walker | None = None, fmt: str = "png") -> Path:
    """``leglab walk --out``: ``walk_<name>.csv`` (:func:`walk_stem`: a walk named ``walk`` is
    ``walk.csv``), ``walk.png``, ``summary.json``; one walk also gets its side-view GIF, several
    (terrain seeds) ``seeds.png``, the histograms of torque peak, cost of transport and
    smallest stability margin."""
    from . import plot

    def fill(tmp: Path) -> None:
        first = next(iter(walks.values()))
        summary = _walk_files(walks, terrains, tmp, title=f"{first.walker} walking", gifs=len(walks) == 1, machine=machine,
                              fmt=fmt)
        if len(walks) > 1:
            plot.save_figure(plot.seed_histograms([w.summary for w in walks.values()]), str(tmp / f"seeds.{fmt}"))
        _write_summary(tmp, summary)

    return write_folder(out_dir, fill)


def _comparison_record(r: Any) -> dict[str, Any]:
    """``summary.json`` of a comparison (see :func:`write_comparison_report`)."""
    return {
        "method": ("each machine walked once on a terrain with one profile (its value exact) and once per seed on a "
                   "random one, the same seeds for every machine; per machine and terrain the mean over the seeds with "
                   f"its two-sided {100 * r.level:g} % Student t interval; per pair (b - a) the paired difference per "
                   "seed, its mean and Student t interval: separated when it excludes 0 (an exact difference: when it "
                   "is not 0)"),
        "machines": {k: {"name": w.name, "source": str(w.source), "mass_kg": w.total_mass, "motor": w.motor.describe()}
                     for k, w in r.machines.items()},
        "terrains": dict(r.terrains), "seeds": list(r.seeds), "seconds": r.seconds, "settle_s": r.settle,
        "ground": r.ground, "level": r.level, "metrics": list(r.metrics),
        "rows": [c.to_dict() for c in r.cells.values()],
        "pairs": [p.to_dict() | ({} if r.sensitivity is None else {"holds_across_range": r.sensitivity.holds_across(p)})
                  for p in r.pairs],
        "verdicts": r.verdicts(),
        "sensitivity": None if r.sensitivity is None else r.sensitivity.to_dict(),
        "walks": {f"{m}/{t}": runs for (m, t), runs in r.summaries.items()},
    }


def _comparison_csv(r: Any) -> str:
    """The comparison's table: a row per machine x terrain, each figure's mean, low and high (SI; empty: undefined)."""
    import csv
    import io as _io

    buf = _io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["machine", "terrain", "walks", *[f"{k}_{q}" for k in r.metrics for q in ("mean", "low", "high")]])
    for c in r.cells.values():
        row = [c.machine, c.terrain, len(c.walks)]
        for k in r.metrics:
            i = c.stats[k]
            row += ["", "", ""] if i is None else [f"{v:.9g}" for v in (i.mean, i.low, i.high)]
        writer.writerow(row)
    return buf.getvalue()


def _comparison_arrays(r: Any) -> Any:
    """(3, P, M, T): mean, low and high of every figure, machine and terrain, in display units (NaN: undefined)."""
    import numpy as np

    from .studies.compare import figure_label

    arrays = np.full((3, len(r.metrics), len(r.machines), len(r.terrains)), np.nan)
    for (m, t), c in r.cells.items():
        mi, ti = list(r.machines).index(m), list(r.terrains).index(t)
        for p, k in enumerate(r.metrics):
            i = c.stats[k]
            if i is not None:
                arrays[:, p, mi, ti] = np.array([i.mean, i.low, i.high]) * figure_label(k)[2]
    return arrays


def write_comparison_report(result: Any, out_dir: str | os.PathLike[str], *, parents: bool = False,
                            fmt: str = "png") -> Path:
    """``leglab compare --out``: ``summary.json`` (the settings, a line per machine x terrain
    with each figure's mean, interval and values, every pair's paired difference and verdict,
    the verdict sentences, and every walk's summary), ``compare.csv`` (the table: a row per
    machine x terrain, each figure's mean and bounds in SI) and ``compare.<fmt>`` (a panel per
    figure, :func:`leglab.plot.compare.comparison_figure`); returns the folder. Written beside
    the target and swapped in whole; a folder leglab did not write is refused.

    ``result``: a :class:`leglab.studies.compare.ComparisonResult`."""
    from . import plot
    from .plot.compare import comparison_figure
    from .studies.compare import figure_label, random_terrain

    r = result
    record, table, arrays = _comparison_record(r), _comparison_csv(r), _comparison_arrays(r)
    panels = [f"{n}{f' ({u})' if u else ''}" for n, u, _ in (figure_label(k) for k in r.metrics)]
    over = f"over {len(r.seeds)} seeds" if any(c.seeds for c in r.cells.values()) else "(one walk each)"
    title = f"{', '.join(r.machines)}: mean, {100 * r.level:g} % interval {over}; {r.seconds:g} s walks, first {r.settle:g} s cut"

    legend = [k if random_terrain(s) else f"{k} (one walk: exact, no interval)" for k, s in r.terrains.items()]

    def fill(tmp: Path) -> None:
        _write_summary(tmp, record)
        atomic_write(tmp / "compare.csv", table)
        plot.save_figure(comparison_figure(*arrays, panels=panels, machines=list(r.machines), terrains=legend,
                                           title=title), str(tmp / f"compare.{fmt}"))

    return write_folder(out_dir, fill, parents=parents)


def __getattr__(name: str) -> Any:
    """``rig_load_from_walk`` moved to :mod:`leglab.studies` (it builds a load from a walk: physics,
    not report writing); the old name answers for one release with a warning."""
    if name == "rig_load_from_walk":
        warnings.warn("leglab.report.rig_load_from_walk is deprecated; use leglab.studies.rig_load_from_walk",
                      DeprecationWarning, stacklevel=2)
        from .studies import rig_load_from_walk

        return rig_load_from_walk
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
