"""Where numba keeps leglab's compiled kernels: ``<user cache dir>/leglab/numba``, unless the
user has set ``NUMBA_CACHE_DIR``.

Imported, for this effect, by every module that compiles kernels (through :mod:`._threads` or
directly), before its first ``@njit(cache=True)``: numba fixes each cached function's folder
when the function is decorated. Importing ``leglab`` itself sets nothing; the first kernel
module does. Nothing here imports numba; if numba is already imported, its configuration is
re-read from the environment so that the kernels decorated after this still use the folder.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

__all__ = ["numba_cache_dir", "configure_numba_cache"]


def numba_cache_dir() -> Path:
    """Leglab's folder for numba's compiled-function cache (``<user cache dir>/leglab/numba``).

    Returns
    -------
    Path
        platformdirs' user cache folder for ``leglab`` plus ``numba``; without platformdirs,
        ``$XDG_CACHE_HOME/leglab/numba`` (if that is an absolute path) or ``~/.cache/leglab/numba``.
    """
    try:
        import platformdirs
    except ImportError:
        xdg = os.environ.get("XDG_CACHE_HOME", "")
        return (Path(xdg) if os.path.isabs(xdg) else Path.home() / ".cache") / "leglab" / "numba"
    return Path(platformdirs.user_cache_dir("leglab", appauthor=False)) / "numba"


def configure_numba_cache() -> None:
    """Point ``NUMBA_CACHE_DIR`` at :func:`numba_cache_dir` unless the user has set it.

    Numba reads the variable when it is imported and fixes each ``cache=True`` function's
    cache folder when the function is decorated, so this runs before any leglab kernel is
    decorated; it does not import numba (an already imported numba re-reads its configuration).
    An empty value counts as unset.
    """
    if not os.environ.get("NUMBA_CACHE_DIR"):
        os.environ["NUMBA_CACHE_DIR"] = str(numba_cache_dir())
        config = sys.modules.get("numba.core.config")
        if config is not None:
            config.reload_config()


configure_numba_cache()
