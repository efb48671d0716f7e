"""The ground of a MuJoCo walk: contact presets and the floor (a plane or a height field).

:class:`Ground` holds the contact properties (friction, MuJoCo's soft-contact time constant);
:func:`add_ground` puts the floor into a model: a plane for flat ground, else a height field
sampled from any leglab terrain profile, extruded across the width, or two independent
tracks (left, right). The walker's model build (:mod:`leglab.walker.build`) calls it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from ..errors import ModelError
from ..terrain.tracks import Tracks
from .model import Walker

__all__ = ["Ground", "GROUNDS", "ground", "add_ground"]

@dataclass(frozen=True)
class Ground:
    """Contact properties: Coulomb friction ``mu``, MuJoCo's ``solref = (timeconst,
    dampratio)`` and ``solimp`` (see the presets in :data:`GROUNDS`)."""

    name: str
    mu: float
    timeconst: float
    dampratio: float = 1.0
    solimp: tuple[float, float, float] = (0.95, 0.99, 0.001)

    def __post_init__(self) -> None:
        if not (self.mu >= 0 and self.timeconst > 0 and self.dampratio > 0):
            raise ModelError(f"ground {self.name!r}: need mu >= 0, timeconst > 0 and dampratio > 0")


# Presets. Friction: typical dry sliding coefficients of a hard plastic foot (acrylic, PLA)
# on the surface, from handbook tables of plastics on wood, concrete and soil (0.3-0.6);
# grass and loose soil also shear, so the coefficient that governs traction is the soil's
# (tan of the internal friction angle, 25-35 deg for loose sand and loam: 0.45-0.7, Bekker,
# Theory of Land Locomotion, 1956). Stiffness: MuJoCo's soft contact is set by a time
# constant (its documentation: solref = (timeconst, dampratio), timeconst >= 2 dt); a hard
# floor is as stiff as the step allows, grass sinks a few mm and loose soil more under this
# machine's weight, damped (soil dissipates: dampratio > 1). The sinkage each preset gives is
# measured and written in docs/walker.md.
GROUNDS: dict[str, Ground] = {
    "hard_floor": Ground("hard_floor", mu=0.5, timeconst=0.002, dampratio=1.0),
    "grass": Ground("grass", mu=0.45, timeconst=0.02, dampratio=1.0, solimp=(0.9, 0.95, 0.002)),
    "loose_soil": Ground("loose_soil", mu=0.55, timeconst=0.04, dampratio=2.0, solimp=(0.9, 0.95, 0.004)),
}


def ground(spec: str | Ground) -> Ground:
    if isinstance(spec, Ground):
        return spec
    if spec not in GROUNDS:
        raise ModelError(f"unknown ground {spec!r}: expected one of {', '.join(GROUNDS)}")
    return GROUNDS[spec]


def contact_kw(g: Ground) -> dict[str, Any]:
    """The contact attributes every touching geom carries."""
    return dict(friction=[g.mu, 0.005, 0.0001], solref=[g.timeconst, g.dampratio], solimp=[*g.solimp, 0.5, 2.0])


def _hfield(spec: Any, terrain: Tracks, x_range: tuple[float, float], width: float, dx: float) -> None:
    left, right = terrain.left, terrain.right
    x = np.arange(x_range[0], x_range[1] + dx, dx)
    hl, hr = left.height(x), right.height(x)
    if not (np.all(np.isfinite(hl)) and np.all(np.isfinite(hr))):
        raise ModelError("terrain: heights are not finite over the walk")
    lo = float(min(hl.min(), hr.min()))
    top = float(max(hl.max(), hr.max())) - lo
    ry = width / 2
    if terrain.split:
        # rows every <= 4 mm across: the right track for y < 0, the left for y > 0, meeting
        # at y = 0 within one row spacing (the feet of a machine stand well off its midplane)
        nrow = 2 * max(2, int(np.ceil(ry / 0.004)))
        y = np.linspace(-ry, ry, nrow)
        rows = np.where((y < 0)[:, None], hr[None, :], hl[None, :])
    else:
        rows = np.stack([hl, hl])
    top = max(top, 1e-9)
    spec.add_hfield(name="terrain", size=[(x[-1] - x[0]) / 2, ry, top, 0.05], nrow=rows.shape[0], ncol=x.size,
                    userdata=((rows - lo) / top).ravel().tolist())
    return None


def _terrain_span(terrain: Tracks) -> tuple[float, float] | None:
    ps = terrain.profiles
    spans = [(float(p.x[0]), float(p.x[-1])) for p in ps if p.x is not None]
    if not spans:
        return None
    return max(s[0] for s in spans), min(s[1] for s in spans)


def _add_height_field(spec: Any, terrain: Tracks, w: Walker, x0: float, distance: float, gkw: dict[str, Any]) -> None:
    """The height field under the walk, from ``x0 - 0.3`` to ``distance + 0.5`` past it."""
    width = 2 * max(abs(leg.y) for leg in w.legs) + 2 * max(w.chassis.size) + 0.1
    lo = x0 - 0.3
    hi = x0 + distance + 0.5
    span = _terrain_span(terrain)
    if span is not None:
        lo, hi = max(lo, span[0]), min(hi, span[1])
    dx = min([0.002] + [float(np.min(np.diff(p.x))) for p in terrain.profiles if p.x is not None])
    dx = max(dx, (hi - lo) / 20000)
    _hfield(spec, terrain, (lo, hi), width, dx)
    xs = np.arange(lo, hi + dx, dx)
    base = float(min(np.min(terrain.left.height(xs)), np.min(terrain.right.height(xs))))
    spec.worldbody.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_HFIELD, hfieldname="terrain",
                            pos=[(lo + xs[-1]) / 2, 0, base], **gkw)


def add_ground(spec: Any, terrain: Tracks | None, g: Ground, w: Walker, x0: float, distance: float) -> None:
    """The floor geom named ``ground`` (a plane if every profile is flat, else a height field)."""
    flat = terrain is None or all(p.kind == "flat" for p in terrain.profiles)
    gkw = dict(contype=0, conaffinity=3, **contact_kw(g), rgba=[0.55, 0.6, 0.5, 1])
    if flat:
        h = 0.0 if terrain is None else float(terrain.left.height(0.0))
        spec.worldbody.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05], pos=[0, 0, h], **gkw)
    else:
        assert terrain is not None
        _add_height_field(spec, terrain, w, x0, distance, gkw)
