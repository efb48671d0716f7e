"""Exceptions raised by leglab.

Every error a user can cause derives from :class:`LeglabError`, so a script (and the CLI)
can catch one type and print one clear line.
"""

from __future__ import annotations

import re
from typing import Any

__all__ = [
    "LeglabError",
    "ModelError",
    "AssemblyError",
    "UnreachableError",
    "ConvergenceError",
    "MissingExtraError",
    "quote",
    "shorten",
]


class LeglabError(Exception):
    """Base class of every error leglab raises on purpose."""


class ModelError(LeglabError, ValueError):
    """A mechanism description, a parameter or an input array is malformed."""


class AssemblyError(LeglabError):
    """A closed linkage cannot be assembled (a loop does not close)."""


class UnreachableError(LeglabError):
    """A target pose or point is out of the mechanism's reach."""


class ConvergenceError(LeglabError):
    """An iterative solver or integrator did not converge."""


class MissingExtraError(LeglabError, ImportError):
    """A feature needs an optional dependency group (an extra) that is not installed."""


def quote(value: Any, limit: int = 60) -> str:
    """``repr(value)``, cut to ``limit`` characters (error messages never echo a whole input)."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return text[: limit - 3] + "..."


def shorten(message: str, limit: int = 480) -> str:
    """One line of at most ``limit`` characters, with every run of more than 160 characters
    without a space (an echoed name or value; a file path is shorter) cut: an error never
    repeats a huge input."""
    one = re.sub(r"\S{161,}", lambda m: m.group(0)[:157] + "...", " ".join(message.split()))
    return one if len(one) <= limit else one[: limit - 3] + "..."
