"""Dynamics of a one-crank linkage: crank torque, joint forces and the reduced equation of motion.

A closed linkage has one coordinate, the crank angle ``theta``; every point moves with the
velocity coefficients ``dp/dtheta`` and ``d2p/dtheta2`` of :func:`~leglab.linkage.kinematics`
at unit crank speed. Then, by virtual work (power balance), the torque the motor must give is

``tau = sum_i [m_i a_ci . dc_i/dtheta + I_i alpha_i dphi_i/dtheta] - sum_i m_i g . dc_i/dtheta
- sum_P F_P . dp_P/dtheta``

and the reduced equation of motion is

``I_eq(theta) theta'' + 1/2 I_eq'(theta) theta'^2 + dV/dtheta = tau_motor + Q_ext`` with
``I_eq = sum m |dc/dtheta|^2 + I (dphi/dtheta)^2`` and ``Q_ext = sum F_P . dp_P/dtheta``.

:func:`joint_forces` solves the Newton-Euler equations of every body for all pin
reactions and the crank torque at once: a second, independent algorithm.

Pin friction (:class:`~leglab.linkage.model.PinFriction`, ``friction=``): at every pin the
torque ``mu r |F_pin| tanh(omega_rel / band) + c omega_rel`` opposes the pin's relative
rotation (the crank's bearing on the frame included). ``F_pin`` depends on the friction
torques themselves, so :func:`joint_forces` iterates: the pin forces without friction give
the torques, the torques enter the Newton-Euler equations as body moments, and so on until a
pass changes no force by more than 1e-10 of the largest (each pass shrinks the change by a
factor of about ``mu r / L`` times the leverage of the pose: 0.13 at worst for the Jansen
leg with the default friction, so about a dozen passes; 0.5 with mu 0.5 on 3 mm pins). A
pose where the passes do not contract is locked by friction (the crank cannot drive it):
a :class:`~leglab.errors.ConvergenceError` says so. :func:`crank_torque` reflects the friction to the crank
by virtual work: the ideal torque plus ``sum_k T_k dphi_rel_k / dtheta`` (the friction
power over the crank speed, without dividing by it).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._types import Array
from ..errors import ConvergenceError, ModelError
from .assemble import check_angles, check_params, check_rates
from .kinematics import kinematics
from .model import FRICTION_BAND, Body, Linkage, PinFriction, Step, StepKind

__all__ = [
    "MassProperties",
    "mass_properties",
    "com_positions",
    "crank_torque",
    "crank_torque_parts",
    "JointForces",
    "joint_forces",
    "EquivalentInertia",
    "equivalent_inertia",
    "forward_dynamics",
    "CrankMotion",
    "simulate_crank",
    "FRICTION_ITERATIONS",
]

FRICTION_ITERATIONS = 60
"""The most fixed-point passes of the pin forces with friction (see the module docstring);
they stop when a pass changes no pin force by more than 1e-10 of the largest."""


@dataclass(frozen=True)
class MassProperties:
    """Per body (axis -1 is the body): mass (kg), COM in its frame ``(u, v)`` (m) and
    inertia about the COM (kg m^2); each ``(..., L)`` (``com_local`` ``(..., L, 2)``)."""

    names: tuple[str, ...]
    mass: Array
    com_local: Array
    inertia: Array


def _cross2(a: Array, b: Array) -> Array:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _frame(xy: Array, body: Body) -> tuple[Array, Array, Array]:
    p0 = xy[..., body.points[0], :]
    d = xy[..., body.points[1], :] - p0
    e = d / np.linalg.norm(d, axis=-1, keepdims=True)
    n = np.stack([-e[..., 1], e[..., 0]], axis=-1)
    return p0, e, n


def _local(p: Array, p0: Array, e: Array, n: Array) -> Array:
    r = p - p0
    return np.stack([np.sum(r * e, -1), np.sum(r * n, -1)], axis=-1)


def com_positions(model: Linkage, xy: ArrayLike, com_local: ArrayLike) -> Array:
    """Where every body's centre of mass is, ``(..., L, 2)``, from the point positions ``xy``
    ``(..., J, 2)`` and the bodies' local centres of mass ``com_local`` ``(..., L, 2)``
    (:attr:`MassProperties.com_local`, in the frame at the body's first point with x towards its
    second, as :func:`mass_properties` reads them)."""
    xy, cl = np.asarray(xy, float), np.asarray(com_local, float)
    p0 = xy[..., [b.points[0] for b in model.bodies], :]
    d = xy[..., [b.points[1] for b in model.bodies], :] - p0
    e = d / np.linalg.norm(d, axis=-1, keepdims=True)
    n = np.stack([-e[..., 1], e[..., 0]], axis=-1)
    return p0 + cl[..., 0:1] * e + cl[..., 1:2] * n


def _plate(pts: Array) -> tuple[Array, Array, Array]:
    """(area, centroid (..., 2), polar inertia per unit mass about the centroid) of a uniform
    polygonal plate with vertices ``pts`` (..., k, 2) in listed order. A plate whose points are
    collinear (an attached point on its frame line) has no area: it is the bar between its
    extreme points, with that bar's centroid and inertia."""
    x, y = pts[..., 0], pts[..., 1]
    x1, y1 = np.roll(x, -1, axis=-1), np.roll(y, -1, axis=-1)
    cr = x * y1 - x1 * y
    A = 0.5 * np.sum(cr, axis=-1)
    Jo = np.sum((x * x + x * x1 + x1 * x1 + y * y + y * y1 + y1 * y1) * cr, axis=-1) / 12.0  # polar, about origin
    diag2 = np.ptp(x, axis=-1) ** 2 + np.ptp(y, axis=-1) ** 2  # >= the bar's length squared, below
    if not np.any(np.abs(A) <= 1e-9 * diag2):  # a real plate everywhere (the usual case): no bar to find
        cx, cy = np.sum((x + x1) * cr, axis=-1) / (6 * A), np.sum((y + y1) * cr, axis=-1) / (6 * A)
        return np.abs(A), np.stack([cx, cy], axis=-1), Jo / A - (cx * cx + cy * cy)
    # the bar through collinear points: along the direction to the point farthest from the first
    r = pts - pts[..., :1, :]
    far = np.take_along_axis(r, np.argmax(np.sum(r * r, -1), -1)[..., None, None], axis=-2)[..., 0, :]
    far_len = np.linalg.norm(far, axis=-1)
    u = far / np.where(far_len > 0, far_len, 1.0)[..., None]
    t = np.sum(r * u[..., None, :], -1)
    length = np.max(t, -1) - np.min(t, -1)
    flat = np.abs(A) <= 1e-9 * length**2  # no area at the points' own scale (or all in one place)
    A_ = np.where(flat, 1.0, A)
    mid = pts[..., 0, :] + 0.5 * (np.max(t, -1) + np.min(t, -1))[..., None] * u
    cx = np.where(flat, mid[..., 0], np.sum((x + x1) * cr, axis=-1) / (6 * A_))
    cy = np.where(flat, mid[..., 1], np.sum((y + y1) * cr, axis=-1) / (6 * A_))
    unit_inertia = np.where(flat, length**2 / 12.0, Jo / A_ - (cx * cx + cy * cy))
    return np.where(flat, 0.0, np.abs(A)), np.stack([cx, cy], axis=-1), unit_inertia


