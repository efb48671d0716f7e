"""The optional dependency groups (pyproject's extras) and the one error a missing one gives.

The default install is what the main job and the core commands need. Each extra's library is
imported only in the module that needs it, inside ``try``/``except ImportError``, which turns a
missing library into :class:`~leglab.errors.MissingExtraError`: one line that names the extra
to install (the CLI prints it and exits with code 2), never an ``ImportError`` traceback.
"""

from __future__ import annotations

from .errors import MissingExtraError

EXTRAS: dict[str, str] = {
    "symbolic": "sympy, symengine",
    "view": "viser, plotly",
    "urdf": "yourdfpy, lxml",
    "export": "ezdxf, shapely, lxml, yourdfpy",
    "video": "imageio-ffmpeg",
    "dask": "dask[distributed]",
    "synth": "pymoo",
}
"""Each extra and the libraries it brings (pyproject.toml's [project.optional-dependencies])."""


def missing(extra: str, what: str, exc: ImportError | None = None) -> MissingExtraError:
    """The error for ``what`` (a feature, e.g. "the viewer") needing ``extra``."""
    if extra not in EXTRAS:
        raise KeyError(extra)
    lib = f" ({exc.name} is not installed)" if exc is not None and exc.name else ""
    return MissingExtraError(f"{what} needs leglab's '{extra}' extra{lib}: pip install 'leglab[{extra}]'")


__all__ = ["EXTRAS", "missing"]
