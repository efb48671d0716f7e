"""The quasi-static layer: where the body of a walking machine rests at each crank angle.

At a crank speed low enough that inertia does not matter, the machine is a rigid set of
feet (the legs' feet in the body frame, a function of the shaft angle) carrying the body
under gravity. At each shaft angle the body takes the pose in which the supporting feet
touch the ground, no foot is below it, and the centre of mass is as low as it can be (a
resting pose; see :mod:`._kernel`). From it follow the feet in contact, the support polygon
(their convex hull on the ground) and the static stability margin, the signed distance from
the ground projection of the centre of mass to the polygon's edge (negative: the machine
tips). With the stance feet not slipping, the body advances by what the feet in contact
push it.

A machine that is symmetric about its x-z plane (every leg has a twin at ``-y`` with the
same linkage, phase and placement, the centre of mass at ``y = 0``) rests with no roll: its
pose is found in the sagittal plane (two feet at a time). Any other machine is solved in
space (three feet at a time, pitch and roll). Both are batched over designs (``params``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._types import Array
from ..errors import ModelError
from ..linkage.assemble import assemble, assemble_numpy, check_params
from ..linkage.dynamics import com_positions, mass_properties
from ..terrain import Profile
from .model import Leg, Walker

__all__ = ["QuasiStatic", "quasi_static", "WalkerMetrics", "walker_metrics", "walker_fields", "WALKER_FIELDS",
           "feet_and_com", "symmetric_twins", "support_margin"]

MAX_TILT = np.radians(60.0)


@dataclass(frozen=True, eq=False)
class QuasiStatic:
    """Resting pose over shaft angles ``theta`` (N,), each array ``(..., N)`` unless said:

    height : body-frame origin height above z = 0 (m); pitch, roll : rad (pitch about +y,
    positive nose-down; roll about +x); body_x : world x of the body origin (m);
    feet_body, feet_world : (..., N, K, 3) contact points of the feet (m);
    contact : (..., N, K) feet carrying the body; feet_in_contact : count;
    com_world : (..., N, 3); margin : static stability margin (m); stable : the pose rests
    with the centre of mass over the support; advance_per_cycle : (...) body advance in one
    shaft turn with no slip (m; for a full-turn ``theta`` grid only, else NaN).
    """

    theta: Array
    height: Array
    pitch: Array
    roll: Array
    body_x: Array
    feet_body: Array
    feet_dx: Array
    feet_y: Array
    feet_z: Array
    contact: NDArray[np.bool_]
    feet_in_contact: NDArray[np.int64]
    com_world: Array
    margin: Array
    stable: NDArray[np.bool_]
    advance_per_cycle: Array
    leg_names: tuple[str, ...]

    @property
    def feet_world(self) -> Array:
        """(..., N, K, 3) world positions of the feet's contact points."""
        return np.stack([self.body_x[..., None] + self.feet_dx, self.feet_y, self.feet_z], axis=-1)


def _leg_params(walker: Walker, leg: Leg, params: Array | None) -> Array | None:
    if params is None or leg.linkage is not walker.legs[0].linkage:
        return None
    return params


def _check(walker: Walker, params: ArrayLike | None) -> Array | None:
    if params is None:
        return None
    if any(leg.linkage is not walker.legs[0].linkage for leg in walker.legs):
        raise ModelError(f"{walker.name}: params apply to a walker whose legs share one linkage")
    return check_params(walker.legs[0].linkage, params)


def feet_and_com(walker: Walker, theta: ArrayLike, *, params: ArrayLike | None = None) -> tuple[Array, Array, Array]:
    """Feet contact points ``(..., N, K, 3)`` (the foot point lowered by the foot radius) and the
    machine's centre of mass ``(..., N, 3)``, in the body frame, at shaft angles ``theta``; and
    the total mass ``(...)``.

    Each linkage is solved once, at the distinct crank angles its legs need (on a regular shaft
    grid with phases on the grid, every leg's angles are the same set), and the legs index it."""
    return _feet_and_com(walker, np.atleast_1d(np.asarray(theta, float)), _check(walker, params), compiled=True)