def _body_props(body: Body, xy: Array) -> tuple[Array, Array, Array]:
    """(mass, com_local (..., 2), inertia about COM) of one body from its point positions."""
    p0, e, n = _frame(xy, body)
    pts = np.stack([_local(xy[..., i, :], p0, e, n) for i in body.points], axis=-2)  # (..., k, 2)
    if len(body.points) == 2:
        L = np.linalg.norm(pts[..., 1, :] - pts[..., 0, :], axis=-1)
        size = L
        centroid = 0.5 * (pts[..., 0, :] + pts[..., 1, :])
        unit_inertia = L**2 / 12.0  # per unit mass, about the centroid
    else:  # uniform polygonal plate, vertices in listed order
        size, centroid, unit_inertia = _plate(pts)
    if body.density is not None:
        thickness = body.section if len(body.points) == 2 else body.thickness
        mass = body.density * float(thickness) * size  # type: ignore[arg-type]
    else:
        mass = np.full(size.shape, body.mass)
    if body.com_point is not None:
        com = _local(xy[..., body.com_point, :], p0, e, n)
    elif body.com_local is not None:
        com = np.broadcast_to(np.asarray(body.com_local, float), centroid.shape)
    else:
        com = centroid
    if body.inertia is not None:
        inertia = np.full(size.shape, body.inertia)
    else:  # the uniform shape's own inertia, moved to the COM by the parallel-axis rule
        inertia = mass * (unit_inertia + np.sum((com - centroid) ** 2, axis=-1))
    return mass, com, inertia


