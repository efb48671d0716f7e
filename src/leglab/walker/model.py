"""Frozen model of a walking machine: several planar legs on one crankshaft, one motor, a body.

Frames (3-D, SI): the body frame has x forward, y to the left, z up; gravity is -z. Each
leg is a :class:`~leglab.linkage.Linkage` whose plane is the body's x-z plane at lateral
offset ``y``: a leg point ``(u, v)`` sits at ``(x + s u, y, z + v)`` in the body frame, with
``s = -1`` for a mirrored leg (reflected about its crank's vertical axis) and ``+1``
otherwise.

The crankshaft turns every crank pin together: the pin of leg ``i`` is at the angle
``drive * theta + phase_i`` (from +x towards +z, the linkage's counter-clockwise sense) where
``theta`` is the shaft's coordinate and ``drive = +-1`` is chosen so that the machine walks
towards +x when ``theta`` increases. In a mirrored leg the same pin angle means the linkage's
own crank angle ``pi - (drive theta + phase_i)``: a facing pair on one pin pushes the same way.
Legs whose crank pivots are not coaxial are tied to the shaft by a lossless 1:1 coupling (a
chain or timing belt); every leg still sees the same ``theta``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from .._types import Array
from ..chain.model import MAX_LENGTH
from ..drive import DCMotor, IdealMotor
from ..errors import ModelError
from ..linkage import check_full_rotation
from ..linkage.dynamics import mass_properties
from ..linkage.model import Linkage, StepKind
from ..mobility import Topology

__all__ = ["Leg", "Chassis", "Walker", "walker", "Material", "FOOT_MATERIALS"]


@dataclass(frozen=True)
class Material:
    """An elastic material of a foot or a floor: Young's modulus ``E`` (Pa), Poisson's ratio
    ``nu`` and where the values come from."""

    name: str
    E: float
    nu: float
    source: str


# Foot materials. Polymers: M. F. Ashby, Materials Selection in Mechanical Design, 4th ed.
# 2011, Appendix A (Table A.3, moduli; Poisson's ratios of polymers 0.35-0.42), at the middle of
# the tabulated ranges; PLA: the resin's tensile modulus 3.6 GPa (NatureWorks Ingeo 4043D data
# sheet), printed parts lower: 3.5 GPa taken. Rubber tip: natural rubber, E 1.5-2.5 MPa,
# nearly incompressible (Ashby, Table A.3).
FOOT_MATERIALS: dict[str, Material] = {
    "PLA": Material("PLA", 3.5e9, 0.36, "Ingeo 4043D data sheet; Ashby 2011 Table A.3"),
    "ABS": Material("ABS", 2.3e9, 0.38, "Ashby 2011 Table A.3"),
    "acrylic": Material("acrylic", 3.0e9, 0.38, "PMMA, Ashby 2011 Table A.3"),
    "rubber": Material("rubber", 2.0e6, 0.49, "natural rubber, Ashby 2011 Table A.3"),
}


@dataclass(frozen=True, eq=False)
class Leg:
    """One leg: its linkage, crank phase on the shaft (rad), placement of the leg's
    ground frame in the body frame (m) and whether it is mirrored."""

    name: str
    linkage: Linkage
    phase: float = 0.0
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    mirror: bool = False

    @property
    def sign(self) -> float:
        """+1, or -1 for a mirrored leg (the leg's u axis runs towards -x)."""
        return -1.0 if self.mirror else 1.0

    def linkage_angle(self, theta: Array, drive: float) -> Array:
        """The linkage's own crank angle (its ``kinematics`` input) at shaft angles ``theta``."""
        pin = drive * np.asarray(theta, float) + self.phase
        own = np.pi - pin if self.mirror else pin
        return own - self.linkage.phase

    def dpsi_dtheta(self, drive: float) -> float:
        """d(linkage crank angle) / d(shaft angle): ``+-1``."""
        return -drive if self.mirror else drive

    def to_body(self, uv: Array) -> Array:
        """Leg-plane points ``(..., 2)`` to body-frame points ``(..., 3)``."""
        uv = np.asarray(uv, float)
        return np.stack([self.x + self.sign * uv[..., 0], np.full(uv.shape[:-1], self.y), self.z + uv[..., 1]], axis=-1)

    def crank_pivot(self) -> Array:
        """The crank pivot in the body frame, (3,)."""
        link = self.linkage
        piv = link.crank.refs[0]
        uv = np.array([link.param(f"{link.names[piv]}.x"), link.param(f"{link.names[piv]}.y")])
        return self.to_body(uv)


MAX_BODY_MASS = 1e4
"""kg: the heaviest body a walker may carry."""
MAX_BODY_INERTIA = 1e5
"""kg m^2: the largest entry of a body's inertia."""


@dataclass(frozen=True)
class Chassis:
    """The rigid body carrying the crankshaft: mass (kg), box size (m, full lengths along
    x, y, z), box centre and centre of mass in the body frame (m), inertia about the COM
    (kg m^2, 3x3; the uniform box's by default)."""

    mass: float
    size: tuple[float, float, float]
    center: tuple[float, float, float] = (0.0, 0.0, 0.0)
    com: tuple[float, float, float] | None = None
    inertia: tuple[tuple[float, float, float], ...] | None = None

    @property
    def com_point(self) -> Array:
        return np.array(self.center if self.com is None else self.com, float)

    @property
    def inertia_matrix(self) -> Array:
        if self.inertia is not None:
            return np.array(self.inertia, float)
        a, b, c = self.size
        m = self.mass
        return np.diag([m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12])


@dataclass(frozen=True, eq=False)
class Walker:
    """A walking machine (see the module docstring).

    Attributes
    ----------
    legs : the legs
    chassis : the body
    motor : the crankshaft's motor, :class:`~leglab.drive.IdealMotor` or :class:`~leglab.drive.DCMotor`
    foot_radius : m, the radius of the spherical feet (contact happens at the foot point minus it)
    foot_material : the feet's material, a key of :data:`FOOT_MATERIALS` (sets the contact
        stiffness on a hard floor, :func:`leglab.walker.ground.contact`)
    drive : +1 or -1, the shaft's sense that walks towards +x (derived from the legs; the
        legs' own ``sense`` is for each leg alone, on its test rig)
    gravity : m/s^2, magnitude (along -z)
    """

    name: str
    legs: tuple[Leg, ...]
    chassis: Chassis
    motor: IdealMotor | DCMotor = field(default_factory=DCMotor)
    foot_radius: float = 0.002
    drive: float = 1.0
    gravity: float = 9.81
    description: str = ""
    source: str = ""
    foot_material: str = "PLA"

    @cached_property
    def leg_mass(self) -> float:  # cached: a walk asks for it a few times and it costs ~0.1 s for 12 legs
        each = {id(leg.linkage): np.sum(mass_properties(leg.linkage).mass) for leg in self.legs}  # once per linkage
        return float(sum(each[id(leg.linkage)] for leg in self.legs))

    @property
    def total_mass(self) -> float:
        return self.chassis.mass + self.leg_mass

    @property
    def leg_size(self) -> float:
        """A length scale of the legs: the largest extent of the first leg's points over a turn (m)."""
        from ..linkage.assemble import assemble_numpy  # 72 angles: not worth numba's start-up

        xy = assemble_numpy(self.legs[0].linkage, np.linspace(0, 2 * np.pi, 72, endpoint=False)).xy
        return float(np.nanmax(np.nanmax(xy, axis=(0, 1)) - np.nanmin(xy, axis=(0, 1))))

    def rig_leg(self, leg: int = 0) -> Linkage:
        """Leg ``leg``'s linkage with its crank turning the way the shaft turns it when the
        machine walks (``sense``), for the test rig of :func:`leglab.rig.analyze`. In a
        machine the shaft's sense is chosen to walk towards +x whatever the leg files say."""
        lg = self.legs[leg]
        return replace(lg.linkage, sense=float(np.sign(lg.dpsi_dtheta(self.drive))))

    def topology(self) -> Topology:
        """Planar topology of the whole machine on its body (the body is the frame): one
        shared crank, every leg's other links and pins. Mobility 1 means one motor drives all."""
        links = 2  # the body (frame) and the crankshaft
        joints = 1  # the shaft's bearing
        for leg in self.legs:
            top = leg.linkage.topology()
            # the leg's own frame is the body and its crank is the shaft: drop both from its count
            links += top.links - 2
            joints += len(top.joint_freedoms) - 1
        return Topology(links=links, joint_freedoms=(1,) * joints, space="planar")

    def __repr__(self) -> str:
        return f"Walker({self.name!r}, {len(self.legs)} legs, {self.total_mass:.3g} kg)"


def _drive_sign(leg: Leg) -> float:
    """+1 if the shaft turning its positive (counter-clockwise) way makes this leg push the body
    towards +x: the stance foot moves towards -x in the body frame."""
    from ..linkage.gait import stance_mask
    from ..linkage.kinematics import kinematics_numpy as kinematics  # building a model never waits for numba

    th = np.linspace(0.0, 2 * np.pi, 720, endpoint=False)
    psi = leg.linkage_angle(th, 1.0)
    kin = kinematics(leg.linkage, np.mod(psi, 2 * np.pi), leg.dpsi_dtheta(1.0))
    p, v, _ = kin.point(leg.linkage.names[leg.linkage.foot])
    mask, _ = stance_mask(p[:, 0], p[:, 1], "band", None)
    vx = leg.sign * float(np.mean(v[mask, 0]))
    return 1.0 if vx < 0 else -1.0


def walker(
    name: str,
    legs: list[Leg] | tuple[Leg, ...],
    chassis: Chassis,
    *,
    motor: IdealMotor | DCMotor | None = None,
    foot_radius: float = 0.002,
    gravity: float = 9.81,
    description: str = "",
    source: str = "",
    foot_material: str = "PLA",
) -> Walker:
    """Build and validate a :class:`Walker` (the Python form of a ``kind: walker`` file).

    Checks: at least one leg; finite, non-negative masses (body mass > 0); a positive box;
    every leg turns fully (the dyad and crank angles named otherwise); legs on one shaft
    (crank pivots on one lateral axis, or coupled); the same foot radius for all; no slider
    joints (not held by the MuJoCo layer yet).
    """
    legs = tuple(legs)
    if not legs:
        raise ModelError(f"{name}: a walker needs at least one leg")
    if not (np.isfinite(chassis.mass) and chassis.mass > 0):
        raise ModelError(f"{name}: body.mass must be a positive finite number of kg, got {chassis.mass}")
    if chassis.mass > MAX_BODY_MASS:  # beyond it MuJoCo's integration of a leg-sized machine overflows
        raise ModelError(f"{name}: body.mass over {MAX_BODY_MASS:g} kg is not a walking machine, got {chassis.mass:g}")
    if not all(np.isfinite(s) and s > 0 for s in chassis.size):
        raise ModelError(f"{name}: body.size must be three positive lengths, got {list(chassis.size)}")
    vals = [*chassis.center, *(chassis.com or ()), foot_radius, gravity]
    if not all(np.isfinite(v) for v in vals):
        raise ModelError(f"{name}: body centre, COM, foot radius and gravity must be finite")
    sizes = [*chassis.size, *chassis.center, *(chassis.com or ()), foot_radius] + [abs(v) for g in legs for v in (g.x, g.y, g.z)]
    if max(abs(v) for v in sizes) > MAX_LENGTH:
        raise ModelError(f"{name}: a body size or leg placement over {MAX_LENGTH:g} m is not a machine (check the units)")
    if chassis.inertia is not None:
        inertia = np.array(chassis.inertia, float)
        if not np.isfinite(inertia).all() or np.abs(inertia).max() > MAX_BODY_INERTIA:
            raise ModelError(f"{name}: body.inertia entries must be finite and at most {MAX_BODY_INERTIA:g} kg m^2")
        if inertia.shape != (3, 3) or not np.allclose(inertia, inertia.T) or np.linalg.eigvalsh(inertia).min() <= 0:
            raise ModelError(f"{name}: body.inertia must be a symmetric positive definite 3x3 matrix")
    if not foot_radius >= 0 or not gravity > 0:
        raise ModelError(f"{name}: foot_radius must be >= 0 and gravity > 0")
    if foot_material not in FOOT_MATERIALS:
        raise ModelError(f"{name}: foot_material {foot_material!r}: expected one of {', '.join(FOOT_MATERIALS)}")
    names = [leg.name for leg in legs]
    if len(set(names)) != len(names):
        raise ModelError(f"{name}: leg names must be unique, got {names}")
    checked: set[int] = set()  # the linkages checked (legs sharing one are checked once: linear in the legs)
    for leg in legs:
        where = f"{name}: leg {leg.name!r}"
        if not all(np.isfinite(v) for v in (leg.phase, leg.x, leg.y, leg.z)):
            raise ModelError(f"{where}: phase and placement must be finite")
        if id(leg.linkage) in checked:
            continue
        checked.add(id(leg.linkage))
        if any(s.kind is StepKind.SLIDER for s in leg.linkage.steps):
            raise ModelError(f"{where}: slider (RRP) joints are not supported in walkers yet")
        props = mass_properties(leg.linkage)
        if not np.all(np.isfinite(props.mass)) or np.any(props.mass < 0):
            raise ModelError(f"{where}: link masses must be finite and >= 0")
        try:
            check_full_rotation(leg.linkage)
        except ModelError as exc:
            raise ModelError(f"{where}: {exc}") from None
        except Exception as exc:  # AssemblyError names the dyad and the angles
            raise type(exc)(f"{where}: {exc}") from None
    drive = _drive_sign(legs[0])
    return Walker(name=name, legs=legs, chassis=chassis, motor=DCMotor() if motor is None else motor,
                  foot_radius=float(foot_radius), drive=drive, gravity=float(gravity), description=description,
                  source=source, foot_material=foot_material)
