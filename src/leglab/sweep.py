"""Batched design sweeps: many variants of a linkage, one row per variant.

``run(model, vary=..., samples=N | grid=K, metrics=...)`` draws or grids the ``vary``
parameters, evaluates them in chunks of ``chunk_size`` designs with the compiled linkage
kernel (one batched call per chunk, threads over designs) and returns a pandas DataFrame:
the parameters, ``ok`` (the crank turns fully) and the metrics. ``backend="dask"`` sends
the same chunks to a ``dask.distributed`` cluster (a ``LocalCluster`` by default, or the
scheduler address given), so a sweep that outgrows one machine runs on many; the table is
identical to the local one.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ._extras import missing
from ._types import Array
from .errors import LeglabError, ModelError
from .linkage.gait import GAIT_FIELDS, GaitMetrics, gait_columns, loop_points
from .linkage.locks import full_turn
from .linkage.model import Linkage
from .safefile import atomic_write
from .walker import Walker
from .walker.quasistatic import WALKER_FIELDS, walker_fields

__all__ = ["run", "design_points", "evaluate", "write", "METRICS", "estimate_seconds", "estimate_walk_seconds",
           "check_walk_cost"]

METRICS = tuple(f for f in GaitMetrics.__dataclass_fields__ if f not in ("ok", "stance", "direction"))
SAMPLERS = ("uniform", "sobol", "lhs")
MAX_STEPS = 36_000  # crank angles per turn: 0.01 degree
CHUNK_SAMPLES = 7_200_000  # designs x angles in one batch (the default 20,000 x 360)
# wall seconds per design and crank angle, a linkage and a walker (all metrics): measured on the
# project's 2-core machine (20,000 Jansen designs in 2.3 s, 2,000 Strandbeest designs in 1.4 s)
SECONDS_PER_DESIGN_ANGLE = {False: 3e-7, True: 2e-6}


def estimate_seconds(designs: int, steps: int, walker: bool = False) -> float:
    """The wall time a sweep of ``designs`` at ``steps`` crank angles takes here (an estimate
    from this machine's benchmark; it scales with the product)."""
    return designs * steps * SECONDS_PER_DESIGN_ANGLE[walker]


# wall seconds of a MuJoCo walk: per time step a fixed part and a part per leg, and the model's build per
# leg; measured on the project's 2-core machine (0.5 s walks at dt 0.25 ms: 8 legs 0.29 ms a step, 12 legs
# 0.33-0.62 ms, 100 legs 2.3 ms; building the 100-leg machine about 7 s)
WALK_STEP_SECONDS = (1e-4, 2.2e-5)
WALK_BUILD_SECONDS_PER_LEG = 0.07


def estimate_walk_seconds(legs: int, seconds: float, dt: float, walks: int = 1) -> float:
    """The wall time ``walks`` walks (one after the other) of ``seconds`` simulated at time
    step ``dt`` by a machine of ``legs`` legs take here (an estimate from this machine's
    benchmark; the steps' cost grows with the legs)."""
    per_step = WALK_STEP_SECONDS[0] + WALK_STEP_SECONDS[1] * legs
    return walks * (seconds / dt * per_step + WALK_BUILD_SECONDS_PER_LEG * legs)


def check_walk_cost(machine: Walker, seconds: float, dt: float = 2.5e-4, *, walks: int = 1, yes: bool = False,
                    max_hours: float = 1.0) -> float:
    """The estimate (s) of :func:`estimate_walk_seconds` for ``machine``, checked before any
    work: over ``max_hours`` a :class:`ModelError` saying the estimate, unless ``yes``. Values
    the walk itself refuses (a non-positive ``dt``, more than ``walker.simulate.MAX_STEPS``
    steps) are left to its own one-line refusals (returns 0 for them)."""
    from .walker.simulate import MAX_STEPS

    if not (np.isfinite(seconds) and np.isfinite(dt) and seconds > 0 and dt > 0) or seconds / dt > MAX_STEPS:
        return 0.0
    est = estimate_walk_seconds(len(machine.legs), seconds, dt, walks)
    if est > max_hours * 3600 and not yes:
        runs = f"{walks} walks" if walks > 1 else "a walk"
        raise ModelError(f"{machine.name}: {runs} of {seconds:g} s at dt = {dt:g} s ({len(machine.legs)} legs): about "
                         f"{est / 3600:.1f} h of computing on this machine (more than {max_hours:g} h); a shorter walk, "
                         "a larger --dt or fewer seeds, or --yes to run it")
    return est


MAX_DESIGNS = 50_000_000  # one sweep's table: ~0.4 GB per parameter column at this size
DASK_ADDRESS = r"^(?:(?:tcp|tls|ws|wss)://)?[A-Za-z0-9.\-\[\]:]+:[0-9]{1,5}$"


def check_dask_address(address: str) -> str:
    """``address`` if it is ``local``, ``host:port`` or ``tcp://host:port`` with a port from 1 to
    65535, else a :class:`ModelError` (before anything connects)."""
    import re

    if address != "local" and (not re.match(DASK_ADDRESS, address) or not 1 <= int(address.rsplit(":", 1)[1]) <= 65535):
        raise ModelError(f"--dask {address[:80]!r}: expected 'local', host:port or tcp://host:port (port 1 to 65535)")
    return address


CONNECT_TIMEOUT_S = 10.0
"""Dask's own connection timeout to a scheduler (its ``distributed.comm.timeouts.connect``, and
the ``Client``'s), s."""
CONNECT_WAIT_S = 15.0
"""The longest :func:`dask_client` waits for a scheduler in all (a peer that accepts and never
answers included), s."""


def dask_client(address: str | None) -> tuple[Any, Any]:
    """A ``dask.distributed`` client: a two-worker ``LocalCluster`` for ``None``/``"local"``,
    else the scheduler at ``address`` (``host:port`` or ``tcp://host:port``), every connection
    wait bounded (:data:`CONNECT_WAIT_S` in all); returns ``(client, cluster or None)``. A
    malformed address, a scheduler that does not answer or answers garbage is a :class:`LeglabError`."""
    try:
        import dask
        from dask.distributed import Client, LocalCluster
    except ImportError as missing_lib:
        raise missing("dask", "Dask", missing_lib) from None
    if address in (None, "local"):
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
        return Client(cluster), cluster
    assert address is not None
    check_dask_address(address)
    import asyncio
    import threading

    box: dict[str, Any] = {}

    def connect() -> None:  # in a daemon thread: a peer that accepts and never answers cannot hold us
        try:
            with dask.config.set({"distributed.comm.timeouts.connect": f"{CONNECT_TIMEOUT_S}s",
                                  "distributed.comm.timeouts.tcp": "30s"}):
                asyncio.run(_handshake(address))  # a peer that is not Dask fails here, before a Client exists
                box["client"] = Client(address, timeout=f"{CONNECT_TIMEOUT_S}s")
        except BaseException as exc:  # noqa: BLE001 - whatever the other end does: one line
            box["error"] = exc

    worker = threading.Thread(target=connect, daemon=True)
    worker.start()
    worker.join(CONNECT_WAIT_S)
    if "client" in box:
        return box["client"], None
    raise LeglabError(f"cannot reach the Dask scheduler at {address!r}: {_why_not(box.get('error'))}")


async def _handshake(address: str) -> None:
    """Connect to ``address`` and exchange Dask's handshake, then hang up: what is not a Dask
    peer fails here, before a ``Client`` exists (a Client whose start failed waits 20 s to
    close when it is collected, and says so on stderr)."""
    from distributed.comm import connect

    comm = await connect(address, timeout=f"{CONNECT_TIMEOUT_S}s")
    await comm.close()


def _why_not(exc: BaseException | None) -> str:
    """Why a connection to a scheduler failed, in words: no answer, the network's own error, or
    an answer that is not Dask's protocol (whose decoding says things like "Unable to allocate
    3 EiB" when it reads a frame length from garbage)."""
    if exc is None:
        return f"no answer within {CONNECT_WAIT_S:g} s"
    if isinstance(exc, (OSError, TimeoutError)) and not isinstance(exc, MemoryError):
        return f"{type(exc).__name__}: {str(exc)[:160]}"
    return "what answers there does not speak Dask's protocol (is it a Dask scheduler's address?)"


def design_points(
    model: Linkage, vary: Mapping[str, Any], *, grid: int | Mapping[str, Sequence[float]] | None = None,
    samples: int | None = None, seed: int | None = None, sampler: str = "uniform",
    check: Callable[[int], None] | None = None,
) -> tuple[list[str], Array]:
    """The varied parameter names and the design points (M, D): a full grid (``grid`` points
    per parameter, or explicit values) or ``samples`` draws within the bounds, by ``sampler``:
    ``"uniform"`` (independent draws), ``"sobol"`` (a scrambled Sobol' sequence) or ``"lhs"``
    (a Latin hypercube), both from ``scipy.stats.qmc`` and seeded by ``seed``. ``check`` is
    called with the number of designs once the inputs are valid, before any point is made
    (a sweep's cost estimate refuses a too-long one there)."""
    if sampler not in SAMPLERS:
        raise ModelError(f"sampler: expected one of {', '.join(SAMPLERS)}, got {sampler!r}")
    if not vary:
        raise ModelError("vary: give at least one parameter with bounds")
    names = list(vary)
    for n in names:
        model.param_index(n)
    if (grid is None) == (samples is None):
        raise ModelError("give exactly one of grid (points per parameter) or samples (random draws)")
    bounds = []
    for n in names:
        v = vary[n]
        try:
            lo, hi = float(v[0]), float(v[1])
        except (TypeError, ValueError, IndexError):
            raise ModelError(f"vary[{n!r}]: expected (lower, upper) bounds in SI units, got {v!r}") from None
        if not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi):
            raise ModelError(f"vary[{n!r}]: expected finite lower <= upper, got ({lo}, {hi})")
        bounds.append((lo, hi))
    if samples is not None:
        if int(samples) != samples or samples < 1:
            raise ModelError(f"samples: expected a positive whole number, got {samples}")
        if samples > MAX_DESIGNS:
            raise ModelError(f"samples: {int(samples):,} designs is too many for one sweep (at most {MAX_DESIGNS:,})")
        if check is not None:
            check(int(samples))
        rng = np.random.default_rng(seed)
        lo_a, hi_a = np.array(bounds).T
        n_pts, dim = int(samples), len(names)
        if sampler == "uniform":
            U = rng.random((n_pts, dim))
        else:
            import warnings

            from scipy.stats import qmc

            engine = qmc.Sobol(dim, scramble=True, seed=rng) if sampler == "sobol" else qmc.LatinHypercube(dim, seed=rng)
            with warnings.catch_warnings():  # Sobol' balance wants 2^m points; any count is still space-filling
                warnings.simplefilter("ignore", UserWarning)
                U = engine.random(n_pts)
        return names, lo_a + (hi_a - lo_a) * U
    if isinstance(grid, Mapping):
        axes = [np.asarray(grid[n], float) for n in names]
    else:
        if int(grid) != grid or int(grid) < 1:  # type: ignore[arg-type]
            raise ModelError(f"grid: expected a positive whole number of points per parameter, got {grid}")
        axes = [np.linspace(lo, hi, int(grid)) for lo, hi in bounds]
    count = int(np.prod([a.size for a in axes], dtype=float))
    if count > MAX_DESIGNS:  # checked before the grid is made
        raise ModelError(f"grid: {count:,} designs is too many for one sweep (at most {MAX_DESIGNS:,})")
    if check is not None:
        check(count)
    mesh = np.meshgrid(*axes, indexing="ij")
    return names, np.stack([m.ravel() for m in mesh], axis=-1)


