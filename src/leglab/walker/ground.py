"""The ground of a MuJoCo walk: contact in physical units, and the floor (a plane or a ribbon of boxes).

Why: the contact's stiffness sets the torque a motor is sized by, so it is computed from the
foot's and the ground's materials rather than picked. :class:`Ground` names a surface: a hard
floor (Hertz contact of the spherical foot on it), or a soil (Bekker's pressure-sinkage
relation). :func:`contact` linearises that law at the machine's static load per foot into a
stiffness ``k`` (N/m) and damping ``b`` (N s/m), and from them MuJoCo's ``solref =
(timeconst, dampratio)``; :func:`resolve` gives the Ground with those filled in (what the
model build uses). :func:`add_ground` puts the floor into a model: a plane for flat ground,
else a ribbon of boxes whose top faces are the terrain profile's chords, across the width
(one profile) or one ribbon per half (left and right tracks).

Conversion (MuJoCo's documentation, "Solver parameters"): MuJoCo's ``solref`` is not a force
law but the reference acceleration ``a_ref = -b' v - k' r`` of the penetration ``r``, i.e. a
stiffness and damping per unit mass of the constraint. A foot carrying its share ``m_eff =
m / n`` of the machine (``n`` supporting feet) on a contact of stiffness ``k`` and damping
``b`` is a damped oscillator ``omega_n = sqrt(k / m_eff)``, ``zeta = b / (2 sqrt(k m_eff))``;
MuJoCo's positive form reproduces exactly that oscillator with ``timeconst = 1 / (zeta
omega_n)`` and ``dampratio = zeta`` (its ``b' = 2 / timeconst``, ``k' = 1 / (timeconst zeta)^2``;
the direct form ``solref = (-k / m_eff, -b / m_eff)`` is the same numbers, without MuJoCo's
step-size guard). So the contact's frequency, damping and impact forces are physical; the
static penetration MuJoCo shows is ``(1 - d) / d`` of the physical sinkage (``d`` the
impedance of ``solimp``, 0.95-0.99), which :attr:`Contact.sinkage_m` gives instead.

MuJoCo needs ``1 / omega_n >= 2 dt`` and rings numerically near it: a contact stiffer than
the step resolves is clamped to ``k_model = m_eff / (CLAMP_STEPS dt)^2``, recorded in
:attr:`Contact.clamped` and ``k_model_N_per_m`` (a hard floor at the default dt is clamped:
docs/walker.md says by how much and what it changes).

Why boxes and not a height field: MuJoCo collides a sphere with a height field prism by
prism (two triangles per cell, the diagonal always the same way), so a foot and its mirror
twin across ``y = 0`` get different numbers of contacts (one or two) where they straddle a
diagonal, a stiffer contact on one side, and the machine yaws on ground whose two sides are
the same (3 deg in 6 s, odd foot counts in 13-21 % of samples). A box spans the width
symmetrically: mirror twins get the same contacts (tests/walker/test_symmetry.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from ..errors import ModelError
from ..terrain.tracks import Tracks
from .model import FOOT_MATERIALS, Material, Walker

if TYPE_CHECKING:
    from .rest import RestPose

__all__ = ["Ground", "GROUNDS", "FLOORS", "Bekker", "Contact", "CLAMP_STEPS", "ground", "contact",
           "resolve", "add_ground", "hertz_stiffness", "bekker_stiffness"]


# Floors (Young's modulus Pa, Poisson's ratio). Concrete: E_cm 30-33 GPa for classes C20/25-C30/37
# and nu = 0.2, EN 1992-1-1 (Eurocode 2) Table 3.1 and 3.1.3(4). Wood floor loaded across the
# grain: the radial modulus of oak, E_R ~ 0.15 E_L with E_L ~ 12 GPa, and nu_RL ~ 0.4, USDA
# Wood Handbook (FPL-GTR-190, 2010) Tables 5-1, 5-2 and 5-3a (order of the tabulated values).
FLOORS: dict[str, Material] = {
    "concrete": Material("concrete", 30e9, 0.20, "EN 1992-1-1 Table 3.1"),
    "wood": Material("wood", 1.8e9, 0.40, "USDA Wood Handbook 2010, Tables 5-1 to 5-3a (oak, radial)"),
}


@dataclass(frozen=True)
class Bekker:
    """Bekker's pressure-sinkage law ``p = (k_c / b + k_phi) z^n`` of a soil (Bekker, Theory of
    Land Locomotion, 1956; Wong, Theory of Ground Vehicles, 4th ed. 2008, eq. 2.48 and
    Table 2.3): ``n`` (1), ``k_c`` (N/m^(n+1)), ``k_phi`` (N/m^(n+2)); ``b`` is the smaller
    width of the loaded area."""

    n: float
    k_c: float
    k_phi: float
    source: str


# Wong 2008 Table 2.3 (measured by the Land Locomotion Laboratory): dry sand n 1.1, k_c 0.99
# kN/m^(n+1), k_phi 1528.43 kN/m^(n+2); sandy loam at 15 % moisture n 0.7, k_c 5.27, k_phi 1515.04.
DRY_SAND = Bekker(1.1, 0.99e3, 1528.43e3, "Wong 2008 Table 2.3, dry sand (LLL)")
SANDY_LOAM = Bekker(0.7, 5.27e3, 1515.04e3, "Wong 2008 Table 2.3, sandy loam 15 % moisture (LLL)")


@dataclass(frozen=True)
class Ground:
    """A surface: Coulomb friction ``mu`` and either a material (``floor``, a key of
    :data:`FLOORS`: Hertz contact of the foot sphere) or a soil (``soil``: Bekker's law), with
    the contact's damping ratio ``dampratio``; or MuJoCo's ``solref = (timeconst, dampratio)``
    given directly (``timeconst`` in s, no physical model). ``solimp`` is MuJoCo's impedance.
    :func:`resolve` fills ``timeconst`` for a machine and a time step."""

    name: str
    mu: float
    timeconst: float | None = None
    dampratio: float = 1.0
    solimp: tuple[float, float, float] = (0.95, 0.99, 0.001)
    floor: str | None = None
    soil: Bekker | None = None

    def __post_init__(self) -> None:
        physical = (self.floor is not None) + (self.soil is not None)
        if physical > 1 or (physical == 0 and self.timeconst is None):
            raise ModelError(f"ground {self.name!r}: give one of floor, soil or timeconst")
        if self.floor is not None and self.floor not in FLOORS:
            raise ModelError(f"ground {self.name!r}: unknown floor {self.floor!r}: expected one of {', '.join(FLOORS)}")
        if not _positive(self.mu, self.dampratio, 1.0 if self.timeconst is None else self.timeconst):
            raise ModelError(f"ground {self.name!r}: need mu >= 0, timeconst > 0 and dampratio > 0")


def _positive(mu: float, *vals: float) -> bool:
    """``mu`` finite and >= 0, every other value finite and > 0."""
    return math.isfinite(mu) and mu >= 0 and all(math.isfinite(v) and v > 0 for v in vals)


# Presets. Friction: typical dry sliding coefficients of a hard plastic foot (acrylic, PLA)
# on the surface, from handbook tables of plastics on wood and concrete (0.3-0.6); grass and
# loose soil also shear, so the coefficient that governs traction is the soil's (tan of the
# internal friction angle: 28 deg for the dry sand, 29 deg for the sandy loam, Wong 2008
# Table 2.3: 0.53, 0.55). Damping: dampratio 1 (critically damped, no rebound) on every
# surface. Soil sinkage is mostly plastic (Wong 2008, 2.4.3: unloading recovers a small part):
# no rebound. On a floor the material pair alone would rebound (a plastic on concrete), but the
# leg's pins and plastic bars between the foot and the body damp; their loss is not modelled
# (docs/walker.md, "Ground and contact", gives what a dampratio of 0.2 changes). Grass is its
# root zone (a sandy loam); the sward and thatch over it, softer in series, are left out.
GROUNDS: dict[str, Ground] = {
    "hard_floor": Ground("hard_floor", mu=0.5, floor="concrete"),
    "wood_floor": Ground("wood_floor", mu=0.45, floor="wood"),
    "grass": Ground("grass", mu=0.45, soil=SANDY_LOAM, solimp=(0.9, 0.95, 0.002)),
    "loose_soil": Ground("loose_soil", mu=0.53, soil=DRY_SAND, solimp=(0.9, 0.95, 0.004)),
}


def ground(spec: str | Ground) -> Ground:
    if isinstance(spec, Ground):
        return spec
    if spec not in GROUNDS:
        raise ModelError(f"unknown ground {spec!r}: expected one of {', '.join(GROUNDS)}")
    return GROUNDS[spec]


def hertz_stiffness(foot: Material, floor: Material, radius: float, load: float) -> float:
    """The tangent stiffness (N/m) of a sphere of ``radius`` (m) pressed on a flat ``floor`` by
    ``load`` (N): Hertz, ``F = 4/3 E* sqrt(R) delta^(3/2)`` (K. L. Johnson, Contact Mechanics,
    1985, eq. 4.22-4.23) with ``1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2``, so ``dF/d delta =
    (6 E*^2 R F)^(1/3)``."""
    e_star = 1.0 / ((1 - foot.nu**2) / foot.E + (1 - floor.nu**2) / floor.E)
    return float((6 * e_star**2 * radius * load) ** (1 / 3))


def bekker_stiffness(soil: Bekker, radius: float, load: float) -> tuple[float, float]:
    """The tangent stiffness (N/m) and sinkage (m) of a foot of ``radius`` (m) in ``soil`` under
    ``load`` (N): the foot bears on its cross-section ``pi R^2`` of width ``b = 2 R`` (the
    sphere sinks past its radius in soft soil), ``F = pi R^2 (k_c / b + k_phi) z^n``, so
    ``z = (F / (pi R^2 K))^(1/n)`` and ``dF/dz = n F / z``."""
    K = soil.k_c / (2 * radius) + soil.k_phi
    z = (load / (math.pi * radius**2 * K)) ** (1 / soil.n)
    return soil.n * load / z, z


@dataclass(frozen=True)
class Contact:
    """The contact of one foot, linearised at its static load.

    load_N : the weight share of one supporting foot, ``m g / n``; m_eff_kg : ``m / n``;
    supporting : ``n``, the mean number of feet carrying the machine in its quasi-static walk;
    k_N_per_m, b_Ns_per_m : the physical stiffness and damping; sinkage_m : the physical static
    sinkage (Hertz approach or Bekker sinkage); k_model_N_per_m : the stiffness MuJoCo is given
    (``k`` unless clamped); timeconst_s, dampratio : MuJoCo's ``solref``; clamped : the step
    could not resolve ``k``; source : where the law's constants come from."""

    ground: str
    foot_material: str
    load_N: float
    m_eff_kg: float
    supporting: float
    k_N_per_m: float
    b_Ns_per_m: float
    sinkage_m: float
    k_model_N_per_m: float
    timeconst_s: float
    dampratio: float
    clamped: bool
    source: str


def _supporting(w: Walker, rest: RestPose | None = None) -> float:
    """The mean number of feet carrying the machine over a quasi-static turn (at least 1);
    ``rest``: that turn (:func:`leglab.walker.rest.rest_turn`) where the caller has it."""
    from .rest import rest_turn

    if len(w.legs) < 3:
        return float(len(w.legs))
    if rest is None:
        try:
            rest = rest_turn(w)
        except ModelError:
            return float(len(w.legs))
    return max(1.0, float(np.mean(rest.feet_in_contact)))


CLAMP_STEPS = 8
"""The shortest contact time constant ``1 / omega_n`` MuJoCo is given, in time steps. Its
documented floor is 2 steps, but there a contact rings numerically: walking the mini_beest at
6 rpm (where the total normal force should stay ``m g``), its standard deviation was 17 % of
``m g`` at 2 steps, 8 % at 4 and 4 % at 8 (dt 0.25 ms, docs/walker.md "Ground and contact")."""


def contact(g: Ground, w: Walker, dt: float, *, rest: RestPose | None = None) -> Contact:
    """The physical contact of ``w``'s feet on ``g`` and MuJoCo's parameters for step ``dt`` (s)
    (``rest``: the machine's resting turn, if the caller has it; else it is found here)."""
    mat = FOOT_MATERIALS[w.foot_material]
    n = _supporting(w, rest)
    m_eff = w.total_mass / n
    load = m_eff * w.gravity
    r = w.foot_radius if w.foot_radius > 0 else 0.002
    if g.floor is not None:
        floor = FLOORS[g.floor]
        k = hertz_stiffness(mat, floor, r, load)
        sink = load / (1.5 * k)  # Hertz: F ~ delta^(3/2), so delta = 2 F / (3 dF/d delta)
        src = f"Hertz, {mat.name} ({mat.source}) on {floor.name} ({floor.source})"
    elif g.soil is not None:
        k, sink = bekker_stiffness(g.soil, r, load)
        src = f"Bekker, {g.soil.source}"
    else:
        assert g.timeconst is not None
        tc = g.timeconst
        k = m_eff / (tc * g.dampratio) ** 2
        return Contact(g.name, mat.name, load, m_eff, n, k, 2 * g.dampratio * math.sqrt(k * m_eff), load / k, k, tc,
                       g.dampratio, False, "MuJoCo solref given directly")
    zeta = g.dampratio
    k_max = m_eff / (CLAMP_STEPS * dt) ** 2  # 1 / omega_n >= CLAMP_STEPS dt
    k_model = min(k, k_max)
    b = 2 * zeta * math.sqrt(k * m_eff)
    omega = math.sqrt(k_model / m_eff)
    return Contact(g.name, mat.name, load, m_eff, n, k, b, sink, k_model, 1 / (zeta * omega), zeta, k > k_max, src)


def resolve(g: Ground, w: Walker, dt: float, *, rest: RestPose | None = None) -> Ground:
    """``g`` with MuJoCo's ``timeconst`` and ``dampratio`` for machine ``w`` at step ``dt``
    (:func:`contact` says whether the step clamped the stiffness, and by how much)."""
    c = contact(g, w, dt, rest=rest)
    return replace(g, timeconst=c.timeconst_s, dampratio=c.dampratio, floor=None, soil=None)


def contact_kw(g: Ground) -> dict[str, Any]:
    """The contact attributes every touching geom carries (``g`` resolved)."""
    if g.timeconst is None:
        raise ModelError(f"ground {g.name!r}: resolve() it for a machine and a time step first")
    return dict(friction=[g.mu, 0.005, 0.0001], solref=[g.timeconst, g.dampratio], solimp=[*g.solimp, 0.5, 2.0])


def _terrain_span(terrain: Tracks) -> tuple[float, float] | None:
    ps = terrain.profiles
    spans = [(float(p.x[0]), float(p.x[-1])) for p in ps if p.x is not None]
    if not spans:
        return None
    return max(s[0] for s in spans), min(s[1] for s in spans)


RIBBON_THICKNESS = 0.02
"""m: how deep each box of a ribbon reaches under its top face (a foot never gets through)."""


def _ribbon(spec: Any, x: Any, h: Any, yc: float, half_width: float, gkw: dict[str, Any], first: bool) -> None:
    """Boxes whose top faces are the chords of the profile ``(x, h)``, spanning ``yc +- half_width``."""
    if not (np.all(np.isfinite(h))):
        raise ModelError("terrain: heights are not finite over the walk")
    t = RIBBON_THICKNESS
    dxs, dhs = np.diff(x), np.diff(h)
    length, slope = np.hypot(dxs, dhs), np.arctan2(dhs, dxs)
    mx, mz = (x[1:] + x[:-1]) / 2, (h[1:] + h[:-1]) / 2
    for i in range(length.size):
        # the box's top face is the chord: its centre half a thickness under it, along the normal
        nx, nz = -math.sin(slope[i]), math.cos(slope[i])
        spec.worldbody.add_geom(name="ground" if first and i == 0 else "", type=mujoco.mjtGeom.mjGEOM_BOX,
                                size=[length[i] / 2, half_width, t / 2], pos=[mx[i] - nx * t / 2, yc, mz[i] - nz * t / 2],
                                quat=[math.cos(-slope[i] / 2), 0.0, math.sin(-slope[i] / 2), 0.0], **gkw)


def _add_ribbons(spec: Any, terrain: Tracks, w: Walker, x0: float, distance: float, gkw: dict[str, Any]) -> None:
    """The floor under the walk, from ``x0 - 0.3`` to ``distance + 0.5`` past it: one ribbon
    across the width, or one per track (left ``y > 0``, right ``y < 0``, meeting at ``y = 0``)."""
    width = 2 * max(abs(leg.y) for leg in w.legs) + 2 * max(w.chassis.size) + 0.1
    lo = x0 - 0.3
    hi = x0 + distance + 0.5
    span = _terrain_span(terrain)
    if span is not None:
        lo, hi = max(lo, span[0]), min(hi, span[1])
    dx = min([0.002] + [float(np.min(np.diff(p.x))) for p in terrain.profiles if p.x is not None])
    dx = max(dx, (hi - lo) / 20000)
    x = np.arange(lo, hi + dx, dx)
    if not terrain.split:
        _ribbon(spec, x, terrain.left.height(x), 0.0, width / 2, gkw, True)
        return
    _ribbon(spec, x, terrain.left.height(x), width / 4, width / 4, gkw, True)
    _ribbon(spec, x, terrain.right.height(x), -width / 4, width / 4, gkw, False)


def add_ground(spec: Any, terrain: Tracks | None, g: Ground, w: Walker, x0: float, distance: float) -> None:
    """The floor: a plane named ``ground`` if every profile is flat, else ribbons of boxes
    (the first named ``ground``); every floor geom belongs to the world body."""
    flat = terrain is None or all(p.kind == "flat" for p in terrain.profiles)
    gkw = dict(contype=0, conaffinity=3, **contact_kw(g), rgba=[0.55, 0.6, 0.5, 1])
    if flat:
        h = 0.0 if terrain is None else float(terrain.left.height(0.0))
        spec.worldbody.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05], pos=[0, 0, h], **gkw)
    else:
        assert terrain is not None
        _add_ribbons(spec, terrain, w, x0, distance, gkw)