def mass_properties(model: Linkage, *, params: ArrayLike | None = None) -> MassProperties:
    """Mass properties of every body from the current dimensions (see :class:`Body`)."""
    from .assemble import assemble_numpy

    p = check_params(model, params)
    th = np.linspace(0.0, 2 * np.pi, 16, endpoint=False)
    # sixteen angles by NumPy: loading a model (a walker's legs) never waits for the compiled
    # kernel's 0.8 s start-up (numba's first load), which light commands like `show` cannot afford
    asm = assemble_numpy(model, th, params=p)
    k = np.argmax(asm.ok, axis=-1)  # the first angle where the linkage assembles
    if not np.all(np.take_along_axis(asm.ok, k[..., None], axis=-1)):
        raise ModelError(f"{model.name}: cannot assemble at any crank angle; no mass properties")
    xy = np.take_along_axis(asm.xy, k[..., None, None, None], axis=-3)[..., 0, :, :]
    props = [_body_props(b, xy) for b in model.bodies]
    return MassProperties(
        names=tuple(b.name for b in model.bodies),
        mass=np.stack([m for m, _, _ in props], axis=-1),
        com_local=np.stack([c for _, c, _ in props], axis=-2),
        inertia=np.stack([i for _, _, i in props], axis=-1),
    )


@dataclass(frozen=True)
class _Coefficients:
    """Velocity coefficients of every COM and body angle: first and second theta-derivatives."""

    c: Array  # (..., N, L, 2) COM positions
    k1: Array  # dc/dtheta
    k2: Array  # d2c/dtheta2
    phi1: Array  # (..., N, L) dphi/dtheta
    phi2: Array
    xy: Array  # (..., N, J, 2) point positions
    p1: Array  # (..., N, J, 2) dp/dtheta
    p2: Array
    ok: NDArray[np.bool_]
    mp: MassProperties


def _coefficients(model: Linkage, th: Array, p: Array) -> _Coefficients:
    mp = mass_properties(model, params=p)
    kin = kinematics(model, th, 1.0, 0.0, params=p)
    i0 = [b.points[0] for b in model.bodies]
    i1 = [b.points[1] for b in model.bodies]
    x0, v0, a0 = kin.xy[..., i0, :], kin.v[..., i0, :], kin.a[..., i0, :]
    r = kin.xy[..., i1, :] - x0
    rv = kin.v[..., i1, :] - v0
    ra = kin.a[..., i1, :] - a0
    rr = np.sum(r * r, -1)
    w = _cross2(r, rv) / rr  # dphi/dtheta
    al = _cross2(r, ra) / rr  # d2phi/dtheta2 (|r| constant on a rigid body)
    e = r / np.sqrt(rr)[..., None]
    n = np.stack([-e[..., 1], e[..., 0]], axis=-1)
    cl = mp.com_local[..., None, :, :]
    q = cl[..., 0:1] * e + cl[..., 1:2] * n  # COM relative to the body origin, world axes
    qp = np.stack([-q[..., 1], q[..., 0]], axis=-1)
    c = x0 + q
    k1 = v0 + w[..., None] * qp
    k2 = a0 + al[..., None] * qp - (w * w)[..., None] * q
    return _Coefficients(c, k1, k2, w, al, kin.xy, kin.v, kin.a, kin.ok, mp)


def _external(model: Linkage, forces: Mapping[str, ArrayLike] | None, shape: tuple[int, ...]) -> list[tuple[int, Array]]:
    out = []
    for name, f in (forces or {}).items():
        i = model.index(name)
        fa = np.asarray(f, float)
        if fa.shape[-1:] != (2,) or not np.all(np.isfinite(fa)):
            raise ModelError(f"external_forces[{name!r}]: expected finite (..., N, 2) forces, got shape {fa.shape}")
        try:
            fa = np.broadcast_to(fa, shape + (2,))
        except ValueError:
            raise ModelError(f"external_forces[{name!r}]: shape {fa.shape} does not match (..., N, 2) = {shape + (2,)}") from None
        out.append((i, fa))
    return out


def _gravity(g: ArrayLike) -> Array:
    ga = np.asarray(g, float)
    if ga.shape != (2,) or not np.all(np.isfinite(ga)):
        raise ModelError(f"gravity: expected two finite numbers (m/s^2), got {g!r}")
    return ga


