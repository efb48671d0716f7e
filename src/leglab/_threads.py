"""Run a compiled kernel over parts of a batch in threads.

The kernels are compiled serial (``nogil=True``), once, for one signature: numba's
``parallel=True`` costs two to three times the compile time of the serial function, and a
first run of a command pays that in silence. For a large batch the wrapper here cuts the
batch into contiguous parts (C-contiguous views, so the kernel's signature does not change)
and runs them in threads, which numba lets run at once because the kernels release the GIL.
A few tens of microseconds to start the threads, so only for batches worth it.
"""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from . import _numba  # noqa: F401  (numba's cache folder, before any kernel that runs here is decorated)

__all__ = ["workers", "parts", "run_parts", "readonly"]


def readonly(a: NDArray[np.generic]) -> NDArray[np.generic]:
    """A C-contiguous read-only view of ``a`` (a copy only if it is not contiguous).

    numba compiles one specialisation per array flag, read-only included; a kernel's inputs
    passed through this keep it at one signature whatever the caller hands in."""
    v = np.ascontiguousarray(a).view()
    v.flags.writeable = False
    return v


def workers() -> int:
    """Threads to use: ``NUMBA_NUM_THREADS`` if set, else the CPUs this process may run on;
    at most ``numba.get_num_threads()`` once numba's own thread pool is running (so
    ``numba.set_num_threads`` is respected; the pool is not started here)."""
    env = os.environ.get("NUMBA_NUM_THREADS", "")
    if env.isdigit() and int(env) > 0:
        n = int(env)
    else:
        try:
            n = len(os.sched_getaffinity(0))
        except AttributeError:  # pragma: no cover - not Linux
            n = os.cpu_count() or 1
    numba_parallel = sys.modules.get("numba.np.ufunc.parallel")  # numba's pool runs only if numba was imported
    if numba_parallel is not None and getattr(numba_parallel, "_is_initialized", False):
        n = min(n, numba_parallel.get_num_threads())
    return max(1, n)


def parts(n: int, k: int) -> list[tuple[int, int]]:
    """``[0, n)`` cut into at most ``k`` contiguous, nearly equal, non-empty ranges."""
    k = max(1, min(k, n))
    q, r = divmod(n, k)
    out, lo = [], 0
    for i in range(k):
        hi = lo + q + (1 if i < r else 0)
        out.append((lo, hi))
        lo = hi
    return out


def run_parts(fn: Callable[[int, int], None], n: int, threads: int, grain: int | None = None) -> None:
    """Call ``fn(lo, hi)`` over contiguous ranges covering ``[0, n)`` in up to ``threads``
    threads (one of them the calling thread); an exception in any part is raised here.

    With ``grain`` the ranges have that size and each thread takes the next one when it is
    done, so a thread slowed by other work on the machine does not hold the others up;
    without it, one range per thread.
    """
    if grain is None or grain >= n:
        ranges = parts(n, threads)
    else:
        ranges = [(lo, min(n, lo + grain)) for lo in range(0, n, max(1, grain))]
    threads = min(threads, len(ranges))
    if threads <= 1:
        for r in ranges:
            fn(*r)
        return
    todo = iter(ranges)
    lock = threading.Lock()
    errors: list[BaseException] = []

    def work() -> None:
        while not errors:
            with lock:
                r = next(todo, None)
            if r is None:
                return
            try:
                fn(*r)
            except BaseException as e:  # pragma: no cover - a kernel does not raise
                errors.append(e)

    ts = [threading.Thread(target=work, daemon=True) for _ in range(threads - 1)]
    for t in ts:
        t.start()
    work()
    for t in ts:
        t.join()
    if errors:  # pragma: no cover
        raise errors[0]
