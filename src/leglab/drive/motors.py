"""Motors that turn a crank: an ideal speed source and a DC gearmotor.

A motor is the one thing the test rig (:func:`leglab.rig.analyze`), the walking machine
(:mod:`leglab.walker`) and the file readers (:mod:`leglab.io`) all need to agree on, so it
lives here, below all three, with nothing but its own parameters and curve: how a run uses
it (a speed imposed, or a torque integrated with the reduced equation of motion) is the
caller's business.

Motors turn the crank in the model's sense (``model.sense``). :class:`IdealMotor` turns it at
constant speed whatever the load; :class:`DCMotor` is a DC gearmotor, ``tau = eta G tau_stall
(1 - G omega / omega_0)`` at the crank, so the crank slows under load.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ModelError
from ..units import rad_s_to_rpm, rpm_to_rad_s

__all__ = ["IdealMotor", "DCMotor", "Motor", "RANGES"]

RANGES: dict[str, tuple[float, float]] = {
    "rpm": (1e-3, 1e5),              # crank or motor speeds, rpm
    "no_load_rpm": (1e-3, 1e6),
    "stall_torque": (1e-9, 1e4),     # N m at the motor shaft: a micro motor to a large servo
    "gear_ratio": (1e-2, 1e5),
    "rotor_inertia": (0.0, 10.0),    # kg m^2
    "voltage": (1e-3, 1e4),          # V
}
"""The range each motor parameter must lie in (SI units, rpm for speeds): beyond it no motor
drives a walking machine, and the integration's numbers would overflow or lose all precision."""


def _in_range(what: str, key: str, value: float) -> None:
    lo, hi = RANGES[key]
    if not lo <= value <= hi:
        raise ModelError(f"{what}: {key} must be within [{lo:g}, {hi:g}], got {value:g}")


@dataclass(frozen=True)
class IdealMotor:
    """A speed source: the crank turns at ``rpm`` in the model's sense whatever the load."""

    rpm: float = 60.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.rpm) and self.rpm > 0):
            raise ModelError(f"motor speed must be a positive number of rpm, got {self.rpm}")
        _in_range("ideal motor", "rpm", self.rpm)

    @property
    def omega(self) -> float:
        return rpm_to_rad_s(self.rpm)

    def describe(self) -> str:
        return f"ideal speed source, {self.rpm:g} rpm"


@dataclass(frozen=True)
class DCMotor:
    """A DC gearmotor: stall torque and no-load speed at the motor shaft, gear ratio,
    gearbox efficiency and rotor inertia (reflected to the crank as ``G^2 J``).

    Crank torque ``eta G tau_stall (1 - G omega / omega_0)``; the default is a small
    6000 rpm, 4 mN m motor with a 100:1 gearbox (60 rpm and 0.28 N m at the crank).
    The electrical side (no inductance) follows from the supply ``voltage``: torque
    constant = back-EMF constant ``k = V / omega_0`` and winding resistance
    ``R = k V / tau_stall``; :meth:`from_electrical` builds a motor from R, k and V instead.
    """

    stall_torque: float = 0.004
    no_load_rpm: float = 6000.0
    gear_ratio: float = 100.0
    efficiency: float = 0.7
    rotor_inertia: float = 1e-7
    voltage: float = 6.0

    @classmethod
    def from_electrical(cls, resistance: float, torque_constant: float, voltage: float, *, gear_ratio: float = 100.0,
                        efficiency: float = 0.7, rotor_inertia: float = 1e-7) -> DCMotor:
        """A motor from its winding resistance (ohm), torque constant (N m/A = V s/rad) and
        supply voltage (V): stall torque ``k V / R``, no-load speed ``V / k``."""
        vals = (resistance, torque_constant, voltage)
        if not all(np.isfinite(v) and v > 0 for v in vals):
            raise ModelError(f"DC motor: resistance, torque constant and voltage must be positive, got {vals}")
        return cls(stall_torque=torque_constant * voltage / resistance,
                   no_load_rpm=rad_s_to_rpm(voltage / torque_constant), gear_ratio=gear_ratio,
                   efficiency=efficiency, rotor_inertia=rotor_inertia, voltage=voltage)

    @property
    def torque_constant(self) -> float:
        """N m/A (= back-EMF constant, V s/rad), at the motor shaft."""
        return self.voltage / rpm_to_rad_s(self.no_load_rpm)

    @property
    def resistance(self) -> float:
        """Winding resistance, ohm."""
        return self.torque_constant * self.voltage / self.stall_torque

    def __post_init__(self) -> None:
        vals = (self.stall_torque, self.no_load_rpm, self.gear_ratio)
        if not all(np.isfinite(v) and v > 0 for v in vals):
            raise ModelError(f"DC motor: stall torque, no-load speed and gear ratio must be positive, got {vals}")
        if not 0 < self.efficiency <= 1 or not self.rotor_inertia >= 0:
            raise ModelError("DC motor: efficiency must be in (0, 1] and rotor inertia >= 0")
        if not (np.isfinite(self.voltage) and self.voltage > 0):
            raise ModelError(f"DC motor: voltage must be positive, got {self.voltage}")
        for key in ("stall_torque", "no_load_rpm", "gear_ratio", "rotor_inertia", "voltage"):
            _in_range("DC motor", key, getattr(self, key))

    @property
    def no_load_omega(self) -> float:
        """No-load crank speed, rad/s."""
        return rpm_to_rad_s(self.no_load_rpm) / self.gear_ratio

    @property
    def stall_crank_torque(self) -> float:
        return self.efficiency * self.gear_ratio * self.stall_torque

    def torque(self, omega: Any) -> Any:
        return self.stall_crank_torque * (1.0 - omega / self.no_load_omega)

    @property
    def reflected_inertia(self) -> float:
        return self.gear_ratio**2 * self.rotor_inertia

    def describe(self) -> str:
        return (f"DC motor {self.stall_torque:g} N m stall, {self.no_load_rpm:g} rpm no-load, "
                f"{self.gear_ratio:g}:1, efficiency {self.efficiency:g}")


Motor = IdealMotor | DCMotor
"""A motor on the crank: :class:`IdealMotor` or :class:`DCMotor`."""
