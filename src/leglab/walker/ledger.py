"""The energy ledger of a MuJoCo walk: where the work goes, step by step.

Every step adds the power of the actuator, of the contacts, of the loop-closure constraints,
of the joint damping and of any applied force (each force times the mean velocity over the
step, trapezoidal in velocity, which is exact for MuJoCo's semi-implicit step up to O(dt)),
and the electrical side ``V i = R i^2 + k i G omega`` of a DC motor. The totals close two
balances (work in = change of mechanical energy + dissipation; electrical in = losses + shaft
work) that :mod:`.summary` reports with their residuals.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from .._types import Array
from ..drive import DCMotor, IdealMotor
from .build import Built

__all__ = ["Electric", "EnergyLedger", "mechanical_energy"]


@dataclass(frozen=True)
class Electric:
    """A DC motor's constants (voltage V, torque constant k, resistance R, gear ratio G,
    gearbox efficiency eta); for an ideal motor the neutral ``(0, 0, 0, 1, 1)``."""

    V: float = 0.0
    k: float = 0.0
    R: float = 0.0
    G: float = 1.0
    eta: float = 1.0

    @classmethod
    def of(cls, motor: IdealMotor | DCMotor) -> Electric:
        if isinstance(motor, DCMotor):
            return cls(motor.voltage, motor.torque_constant, motor.resistance, motor.gear_ratio, motor.efficiency)
        return cls()

    def current(self, omega: Any) -> Any:
        """The winding current (A) at shaft speed ``omega`` (rad/s)."""
        return (self.V - self.k * self.G * omega) / self.R


def mechanical_energy(m: Any, d: Any) -> float:
    """Potential plus kinetic energy (J) of the model's current state."""
    mujoco.mj_energyPos(m, d)
    mujoco.mj_energyVel(m, d)
    return float(d.energy[0] + d.energy[1])


def _xfrc_power(m: Any, d: Any, v: Array) -> float:
    out = np.zeros(m.nv)
    for bid in np.flatnonzero(np.any(d.xfrc_applied != 0, axis=1)):
        mujoco.mj_applyFT(m, d, d.xfrc_applied[bid, :3], d.xfrc_applied[bid, 3:], d.xipos[bid], int(bid), out)
    return float(out @ v)


class EnergyLedger:
    """Accumulates ``work`` (J: actuator, contact, equality, friction_loss, passive, applied)
    and, for a DC motor, ``elec`` (J: electrical, winding, gearbox) over a walk.

    Call :meth:`start` once the initial state is computed, :meth:`after_step` after every
    ``mj_step`` and :meth:`finish` at the end (the change of mechanical energy)."""

    def __init__(self, b: Built, electric: Electric | None, dt: float, applied: bool) -> None:
        m = b.model
        self.m, self.dt, self.dof = m, dt, b.shaft_dof
        self.electric, self.applied = electric, applied
        self.work = {"actuator": 0.0, "contact": 0.0, "equality": 0.0, "friction_loss": 0.0, "passive": 0.0,
                     "applied": 0.0}
        self.elec = {"electrical": 0.0, "winding": 0.0, "gearbox": 0.0}
        # the actuator's force depends on the shaft speed: d tau / d omega
        self.dtau_dv = float(m.actuator_gear[0, 0] ** 2 * m.actuator_biasprm[0, 2])
        self.passive = bool(np.any(m.dof_damping > 0))
        self.vm = np.empty(m.nv)
        self.jv = np.empty(0)
        self.v_prev = np.empty(m.nv)
        self.E0 = 0.0

    def start(self, d: Any) -> None:
        self.E0 = mechanical_energy(self.m, d)
        self.v_prev = d.qvel.copy()

    def after_step(self, d: Any) -> Any:
        """Book the step just taken; returns the shaft torque over it (N m)."""
        dt, dof, vm, v_prev = self.dt, self.dof, self.vm, self.v_prev
        np.add(v_prev, d.qvel, out=vm)
        vm *= 0.5
        # forces of the step (computed at its start) times the mean velocity over it; the
        # actuator's velocity term is integrated implicitly by the step, so its force is the
        # one at the step's end velocity
        wbar = vm[dof]
        tau_step = d.qfrc_actuator[dof] + self.dtau_dv * (d.qvel[dof] - v_prev[dof])
        work = self.work
        work["actuator"] += dt * tau_step * wbar
        if self.passive:
            work["passive"] += dt * float(d.qfrc_passive @ vm)
        if self.applied:
            work["applied"] += dt * _xfrc_power(self.m, d, vm)
        self._constraints(d)
        if self.electric is not None:
            self._electrical(wbar)
        v_prev[:] = d.qvel
        return tau_step

    def _constraints(self, d: Any) -> None:
        """Constraint power by kind: efc_force . J vm; MuJoCo orders the rows equality,
        friction loss, limits, contacts."""
        n = d.nefc
        if not n:
            return
        dt, vm = self.dt, self.vm
        if self.jv.size < n:
            self.jv = np.empty(2 * n)
        jv = self.jv
        mujoco.mj_mulJacVec(self.m, d, jv[:n], vm)
        ne, nf = d.ne, d.nf
        f = d.efc_force
        pe = float(f[:ne] @ jv[:ne])
        pf = float(f[ne:ne + nf] @ jv[ne:ne + nf])
        self.work["equality"] += dt * pe
        self.work["friction_loss"] += dt * pf
        self.work["contact"] += dt * (float(f[:n] @ jv[:n]) - pe - pf)

    def _electrical(self, wbar: Any) -> None:
        e, dt, elec = self.electric, self.dt, self.elec
        assert e is not None
        i = e.current(wbar)
        elec["electrical"] += dt * e.V * i
        elec["winding"] += dt * i * i * e.R
        elec["gearbox"] += dt * (1 - e.eta) * e.k * i * e.G * wbar

    def finish(self, d: Any) -> float:
        """The change of mechanical energy (J) since :meth:`start`."""
        mujoco.mj_forward(self.m, d)
        return mechanical_energy(self.m, d) - self.E0