def _motion(model: Linkage, crank_angle: ArrayLike, crank_speed: ArrayLike, crank_accel: ArrayLike,
            gravity: ArrayLike | None, params: ArrayLike | None) -> tuple[_Coefficients, Array, Array, Array]:
    """Validated inputs of the dynamics functions: velocity coefficients, speeds, accelerations, gravity."""
    th = check_angles(crank_angle)
    p = check_params(model, params)
    w, al = check_rates(th, crank_speed, crank_accel)
    return _coefficients(model, th, p), w, al, _gravity(model.gravity if gravity is None else gravity)


def crank_torque(
    model: Linkage,
    crank_angle: ArrayLike,
    crank_speed: ArrayLike,
    crank_accel: ArrayLike = 0.0,
    *,
    external_forces: Mapping[str, ArrayLike] | None = None,
    gravity: ArrayLike | None = None,
    params: ArrayLike | None = None,
    friction: PinFriction | None = None,
) -> Array:
    """The torque the motor must give about the crank axis (counter-clockwise positive),
    by virtual work, ``(..., N)``.

    ``external_forces`` maps point names to the forces applied *to* the linkage at those
    points (for a foot, the ground reaction), each broadcastable to ``(..., N, 2)``.
    ``friction``: pin friction to add (the pin forces from :func:`joint_forces`, iterated;
    see the module docstring); None (the default) is the ideal, frictionless linkage,
    whatever ``model.pin_friction`` says. NaN where the linkage cannot assemble.

    >>> import leglab
    >>> tau = crank_torque(leglab.load("jansen"), np.linspace(0, 6.28, 4), 2 * np.pi)
    >>> tau.shape
    (4,)
    """
    ideal, fric = crank_torque_parts(model, crank_angle, crank_speed, crank_accel, external_forces=external_forces,
                                     gravity=gravity, params=params, friction=friction)
    return ideal if fric is None else ideal + fric


def crank_torque_parts(
    model: Linkage,
    crank_angle: ArrayLike,
    crank_speed: ArrayLike,
    crank_accel: ArrayLike = 0.0,
    *,
    external_forces: Mapping[str, ArrayLike] | None = None,
    gravity: ArrayLike | None = None,
    params: ArrayLike | None = None,
    friction: PinFriction | None = None,
) -> tuple[Array, Array | None]:
    """:func:`crank_torque` in its two parts, from one kinematic solution: the ideal
    linkage's torque and the pins' friction's share ``(..., N)`` (None without friction), so
    a caller that books the friction's work apart does not solve the motion twice."""
    co, w, al, g = _motion(model, crank_angle, crank_speed, crank_accel, gravity, params)
    m = co.mp.mass[..., None, :]
    inertia = co.mp.inertia[..., None, :]
    a_c = al[:, None, None] * co.k1 + (w * w)[:, None, None] * co.k2
    alpha = al[:, None] * co.phi1 + (w * w)[:, None] * co.phi2
    tau = np.sum(m * np.sum((a_c - g) * co.k1, -1) + inertia * alpha * co.phi1, axis=-1)
    for i, f in _external(model, external_forces, co.ok.shape):
        tau = tau - np.sum(f * co.p1[..., i, :], -1)
    if friction is None or not friction.active:
        return tau, None
    ne = _NewtonEuler(model, co, w, al, g, external_forces)
    _, T, dphi = ne.solve_with_friction(friction)
    return tau, -np.sum(T * dphi, axis=-1)  # the pins' torques on their bodies do work T . dphi_rel


@dataclass(frozen=True)
class JointForces:
    """Newton-Euler solution: ``torque`` (..., N) and, per pin, the force ``(..., N, 2)`` that
    body ``by`` exerts on body ``on`` at ``point`` (``by = "ground"`` at a frame pivot).
    Slider normal forces are listed with ``point`` the slider point. ``pin_torque``
    (..., N, K): with friction, the friction torque the pin exerts on ``on`` (minus that on
    ``by``), zero for slider normals; None without friction."""

    torque: Array
    point: tuple[str, ...]
    on: tuple[str, ...]
    by: tuple[str, ...]
    force: Array  # (..., N, K, 2)
    pin_torque: Array | None = None

    def get(self, point: str, on: str) -> Array:
        for k, (pt, o) in enumerate(zip(self.point, self.on, strict=True)):
            if pt == point and o == on:
                return self.force[..., k, :]
        raise ModelError(f"no joint force at {point!r} on {on!r}")


