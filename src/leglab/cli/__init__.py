"""The ``leglab`` command line (Typer + Rich), one module per domain. It parses, loads, calls the
library, writes.

Errors a user can cause come out as one line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import os
import sys
import warnings
from typing import Any

# leglab's work is batches of small matrices, spread over the cores by its own threads and
# processes (leglab._threads, the walk pool, Dask); OpenBLAS's thread pool adds nothing there
# but its start-up, about 0.1 s of CPU on every command in threads that wait for work, and
# competes with ours for the cores. Set before NumPy is first imported; a value the user has
# set wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from ..errors import LeglabError, shorten
from ..units import UnitWarning
from . import chain, export, info, linkage, machine, synthesis, view  # noqa: F401  (each registers its commands)
from ._common import app, err, warn

# commands listed in `leglab --help` by domain, in the order a user meets them
_ORDER = ("info", "chain", "linkage", "machine", "export", "synthesis", "view")
app.registered_commands.sort(key=lambda c: _ORDER.index(c.callback.__module__.rsplit(".", 1)[1]) if c.callback else 0)

__all__ = ["app", "main", "run"]

_LIGHT = {"mechanisms", "--help", "-h", "--version", "dof"}


def _first_run_note(args: list[str]) -> None:
    """Say once that the first run compiles leglab's kernels (numba caches them after)."""
    import os
    from pathlib import Path as _P

    if not args or set(args) & _LIGHT or not sys.stderr.isatty():  # a note for a person at a terminal
        return
    from .._numba import numba_cache_dir  # where the kernels will be cached (the user's NUMBA_CACHE_DIR first)

    cache = _P(os.environ.get("NUMBA_CACHE_DIR") or numba_cache_dir())
    try:
        compiled = cache.is_dir() and any(cache.rglob("*.nbi"))
    except OSError:
        return
    if not compiled:
        err.print("compiling leglab's kernels (first run only; later runs start at once)", highlight=False)


def _show_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int, file: Any = None,
                  line: str | None = None, *, shown: Any = warnings.showwarning) -> None:
    """A leglab unit warning as one ``warning: ...`` line; any other as Python shows it."""
    if issubclass(category, UnitWarning):
        warn(str(message))
    else:
        shown(message, category, filename, lineno, file, line)


def main(argv: list[str] | None = None) -> int:
    """Entry point: run the app, turning leglab errors into one line and exit code 2."""
    with warnings.catch_warnings():
        warnings.showwarning = _show_warning
        warnings.simplefilter("always", UnitWarning)
        return _main(argv)


def _main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    for k, a in enumerate(args):  # '--dask' alone means a local cluster
        if a == "--dask" and (k + 1 == len(args) or args[k + 1].startswith("-")):
            args.insert(k + 1, "local")
            break
    _first_run_note(args)
    try:
        # not standalone: usage errors come here and leave as one line, like leglab's own
        result = app(args=args, standalone_mode=False, prog_name="leglab")
        return result if isinstance(result, int) else 0
    except SystemExit as exc:
        code = exc.code
        return code if isinstance(code, int) else (0 if code is None else 1)
    except LeglabError as exc:
        err.print(f"error: {shorten(str(exc))}", markup=False, highlight=False, soft_wrap=True)
        return 2
    except KeyboardInterrupt:
        err.print("interrupted")
        return 130
    except OSError as exc:  # the file system said no (full, read-only, a name too long, ...): one line
        where = f"{exc.filename}: " if exc.filename else ""
        err.print(f"error: {shorten(where + (exc.strerror or str(exc)))}", markup=False, highlight=False, soft_wrap=True)
        return 2
    except Exception as exc:
        # Click's usage errors (an unknown option, a missing argument, a bad value) and its
        # Abort; told apart by what they carry, since Typer may bring its own copy of Click
        if type(exc).__name__ == "Abort":
            err.print("interrupted")
            return 130
        if not (hasattr(exc, "format_message") and hasattr(exc, "exit_code")):
            raise
        known = args and not args[0].startswith("-") and "No such command" not in exc.format_message()
        sub = f"leglab {args[0]} --help" if known else "leglab --help"
        err.print(f"error: {shorten(exc.format_message())} (see {sub})", markup=False, highlight=False, soft_wrap=True)
        return int(exc.exit_code)
    return 0


def run() -> None:
    """Console-script entry point."""
    sys.exit(main())