def _feet_and_com(walker: Walker, th: Array, p: Array | None, *, compiled: bool) -> tuple[Array, Array, Array]:
    """:func:`feet_and_com` by the compiled kernels (``compiled``) or by NumPy alone (one
    machine's pose without numba's start-up; the kernels' oracle in the tests)."""
    N, K = th.size, len(walker.legs)
    batch = () if p is None else p.shape[:-1]
    D = int(np.prod(batch, dtype=int))
    F = np.empty((D, N, K, 3))
    C = np.zeros((D, N, 3))
    msum = np.full(D, walker.chassis.mass)
    groups: dict[int, list[int]] = {}
    for i, leg in enumerate(walker.legs):
        groups.setdefault(id(leg.linkage), []).append(i)
    for members in groups.values():
        msum = msum + _place_linkage(walker, members, th, p, batch, compiled, F, C) * len(members)
    C += walker.chassis.mass * walker.chassis.com_point
    C /= msum[:, None, None]
    return F.reshape(batch + (N, K, 3)), C.reshape(batch + (N, 3)), msum.reshape(batch)


def _place_linkage(walker: Walker, members: list[int], th: Array, p: Array | None, batch: tuple[int, ...], compiled: bool,
                   F: Array, C: Array) -> Array:
    """The legs ``members`` (sharing one linkage) into the feet ``F`` and the mass moment
    ``C``; returns the leg's mass (D,)."""
    D, N = F.shape[0], th.size
    link = walker.legs[members[0]].linkage
    lp = _leg_params(walker, walker.legs[members[0]], p)
    psi = np.concatenate([np.mod(walker.legs[i].linkage_angle(th, walker.drive), 2 * np.pi) for i in members])
    psi = np.where(np.isclose(psi, 2 * np.pi, rtol=0, atol=1e-12), 0.0, psi)
    uniq, inv = np.unique(np.round(psi, 11), return_inverse=True)
    asm = (assemble if compiled else assemble_numpy)(link, uniq, params=lp)
    if not np.all(asm.ok):
        raise ModelError(f"{walker.name}: leg {link.name!r} does not assemble at every shaft angle asked for")
    xy = np.ascontiguousarray(asm.xy.reshape(D, uniq.size, -1, 2))
    props = mass_properties(link, params=lp)
    L = len(link.bodies)
    mass = np.ascontiguousarray(np.broadcast_to(props.mass, batch + (L,)).reshape(D, L))
    cl = np.broadcast_to(props.com_local, batch + (L, 2)).reshape(D, L, 2)
    Mleg = mass.sum(axis=-1)
    legs = [walker.legs[i] for i in members]
    off = np.array([[lg.x, lg.y, lg.z, i] for lg, i in zip(legs, members, strict=True)], float)
    idx = np.ascontiguousarray(inv.reshape(len(members), N).astype(np.int64))
    sign = np.array([lg.sign for lg in legs])
    if not compiled:
        _place_legs_numpy(com_positions(link, xy, cl[:, None]), xy[:, :, link.foot], mass, idx, sign, off,
                          float(walker.foot_radius), F, C)
        return Mleg
    from . import _kernel  # numba: loaded where a kernel runs, not with the module

    i0 = np.array([b.points[0] for b in link.bodies], np.int64)
    i1 = np.array([b.points[1] for b in link.bodies], np.int64)
    Cm = np.empty((D, uniq.size, 2))
    _kernel.leg_com(xy, i0, i1, np.ascontiguousarray(cl[..., 0]), np.ascontiguousarray(cl[..., 1]), mass, Cm)
    _kernel.place_legs(np.ascontiguousarray(xy[:, :, link.foot, :]), Cm, Mleg, idx, sign, off, float(walker.foot_radius), F, C)
    return Mleg


def _place_legs_numpy(com: Array, foot: Array, mass: Array, idx: NDArray[np.int64], sign: Array, off: Array,
                      radius: float, F: Array, C: Array) -> None:
    """The legs of one linkage into the feet ``F`` (D, N, K, 3) and the mass moment ``C``
    (D, N, 3), by array operations, from its links' centres of mass ``com`` (D, U, L, 2) and
    its foot ``foot`` (D, U, 2) at the linkage's U solved angles: a leg at ``off`` (x, y, z, k)
    takes them at its angle indices, x mirrored by ``sign``."""
    Cm = np.einsum("dl,duli->dui", mass, com)  # sum over links of m_b c_b
    Mleg = mass.sum(axis=-1)[:, None]
    for g, (x, y, z, k) in enumerate(off):
        j = idx[g]
        F[:, :, int(k)] = np.stack([np.broadcast_to(x + sign[g] * foot[:, j, 0], F.shape[:2]),
                                    np.full(F.shape[:2], y), z + foot[:, j, 1] - radius], axis=-1)
        C += np.stack([Mleg * x + sign[g] * Cm[:, j, 0], np.broadcast_to(Mleg * y, F.shape[:2]), Mleg * z + Cm[:, j, 1]],
                      axis=-1)


