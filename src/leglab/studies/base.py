"""What the studies share: the progress callback's type, the short name of a terrain spec, and
running independent walks in worker processes with results identical to a serial run."""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Mapping
from concurrent.futures import ProcessPoolExecutor
from typing import Any

__all__ = ["Progress", "terrain_key", "default_workers", "run_walks"]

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


def run_walks(walker: Any, terrains: Mapping[str, Any], *, workers: int, progress: Progress | None,
              label: str, done0: float = 0.0, share: float = 1.0, **kwargs: Any) -> dict[str, Any]:
    """``walker.simulate(walker, terrain=terrains[name], **kwargs)`` for every name, in order.

    With ``workers`` > 1 the walks run in that many fresh processes (the ``spawn`` context:
    nothing of the caller's state is inherited, so a walk is the same computation as in the
    serial run, and its result is identical to the last digit); with 1, one after the other
    in this process. ``progress`` hears of each walk over ``done0`` to ``done0 + share``."""
    from ..walker.simulate import simulate

    n = len(terrains)
    if workers <= 1 or n < 2:
        out: dict[str, Any] = {}
        for k, (name, prof) in enumerate(terrains.items()):
            if progress is not None:
                progress(f"{label}: walking on {name} (MuJoCo)", done0 + share * k / n)
            out[name] = simulate(walker, terrain=prof, **kwargs)
        return out
    if progress is not None:
        progress(f"{label}: walking on {', '.join(terrains)} (MuJoCo, {min(workers, n)} processes)", done0)
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=min(workers, n), mp_context=ctx) as pool:
        futures = {name: pool.submit(simulate, walker, terrain=prof, **kwargs) for name, prof in terrains.items()}
        results: dict[str, Any] = {}
        for name, fut in futures.items():
            results[name] = fut.result()
            if progress is not None:
                progress(f"{label}: walked on {name}", done0 + share * len(results) / n)
    return results