class _NewtonEuler:
    """The Newton-Euler system ``A x = rhs`` of every body (see :func:`joint_forces`), with
    the pins' list, solvable with or without pin-friction moments."""

    def __init__(self, model: Linkage, co: _Coefficients, w: Array, al: Array, g: Array,
                 external_forces: Mapping[str, ArrayLike] | None) -> None:
        self.model, self.co, self.w = model, co, w
        bodies = model.bodies
        nb = len(bodies)
        members: dict[int, list[int]] = {}
        for b, body in enumerate(bodies):
            for i in body.points:
                members.setdefault(i, []).append(b)
        # unknowns: pin forces (2 each), slider normals (1 each), the crank torque (1)
        pins: list[tuple[int, int, int]] = []  # (point, on body, by body or -1 for ground)
        for i, bs in members.items():
            ref = -1 if i in model.ground else bs[0]
            pins += [(i, b, ref) for b in bs if b != ref]
        self.members, self.pins = members, pins
        self.sliders = [s for s in model.steps if s.kind is StepKind.SLIDER]
        crank = model.crank
        crank_body = next((b for b, body in enumerate(bodies) if {crank.refs[0], crank.point} <= set(body.points)), None)
        if crank_body is None:
            raise ModelError(f"{model.name}: no body holds both the crank pivot and the crank pin")
        n_unk = 2 * len(pins) + len(self.sliders) + 1
        if n_unk != 3 * nb:
            raise ModelError(
                f"{model.name}: {n_unk} unknown joint forces for {3 * nb} body equations; the linkage is not a mechanism of mobility 1"
            )
        self.A = np.zeros(co.ok.shape + (3 * nb, n_unk))
        self.rhs = np.zeros(co.ok.shape + (3 * nb,))
        col = 0
        for i, on, by in pins:
            self._add_force(on, col, None, co.xy[..., i, :], 1.0)
            self._add_force(by, col, None, co.xy[..., i, :], -1.0)
            col += 2
        col = self._slider_columns(col)
        self.A[..., 3 * crank_body + 2, col] = 1.0  # the motor torque on the crank
        self._right_hand_side(al, w, g, external_forces)
        ok = co.ok
        self.A = np.where(ok[..., None, None], self.A, np.eye(3 * nb, n_unk))
        self.rhs = np.where(ok[..., None], self.rhs, 0.0)

    def _slider_columns(self, col: int) -> int:
        """Each slider's normal force, from column ``col`` on; returns the next column."""
        model, bodies, members = self.model, self.model.bodies, self.members
        for s in self.sliders:
            i, line = s.point, (s.refs[1], s.refs[2])
            line_body = next((b for b, body in enumerate(bodies) if set(line) <= set(body.points)),
                             -1 if set(line) <= set(model.ground) else None)
            if line_body is None:
                raise ModelError(f"{model.name}: slider {model.names[i]}'s line is not on one body")
            nrm = self.slider_normal(s)
            self._add_force(members[i][0], col, nrm, self.co.xy[..., i, :], 1.0)  # the line pushes the pin along its normal
            self._add_force(line_body, col, nrm, self.co.xy[..., i, :], -1.0)
            col += 1
        return col

    def slider_normal(self, s: Step) -> Array:
        xy = self.co.xy
        d = xy[..., s.refs[2], :] - xy[..., s.refs[1], :]
        return np.stack([-d[..., 1], d[..., 0]], axis=-1) / np.linalg.norm(d, axis=-1, keepdims=True)

    def _add_force(self, body: int, col: int, direction: Array | None, at: Array, sign: float) -> None:
        """Column ``col`` is a force on ``body`` at ``at``; direction None means the x and y
        components are unknowns col and col + 1."""
        if body < 0:
            return
        A = self.A
        r = at - self.co.c[..., body, :]
        if direction is None:
            A[..., 3 * body, col] += sign
            A[..., 3 * body + 1, col + 1] += sign
            A[..., 3 * body + 2, col] += -sign * r[..., 1]
            A[..., 3 * body + 2, col + 1] += sign * r[..., 0]
        else:
            A[..., 3 * body, col] += sign * direction[..., 0]
            A[..., 3 * body + 1, col] += sign * direction[..., 1]
            A[..., 3 * body + 2, col] += sign * _cross2(r, direction)

    def _right_hand_side(self, al: Array, w: Array, g: Array, external_forces: Mapping[str, ArrayLike] | None) -> None:
        """Inertial forces minus gravity and external forces."""
        co, rhs, model = self.co, self.rhs, self.model
        m = co.mp.mass[..., None, :]
        a_c = al[:, None, None] * co.k1 + (w * w)[:, None, None] * co.k2
        alpha = al[:, None] * co.phi1 + (w * w)[:, None] * co.phi2
        for b in range(len(model.bodies)):
            rhs[..., 3 * b] = m[..., b] * (a_c[..., b, 0] - g[0])
            rhs[..., 3 * b + 1] = m[..., b] * (a_c[..., b, 1] - g[1])
            rhs[..., 3 * b + 2] = co.mp.inertia[..., None, b] * alpha[..., b]
        for i, f in _external(model, external_forces, co.ok.shape):
            if i not in self.members:
                raise ModelError(f"external_forces: point {model.names[i]!r} is on no moving body")
            b = self.members[i][0]
            r = co.xy[..., i, :] - co.c[..., b, :]
            rhs[..., 3 * b] -= f[..., 0]
            rhs[..., 3 * b + 1] -= f[..., 1]
            rhs[..., 3 * b + 2] -= _cross2(r, f)

    def solve(self, rhs: Array) -> Array:
        try:
            x = np.linalg.solve(self.A, rhs[..., None])[..., 0]
        except np.linalg.LinAlgError:
            raise ConvergenceError(f"{self.model.name}: the joint-force equations are singular (a locked or toggle position)") from None
        return np.where(self.co.ok[..., None], x, np.nan)

    def relative_rates(self) -> Array:
        """``dphi_rel / dtheta`` (..., N, K) of every pin: the turn of ``on`` against ``by``."""
        phi1 = self.co.phi1
        zero = np.zeros(phi1.shape[:-1])
        return np.stack([phi1[..., on] - (phi1[..., by] if by >= 0 else zero) for _, on, by in self.pins], axis=-1)

    def solve_with_friction(self, friction: PinFriction) -> tuple[Array, Array, Array]:
        """(x, T, dphi): the unknowns with pin friction (fixed point), the friction torque
        ``T`` (..., N, K) each pin exerts on its ``on`` body and the pins' ``dphi_rel/dtheta``."""
        dphi = self.relative_rates()
        w_rel = dphi * self.w[:, None]
        sgn = np.tanh(w_rel / FRICTION_BAND)
        K = len(self.pins)
        x = self.solve(self.rhs)
        T = np.zeros_like(w_rel)
        F_prev = np.linalg.norm(x[..., : 2 * K].reshape(x.shape[:-1] + (K, 2)), axis=-1)
        for _ in range(FRICTION_ITERATIONS):
            T = -(friction.coulomb_arm * F_prev * sgn + friction.viscous * w_rel)
            rhs = self.rhs.copy()
            for k, (_, on, by) in enumerate(self.pins):  # a body moment moves to the right-hand side
                rhs[..., 3 * on + 2] -= T[..., k]
                if by >= 0:
                    rhs[..., 3 * by + 2] += T[..., k]
            x = self.solve(rhs)
            F = np.linalg.norm(x[..., : 2 * K].reshape(x.shape[:-1] + (K, 2)), axis=-1)
            change = np.nanmax(np.abs(F - F_prev)) if F.size else 0.0
            scale = np.nanmax(F) if F.size else 0.0
            F_prev = F
            if not change > 1e-10 * scale:  # converged (or nothing assembles: NaN)
                break
        else:
            raise ConvergenceError(f"{self.model.name}: the pin forces with friction do not converge (mu r = "
                                   f"{friction.coulomb_arm:g} m): the linkage is locked by friction in some pose")
        T = -(friction.coulomb_arm * F_prev * sgn + friction.viscous * w_rel)
        return x, T, dphi


