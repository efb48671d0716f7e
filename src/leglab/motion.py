"""Deprecated: the old single-leg study, now :mod:`leglab.rig` (``analyze``, ``MotionResult``)
and :mod:`leglab.drive` (the motors and the loads on a foot).

Kept for one release so that scripts written against ``leglab.motion`` keep working; the
names below are the very objects of their new homes. Importing this module warns.
"""

from __future__ import annotations

import warnings

from .drive import ContactLoad, DCMotor, IdealMotor, Load, Motor, PrescribedLoad, RecordedLoad
from .rig import SERIES_UNITS, MotionResult, analyze

warnings.warn("leglab.motion is deprecated; use leglab.rig (analyze, MotionResult) and leglab.drive (motors, loads)",
              DeprecationWarning, stacklevel=2)

__all__ = ["IdealMotor", "DCMotor", "ContactLoad", "PrescribedLoad", "RecordedLoad", "MotionResult", "analyze",
           "Motor", "Load", "SERIES_UNITS"]
