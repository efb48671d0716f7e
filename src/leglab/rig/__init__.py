"""The leg on its test rig, the paper's single-leg study: the crank driven by a motor, the foot
under a load, the hip carried at a fixed height and speed (in effect fixed under a prescribed
or recorded force; dragged over the terrain under a contact law).

:func:`analyze` drives a linkage with a motor and a load of :mod:`leglab.drive` and returns a
:class:`RigResult` (series in the units of :data:`SERIES_UNITS`, and a summary: a
:class:`RigSummary`; the shape of :mod:`leglab.results`). ``MotionResult`` is its former
name, the same class. The DC
motor's run is integrated by a compiled kernel (``rig/_kernel.py``). This room sits above
linkage, terrain and drive, beside the walker; it imports neither the walker nor anything
above it.
"""

from __future__ import annotations

from .analysis import SERIES_UNITS, MotionResult, RigResult, RigSummary, analyze

__all__ = ["analyze", "RigResult", "MotionResult", "RigSummary", "SERIES_UNITS"]