def joint_forces(
    model: Linkage,
    crank_angle: ArrayLike,
    crank_speed: ArrayLike,
    crank_accel: ArrayLike = 0.0,
    *,
    external_forces: Mapping[str, ArrayLike] | None = None,
    gravity: ArrayLike | None = None,
    params: ArrayLike | None = None,
    friction: PinFriction | None = None,
) -> JointForces:
    """Every pin reaction and the crank torque from the Newton-Euler equations of all bodies.

    For each moving body ``sum F = m a_c`` and ``sum M_c = I alpha``; at a point shared by
    ``k`` bodies (the ground counts) there are ``k - 1`` unknown pin forces, each slider
    adds its normal force, and the crank body takes the motor torque: a square linear
    system per sample (``3 bodies`` equations), solved batched. At a point shared by
    several bodies the pin belongs to the frame if it is a frame pivot, else to the first
    body listed; every other body turns on it (the pairs ``(on, by)``).

    ``friction``: pin friction (None, the default: ideal pins); its torques enter as body
    moments, iterated to a fixed point with the pin forces (the module docstring), and the
    motor torque then includes them. Slider normals carry no friction.
    """
    co, w, al, g = _motion(model, crank_angle, crank_speed, crank_accel, gravity, params)
    ne = _NewtonEuler(model, co, w, al, g, external_forces)
    T: Array | None = None
    if friction is not None and friction.active:
        x, T, _ = ne.solve_with_friction(friction)
        T = np.concatenate([T, np.zeros(T.shape[:-1] + (len(ne.sliders),))], axis=-1)
    else:
        x = ne.solve(ne.rhs)
    pins, sliders, members = ne.pins, ne.sliders, ne.members
    names = [b.name for b in model.bodies]
    point = tuple(model.names[i] for i, _, _ in pins) + tuple(model.names[s.point] for s in sliders)
    on_n = tuple(names[o] for _, o, _ in pins) + tuple(names[members[s.point][0]] for s in sliders)
    by_n = tuple("ground" if b < 0 else names[b] for _, _, b in pins) + ("slider line",) * len(sliders)
    F = [x[..., 2 * k : 2 * k + 2] for k in range(len(pins))]
    base = 2 * len(pins)
    for k, s in enumerate(sliders):
        F.append(x[..., base + k, None] * ne.slider_normal(s))
    return JointForces(torque=np.asarray(x[..., -1], dtype=float), point=point, on=on_n, by=by_n, force=np.stack(F, axis=-2),
                       pin_torque=T)


