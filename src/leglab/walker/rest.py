"""One machine at rest on level ground over a shaft turn, by NumPy alone.

Building a machine's MuJoCo model needs two quasi-static facts: the pose it starts in (at
shaft angle 0) and how many feet carry it on average (which sets each foot's share of the
load, hence the contact stiffness; :mod:`.ground`). Exporting a walker to MJCF needs nothing
else from the quasi-static layer, and it is a light command: the compiled kernels of
:mod:`.quasistatic` cost about 0.9 s of numba start-up (its import, its target, and the BLAS
check that imports SciPy's linear algebra) for a job of 72 poses. So a machine symmetric
about its x-z plane, the only kind whose pose lies in the sagittal plane, is solved here with
array operations; any other machine falls back to :func:`.quasistatic.quasi_static`.

The pose follows the kernel's rules (see :mod:`._kernel`): the supports are the edges of the
feet's lower convex hull tilted less than ``MAX_TILT``; the body keeps the support it rests
on while it carries the centre of mass, else rolls onto the carrying support nearest its
previous pitch, else (it tips) takes the lowest centre of mass; a periodic turn is run twice
and the second pass kept. The hull is found differently: an edge is a pair of feet with
every other foot above the line through them (a collinear foot only between them), where
the kernel runs a monotone chain; the tests hold the two to each other.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .._types import Array
from ..errors import ModelError
from .model import Walker
from .quasistatic import MAX_TILT, _feet_and_com, symmetric_twins

__all__ = ["RestPose", "rest_turn"]


@dataclass(frozen=True, eq=False)
class RestPose:
    """A machine at rest on level ground (z = 0) at shaft angles ``theta`` (N,):

    height : (N,) body-frame origin above the ground (m); pitch, roll : (N,) rad (as in
    :class:`.quasistatic.QuasiStatic`); feet_dx : (N, K) world x of the feet's contact points
    from the body origin (m); contact : (N, K) the feet that carry the body."""

    theta: Array
    height: Array
    pitch: Array
    roll: Array
    feet_dx: Array
    contact: NDArray[np.bool_]

    @property
    def feet_in_contact(self) -> NDArray[np.int64]:
        """(N,) the number of feet carrying the body."""
        return self.contact.sum(axis=-1)


def _edges(x: Array, z: Array) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """The lower convex hull's edges (a, b) of the points (x, z) (K,), left to right: every
    other point lies above the line from a to b, or on it between them."""
    order = np.argsort(x, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    pa, pb = np.triu_indices(order.size, 1)  # positions in x order, pa < pb
    a, b = order[pa], order[pb]
    cross = (x[b] - x[a])[:, None] * (z[None, :] - z[a][:, None]) - (z[b] - z[a])[:, None] * (x[None, :] - x[a][:, None])
    between = (rank[None, :] > pa[:, None]) & (rank[None, :] < pb[:, None])
    others = np.ones(cross.shape, bool)
    others[np.arange(a.size), a] = others[np.arange(a.size), b] = False
    hull = np.all(~others | (cross > 0) | ((cross == 0) & between), axis=1)
    return a[hull], b[hull]


def _sagittal(Fx: Array, Fz: Array, cx: Array, cz: Array, periodic: bool) -> tuple[Array, Array]:
    """Pitch (N,) and height (N,) of the body resting on the feet (Fx, Fz)
    (N, K) of one of each twin, centre of mass (cx, cz) (N,), on level ground z = 0."""
    N = Fx.shape[0]
    phi, h = np.full(N, np.nan), np.full(N, np.nan)
    cos_max = np.cos(MAX_TILT)
    prev = (-1, -1)
    ca, sa = 1.0, 0.0  # cos and sin of the previous pitch (level at the start)
    for _ in range(2 if periodic else 1):
        for n in range(N):
            a, b = _edges(Fx[n], Fz[n])
            dx, dz = Fx[n, b] - Fx[n, a], Fz[n, b] - Fz[n, a]
            L = np.sqrt(dx * dx + dz * dz)
            ok = (L >= 1e-15) & (dx >= cos_max * L)
            if not ok.any():
                phi[n], h[n] = np.nan, np.nan
                continue
            a, b, dx, dz, L = a[ok], b[ok], dx[ok], dz[ok], L[ok]
            ex, ez = dx / L, dz / L
            rx, rz = cx[n] - Fx[n, a], cz[n] - Fz[n, a]
            u = (rx * dx + rz * dz) / (L * L)
            carry = (u >= -1e-12) & (u <= 1.0 + 1e-12)
            same = carry & (a == prev[0]) & (b == prev[1])
            if same.any():
                i = int(np.argmax(same))
            elif carry.any():
                i = int(np.argmax(np.where(carry, ex * ca + ez * sa, -np.inf)))
            else:
                i = int(np.argmin(-ez * rx + ex * rz))  # the lowest centre of mass: it tips
            phi[n] = np.arctan2(ez[i], ex[i])
            h[n] = -(-ez[i] * Fx[n, a[i]] + ex[i] * Fz[n, a[i]])
            prev, ca, sa = (int(a[i]), int(b[i])), float(ex[i]), float(ez[i])
    return phi, h


def rest_turn(walker: Walker, samples: int = 72, *, contact_tol: float | None = None) -> RestPose:
    """``walker`` at rest on level ground at ``samples`` shaft angles over a turn (from 0).

    A foot within ``contact_tol`` of the ground carries the body (default 1e-4 of the leg
    size, as in :func:`.quasistatic.quasi_static`, which this equals to rounding).

    >>> import leglab
    >>> r = rest_turn(leglab.load("strandbeest"))
    >>> int(r.feet_in_contact.min()) >= 4, abs(float(r.pitch.max())) < 0.1
    (True, True)
    """
    th = np.linspace(0.0, 2 * np.pi, int(samples), endpoint=False)
    if int(samples) != samples or samples < 2:
        raise ModelError(f"samples: expected a whole number >= 2, got {samples}")
    tol = 1e-4 * walker.leg_size if contact_tol is None else float(contact_tol)
    twins = symmetric_twins(walker)
    if twins is None:  # a pose in space: the compiled layer's three-feet supports
        from .quasistatic import quasi_static

        qs = quasi_static(walker, th, contact_tol=tol)
        return RestPose(th, qs.height, qs.pitch, qs.roll, qs.feet_dx, qs.contact)
    F, c, _ = _feet_and_com(walker, th, None, compiled=False)
    idx = np.asarray(twins)
    phi, h = _sagittal(F[:, idx, 0], F[:, idx, 2], c[:, 0], c[:, 2], periodic=True)
    if np.any(np.isnan(h)):
        bad = int(np.flatnonzero(np.isnan(h))[0])
        raise ModelError(f"{walker.name}: no resting pose within {np.degrees(MAX_TILT):.0f} deg of level at shaft angle "
                         f"{np.degrees(th[bad]):.1f} deg (the feet cannot carry the body)")
    s, co = np.sin(phi), np.cos(phi)
    dx = co[:, None] * F[..., 0] + s[:, None] * F[..., 2]  # R = Ry(pitch): the feet's world x from the body origin
    z = h[:, None] - s[:, None] * F[..., 0] + co[:, None] * F[..., 2]
    return RestPose(th, h, np.arcsin(np.clip(s, -1, 1)), np.zeros(th.size), dx, z <= tol)
