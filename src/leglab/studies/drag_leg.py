"""The hip-dragging study: one leg with its hip moved at a fixed height and speed over the ground.

An imposed motion, kept for comparison with the paper's test rig: the stance foot slides and
the imposed motion does work (``ground_work_J`` in the summary). :func:`drag_leg` runs the
leg (:func:`leglab.rig.analyze` with a contact load) for every terrain and motor;
:func:`leglab.report.write_report` writes the result to a folder.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ..drive import ContactLoad, DCMotor, IdealMotor, Motor
from ..linkage.model import Linkage
from ..rig import RigResult
from ..rig import analyze as run_rig
from ..terrain import Profile, parse
from .base import Progress, terrain_key

__all__ = ["DragLegResult", "drag_leg"]


@dataclass(frozen=True, eq=False)
class DragLegResult:
    """The runs of ``linkage``: ``results`` (``<terrain>_<motor>`` -> :class:`~leglab.rig.RigResult`,
    terrain by terrain, motor by motor), the terrains and the motors by name, and the
    settings."""

    linkage: Linkage
    results: dict[str, RigResult]
    terrains: tuple[tuple[str, Profile], ...]
    motors: tuple[tuple[str, Motor], ...]
    weight: float
    cycles: int
    steps: int


def drag_leg(linkage: Linkage, terrain: str | Sequence[str] = "flat,rough",
             motors: Sequence[tuple[str, Motor]] = (("ideal", IdealMotor(rpm=60.0)), ("dc", DCMotor())), *,
             weight: float = 2.0, cycles: int = 5, steps: int = 720, seed: int = 1,
             progress: Progress | None = None) -> DragLegResult:
    """Drag ``linkage``'s hip over every terrain with every motor.

    Parameters
    ----------
    terrain : comma-separated terrain specs (:func:`leglab.terrain.parse`, made with ``seed``),
        or a sequence of them
    motors : (name, motor) pairs; a result is named ``<terrain key>_<motor name>``
    weight : the body weight the leg carries (N), its contact load's
    cycles, steps : crank revolutions per run and samples per revolution
    progress : ``progress(description, done)``, ``done`` from 0 to 1
    """
    specs = terrain.split(",") if isinstance(terrain, str) else list(terrain)
    terrains = tuple((terrain_key(t.strip()), parse(t.strip(), seed=seed)) for t in specs if t.strip())
    mots = tuple(motors)
    load = ContactLoad(weight=weight)
    results: dict[str, RigResult] = {}
    n, k = len(terrains) * len(mots), 0
    for tk, prof in terrains:
        for mk, mot in mots:
            if progress is not None:
                progress(f"{linkage.name}: {tk}, {mk} motor", k / max(n, 1))
            results[f"{tk}_{mk}"] = run_rig(linkage, terrain=prof, motor=mot, load=load, cycles=cycles,
                                            steps_per_cycle=steps)
            k += 1
    if progress is not None:
        progress(f"{linkage.name}: done", 1.0)
    return DragLegResult(linkage=linkage, results=results, terrains=terrains, motors=mots, weight=weight, cycles=cycles,
                         steps=steps)
