"""The result of a dynamic walk: :class:`WalkResult` (series, feet, summary) and the units of
its series. No MuJoCo here.

It has the shape of :mod:`leglab.results` (series with units, ``to_frame``, a summary as a
mapping and as a typed :class:`~leglab.walker.summary.WalkSummary`), like the rig's result.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

from .._types import Array
from ..results import SeriesResult, Summary, SummaryRecord
from .summary import WalkSummary

__all__ = ["WalkResult", "WalkSummaryMap", "SERIES_UNITS", "FEET_UNITS"]

SERIES_UNITS: dict[str, str] = {
    "t": "s", "x": "m", "y": "m", "z": "m", "roll": "rad", "pitch": "rad", "yaw": "rad", "roll_rate": "rad/s",
    "pitch_rate": "rad/s", "yaw_rate": "rad/s", "vx": "m/s", "vz": "m/s", "crank_angle": "rad", "crank_speed": "rad/s",
    "crank_accel": "rad/s^2", "motor_torque": "N m", "current": "A", "electrical_power": "W", "mechanical_power": "W",
    "feet_in_contact": "1", "stability_margin": "m", "loop_error": "m",
}
"""The walk's series (in the recorder's order) and their units."""

FEET_UNITS: dict[str, str] = {
    "x": "m", "y": "m", "z": "m", "force_x": "N", "force_z": "N", "normal_force": "N", "friction_force": "N",
    "slip_speed": "m/s", "penetration": "m", "contact": "1",
}
"""The quantities recorded per foot (in the recorder's order) and their units."""


class WalkSummaryMap(Summary):
    """:attr:`WalkResult.summary`: the dict of :class:`WalkSummary`, old key names readable."""

    RENAMED = WalkSummary.RENAMED


@dataclass(frozen=True, eq=False)
class WalkResult(SeriesResult):
    """A dynamic walk: ``series`` (name -> (T,) array), ``feet`` (name -> (T, K) array, one
    column per foot, ``foot_names``), ``summary`` (scalars and the status, a
    :class:`WalkSummaryMap`: the typed form is :attr:`summary_typed`), and what produced it.

    Series (SI, :data:`SERIES_UNITS`): t, x, y, z (body origin), roll, pitch, yaw and their
    rates, vx, vz, crank_angle, crank_speed, crank_accel, motor_torque (delivered to the legs
    at the crank, the rotor's ``J alpha`` taken off), current, electrical_power,
    mechanical_power, feet_in_contact, stability_margin, loop_error. Feet
    (:data:`FEET_UNITS`): x, y, z (foot centre), force_x, force_z (the ground's force on the
    foot, world), normal_force, friction_force, slip_speed, penetration, contact (0/1).
    """

    SERIES_UNITS: ClassVar[Mapping[str, str]] = SERIES_UNITS
    SUMMARY_MAP: ClassVar[type[Summary]] = WalkSummaryMap
    SUMMARY_TYPE: ClassVar[type[SummaryRecord]] = WalkSummary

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

    def columns(self) -> dict[str, Array]:
        """The series and the feet's columns (``<foot>_<quantity>``), name -> (T,) array."""
        cols = dict(self.series)
        for q, a in self.feet.items():
            for k, n in enumerate(self.foot_names):
                cols[f"{n}_{q}"] = a[:, k]
        return cols

    @property
    def units(self) -> dict[str, str]:
        """The unit of each column of :meth:`to_frame`."""
        out = {k: SERIES_UNITS.get(k, "") for k in self.series}
        for q in self.feet:
            for n in self.foot_names:
                out[f"{n}_{q}"] = FEET_UNITS.get(q, "")
        return out