def symmetric_twins(walker: Walker) -> list[int] | None:
    """For a machine symmetric about its x-z plane, the indices of one leg of each twin pair
    (legs on the plane count once); None otherwise."""
    if abs(walker.chassis.com_point[1]) > 1e-12:
        return None
    legs = walker.legs
    used: set[int] = set()
    keep: list[int] = []
    for i, a in enumerate(legs):
        if i in used:
            continue
        if abs(a.y) < 1e-12:
            used.add(i)
            keep.append(i)
            continue
        for j in range(i + 1, len(legs)):
            b = legs[j]
            if j not in used and b.linkage is a.linkage and b.mirror == a.mirror and abs(b.y + a.y) < 1e-12 \
                    and all(abs(s - t) < 1e-12 for s, t in ((a.phase, b.phase), (a.x, b.x), (a.z, b.z))):
                used.update((i, j))
                keep.append(i)
                break
        else:
            return None
    return keep


def _rotation(n: Array) -> tuple[Array, Array]:
    """Horizontal world axes e_x, e_y in the body frame from the up vector n (..., 3), for
    R = Ry(pitch) Rx(roll)."""
    sphi = -n[..., 0]
    cphi = np.sqrt(np.maximum(1 - sphi**2, 0.0))
    srho, crho = n[..., 1] / cphi, n[..., 2] / cphi
    ex = np.stack([cphi, sphi * srho, sphi * crho], axis=-1)
    ey = np.stack([np.zeros_like(cphi), crho, -srho], axis=-1)
    return ex, ey


def _pose(F: Array, c: Array, G: Array, twins: list[int] | None, flat: float | None,
          periodic: bool) -> tuple[Array, Array, Any, Any, Any]:
    """Up vector n (D, N, 3), height (D, N), stable (D, N) and the support's feet and load
    shares (D, N, 3) along the shaft angles (``flat``: the ground height when it is level
    everywhere, which takes the hull kernel)."""
    from . import _kernel  # numba: loaded where a kernel runs
    D, N = F.shape[0], F.shape[1]
    h = np.empty((D, N))
    stable = np.empty((D, N), np.bool_)
    sup = np.empty((D, N, 3), np.int64)
    share = np.zeros((D, N, 3))
    Fc, cc = np.ascontiguousarray(F), np.ascontiguousarray(c)
    if twins is not None:
        idx = np.asarray(twins, np.int64)
        phi = np.empty((D, N))
        if flat is not None:
            _kernel.sagittal_flat_path(Fc, idx, float(flat), cc, MAX_TILT, periodic, phi, h, stable, sup, share)
        else:
            _kernel.sagittal_path(Fc, idx, np.ascontiguousarray(G), cc, MAX_TILT, periodic, phi, h, stable, sup, share)
        n = np.stack([-np.sin(phi), np.zeros((D, N)), np.cos(phi)], axis=-1)
    else:
        n = np.empty((D, N, 3))
        _kernel.spatial_path(Fc, np.ascontiguousarray(G), cc, MAX_TILT, periodic, n, h, stable, sup, share)
    return n, h, stable, sup, share


def support_margin(px: Array, py: Array, contact: NDArray[np.bool_], qx: Array, qy: Array) -> Array:
    """Signed distance (m) from ``(qx, qy)`` (...,) to the convex hull of the points
    ``(px, py)`` (..., K) where ``contact``; positive inside, ``-inf`` with no point."""
    from . import _kernel  # numba: loaded where a kernel runs
    shape = np.shape(qx)
    K = np.shape(px)[-1]
    out = np.empty(int(np.prod(shape, dtype=int)))
    _kernel.support_margin(np.ascontiguousarray(np.reshape(px, (-1, K)), float), np.ascontiguousarray(np.reshape(py, (-1, K)), float),
                           np.ascontiguousarray(np.reshape(contact, (-1, K)), np.bool_), np.ascontiguousarray(np.ravel(qx), float),
                           np.ascontiguousarray(np.ravel(qy), float), out)
    return out.reshape(shape)


