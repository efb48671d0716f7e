"""Frozen model of a closed-loop planar linkage driven by one crank.

A linkage is solved as a sequence of steps, each placing one new point from points already
known (the dyad decomposition): the crank pin on a circle about its pivot, then RRR dyads
(circle-circle intersections), RRP dyads (circle-line) and points rigidly attached to a
link. The branch of every dyad is part of the model (``side``), never inferred from a
previous frame. All dimensions live in one parameter vector (``params``, SI units), named
by the points they join (``model.parameter_names``), so a batch of designs is a batch of
parameter vectors.
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from .._types import Array
from ..errors import ModelError
from ..mobility import Topology

__all__ = ["StepKind", "Step", "Body", "Linkage"]


class StepKind(enum.StrEnum):
    CRANK = "crank"  # pin on a circle about a ground pivot, at the crank angle + phase
    DYAD = "dyad"  # RRR: |P - P1| = r1, |P - P2| = r2; sign +1 = left of P1 -> P2
    SLIDER = "slider"  # RRP: |P - A| = r and P on the line L1 -> L2; sign +1 = ahead along it
    ATTACHED = "attached"  # P = A + u e + v n in the frame of the link through A and C


@dataclass(frozen=True)
class Step:
    """One solve step: the new point, the known points it uses and its parameters."""

    kind: StepKind
    point: int
    refs: tuple[int, ...]
    params: tuple[int, ...]
    sign: float = 1.0


@dataclass(frozen=True, eq=False)
class Body:
    """A rigid body of the linkage: its points and how its mass properties are defined.

    The body frame has its origin at the first point and x towards the second. Mass
    properties are resolved from the current dimensions (so they follow a design change):

    - ``mass``: kg; or, when ``density`` (kg/m^3) is given, ``density * section * length``
      for a two-point bar or ``density * thickness * area`` for a plate of three or more
      points (the polygon in listed order).
    - ``com``: ``com_point`` (a point of the body) or ``com_local`` (u, v in the body frame);
      by default the centroid of the uniform bar or plate.
    - ``inertia``: kg m^2 about the COM; by default the uniform slender bar ``m L^2 / 12``
      or the uniform polygonal plate.

    Bodies with no mass given are massless (a bar implied by a dyad, for example).
    """

    name: str
    points: tuple[int, ...]
    mass: float = 0.0
    com_point: int | None = None
    com_local: tuple[float, float] | None = None
    inertia: float | None = None
    density: float | None = None
    section: float | None = None
    thickness: float | None = None
    declared: bool = True  # False for bars implied by a dyad but not listed under links

    def with_points(self, points: Sequence[int]) -> Body:
        """The body carrying more points (attached ones)."""
        return replace(self, points=self.points + tuple(points))


@dataclass(frozen=True, eq=False)
class Linkage:
    """A single-crank planar linkage (see the module docstring).

    Attributes
    ----------
    names : point names, in solve order (ground points first, then the crank pin, ...)
    ground : indices of the ground points
    steps : the solve steps, crank first
    params : (P,) dimension vector, SI; parameter_names : (P,) its names
    foot : index of the foot point
    bodies : the moving rigid bodies (declared links, then implied bars)
    gravity : (2,) gravitational acceleration, m/s^2
    sense : the way the motor turns the crank, +1 counter-clockwise (the default) or -1
        clockwise (``crank: {sense: cw}`` in a file). A crank angle is always measured
        counter-clockwise; the sense is what the motion analysis, the gait's ``direction``,
        the drawings and the fixed-hip MuJoCo rig take for the crank's running direction, so
        a model chooses which way it walks.
    """

    name: str
    names: tuple[str, ...]
    ground: tuple[int, ...]
    steps: tuple[Step, ...]
    params: Array
    parameter_names: tuple[str, ...]
    foot: int
    bodies: tuple[Body, ...]
    phase: float = 0.0
    gravity: tuple[float, float] = (0.0, -9.81)
    sense: float = 1.0
    description: str = ""
    source: str = field(default="")

    def __post_init__(self) -> None:
        if self.sense not in (1.0, -1.0):
            raise ModelError(f"{self.name}: crank sense must be +1 (counter-clockwise) or -1 (clockwise), got {self.sense!r}")

    @property
    def crank(self) -> Step:
        return self.steps[0]

    def index(self, point: str) -> int:
        """Index of a point by name."""
        try:
            return self.names.index(point)
        except ValueError:
            raise ModelError(f"{self.name}: no point named {point!r} (points: {', '.join(self.names)})") from None

    def param(self, name: str) -> float:
        """Value of a named dimension parameter (SI)."""
        return float(self.params[self.param_index(name)])

    def param_index(self, name: str) -> int:
        try:
            return self.parameter_names.index(name)
        except ValueError:
            raise ModelError(
                f"{self.name}: unknown parameter {name!r} (parameters: {', '.join(self.parameter_names)})"
            ) from None

    def with_params(self, params: Array) -> Linkage:
        """The same linkage with another dimension vector."""
        p = np.array(params, dtype=float)
        if p.shape != self.params.shape or not np.all(np.isfinite(p)):
            raise ModelError(f"params: expected {self.params.size} finite values, got shape {p.shape}")
        p.flags.writeable = False
        return replace(self, params=p)

    def topology(self) -> Topology:
        """Planar topology: ground + bodies (+ a block per slider); pins joining k bodies
        count k - 1 joints, each slider adds a prismatic joint."""
        members: dict[int, int] = {i: 0 for i in range(len(self.names))}
        for i in self.ground:
            members[i] += 1
        for b in self.bodies:
            for i in b.points:
                members[i] += 1
        sliders = [s for s in self.steps if s.kind is StepKind.SLIDER]
        for s in sliders:
            members[s.point] += 1  # the slider block
        links = 1 + len(self.bodies) + len(sliders)
        joints = sum(max(k - 1, 0) for k in members.values()) + len(sliders)
        return Topology(links=links, joint_freedoms=(1,) * joints, space="planar")

    def __repr__(self) -> str:
        return f"Linkage({self.name!r}, {len(self.names)} points, foot {self.names[self.foot]!r})"
