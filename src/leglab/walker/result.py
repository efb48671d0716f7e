"""The result of a dynamic walk: :class:`WalkResult` (series, feet, summary). No MuJoCo here."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .summary import WalkSummary

__all__ = ["WalkResult"]

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class WalkResult:
    """A dynamic walk: ``series`` (name -> (T,) array), ``feet`` (name -> (T, K) array, one
    column per foot, ``foot_names``), ``summary`` (scalars and the status, a dict: the typed
    form is :attr:`summary_typed`), and what produced it.

    Series (SI): t, x, y, z (body origin), roll, pitch, yaw and their rates, vx, vz,
    crank_angle, crank_speed, crank_accel, motor_torque (delivered to the legs at the
    crank, the rotor's ``J alpha`` taken off), current, electrical_power,
    mechanical_power, feet_in_contact, stability_margin, loop_error. Feet: x, y, z (foot
    centre), force_x, force_z (the ground's force on the foot, world), normal_force,
    friction_force, slip_speed, penetration, contact (0/1).
    """

    walker: str
    terrain: str
    motor: str
    ground: str
    series: dict[str, Array]
    feet: dict[str, Array]
    foot_names: tuple[str, ...]
    summary: dict[str, Any]

    @property
    def summary_typed(self) -> WalkSummary:
        """The summary as a :class:`~leglab.walker.summary.WalkSummary`."""
        return WalkSummary.from_dict(self.summary)

    def to_frame(self) -> Any:
        """The series and the feet's columns (``<foot>_<quantity>``) as a pandas DataFrame."""
        import pandas as pd

        cols = dict(self.series)
        for q, a in self.feet.items():
            for k, n in enumerate(self.foot_names):
                cols[f"{n}_{q}"] = a[:, k]
        return pd.DataFrame(cols)
