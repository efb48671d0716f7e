"""What the studies share: the progress callback's type, the short name of a terrain spec, and
running independent walks in worker processes with results identical to a serial run."""

from __future__ import annotations

import multiprocessing
import os
import sys
from collections.abc import Callable, Mapping
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Any

__all__ = ["Progress", "terrain_key", "default_workers", "main_importable", "run_walks"]

Progress = Callable[[str, float], None]
"""``progress(description, done)``: what the study is doing and the fraction finished (0 to 1)."""


def terrain_key(spec: str) -> str:
    """A terrain spec as a short name for results and files: ``iso8608:C`` -> ``iso8608-C``,
    ``sinusoid:5:200`` -> ``sinusoid-5-200``."""
    key = "".join(c if c.isalnum() else "-" for c in spec.split(":", 1)[0] if spec)
    rest = spec.split(":", 1)[1] if ":" in spec else ""
    tail = "".join(c if c.isalnum() or c == "." else "-" for c in rest)
    return (key + ("-" + tail if tail else "")).strip("-")


def default_workers() -> int:
    """Two worker processes, or one on a single core."""
    return min(2, os.cpu_count() or 1)


def main_importable() -> bool:
    """Whether a fresh process can import the caller's main module, as ``spawn`` does: not a
    script read from standard input (``python - < script.py``: its ``__file__`` names no file)."""
    main = sys.modules.get("__main__")
    if main is None or getattr(getattr(main, "__spec__", None), "name", None) is not None:
        return True
    path = getattr(main, "__file__", None)
    return path is None or os.path.exists(path)


def run_walks(walker: Any, terrains: Mapping[str, Any], *, workers: int, progress: Progress | None,
              label: str, done0: float = 0.0, share: float = 1.0, **kwargs: Any) -> dict[str, Any]:
    """``walker.simulate(walker, terrain=terrains[name], **kwargs)`` for every name, in order.

    With ``workers`` > 1 the walks run in that many processes at once: this one and fresh
    ones (the ``spawn`` context: nothing of the caller's state is inherited, so a walk is the
    same computation as in the serial run, and its result is identical to the last digit);
    with 1, one after the other in this process. A script that runs a study with workers needs multiprocessing's
    ``if __name__ == "__main__":`` guard; where a worker cannot start (no such guard, a
    script read from standard input) the walks run here, one after the other, with the same
    results. ``progress`` hears of each walk over ``done0`` to ``done0 + share``."""
    n = len(terrains)
    if workers > 1 and n > 1 and main_importable():
        try:
            return _run_pool(walker, terrains, workers, progress, label, done0, share, kwargs)
        except BrokenProcessPool:
            pass  # a worker died starting (or was killed): the walks run here
    return _run_serial(walker, terrains, progress, label, done0, share, kwargs)


def _run_serial(walker: Any, terrains: Mapping[str, Any], progress: Progress | None, label: str, done0: float,
                share: float, kwargs: dict[str, Any]) -> dict[str, Any]:
    from ..walker.simulate import simulate

    n = len(terrains)
    out: dict[str, Any] = {}
    for k, (name, prof) in enumerate(terrains.items()):
        if progress is not None:
            progress(f"{label}: walking on {name} (MuJoCo)", done0 + share * k / n)
        out[name] = simulate(walker, terrain=prof, **kwargs)
    return out


def _run_pool(walker: Any, terrains: Mapping[str, Any], workers: int, progress: Progress | None, label: str,
              done0: float, share: float, kwargs: dict[str, Any]) -> dict[str, Any]:
    """The first walk here, the others at the same time in ``workers - 1`` spawned processes
    (this process is one of the ``workers``: it has leglab imported already)."""
    from ..walker.simulate import simulate

    names = list(terrains)
    n = len(names)
    if progress is not None:
        progress(f"{label}: walking on {', '.join(names)} (MuJoCo, {min(workers, n)} processes)", done0)
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=min(workers - 1, n - 1), mp_context=ctx) as pool:
        futures = {name: pool.submit(simulate, walker, terrain=terrains[name], **kwargs) for name in names[1:]}
        results: dict[str, Any] = {names[0]: simulate(walker, terrain=terrains[names[0]], **kwargs)}
        for name in names[1:]:
            if progress is not None:
                progress(f"{label}: walked on {', '.join(results)}", done0 + share * len(results) / n)
            results[name] = futures[name].result()
    return {name: results[name] for name in names}