def evaluate(machine: Linkage | Walker, names: list[str], points: Array, metrics: Sequence[str], steps: int,
             stance: str) -> dict[str, Any]:
    """Metrics of the design points (M, D), one batched kernel call; for a walker the points
    are designs of its (shared) leg, and the walker's quasi-static metrics are added."""
    model = machine.legs[0].linkage if isinstance(machine, Walker) else machine
    P = np.broadcast_to(model.params, (len(points),) + model.params.shape).copy()
    P[:, [model.param_index(n) for n in names]] = points
    th = np.linspace(0.0, 2 * np.pi, steps, endpoint=False)
    speed = {"stance_speed_cv", "foot_speed_ratio", "max_foot_speed"}
    loops = loop_points(model) if "min_transmission_angle" in metrics else []
    # one fused kernel pass; the velocity solve and the loop angles only when asked for
    vals, ok = gait_columns(model, th, P, loops, arc=stance == "arc", band=None, velocities=bool(speed & set(metrics)))
    exact = full_turn(model, params=P, sampled_ok=ok, samples=steps)  # exact: no window slips between samples
    if not np.array_equal(exact, ok):
        vals = np.where(exact[:, None], vals, np.nan)
        ok = exact
    out: dict[str, Any] = {"ok": ok}
    for m in metrics:
        if m in GAIT_FIELDS:
            out[m] = vals[:, GAIT_FIELDS.index(m)]
    wanted = [m for m in metrics if m in WALKER_FIELDS]
    if isinstance(machine, Walker) and wanted:
        wf = walker_fields(machine, P, np.asarray(ok, bool), samples=steps)
        for m in wanted:
            out[m] = wf[m]
        out["ok"] = np.asarray(ok, bool) & wf["walker_ok"]
    return out


