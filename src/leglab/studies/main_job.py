"""The main job: the machine walking on flat and rough ground, then its leg on the test rig.

The pipeline of ``leglab analyze`` as one function, :func:`main_job`:

1. the machine walks (MuJoCo) once on flat ground and once per seed of the rough ground (an
   ISO 8608 class by default; 8 seeds of 8 s by default), the walks shared by the processes
   (:func:`leglab.studies.base.run_tasks`: they are independent); every figure leaves out the
   first :data:`SETTLE_S` s (the start-up: the body settling onto its feet, the motor
   spinning up);
2. every figure of the walks' summaries flat against rough, as the mean over the seeds with
   its 95 % interval (:mod:`leglab.studies.stats`); with ``sensitivity`` the same comparison
   at the low and high ends of a plausible range of the ground's stiffness and of its
   friction (:func:`sensitivity_range`), and whether each difference holds across it;
3. the leg that drives the machine most on flat ground (:func:`.rig_replay.choose_leg`),
   turning as it does in the machine (:meth:`Walker.rig_leg`), runs on the test rig (hip
   fixed, ideal motor at ``rpm``) replaying the ground force its foot felt on the flat walk
   and on the first rough walk (:func:`.rig_replay.rig_runs`: whole turns, phase-averaged),
   with the leg in the air as a reference.

The result, :class:`MainJobResult`, holds the walks, the comparison, the rig runs, the
terrains and the settings; :func:`leglab.report.write_machine_report` writes it to a folder.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..drive import RecordedLoad
from ..errors import ModelError
from ..linkage.model import Linkage
from ..rig import RigResult
from ..terrain import Profile, parse
from ..walker import Walker
from ..walker.ground import Ground, ground
from ..walker.result import WalkResult
from .base import Progress, default_workers, run_tasks, terrain_key
from .rig_replay import choose_leg, replay_load, rig_runs
from .stats import Comparison, compare_summaries, holds_across, same_sign

__all__ = ["MainJobResult", "Sensitivity", "main_job", "rig_load_from_walk", "sensitivity_range", "ground_variant",
           "sensitivity_grounds", "SETTLE_S", "DEFAULT_SEEDS", "DEFAULT_SECONDS", "SENSITIVITY_SEEDS"]

SETTLE_S = 1.0
"""The start-up cut (s): every figure of a walk leaves out its first second (the body settles
onto its feet and the motor spins up within it; ``simulate(settle=...)``)."""
DEFAULT_SEEDS = 8
"""Rough-ground seeds of the main job (issue 20: at least 8)."""
DEFAULT_SECONDS = 8.0
"""Length of each walk (s): 7 s after the start-up cut."""
SENSITIVITY_SEEDS = 4
"""Rough-ground seeds per setting of the sensitivity check (fewer than the main job's, for its
cost: the intervals there are wider, t(0.975, 3) = 3.18 against 2.36 for 8 seeds)."""
_DT = 2.5e-4  # the walks' time step (simulate's default), s


@dataclass(frozen=True, eq=False)
class Sensitivity:
    """The comparison at each setting of the sensitivity check.

    ``grounds``: setting label (``default``, ``timeconst=0.0005``, ``mu=0.3``, ...) -> the
    :class:`~leglab.walker.ground.Ground` walked; ``fields``: label -> (field, value) varied
    (``default``: the main run's); ``stats``: label -> figure -> :class:`Comparison`;
    ``summaries``: label -> walk name -> summary; ``seeds``: the seeds of the varied settings.
    """

    grounds: dict[str, Ground]
    fields: dict[str, tuple[str, float]]
    stats: dict[str, dict[str, Comparison]]
    summaries: dict[str, dict[str, Any]]
    seeds: tuple[int, ...]

    def holds_across(self, key: str) -> bool:
        """Whether the difference of figure ``key`` holds at every setting with one sign."""
        rows = [s[key] for s in self.stats.values() if key in s]
        return len(rows) == len(self.stats) and holds_across(rows)

    def same_sign(self, key: str) -> bool:
        """Whether the difference of figure ``key`` has one sign at every setting, held or not."""
        rows = [s[key] for s in self.stats.values() if key in s]
        return len(rows) == len(self.stats) and same_sign(rows)


@dataclass(frozen=True, eq=False)
class MainJobResult:
    """The main job's outcome.

    ``walks``: ``flat``, then one walk per rough seed, ``<rough>-seed<n>`` (the rough
    one's :func:`terrain_key`) -> :class:`~leglab.walker.result.WalkResult`; ``terrains``: the
    same names -> the profile walked (None: flat); ``stats``: summary figure (nested keys as
    ``outer.inner``) -> :class:`~leglab.studies.stats.Comparison`, flat against the rough
    seeds; ``sensitivity``: the check over the ground's stiffness and friction (None if not
    asked); ``rig``: ``flat_replay``, ``<rough>_replay`` and ``unloaded_ideal`` -> :class:`~leglab.rig.RigResult`;
    ``rig_leg``: the leg on the rig; and the settings it ran with (``seed``: the first rough
    seed; ``seeds``: all of them; ``settle``: the start-up cut, s).
    """

    machine: Walker
    walks: dict[str, WalkResult]
    rig: dict[str, RigResult]
    terrains: dict[str, Profile | None]
    rig_leg: Linkage
    rough: str
    seconds: float
    rpm: float
    seed: int
    seeds: tuple[int, ...]
    settle: float
    stats: dict[str, Comparison]
    sensitivity: Sensitivity | None = None

    @property
    def rough_walks(self) -> dict[str, WalkResult]:
        """The rough walks in seed order (every walk but ``flat``)."""
        return {k: w for k, w in self.walks.items() if k != "flat"}

    @property
    def seed_summaries(self) -> dict[int, Any]:
        """Rough seed -> that walk's summary."""
        return {s: w.summary for s, w in zip(self.seeds, self.rough_walks.values(), strict=True)}

    def table(self) -> dict[str, dict[str, Any]]:
        """The stats table: figure -> flat, rough mean and interval, difference and its
        interval, ratio, ``holds`` and, with a sensitivity check, ``holds_across_range``."""
        out: dict[str, dict[str, Any]] = {}
        for key, c in self.stats.items():
            row = c.to_dict()
            if self.sensitivity is not None:
                row["holds_across_range"] = self.sensitivity.holds_across(key)
            out[key] = row
        return out


def rig_load_from_walk(machine: Walker, walk: WalkResult, leg: int = 0) -> RecordedLoad:
    """Deprecated: use :func:`leglab.studies.rig_replay.replay_load` (whole turns, phase-averaged;
    this name interpolated across turns and across the record's end, and now returns the replay)."""
    warnings.warn("leglab.studies.main_job.rig_load_from_walk is deprecated; use "
                  "leglab.studies.rig_replay.replay_load", DeprecationWarning, stacklevel=2)
    return replay_load(machine, walk, leg)


def ground_variant(preset: str | Ground, field: str, value: float) -> Ground:
    """The ground ``preset`` with one contact field set to ``value`` (its name says which)."""
    g = ground(preset)
    if not hasattr(g, field):
        raise ModelError(f"ground {g.name!r} has no field {field!r}")
    kw: dict[str, Any] = {field: float(value)}
    if field in ("timeconst", "dampratio"):  # MuJoCo's solref given directly, not from the materials
        kw.update(floor=None, soil=None, timeconst=float(value) if field == "timeconst" else g.timeconst)
        if kw["timeconst"] is None:
            raise ModelError(f"ground {g.name!r}: set its timeconst to vary its dampratio")
    return replace(g, name=f"{g.name}:{field}={value:g}", **kw)


def sensitivity_range(preset: str | Ground = "hard_floor", dt: float = _DT) -> dict[str, tuple[float, ...]]:
    """The ground fields the sensitivity check varies, each with its low and high value (the
    preset's own value is the main run, the middle setting).

    - stiffness, as MuJoCo's contact time constant ``timeconst`` (s): from 2 dt, the stiffest
      contact MuJoCo integrates stably (its documentation of ``solref``: timeconst at least
      twice the time step) and the nearest to the Hertz stiffness of a plastic foot on a hard
      floor, to 50 dt (12.5 ms at 0.25 ms), a floor with give and still below the grass
      preset's 20 ms: the span over which issue 20 measured the torque peak change tenfold;
    - friction ``mu``: 0.3 to 0.6, the handbook range of dry plastics (acrylic, PLA) sliding
      on wood, concrete and soil that the presets are taken from (:mod:`leglab.walker.ground`).

    A preset's own time constant comes from its materials for the machine and the step
    (:func:`leglab.walker.ground.resolve`: Hertz on a hard floor, clamped to 8 dt there, 2 ms
    at 0.25 ms; Bekker on soil); a varied setting sets it outright.
    """
    ground(preset)
    return {"timeconst": (2 * dt, 50 * dt), "mu": (0.3, 0.6)}


def main_job(walker: Walker, *, rough: str = "iso8608:C", seconds: float = DEFAULT_SECONDS, rpm: float = 60.0,
             seed: int = 1, seeds: int = DEFAULT_SEEDS, ground_preset: str | Ground = "hard_floor",
             sensitivity: bool = False, sensitivity_seeds: int = SENSITIVITY_SEEDS, workers: int | None = None,
             settle: float = SETTLE_S, progress: Progress | None = None) -> MainJobResult:
    """Walk ``walker`` on flat ground and on ``rough`` ground made with ``seeds`` seeds from
    ``seed``, ``seconds`` each; compare every figure; then run its leg on the test rig at
    ``rpm`` replaying the foot force of the flat walk and of the first rough walk.

    Parameters
    ----------
    rough : a terrain spec (:func:`leglab.terrain.parse`), made with ``seed``, ``seed + 1``, ...
    seconds : length of each walk (s): at least ``settle`` plus two crank turns at the motor's
        no-load speed (the rig replays whole turns after the start-up)
    settle : the start-up left out of every figure and of the rig's replay (s; default
        :data:`SETTLE_S`)
    seeds : rough seeds (at least 1; an interval needs 2)
    ground_preset : the ground's contact (a preset name or a :class:`Ground`)
    sensitivity : also compare at the low and high ends of :func:`sensitivity_range` (the
        stiffness and the friction of ``ground_preset``), ``sensitivity_seeds`` seeds each
    workers : processes sharing the walks (default ``min(2, os.cpu_count())``; 1 runs them
        one after the other here); the results are the same either way
    progress : ``progress(description, done)``, ``done`` from 0 to 1

    Returns
    -------
    MainJobResult
    """
    _check_seeds(seeds, sensitivity_seeds)
    _check_seconds(walker, seconds, settle)
    nproc = default_workers() if workers is None else int(workers)
    rkey = terrain_key(rough)
    gnd = ground(ground_preset)
    seed_list = tuple(range(seed, seed + int(seeds)))
    terrains: dict[str, Any] = {"flat": None, **{f"{rkey}-seed{s}": parse(rough, seed=s) for s in seed_list}}
    common = {"seconds": seconds, "settle": settle, "ground_preset": gnd}
    share = 0.45 if sensitivity else 0.8
    walks = run_tasks(walker, {k: {"terrain": p, **common} for k, p in terrains.items()}, workers=nproc,
                      progress=progress, label=walker.name, share=share)
    stats = compare_summaries(walks["flat"].summary, [w.summary for k, w in walks.items() if k != "flat"])
    sens = _sensitivity(walker, rough, rkey, gnd, seed, int(sensitivity_seeds), common, walks, stats, nproc,
                        progress, share) if sensitivity else None
    if progress is not None:
        progress("the leg on its test rig", 0.9)
    # like with like: the same leg (the one driving the machine most on flat ground) replays the
    # force its foot felt on the flat walk and on the first rough one (whole turns, phase-averaged)
    li = choose_leg(walker, walks["flat"], settle=settle)
    leg = walker.rig_leg(li)  # turning as it does in the machine
    rig = rig_runs(walker, {"flat": walks["flat"], rkey: walks[f"{rkey}-seed{seed}"]}, rpm, leg=li, settle=settle)
    if progress is not None:
        progress("done", 1.0)
    return MainJobResult(machine=walker, walks=walks, rig=rig, terrains=terrains, rig_leg=leg, rough=rough,
                         seconds=seconds, rpm=rpm, seed=seed, seeds=seed_list, settle=settle, stats=stats,
                         sensitivity=sens)


def _check_seconds(walker: Walker, seconds: float, settle: float) -> None:
    """Walks long enough for the rig's replay: two crank turns at the motor's no-load speed
    after the start-up (a whole turn, whatever phase the start-up ends at)."""
    rpm = walker.motor.free_crank_rpm
    if not (np.isfinite(settle) and settle >= 0):
        raise ModelError(f"main job: settle must be a time >= 0 s, got {settle}")
    need = settle + 2 * 60.0 / rpm
    if not (np.isfinite(seconds) and seconds >= need):
        raise ModelError(f"main job: {seconds:g} s walks are too short: the rig replays whole crank turns after the "
                         f"{settle:g} s start-up, which needs at least {need:.3g} s at {rpm:.3g} rpm (two turns)")


def _check_seeds(seeds: int, sensitivity_seeds: int) -> None:
    for name, v in (("seeds", seeds), ("sensitivity_seeds", sensitivity_seeds)):
        if int(v) != v or v < 1:
            raise ModelError(f"main job: {name} must be a whole number >= 1, got {v}")


def sensitivity_grounds(gnd: Ground) -> tuple[dict[str, Ground], dict[str, tuple[str, float]]]:
    """The sensitivity check's grounds by label (``default``: ``gnd`` itself, first; then
    ``timeconst=0.0005``, ``mu=0.3``, ...: :func:`sensitivity_range`'s ends, those equal to the
    preset's own value left out) and the (field, value) each varies (``default``: ``("", nan)``)."""
    grounds: dict[str, Ground] = {"default": gnd}
    fields: dict[str, tuple[str, float]] = {"default": ("", float("nan"))}
    for field, values in sensitivity_range(gnd).items():
        for v in values:
            if v != getattr(gnd, field):
                grounds[f"{field}={v:g}"] = ground_variant(gnd, field, v)
                fields[f"{field}={v:g}"] = (field, float(v))
    return grounds, fields


def _sensitivity(walker: Walker, rough: str, rkey: str, gnd: Ground, seed: int, nseeds: int, common: dict[str, Any],
                 main: Mapping[str, WalkResult], main_stats: dict[str, Comparison], nproc: int,
                 progress: Progress | None, done0: float) -> Sensitivity:
    """The comparison at the low and high ends of each field of :func:`sensitivity_range`
    (``nseeds`` rough seeds each, all walks shared by the processes at once), the main run
    being the middle setting."""
    grounds, fields = sensitivity_grounds(gnd)
    seed_list = tuple(range(seed, seed + nseeds))
    tasks: dict[str, dict[str, Any]] = {}
    for lab, g in list(grounds.items())[1:]:
        tasks[f"{lab}/flat"] = {**common, "terrain": None, "ground_preset": g}
        for s in seed_list:
            tasks[f"{lab}/{rkey}-seed{s}"] = {**common, "terrain": parse(rough, seed=s), "ground_preset": g}
    done = run_tasks(walker, tasks, workers=nproc, progress=progress, label=f"{walker.name}, sensitivity",
                     done0=done0, share=0.9 - done0)
    summaries: dict[str, dict[str, Any]] = {"default": {k: w.summary for k, w in main.items()}}
    stats: dict[str, dict[str, Comparison]] = {"default": main_stats}
    for lab in list(grounds)[1:]:
        runs = {k.split("/", 1)[1]: w.summary for k, w in done.items() if k.split("/", 1)[0] == lab}
        summaries[lab] = runs
        stats[lab] = compare_summaries(runs["flat"], [v for k, v in runs.items() if k != "flat"])
    return Sensitivity(grounds=grounds, fields=fields, stats=stats, summaries=summaries, seeds=seed_list)
