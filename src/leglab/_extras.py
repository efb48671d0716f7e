"""The optional dependency groups (pyproject's extras) and the one error a missing one gives.

The default install is what the main job and the core commands need. Each extra's library is
imported only in the module that needs it, inside ``try``/``except ImportError``, which turns a
missing library into :class:`~leglab.errors.MissingExtraError`: one line that names the extra
to install (the CLI prints it and exits with code 2), never an ``ImportError`` traceback.
"""

from __future__ import annotations

import importlib

from .errors import MissingExtraError

EXTRAS: dict[str, tuple[str, ...]] = {
    "symbolic": ("sympy", "symengine"),
    "view": ("viser", "plotly"),
    "urdf": ("lxml",),
    "export": ("ezdxf", "shapely", "lxml"),
    "video": ("imageio_ffmpeg",),
    "dask": ("dask", "distributed"),
    "synth": ("pymoo",),
}
"""Each extra and the modules it brings (pyproject.toml's [project.optional-dependencies])."""


def missing(extra: str, what: str, exc: ImportError | None = None) -> MissingExtraError:
    """The error for ``what`` (a feature, e.g. "the viewer") needing ``extra``."""
    if extra not in EXTRAS:
        raise KeyError(extra)
    lib = f" ({exc.name} is not installed)" if exc is not None and exc.name else ""
    return MissingExtraError(f"{what} needs leglab's '{extra}' extra{lib}: pip install 'leglab[{extra}]'")


def require(extra: str, what: str) -> None:
    """Raise :func:`missing`'s error now, before any work, if ``extra`` is not installed."""
    for name in EXTRAS[extra]:
        try:
            importlib.import_module(name)
        except ImportError as exc:
            raise missing(extra, what, exc) from None


__all__ = ["EXTRAS", "missing", "require"]