def quasi_static(
    walker: Walker,
    theta: ArrayLike | None = None,
    *,
    terrain: Profile | None = None,
    params: ArrayLike | None = None,
    body_x: ArrayLike | None = None,
    x0: float = 0.0,
    contact_tol: float | None = None,
) -> QuasiStatic:
    """The resting pose of ``walker`` at shaft angles ``theta`` (one turn of 360 samples by default).

    Parameters
    ----------
    theta : (N,) shaft angles, rad
    terrain : the ground (flat by default), extruded across y
    params : (..., P) leg designs (legs sharing one linkage), as for the linkage functions
    body_x : (N,) world x of the body origin (for example MuJoCo's); by default the no-slip
        advance from ``x0``
    contact_tol : a foot within this height of the ground carries the body (default 1e-4 of
        the leg size)

    >>> import leglab
    >>> qs = quasi_static(leglab.load("strandbeest"))
    >>> bool(qs.stable.all()), int(qs.feet_in_contact.min()) >= 4
    (True, True)
    """
    from . import _kernel  # numba: loaded where a kernel runs
    th = np.linspace(0.0, 2 * np.pi, 360, endpoint=False) if theta is None else np.atleast_1d(np.asarray(theta, float))
    if th.ndim != 1 or th.size < 2 or not np.all(np.isfinite(th)):
        raise ModelError("theta: expected at least two finite shaft angles (rad)")
    steps = np.diff(th)
    periodic = bool(theta is None or (np.allclose(steps, steps[0]) and np.isclose(th[-1] + steps[0] - th[0], 2 * np.pi)))
    F, c, _ = feet_and_com(walker, th, params=params)
    batch = F.shape[:-3]
    N, K = F.shape[-3], F.shape[-2]
    tol = 1e-4 * walker.leg_size if contact_tol is None else float(contact_tol)
    if not (np.isfinite(tol) and tol >= 0):
        raise ModelError(f"contact_tol: expected a length >= 0 (m), got {contact_tol}")
    twins = symmetric_twins(walker)
    flat_ground = terrain is None or terrain.kind == "flat"
    ground0 = float(terrain.height(0.0)) if terrain is not None and flat_ground else 0.0
    G = np.full((1, 1, 1) if flat_ground else F.shape[:-1], ground0)  # level ground: one height for every foot
    X = None if body_x is None else np.broadcast_to(np.asarray(body_x, float), batch + (N,))
    if X is not None and X.shape[-1] != N:
        raise ModelError(f"body_x: expected {N} values, one per shaft angle")
    D = int(np.prod(batch, dtype=int))
    Fd = np.ascontiguousarray(F.reshape(D, N, K, 3))
    cd = c.reshape(D, N, 3)
    wx: Any = np.empty((D * N, K))
    wy: Any = np.empty((D * N, K))
    hz: Any = np.empty((D * N, K))
    contact: Any = np.empty((D * N, K), np.bool_)
    for _ in range(1 if flat_ground else 4):
        Gd = np.broadcast_to(G, (D, N, K)) if flat_ground else G.reshape(D, N, K)
        n, h, stable, sup, share = _pose(Fd, cd, Gd, twins, ground0 if flat_ground else None, periodic)
        _kernel.frame_feet(Fd.reshape(D * N, K, 3), np.ascontiguousarray(n.reshape(D * N, 3)), h.reshape(D * N),
                           np.ascontiguousarray(G.reshape(-1, 1) if flat_ground else G.reshape(D * N, K)), tol, wx, wy, hz, contact)
        if body_x is None:
            dX = np.empty(batch + (N,))
            _kernel.advance_stick(wx.reshape(D, N, K), contact.reshape(D, N, K), sup, share, periodic, dX.reshape(D, N))
            X = x0 + np.concatenate([np.zeros(batch + (1,)), np.cumsum(dX[..., :-1], axis=-1)], axis=-1)
            adv = np.sum(dX, axis=-1) if periodic else np.full(batch, np.nan)
        else:
            adv = np.full(batch, np.nan)
        assert X is not None
        if not flat_ground:
            assert terrain is not None
            G = terrain.height(X[..., None] + wx.reshape(batch + (N, K)))
    n, h, stable = n.reshape(batch + (N, 3)), h.reshape(batch + (N,)), stable.reshape(batch + (N,))
    wx, wy, hz = (a.reshape(batch + (N, K)) for a in (wx, wy, hz))
    contact = contact.reshape(batch + (N, K))
    if np.any(np.isnan(h)):
        bad = np.flatnonzero(np.isnan(h.reshape(-1)))[0] % N
        raise ModelError(f"{walker.name}: no resting pose within {np.degrees(MAX_TILT):.0f} deg of level at shaft angle "
                         f"{np.degrees(th[bad]):.1f} deg (the feet cannot carry the body)")
    assert X is not None
    ex, ey = _rotation(n)
    qx = np.sum(ex * c, axis=-1)
    qy = np.sum(ey * c, axis=-1)
    margin = support_margin(wx, wy, contact, qx, qy)
    com_world = np.stack([X + qx, qy, h + np.sum(n * c, axis=-1)], axis=-1)
    pitch = np.arcsin(np.clip(-n[..., 0], -1, 1))
    roll = np.arctan2(n[..., 1], n[..., 2])
    return QuasiStatic(theta=th, height=h, pitch=pitch, roll=roll, body_x=np.array(X), feet_body=F, feet_dx=wx, feet_y=wy, feet_z=hz,
                       contact=contact, feet_in_contact=contact.sum(axis=-1), com_world=com_world, margin=margin,
                       stable=np.asarray(stable, bool) & (margin >= 0), advance_per_cycle=np.asarray(adv),
                       leg_names=tuple(leg.name for leg in walker.legs))


