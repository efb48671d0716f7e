"""Foot-ground contact laws: normal force from penetration, regularised Coulomb friction.

- Hunt-Crossley (default): ``F_n = k delta^n (1 + alpha ddelta/dt)``, clamped at zero
  (the ground only pushes), ``alpha = 3 (1 - e) / (2 v_impact)`` for a restitution ``e``.
- Kelvin-Voigt: ``F_n = k delta + c ddelta/dt``, clamped at zero.
- Friction: ``F_t = -mu F_n tanh(v_t / v_eps)``, a smooth Coulomb law.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._types import Array
from ..errors import ModelError

__all__ = ["HuntCrossley", "KelvinVoigt", "ContactLaw"]



@dataclass(frozen=True)
class HuntCrossley:
    """Hunt-Crossley contact: stiffness ``k`` (N/m^n), exponent ``n``, damping ``alpha``
    (s/m), friction ``mu``, friction regularisation speed ``v_eps`` (m/s).

    The defaults model a rubber-padded foot on firm soil: 2 N sink it about 2.6 mm.
    """

    k: float = 1.5e4
    n: float = 1.5
    alpha: float = 0.5
    mu: float = 0.6
    v_eps: float = 0.01

    def __post_init__(self) -> None:
        if not (self.k > 0 and self.n >= 1 and self.alpha >= 0 and self.mu >= 0 and self.v_eps > 0):
            raise ModelError(f"HuntCrossley: need k > 0, n >= 1, alpha >= 0, mu >= 0, v_eps > 0 (got {self})")

    def normal(self, delta: ArrayLike, delta_dot: ArrayLike) -> Array:
        d = np.maximum(np.asarray(delta, float), 0.0)
        return np.maximum(self.k * d**self.n * (1.0 + self.alpha * np.asarray(delta_dot, float)), 0.0)

    def penetration_for(self, force: float) -> float:
        """Static penetration under a normal force."""
        return float((max(force, 0.0) / self.k) ** (1.0 / self.n))

    def friction(self, fn: ArrayLike, v_t: ArrayLike) -> Array:
        return -self.mu * np.asarray(fn, float) * np.tanh(np.asarray(v_t, float) / self.v_eps)


@dataclass(frozen=True)
class KelvinVoigt:
    """Linear spring-damper contact: stiffness ``k`` (N/m), damping ``c`` (N s/m)."""

    k: float = 800.0
    c: float = 5.0
    mu: float = 0.6
    v_eps: float = 0.01

    def __post_init__(self) -> None:
        if not (self.k > 0 and self.c >= 0 and self.mu >= 0 and self.v_eps > 0):
            raise ModelError(f"KelvinVoigt: need k > 0, c >= 0, mu >= 0, v_eps > 0 (got {self})")

    def normal(self, delta: ArrayLike, delta_dot: ArrayLike) -> Array:
        d = np.asarray(delta, float)
        f = self.k * np.maximum(d, 0.0) + self.c * np.asarray(delta_dot, float)
        return np.where(d > 0, np.maximum(f, 0.0), 0.0)

    def penetration_for(self, force: float) -> float:
        return float(max(force, 0.0) / self.k)

    def friction(self, fn: ArrayLike, v_t: ArrayLike) -> Array:
        return -self.mu * np.asarray(fn, float) * np.tanh(np.asarray(v_t, float) / self.v_eps)


ContactLaw = HuntCrossley | KelvinVoigt
