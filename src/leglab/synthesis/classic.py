"""Classical synthesis: Freudenstein's function generation through three precision points,
geometric scaling, and ``coupler_path`` (path generation, kept for its callers; see
:func:`leglab.synthesis.path.synthesize_path`)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from .._types import Array
from ..errors import ModelError
from ..linkage import assemble
from ..linkage.model import Body, Linkage
from .result import SynthesisResult

__all__ = ["FourBar", "freudenstein", "coupler_path", "scale"]



@dataclass(frozen=True)
class FourBar:
    """A four-bar: crank ``a``, coupler ``b``, rocker ``c``, ground ``d`` (ground pivots at
    (0, 0) and (d, 0)), with the assembly branch that reproduces the synthesis."""

    a: float
    b: float
    c: float
    d: float
    side: str = "left"
    crank_phase: float = 0.0  # pi where Freudenstein's crank length came out negative
    rocker_flip: bool = False  # the output is the rocker line beyond B (a negative rocker length)

    def model(self, *, name: str = "freudenstein", foot: tuple[float, float] = (0.0, 0.0)) -> Linkage:
        """A linkage of this four-bar (SI units); ``foot`` is a coupler point (u, v)."""
        from ..io import loads

        return loads(
            f"""
kind: linkage
name: {name}
ground: {{O: [0, 0], B: [{float(self.d)!r}, 0]}}
crank: {{name: A, pivot: O, length: {float(self.a)!r}, phase: {float(self.crank_phase)!r}}}
joints:
  - {{name: C, from: [A, B], lengths: [{float(self.b)!r}, {float(self.c)!r}], side: {self.side}}}
  - {{name: P, frame: [A, C], at: [{float(foot[0])!r}, {float(foot[1])!r}]}}
foot: P
""",
            name,
        )

    def output_angle(self, crank_angle: ArrayLike) -> Array:
        """Rocker angle (of B -> C from +x) at the crank angles."""
        asm = assemble(self.model(), crank_angle)
        r = asm.point("C") - asm.point("B")
        return np.arctan2(r[..., 1], r[..., 0]) + (np.pi if self.rocker_flip else 0.0)


def freudenstein(crank_angles: ArrayLike, rocker_angles: ArrayLike, *, ground: float = 1.0) -> FourBar:
    """Function generation through three precision points by Freudenstein's equation
    ``K1 cos(phi) - K2 cos(theta) + K3 = cos(theta - phi)`` with ``K1 = d/a``, ``K2 = d/c``,
    ``K3 = (a^2 - b^2 + c^2 + d^2) / (2 a c)`` (theta the crank, phi the rocker angle, both
    from the ground line)."""
    th = np.asarray(crank_angles, float)
    ph = np.asarray(rocker_angles, float)
    if th.shape != (3,) or ph.shape != (3,) or not (np.all(np.isfinite(th)) and np.all(np.isfinite(ph))):
        raise ModelError("freudenstein: give three crank angles and three rocker angles (rad)")
    A = np.column_stack([np.cos(ph), -np.cos(th), np.ones(3)])
    if abs(np.linalg.det(A)) < 1e-12:
        raise ModelError("freudenstein: the precision points are degenerate (repeated angles)")
    K1, K2, K3 = np.linalg.solve(A, np.cos(th - ph))
    d = float(ground)
    a, c = d / K1, d / K2
    b2 = a * a + c * c + d * d - 2 * a * c * K3
    if not (b2 > 0):
        raise ModelError("freudenstein: these precision points give no real coupler length")
    phase, flip = (np.pi if a < 0 else 0.0), bool(c < 0)
    a, c, b = float(abs(a)), float(abs(c)), float(np.sqrt(b2))
    # choose the branch that reproduces the precision points
    for side in ("left", "right"):
        fb = FourBar(a, b, c, d, side, phase, flip)
        try:
            phi = fb.output_angle(th)
        except ModelError:
            continue
        if np.all(np.isfinite(phi)) and np.allclose(np.angle(np.exp(1j * (phi - ph))), 0.0, atol=1e-8):
            return fb
    raise ModelError("freudenstein: the four-bar through these precision points cannot assemble at all of them "
                     "(it changes branch between them); choose other precision points")


def coupler_path(
    model: Linkage,
    points: ArrayLike,
    *,
    vary: Mapping[str, tuple[float, float]],
    samples: int = 360,
    budget: int = 4000,
    seed: int = 0,
) -> SynthesisResult:
    """Path synthesis through ordered ``points`` ((K, 2), m): :func:`~leglab.synthesis.path.synthesize_path`
    without timing, its result with ``metrics`` (``rms_distance``, ``max_distance``, ``error``) and a
    ``feasible_fraction`` of 1."""
    from .path import synthesize_path

    r = synthesize_path(model, points, vary=vary, samples=samples, budget=budget, seed=seed)
    rms = r.rms_distance
    assert rms is not None and r.distance is not None and r.error is not None
    return replace(r, metrics={"rms_distance": rms, "max_distance": float(r.distance.max()), "error": r.error},
                   start_metrics={}, feasible_fraction=1.0)


def scale(model: Linkage, factor: float, *, mass_scaling: str = "geometric") -> Linkage:
    """The linkage with every length times ``factor``; masses and inertias by ``mass_scaling``:

    - ``"geometric"``: every dimension scaled, same material: mass x f^3, inertia x f^5;
    - ``"planar"``: in-plane dimensions scaled, plate thickness kept: mass x f^2, inertia x f^4;
    - ``"none"``: masses and inertias kept.

    At the same crank speed, geometric scaling multiplies inertial torques by f^5 and gravity
    torques by f^4; at the dynamically similar speed ``omega x f^-1/2`` (equal Froude number)
    every torque scales by f^4, power by f^3.5 and the walking speed by f^1/2.
    """
    f = float(factor)
    if not (np.isfinite(f) and f > 0):
        raise ModelError(f"scale: factor must be positive, got {factor}")
    laws = {"geometric": (3, 5, 2, 1), "planar": (2, 4, 1, 0), "none": (0, 2, 0, 0)}
    if mass_scaling not in laws:
        raise ModelError(f"mass_scaling: expected one of {', '.join(laws)}, got {mass_scaling!r}")
    m_exp, i_exp, sec_exp, t_exp = laws[mass_scaling]
    bodies = []
    for b in model.bodies:
        if b.density is not None:
            # density stays; the cross-section or thickness follow the law (mass = rho * section * L or rho * t * area)
            if mass_scaling == "none":
                length_factor = f if len(b.points) == 2 else f * f
                bodies.append(replace(b, density=b.density / length_factor))
                continue
            bodies.append(replace(b, section=None if b.section is None else b.section * f**sec_exp,
                                  thickness=None if b.thickness is None else b.thickness * f**t_exp,
                                  com_local=None if b.com_local is None else (b.com_local[0] * f, b.com_local[1] * f),
                                  inertia=None if b.inertia is None else b.inertia * f**i_exp))
        else:
            bodies.append(_scaled_body(b, f, m_exp, i_exp))
    return replace(model, params=_frozen(model.params * f), bodies=tuple(bodies), name=model.name)


def _scaled_body(b: Body, f: float, m_exp: int, i_exp: int) -> Body:
    return replace(b, mass=b.mass * f**m_exp, com_local=None if b.com_local is None else (b.com_local[0] * f, b.com_local[1] * f),
                   inertia=None if b.inertia is None else b.inertia * f**i_exp)


def _frozen(a: Array) -> Array:
    out = np.array(a, dtype=float)
    out.flags.writeable = False
    return out