@dataclass(frozen=True)
class EquivalentInertia:
    """``I_eq(theta)`` (kg m^2), ``dI_eq/dtheta`` and ``dV/dtheta`` (N m) over crank angles."""

    crank_angle: Array
    I_eq: Array
    dI_eq: Array
    dV: Array


def equivalent_inertia(
    model: Linkage, crank_angle: ArrayLike, *, gravity: ArrayLike | None = None, params: ArrayLike | None = None
) -> EquivalentInertia:
    """The reduced inertia of the whole linkage seen at the crank, its derivative and the
    gravity moment ``dV/dtheta`` (``V = -sum m g . c``)."""
    th = check_angles(crank_angle)
    p = check_params(model, params)
    co = _coefficients(model, th, p)
    g = _gravity(model.gravity if gravity is None else gravity)
    m = co.mp.mass[..., None, :]
    inertia = co.mp.inertia[..., None, :]
    I_eq = np.sum(m * np.sum(co.k1 * co.k1, -1) + inertia * co.phi1**2, axis=-1)
    dI = 2.0 * np.sum(m * np.sum(co.k1 * co.k2, -1) + inertia * co.phi1 * co.phi2, axis=-1)
    dV = -np.sum(m * np.sum(g * co.k1, -1), axis=-1)
    return EquivalentInertia(th, I_eq, dI, dV)


def forward_dynamics(
    model: Linkage,
    crank_angle: ArrayLike,
    crank_speed: ArrayLike,
    motor_torque: ArrayLike,
    *,
    external_forces: Mapping[str, ArrayLike] | None = None,
    gravity: ArrayLike | None = None,
    params: ArrayLike | None = None,
) -> Array:
    """The crank acceleration ``theta''`` that a motor torque produces, ``(..., N)``:
    ``(tau + sum F . dp/dtheta - 1/2 I_eq' theta'^2 - dV/dtheta) / I_eq``."""
    co, w, _, g = _motion(model, crank_angle, crank_speed, 0.0, gravity, params)
    m = co.mp.mass[..., None, :]
    inertia = co.mp.inertia[..., None, :]
    I_eq = np.sum(m * np.sum(co.k1 * co.k1, -1) + inertia * co.phi1**2, axis=-1)
    if np.any(I_eq <= 0):
        raise ModelError(f"{model.name}: the linkage has no inertia at the crank; give its links mass")
    # the torque needed at zero acceleration, then the remainder accelerates I_eq
    tau0 = np.sum(m * np.sum(((w * w)[:, None, None] * co.k2 - g) * co.k1, -1) + inertia * (w * w)[:, None] * co.phi2 * co.phi1, axis=-1)
    for i, f in _external(model, external_forces, co.ok.shape):
        tau0 = tau0 - np.sum(f * co.p1[..., i, :], -1)
    return (np.asarray(motor_torque, float) - tau0) / I_eq


