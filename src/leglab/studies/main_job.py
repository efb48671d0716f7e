"""The main job: the machine walking on flat and rough ground, then its leg on the test rig.

The pipeline of ``leglab analyze`` as one function, :func:`main_job`:

1. the machine walks (MuJoCo) on flat ground and on the rough ground (an ISO 8608 class by
   default), the two walks in two processes (they are independent);
2. the leg of the machine, turning as it does in the machine (:meth:`Walker.rig_leg`),
   runs on the test rig (hip fixed, ideal motor at ``rpm``) with no load and with the
   ground force its foot felt on the rough walk (:func:`rig_load_from_walk`).

The result, :class:`MainJobResult`, holds the walks, the rig runs, the terrains and the
settings; :func:`leglab.report.write_machine_report` writes it to a folder.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..drive import IdealMotor, PrescribedLoad, RecordedLoad
from ..linkage.model import Linkage
from ..rig import RigResult
from ..rig import analyze as run_rig
from ..terrain import Profile, parse
from ..walker import Walker
from ..walker.result import WalkResult
from .base import Progress, default_workers, run_walks, terrain_key

__all__ = ["MainJobResult", "main_job", "rig_load_from_walk"]


@dataclass(frozen=True, eq=False)
class MainJobResult:
    """The main job's outcome.

    ``walks``: terrain name (``flat``, then the rough one's :func:`terrain_key`) ->
    :class:`~leglab.walker.result.WalkResult`; ``rig``: ``flat_ideal`` and
    ``<rough>_ideal`` -> :class:`~leglab.rig.RigResult`; ``terrains``: the same names as
    ``walks`` -> the profile walked (None: flat); ``rig_leg``: the leg on the rig; and the
    settings it ran with.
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


def rig_load_from_walk(machine: Walker, walk: WalkResult, leg: int = 0) -> RecordedLoad:
    """The ground force one foot felt during a walk, as a load for the leg's test rig: the
    world force (x, z) on the foot, taken into the leg's plane (mirrored legs flip x), as a
    function of the leg's own crank angle unwrapped over the walk (sorted increasing)."""
    w = machine
    lg = w.legs[leg]
    q = walk.series["crank_angle"]
    psi = lg.linkage_angle(q, w.drive)
    turns = np.floor(q / (2 * np.pi))
    u = 2 * np.pi * turns + np.mod(psi, 2 * np.pi)
    order = np.argsort(u, kind="stable")
    u, keep = np.unique(u[order], return_index=True)
    fx = lg.sign * walk.feet["force_x"][order, leg][keep]
    fy = walk.feet["force_z"][order, leg][keep]
    return RecordedLoad(angle=u - u[0], fx=fx, fy=fy,
                        description=f"foot force of leg {lg.name} recorded walking on {walk.terrain}")


def main_job(walker: Walker, *, rough: str = "iso8608:C", seconds: float = 6.0, rpm: float = 60.0, seed: int = 1,
             workers: int | None = None, progress: Progress | None = None) -> MainJobResult:
    """Walk ``walker`` on flat and on ``rough`` ground for ``seconds`` each, then run its leg
    on the test rig at ``rpm`` with no load and with the foot force of the rough walk.

    Parameters
    ----------
    rough : a terrain spec (:func:`leglab.terrain.parse`), made with ``seed``
    workers : processes for the two walks (default ``min(2, os.cpu_count())``; 1 runs them
        one after the other here); the results are the same either way
    progress : ``progress(description, done)``, ``done`` from 0 to 1

    Returns
    -------
    MainJobResult
    """
    nproc = default_workers() if workers is None else int(workers)
    rkey = terrain_key(rough)
    terrains: dict[str, Any] = {"flat": None, rkey: parse(rough, seed=seed)}
    walks = run_walks(walker, terrains, workers=nproc, progress=progress, label=walker.name, share=2 / 3,
                      seconds=seconds)
    if progress is not None:
        progress("the leg on its test rig", 2 / 3)
    leg = walker.rig_leg(0)  # turning as it does in the machine
    rig = {"flat_ideal": run_rig(leg, motor=IdealMotor(rpm=rpm), load=PrescribedLoad(mean=0.0), cycles=5),
           f"{rkey}_ideal": run_rig(leg, motor=IdealMotor(rpm=rpm), load=rig_load_from_walk(walker, walks[rkey]),
                                    cycles=5)}
    if progress is not None:
        progress("done", 1.0)
    return MainJobResult(machine=walker, walks=walks, rig=rig, terrains=terrains, rig_leg=leg, rough=rough,
                         seconds=seconds, rpm=rpm, seed=seed)
