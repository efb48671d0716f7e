"""Motors and the loads on a foot: the drive of a leg, shared by the test rig, the walker and io.

:mod:`~leglab.drive.motors` holds the motors that turn a crank (:class:`IdealMotor`, a speed
source; :class:`DCMotor`, a DC gearmotor) and :mod:`~leglab.drive.loads` the forces on a foot
(:class:`ContactLoad`, :class:`PrescribedLoad`, :class:`RecordedLoad`). This room imports only
the layers below it (errors, array types, terrain's contact laws), never the rig or the walker
that use it.
"""

from __future__ import annotations

from .loads import ContactLoad, Load, PrescribedLoad, RecordedLoad
from .motors import DCMotor, IdealMotor, Motor

__all__ = ["IdealMotor", "DCMotor", "Motor", "ContactLoad", "PrescribedLoad", "RecordedLoad", "Load"]
