"""Report folders: the leg on its test rig (the paper's Figures 2-4) and the machine walking.

A folder is built beside its destination and swapped in whole (:func:`leglab.safefile.write_folder`):
an existing report is replaced whole or not at all, and a folder that leglab did not write is
never replaced or emptied. The results come from :mod:`leglab.studies` and the analyses;
this module only writes them (CSV, JSON, figures): no physics here.
"""

from __future__ import annotations

import json
import os
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from ._json import jsonable
from .rig import SERIES_UNITS, MotionResult
from .safefile import atomic_write, write_folder
from .walker import Walker

__all__ = ["write_report", "write_machine_report", "write_walk_report"]


def _write_summary(folder: Path, summary: Mapping[str, Any]) -> None:
    atomic_write(folder / "summary.json", json.dumps(jsonable(summary), indent=2) + "\n")


def _rig_files(results: Mapping[str, MotionResult], folder: Path, prefix: str = "", fmt: str = "png") -> dict[str, Any]:
    """CSV per scenario and the paper's figures: ``flat_<motor>`` makes Figure 2, every other
    terrain Figure 3 and, against ``flat_<motor>``, Figure 4."""
    from . import plot

    summary: dict[str, Any] = {}
    for name, r in results.items():
        frame = r.to_frame()
        frame.columns = [f"{c}_{SERIES_UNITS.get(c, '').replace('/', 'per').replace(' ', '').replace('^', '')}"
                         .rstrip("_") for c in frame.columns]
        atomic_write(folder / f"{prefix}{name}.csv", frame.to_csv(index=False, float_format="%.9g"))
        summary[name] = {"terrain": r.terrain, "motor": r.motor, "load": r.load, **r.summary}
    for name, r in results.items():
        terrain, _, motor = name.rpartition("_")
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


def _walk_files(walks: Mapping[str, Any], terrains: Mapping[str, Any], folder: Path, *, title: str, gifs: bool,
                machine: Walker | None, fmt: str = "png") -> dict[str, Any]:
    """``walk_<name>.csv`` per walk, ``walk.png`` (the first five overlaid) and, if asked, a
    side-view ``walk_<name>.gif`` per walk; returns the walks' summaries by name."""
    from . import plot

    summary: dict[str, Any] = {}
    for name, wr in walks.items():
        atomic_write(folder / f"walk_{name}.csv", wr.to_frame().to_csv(index=False, float_format="%.7g"))
        summary[name] = {"terrain": wr.terrain, "motor": wr.motor, "ground": wr.ground, **wr.summary}
    shown = list(walks)[:5]
    if shown:
        plot.save_figure(plot.walk_series([walks[k] for k in shown], shown, title=title), str(folder / f"walk.{fmt}"))
    if gifs:
        chassis = None if machine is None else machine.chassis
        for name, wr in walks.items():
            plot.animate_walk(wr, terrains.get(name), str(folder / f"walk_{name}.gif"), chassis=chassis)
    return summary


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
                         gif: bool = True, fmt: str = "png") -> Path:
    """The main job's folder: ``rig_*`` (the leg on its test rig: CSV and Figures 2-4),
    ``walk_<terrain>.csv``, ``walk.png`` (flat against rough), ``walk_<terrain>.gif`` (side
    view) and ``summary.json`` with both parts; figures in ``fmt`` (png, svg or pdf)."""

    def fill(tmp: Path) -> None:
        first = next(iter(walks.values()), None)
        title = "" if first is None else f"{first.walker} walking: flat against rough ({first.motor})"
        # the walk's files (CSV, figure, GIFs) in a second process while this one writes the rig's
        rig_summary, walk_summary = _beside(lambda: _rig_files(rig, tmp, prefix="rig_", fmt=fmt), _walk_files,
                                            walks, terrains, tmp, title=title, gifs=gif, machine=machine, fmt=fmt)
        _write_summary(tmp, {"rig": rig_summary, "machine": walk_summary})

    return write_folder(out_dir, fill, parents=parents)


def write_walk_report(walks: Mapping[str, Any], terrains: Mapping[str, Any], out_dir: str | os.PathLike[str], *,
                      machine: Walker | None = None, fmt: str = "png") -> Path:
    """``leglab walk --out``: ``walk_<name>.csv``, ``walk.png``, ``summary.json``; one walk
    also gets its side-view GIF, several (terrain seeds) ``seeds.png``, the histograms of
    torque peak, cost of transport and smallest stability margin."""
    from . import plot

    def fill(tmp: Path) -> None:
        first = next(iter(walks.values()))
        summary = _walk_files(walks, terrains, tmp, title=f"{first.walker} walking", gifs=len(walks) == 1, machine=machine,
                              fmt=fmt)
        if len(walks) > 1:
            plot.save_figure(plot.seed_histograms([w.summary for w in walks.values()]), str(tmp / f"seeds.{fmt}"))
        _write_summary(tmp, summary)

    return write_folder(out_dir, fill)


def __getattr__(name: str) -> Any:
    """``rig_load_from_walk`` moved to :mod:`leglab.studies` (it builds a load from a walk: physics,
    not report writing); the old name answers for one release with a warning."""
    if name == "rig_load_from_walk":
        warnings.warn("leglab.report.rig_load_from_walk is deprecated; use leglab.studies.rig_load_from_walk",
                      DeprecationWarning, stacklevel=2)
        from .studies import rig_load_from_walk

        return rig_load_from_walk
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