@dataclass(frozen=True)
class CrankMotion:
    """Crank angle, speed and acceleration over time; ``stalled_at`` is the crank angle
    (rad) where the crank stopped, or None."""

    t: Array
    theta: Array
    omega: Array
    alpha: Array
    stalled_at: float | None


def simulate_crank(
    model: Linkage,
    motor: Callable[[float, float, float], float],
    t: ArrayLike,
    *,
    theta0: float = 0.0,
    omega0: float = 0.0,
    external: Callable[[float, float, float], float] | None = None,
    extra_inertia: float = 0.0,
    gravity: ArrayLike | None = None,
    samples: int = 3600,
    rtol: float = 1e-8,
    atol: float = 1e-10,
) -> CrankMotion:
    """Integrate ``I_eq theta'' + 1/2 I_eq' theta'^2 + dV/dtheta = tau_motor + Q_ext``.

    ``motor(t, theta, omega)`` and ``external(t, theta, omega)`` (the generalised force
    ``sum F . dp/dtheta`` of the external loads) return torques; ``extra_inertia`` adds a
    constant (a motor rotor reflected through its gear). ``I_eq``, ``I_eq'`` and
    ``dV/dtheta`` are tabulated over one revolution (``samples``) and interpolated
    periodically. Integration stops if the crank stalls (its speed reaches zero).
    """
    from scipy.integrate import solve_ivp

    ts = np.asarray(t, float)
    if ts.ndim != 1 or ts.size < 2 or np.any(np.diff(ts) <= 0):
        raise ModelError("t: expected an increasing 1-D array of at least two times")
    grid = np.linspace(0.0, 2 * np.pi, samples + 1)
    eq = equivalent_inertia(model, grid[:-1], gravity=gravity)
    if not np.all(np.isfinite(eq.I_eq)):
        raise ModelError(f"{model.name}: the linkage cannot turn a full revolution")
    I_tab = np.append(eq.I_eq, eq.I_eq[0]) + extra_inertia
    dI_tab = np.append(eq.dI_eq, eq.dI_eq[0])
    dV_tab = np.append(eq.dV, eq.dV[0])
    if np.min(I_tab) <= 0:
        raise ModelError(f"{model.name}: the linkage has no inertia at the crank; give its links mass or the motor a rotor")

    def rhs(tt: float, x: Array) -> Array:
        th = float(np.mod(x[0], 2 * np.pi))
        Ieq = np.interp(th, grid, I_tab)
        q = float(motor(tt, float(x[0]), float(x[1])))
        if external is not None:
            q += float(external(tt, float(x[0]), float(x[1])))
        acc = (q - 0.5 * np.interp(th, grid, dI_tab) * x[1] ** 2 - np.interp(th, grid, dV_tab)) / Ieq
        return np.array([x[1], acc])

    def stall(tt: float, x: Array) -> float:
        return float(x[1])

    stall.terminal = True  # type: ignore[attr-defined]
    stall.direction = -1  # type: ignore[attr-defined]
    sol = solve_ivp(rhs, (ts[0], ts[-1]), [theta0, omega0], t_eval=ts, rtol=rtol, atol=atol, method="LSODA",
                    events=stall if omega0 > 0 else None)
    if sol.status == -1:
        raise ConvergenceError(f"{model.name}: crank integration failed: {sol.message}")
    stalled = None
    if sol.status == 1 and sol.t_events and sol.t_events[0].size:
        stalled = float(np.mod(sol.y_events[0][0][0], 2 * np.pi))
    n = sol.t.size
    theta, omega = sol.y[0], sol.y[1]
    alpha = np.array([rhs(tt, np.array([a, b]))[1] for tt, a, b in zip(sol.t, theta, omega, strict=True)])
    return CrankMotion(t=ts[:n], theta=theta, omega=omega, alpha=alpha, stalled_at=stalled)