def _chunk_frame(model: Linkage | Walker, names: list[str], points: Array, metrics: Sequence[str], steps: int, stance: str) -> Any:
    import pandas as pd

    res = evaluate(model, names, points, metrics, steps, stance)
    df = pd.DataFrame(points, columns=names)
    for k, v in res.items():
        df[k] = v
    return df


def run(
    model: Linkage | Walker,
    *,
    vary: Mapping[str, Any],
    grid: int | Mapping[str, Sequence[float]] | None = None,
    samples: int | None = None,
    metrics: Sequence[str] | None = None,
    backend: str = "local",
    scheduler: str | None = None,
    chunk_size: int = 20_000,
    seed: int | None = None,
    steps: int = 360,
    stance: str = "band",
    progress: Any = None,
    sampler: str = "uniform",
    max_hours: float = 1.0,
) -> Any:
    """Evaluate many variants of ``model``; returns a DataFrame, one row per variant.

    Parameters
    ----------
    vary : parameter name -> (lower, upper) in SI units
    grid / samples : a full grid (points per parameter, or explicit values per parameter) or
        ``samples`` draws (seeded by ``seed``)
    sampler : how ``samples`` are drawn: ``"uniform"``, ``"sobol"`` or ``"lhs"`` (space-filling,
        ``scipy.stats.qmc``)
    max_hours : a sweep estimated (:func:`estimate_seconds`) to take longer is refused before
        any work, with the estimate
    metrics : GaitMetrics field names; all of them by default (for a walker, whose leg's
        dimensions are varied, also ``stability_margin``, ``body_heave``, ``body_pitch`` and
        ``feet_in_contact_min``: the quasi-static metrics over a turn on flat ground)
    backend : ``"local"`` (batched NumPy and the compiled kernel in this process) or ``"dask"``
        (a ``LocalCluster`` of two workers, or the cluster at ``scheduler``)
    chunk_size : designs per batched call (and per Dask task)
    steps : crank angles per revolution
    progress : optional callable ``progress(done, total)``: chunks done (0 before the first), as each finishes
    """
    import pandas as pd

    known = METRICS + (WALKER_FIELDS if isinstance(model, Walker) else ())
    mets = list(known if metrics is None else metrics)
    bad = [m for m in mets if m not in known]
    if bad:
        raise ModelError(f"metrics: unknown {bad} (known: {', '.join(known)})")
    if stance not in ("band", "arc"):
        raise ModelError(f"stance: expected 'band' or 'arc', got {stance!r}")
    if backend not in ("local", "dask"):
        raise ModelError(f"backend: expected 'local' or 'dask', got {backend!r}")
    if int(chunk_size) != chunk_size or chunk_size < 1 or int(steps) != steps or not 16 <= steps <= MAX_STEPS:
        raise ModelError(f"chunk_size must be a positive whole number and steps a whole number from 16 to {MAX_STEPS:,}")
    chunk_size = max(1, min(int(chunk_size), CHUNK_SAMPLES // int(steps)))  # a batch's arrays stay ~100 MB
    leg = model.legs[0].linkage if isinstance(model, Walker) else model
    if isinstance(model, Walker) and any(lg.linkage is not leg for lg in model.legs):
        raise ModelError(f"{model.name}: a sweep varies the one leg design that every leg shares")

    def affordable(n: int) -> None:  # before 5e7 designs are drawn (4 s and 800 MB for nothing)
        hours = estimate_seconds(n, int(steps), isinstance(model, Walker)) / 3600
        if hours > max_hours:
            raise ModelError(f"{n:,} designs x {int(steps)} crank angles: about {hours:.1f} h on this machine "
                             f"(more than {max_hours:g} h); fewer designs or angles, or allow it (max_hours, --yes)")

    names, pts = design_points(leg, vary, grid=grid, samples=samples, seed=seed, sampler=sampler, check=affordable)
    chunks = [pts[i : i + chunk_size] for i in range(0, len(pts), chunk_size)]
    if backend == "local":
        frames = _run_local(model, names, chunks, mets, steps, stance, progress=progress)
    else:
        frames = _run_dask(model, names, chunks, mets, steps, stance, scheduler=scheduler, progress=progress)
    df = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=names + ["ok"] + mets)
    return df


def _run_local(model: Linkage | Walker, names: list[str], chunks: list[Array], mets: list[str], steps: int, stance: str,
               *, progress: Any) -> list[Any]:
    """The chunks' tables here, one after the other, ``progress(done, total)`` from 0 (before the
    first chunk's kernels load) as each is done."""
    frames: list[Any] = []
    if progress is not None:
        progress(0, len(chunks))
    for k, c in enumerate(chunks):
        frames.append(_chunk_frame(model, names, c, mets, steps, stance))
        if progress is not None:
            progress(k + 1, len(chunks))
    return frames


def _run_dask(model: Linkage | Walker, names: list[str], chunks: list[Array], mets: list[str], steps: int, stance: str,
              *, scheduler: str | None, progress: Any) -> list[Any]:
    """The chunks as tasks on Dask, ``progress(done, total)`` from 0 (before a local cluster
    starts, once a scheduler answers: an address that fails is its one error line) as each
    future finishes; the cluster closed in order (:func:`dask_close`)."""
    local = scheduler in (None, "local")
    if progress is not None and local:
        progress(0, len(chunks))
    client, cluster = dask_client(scheduler)
    if progress is not None and not local:
        progress(0, len(chunks))  # says which extra is missing, if Dask is
    try:
        futures = [client.submit(_chunk_frame, model, names, c, mets, steps, stance, pure=False) for c in chunks]
        return dask_gather(client, futures, progress)
    finally:
        dask_close(client, cluster)


CLOSE_S = 30.0
"""How long closing a Dask run waits for the client, each worker and the cluster (s)."""


def dask_close(client: Any, cluster: Any, *, timeout_s: float = CLOSE_S) -> None:
    """End a Dask run in order: the client first (its futures released), then, for a
    ``LocalCluster`` this run started (``cluster``, else ``None``), each worker with
    ``timeout_s`` to end (its nanny waits 0.8 of that for the process to exit), then the
    cluster. The cluster's own close gives a nanny 5 s (4 s for the process), less than a
    worker that has loaded MuJoCo and the compiled kernels can take to exit on a busy machine;
    then it kills the worker and says "Worker process still alive after 4.0 seconds, killing"."""
    try:
        client.close(timeout=timeout_s)
    finally:
        if cluster is not None:
            try:
                cluster.sync(_close_workers, list(cluster.workers.values()), timeout_s)
            finally:
                cluster.close(timeout=timeout_s)


async def _close_workers(workers: list[Any], timeout_s: float) -> None:
    import asyncio

    await asyncio.gather(*(w.close(timeout=timeout_s) for w in workers))


WORKERLESS_S = 60.0
"""How long a Dask run waits with no worker on the scheduler before it gives up (s)."""


def dask_gather(client: Any, futures: list[Any], progress: Any = None, *, workerless_s: float = WORKERLESS_S,
                poll_s: float = 1.0) -> list[Any]:
    """The futures' results in order, ``progress(done, total)`` as each finishes. Every wait is
    bounded: a scheduler that has had no worker for ``workerless_s`` (none ever joined, or the
    last one died and no other came) is a :class:`LeglabError`; a replacement worker that joins
    in time lets the run finish."""
    import time

    from dask.distributed import wait

    results: list[Any] = [None] * len(futures)
    index = {f.key: i for i, f in enumerate(futures)}
    pending, done_count, alone_since = set(futures), 0, None
    while pending:
        try:
            done, pending = wait(pending, timeout=poll_s, return_when="FIRST_COMPLETED")
        except TimeoutError:  # none finished within the poll
            done = set()
        for fut in done:
            results[index[fut.key]] = fut.result()
            done_count += 1
            if progress is not None:
                progress(done_count, len(futures))
        if done:
            alone_since = None
            continue
        if client.scheduler_info().get("workers"):
            alone_since = None
        elif alone_since is None:
            alone_since = time.monotonic()
        elif time.monotonic() - alone_since > workerless_s:
            raise LeglabError(f"the Dask scheduler has had no worker for {workerless_s:g} s "
                              f"({done_count} of {len(futures)} tasks done); start a worker, or run without --dask")
    return results


def with_units(df: Any) -> Any:
    """The table with the unit in every column name (``BC_m``, ``stroke_m``,
    ``min_transmission_angle_rad``, ...): dimensions are lengths, metrics as they are."""
    from .units import DIMENSION_OF

    unit = {"length": "_m", "angle": "_rad", "torque": "_Nm", "dimensionless": "", "count": ""}
    names = {}
    for c in df.columns:
        if c == "ok":
            names[c] = c
        elif c == "max_foot_speed":
            names[c] = "max_foot_speed_m_per_rad"
        else:
            names[c] = f"{c}{unit[DIMENSION_OF.get(c, 'length')]}"
    return df.rename(columns=names)


def check_sidecar(path: str | os.PathLike[str]) -> Path:
    """The ``<file>.meta.json`` beside a CSV table: refused if a file of that name exists
    that leglab did not write (it is never replaced)."""
    import json

    side = Path(path).with_name(Path(path).name + ".meta.json")
    if side.exists():
        try:
            ours = json.loads(side.read_text(encoding="utf-8")).get("tool") == "leglab"
        except (OSError, ValueError, AttributeError):
            ours = False
        if not ours:
            raise LeglabError(f"{side}: exists and was not written by leglab; refusing to replace it")
    return side


def write(df: Any, path: str | os.PathLike[str], *, meta: Mapping[str, Any] | None = None) -> Path:
    """Write a sweep table atomically: Parquet for ``.parquet``, otherwise CSV; the unit in
    every column name (:func:`with_units`). ``meta`` (model, bounds, seed, ...) goes into the
    Parquet file's metadata, or beside a CSV as ``<file>.meta.json``."""
    import io as _io
    import json

    p = Path(path)
    side = check_sidecar(p) if meta is not None and p.suffix != ".parquet" else None
    table = with_units(df)
    info = json.dumps({"tool": "leglab", **(meta or {})}, default=str)
    if p.suffix == ".parquet":
        buf = _io.BytesIO()
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise LeglabError("writing Parquet needs pyarrow: pip install 'leglab[dask]', or write a .csv") from None
        arrow = pa.Table.from_pandas(table, preserve_index=False)
        arrow = arrow.replace_schema_metadata({**(arrow.schema.metadata or {}), b"leglab": info.encode()})
        pq.write_table(arrow, buf)
        return atomic_write(p, buf.getvalue())
    out = atomic_write(p, table.to_csv(index=False))  # shortest round-trip numbers: a row reproduces its design
    if side is not None:
        atomic_write(side, info + "\n")
    return out