@dataclass(frozen=True)
class WalkerMetrics:
    """Per design (each ``(...)``): ``stability_margin`` (m, the smallest over a turn),
    ``body_heave`` (m, peak-to-peak height), ``body_pitch`` (rad, peak-to-peak),
    ``feet_in_contact_min``, ``advance_per_cycle`` (m), ``ok`` (stable all turn)."""

    stability_margin: Array
    body_heave: Array
    body_pitch: Array
    feet_in_contact_min: Array
    advance_per_cycle: Array
    ok: NDArray[np.bool_]


WALKER_FIELDS = ("stability_margin", "body_heave", "body_pitch", "feet_in_contact_min")


def walker_metrics(walker: Walker, *, params: ArrayLike | None = None, samples: int = 360) -> WalkerMetrics:
    """Quasi-static metrics of a machine over one shaft turn on flat ground, batched over designs."""
    if int(samples) != samples or samples < 12:
        raise ModelError(f"samples: expected a whole number >= 12, got {samples}")
    th = np.linspace(0, 2 * np.pi, int(samples), endpoint=False)
    p = _check(walker, params)
    if p is None or p.ndim == 1:
        chunks = [p]
        batch: tuple[int, ...] = ()
    else:  # designs in chunks small enough for every per-foot array to stay in cache
        batch = p.shape[:-1]
        flat = p.reshape(-1, p.shape[-1])
        chunks = [flat[i:i + 128] for i in range(0, flat.shape[0], 128)]
    parts: dict[str, list[Array]] = {k: [] for k in ("stability_margin", "body_heave", "body_pitch", "feet_in_contact_min",
                                                     "advance_per_cycle", "ok")}
    for chunk in chunks:
        qs = quasi_static(walker, th, params=chunk)
        parts["stability_margin"].append(qs.margin.min(axis=-1))
        parts["body_heave"].append(np.ptp(qs.height, axis=-1))
        parts["body_pitch"].append(np.ptp(qs.pitch, axis=-1))
        parts["feet_in_contact_min"].append(qs.feet_in_contact.min(axis=-1).astype(float))
        parts["advance_per_cycle"].append(qs.advance_per_cycle)
        parts["ok"].append(np.asarray(qs.stable.all(axis=-1), bool))
    out: dict[str, Any] = {k: (np.concatenate([np.atleast_1d(v) for v in vs]).reshape(batch) if batch else vs[0])
                           for k, vs in parts.items()}
    return WalkerMetrics(**out)


def walker_fields(walker: Walker, params: Array, ok: NDArray[np.bool_], *, samples: int = 360) -> dict[str, Array]:
    """:data:`WALKER_FIELDS` (and ``advance_per_cycle``, ``walker_ok``) for designs ``params``
    (M, P) of the walker's shared leg; NaN (and ``walker_ok`` False) where ``ok`` is False (the
    leg does not turn fully) or the machine finds no resting pose."""
    M = params.shape[0]
    names = WALKER_FIELDS + ("advance_per_cycle",)
    out = {k: np.full(M, np.nan) for k in names}
    out["walker_ok"] = np.zeros(M, bool)
    good = np.flatnonzero(ok)
    if good.size:
        try:
            wm = walker_metrics(walker, params=params[good], samples=samples)
        except ModelError:  # some design has no resting pose: evaluate one by one
            for i in good:
                try:
                    one = walker_metrics(walker, params=params[i], samples=samples)
                except ModelError:
                    continue
                for k in names:
                    out[k][i] = float(getattr(one, k))
                out["walker_ok"][i] = bool(one.ok)
            return out
        for k in names:
            out[k][good] = getattr(wm, k)
        out["walker_ok"][good] = wm.ok
    return out
