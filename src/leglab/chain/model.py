"""Frozen serial-chain model (struct of arrays): Denavit-Hartenberg or a general placement
per joint (the form a URDF takes)."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._types import Array
from ..errors import ModelError
from ..mobility import Topology
from ..spatial import check_transform, rpy_from_matrix

__all__ = ["Convention", "SerialChain", "serial_chain", "to_general", "joint_origins"]


class Convention(enum.StrEnum):
    """How a joint is placed: DH ``standard`` (Rz Tz Tx Rx), DH ``modified`` (Craig: Rx Tx
    Rz Tz) or ``general``: a fixed ``placement[i]`` (4x4) followed by the joint's motion
    about / along its local z axis, ``A_i = placement[i] Rz(q_i + offset[i])`` (or ``Tz``)."""

    STANDARD = "standard"
    MODIFIED = "modified"
    GENERAL = "general"


def _frozen(a: ArrayLike, shape: tuple[int, ...] | None = None) -> Array:
    arr = np.array(a, dtype=float)
    if shape is not None:
        arr = np.broadcast_to(arr, shape).copy()
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True, eq=False)
class SerialChain:
    """A serial chain of ``n`` revolute or prismatic joints.

    Per-joint parameters are ``(n,)`` arrays (the only source of truth). For joint ``i``
    the DH variables are ``theta_i = theta[i] + (q_i + offset[i] if revolute)`` and
    ``d_i = d[i] + (q_i + offset[i] if prismatic)``. In the modified convention ``a`` and
    ``alpha`` of joint ``i`` are Craig's ``a_{i-1}``, ``alpha_{i-1}``. In the general
    convention ``a, alpha, d, theta`` are zero and ``placement[i]`` is the fixed transform
    from link frame ``i - 1`` to joint ``i``'s frame; the joint turns about (slides along) that
    frame's z axis, and link frame ``i`` is the joint frame after the motion (as in modified DH,
    of which this is the generalisation).

    Attributes
    ----------
    prismatic : (n,) bool
    a, alpha, d, theta, offset : (n,)
    qlim : (n, 2), ``-inf``/``inf`` where a joint has no limit
    mass : (n,); com : (n, 3) in link frame i; inertia : (n, 3, 3) about the COM, frame-i axes
    armature, viscous, coulomb : (n,) joint-space terms (zero by default)
    gravity : (3,) gravitational acceleration in the base frame
    base : (4, 4) ``T_world_base``; tool : (4, 4) ``T_n_tool``
    placement : (n, 4, 4) in the general convention, else ``None``
    joint_names : n names; link_names : n + 1 names (the base first); tool_name : the tool frame's
    """

    name: str
    convention: Convention
    prismatic: NDArray[np.bool_]
    a: Array
    alpha: Array
    d: Array
    theta: Array
    offset: Array
    qlim: Array
    mass: Array
    com: Array
    inertia: Array
    armature: Array
    viscous: Array
    coulomb: Array
    gravity: Array
    base: Array
    tool: Array
    source: str = field(default="")
    placement: Array | None = None
    joint_names: tuple[str, ...] = ()
    link_names: tuple[str, ...] = ()
    tool_name: str = "tool"

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.prismatic.shape[0])

    @property
    def kernel_geometry(self) -> tuple[Any, ...]:
        """``(conv, prismatic, a, [cos alpha; sin alpha] (2, n), d, theta, offset, base, placement)``
        as the compiled kernels take them (conv: 0 standard, 1 modified, 2 general)."""
        got = self.__dict__.get("_kernel_geometry")
        if got is None:  # derived once from the frozen arrays (not a cache later results depend on)
            conv = {Convention.STANDARD: 0, Convention.MODIFIED: 1, Convention.GENERAL: 2}[self.convention]
            place = self.placement if self.placement is not None else np.zeros((0, 4, 4))
            cs_alpha = np.ascontiguousarray(np.stack([np.cos(self.alpha), np.sin(self.alpha)]))
            got = (conv, self.prismatic, self.a, cs_alpha, self.d, self.theta, self.offset, self.base,
                   np.ascontiguousarray(place))
            object.__setattr__(self, "_kernel_geometry", got)
        return got

    @property
    def is_dh(self) -> bool:
        """True for a DH chain (standard or modified), False for general placements."""
        return self.convention is not Convention.GENERAL

    @property
    def has_limits(self) -> bool:
        return bool(np.isfinite(self.qlim).any())

    @property
    def has_inertia(self) -> bool:
        return bool(self.mass.any() or self.inertia.any() or self.armature.any())

    def topology(self) -> Topology:
        """n joints and n moving links plus the frame, one freedom each, in space."""
        return Topology(links=self.n + 1, joint_freedoms=(1,) * self.n, space="spatial")

    def __repr__(self) -> str:
        kinds = "".join("P" if p else "R" for p in self.prismatic)
        form = f"{self.convention.value} DH" if self.is_dh else "general placement"
        return f"SerialChain({self.name!r}, {form}, {kinds})"


MAX_LENGTH = 1e4  # m: no mechanism is larger; a bigger number is a unit mistake (and overflows products)


def _names(x: object, n: int, key: str, default: list[str]) -> tuple[str, ...]:
    if x is None:
        return tuple(default)
    names = tuple(str(v) for v in x) if isinstance(x, (list, tuple)) else None
    if names is None or len(names) != n:
        raise ModelError(f"{key}: expected {n} names, got {x!r}"[:300])
    if any(not v.strip() for v in names):
        raise ModelError(f"{key}: names must not be empty")
    if len(set(names)) != n:
        dup = sorted({v for v in names if names.count(v) > 1})
        raise ModelError(f"{key}: names must be unique, {dup} repeat"[:300])
    return names


def _placements(placement: ArrayLike) -> Array:
    """General joint placements ``(n, 4, 4)``, checked and frozen."""
    place = check_transform(placement, "placement")
    if place.ndim != 3:
        raise ModelError(f"placement: expected shape (n, 4, 4), got {place.shape}")
    if np.any(np.abs(place[:, :3, 3]) > MAX_LENGTH):
        raise ModelError(f"placement: a length over {MAX_LENGTH:g} m is not a mechanism (check the units)")
    return _frozen(place)


def _limits(qlim: ArrayLike | None, n: int) -> Array:
    """Joint limits ``(n, 2)``: lower <= upper, each leaving the joint some value."""
    lim = np.tile([-np.inf, np.inf], (n, 1)) if qlim is None else np.asarray(qlim, float)
    if lim.shape != (n, 2):
        raise ModelError(f"qlim: expected shape ({n}, 2), got {lim.shape}")
    if np.any(np.isnan(lim)) or np.any(lim[:, 0] > lim[:, 1]):
        raise ModelError("qlim: each limit must be [lower, upper] with lower <= upper")
    if np.any(lim[:, 0] == np.inf) or np.any(lim[:, 1] == -np.inf):
        raise ModelError("qlim: a lower limit of +inf or an upper limit of -inf leaves the joint no value")
    return lim


def _com_and_inertia(com: ArrayLike | None, inertia: ArrayLike | None, n: int, a: Array,
                     d: ArrayLike | None) -> tuple[Array, Array]:
    """Centres of mass ``(n, 3)`` and inertias ``(n, 3, 3)`` (symmetric, positive semi-definite),
    with the chain's lengths under :data:`MAX_LENGTH`."""
    c = _frozen(np.zeros((n, 3)) if com is None else com)
    if c.shape != (n, 3):
        raise ModelError(f"com: expected shape ({n}, 3), got {c.shape}")
    if not np.all(np.isfinite(c)):
        raise ModelError("com: contains NaN or infinity")
    inertia_arr = _frozen(np.zeros((n, 3, 3)) if inertia is None else inertia)
    if inertia_arr.shape != (n, 3, 3):
        raise ModelError(f"inertia: expected shape ({n}, 3, 3), got {inertia_arr.shape}")
    if not np.all(np.isfinite(inertia_arr)):
        raise ModelError("inertia: contains NaN or infinity")
    lengths = np.concatenate([a, np.asarray(d if d is not None else 0.0, float).ravel(), c.ravel()])
    if np.any(np.abs(lengths) > MAX_LENGTH):
        raise ModelError(f"a, d, com: a length over {MAX_LENGTH:g} m is not a mechanism (check the units)")
    for i, inertia_i in enumerate(inertia_arr):
        if not np.allclose(inertia_i, inertia_i.T, atol=1e-12):
            raise ModelError(f"inertia of joint {i}: must be symmetric")
        if np.linalg.eigvalsh(inertia_i).min() < -1e-12:
            raise ModelError(f"inertia of joint {i}: must be positive semi-definite")
    return c, inertia_arr


def serial_chain(
    *,
    a: ArrayLike | None = None,
    alpha: ArrayLike | None = None,
    d: ArrayLike | None = None,
    theta: ArrayLike | None = None,
    offset: ArrayLike | None = None,
    prismatic: ArrayLike | None = None,
    qlim: ArrayLike | None = None,
    mass: ArrayLike | None = None,
    com: ArrayLike | None = None,
    inertia: ArrayLike | None = None,
    armature: ArrayLike | None = None,
    viscous: ArrayLike | None = None,
    coulomb: ArrayLike | None = None,
    gravity: ArrayLike = (0.0, 0.0, -9.81),
    base: ArrayLike | None = None,
    tool: ArrayLike | None = None,
    convention: Convention | str = Convention.STANDARD,
    placement: ArrayLike | None = None,
    joint_names: list[str] | tuple[str, ...] | None = None,
    link_names: list[str] | tuple[str, ...] | None = None,
    tool_name: str = "tool",
    name: str = "chain",
    source: str = "",
) -> SerialChain:
    """Build a validated :class:`SerialChain` from per-joint arrays (SI units, radians).

    Give the DH parameters ``a`` (and ``alpha, d, theta``), or ``placement``: ``(n, 4, 4)``
    fixed transforms, joint ``i`` then turning about (sliding along) the local z axis of
    ``placement[i]`` (the general convention, which a URDF chain becomes).

    >>> arm = serial_chain(a=[1.0, 1.0])     # planar 2R arm with unit links
    >>> arm
    SerialChain('chain', standard DH, RR)
    >>> import numpy as np
    >>> shift = np.eye(4); shift[0, 3] = 1.0
    >>> serial_chain(placement=[np.eye(4), shift])
    SerialChain('chain', general placement, RR)
    """
    place: Array | None = None
    if placement is not None:
        if a is not None or alpha is not None or d is not None or theta is not None:
            raise ModelError("placement: give either DH parameters (a, alpha, d, theta) or placements, not both")
        place = _placements(placement)
        convention = Convention.GENERAL
        a = np.zeros(place.shape[0])
    elif Convention(convention) is Convention.GENERAL:
        raise ModelError("convention: a general chain needs its joint placements (placement=...)")
    if a is None:
        raise ModelError("a: expected one value per joint (or placement=...)")
    a_arr = np.atleast_1d(np.asarray(a, dtype=float))
    if a_arr.ndim != 1 or a_arr.size == 0:
        raise ModelError("a: expected one value per joint")
    if not np.all(np.isfinite(a_arr)):
        raise ModelError("a: contains NaN or infinity")
    n = a_arr.size

    def vec(x: ArrayLike | None, key: str, default: float = 0.0) -> Array:
        if x is None:
            return _frozen(default, (n,))
        arr = np.asarray(x, dtype=float)
        if arr.shape not in ((), (n,)):
            raise ModelError(f"{key}: expected {n} values, got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ModelError(f"{key}: contains NaN or infinity")
        return _frozen(arr, (n,))

    pris = np.zeros(n, bool) if prismatic is None else np.asarray(prismatic, bool)
    if pris.shape != (n,):
        raise ModelError(f"prismatic: expected {n} flags, got shape {pris.shape}")
    pris = pris.copy()
    pris.flags.writeable = False
    lim = _limits(qlim, n)
    m = vec(mass, "mass")
    if np.any(m < 0):
        raise ModelError("mass: must be non-negative")
    c, inertia_arr = _com_and_inertia(com, inertia, n, a_arr, d)
    g = np.asarray(gravity, float)
    if g.shape != (3,) or not np.all(np.isfinite(g)):
        raise ModelError("gravity: expected three finite numbers")
    return SerialChain(
        name=name,
        convention=Convention(convention),
        prismatic=pris,
        a=_frozen(a_arr),
        alpha=vec(alpha, "alpha"),
        d=vec(d, "d"),
        theta=vec(theta, "theta"),
        offset=vec(offset, "offset"),
        qlim=_frozen(lim),
        mass=m,
        com=c,
        inertia=inertia_arr,
        armature=vec(armature, "armature"),
        viscous=vec(viscous, "viscous"),
        coulomb=vec(coulomb, "coulomb"),
        gravity=_frozen(g),
        base=_frozen(np.eye(4) if base is None else check_transform(base, "base")),
        tool=_frozen(np.eye(4) if tool is None else check_transform(tool, "tool")),
        source=source,
        placement=place,
        joint_names=_names(joint_names, n, "joint_names", [f"joint{i + 1}" for i in range(n)]),
        link_names=_names(link_names, n + 1, "link_names", ["base"] + [f"link{i + 1}" for i in range(n)]),
        tool_name=str(tool_name) or "tool",
    )


def _motion(prismatic: bool, x: float) -> Array:
    """The joint motion at value ``x``: ``Rz(x)`` (revolute) or ``Tz(x)`` (prismatic)."""
    T = np.eye(4)
    if prismatic:
        T[2, 3] = x
    else:
        c, s = np.cos(x), np.sin(x)
        T[:2, :2] = [[c, -s], [s, c]]
    return T


def _dh_at_zero(model: SerialChain) -> Array:
    """DH link transforms ``A_i`` at ``q = 0`` (offsets included), ``(n, 4, 4)``."""
    out = np.empty((model.n, 4, 4))
    for i in range(model.n):
        p = bool(model.prismatic[i])
        th = model.theta[i] + (0.0 if p else model.offset[i])
        di = model.d[i] + (model.offset[i] if p else 0.0)
        ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(model.alpha[i]), np.sin(model.alpha[i])
        a = model.a[i]
        if model.convention is Convention.STANDARD:
            out[i] = [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, di], [0, 0, 0, 1]]
        else:
            out[i] = [[ct, -st, 0, a], [st * ca, ct * ca, -sa, -di * sa], [st * sa, ct * sa, ca, di * ca], [0, 0, 0, 1]]
    return out


def to_general(model: SerialChain) -> SerialChain:
    """The same chain in the general convention, with every offset folded into the placements.

    Forward kinematics, Jacobians and dynamics are unchanged. Modified DH keeps its link
    frames (``placement[i]`` is the DH transform at ``q = 0``). Standard DH moves each joint
    *before* its fixed part (``A_i = Rz(q_i) B_i``), so link frame ``i`` of the result is the
    DH frame ``i - 1`` turned by ``q_i`` (where the joint sits), ``B_i`` becomes the next
    placement and the last one joins the tool; the centres of mass and inertias are
    re-expressed in the new link frames.
    """
    n = model.n
    com, inertia = model.com.copy(), model.inertia.copy()
    tool = model.tool
    if model.convention is Convention.GENERAL:
        assert model.placement is not None
        place = np.array([model.placement[i] @ _motion(bool(model.prismatic[i]), model.offset[i]) for i in range(n)])
    elif model.convention is Convention.MODIFIED:
        place = _dh_at_zero(model)
    else:
        B = _dh_at_zero(model)
        place = np.concatenate([np.eye(4)[None], B[:-1]])
        tool = B[-1] @ model.tool
        com = np.einsum("nij,nj->ni", B[:, :3, :3], model.com) + B[:, :3, 3]
        inertia = np.einsum("nij,njk,nlk->nil", B[:, :3, :3], model.inertia, B[:, :3, :3])
        inertia = 0.5 * (inertia + np.swapaxes(inertia, -1, -2))
    return serial_chain(
        placement=place, prismatic=model.prismatic, qlim=model.qlim, mass=model.mass, com=com, inertia=inertia,
        armature=model.armature, viscous=model.viscous, coulomb=model.coulomb, gravity=model.gravity,
        base=model.base, tool=tool, joint_names=model.joint_names or None, link_names=model.link_names or None,
        tool_name=model.tool_name, name=model.name, source=model.source,
    )


def joint_origins(model: SerialChain) -> tuple[Array, Array]:
    """Each joint's placement in the general form (:func:`to_general`) as URDF-style
    ``xyz`` (n, 3) in m and ``rpy`` (n, 3) in rad (``R = Rz(yaw) Ry(pitch) Rx(roll)``); the
    first includes the base transform. What ``show`` can print for a chain without DH numbers.

    >>> import numpy as np
    >>> xyz, rpy = joint_origins(serial_chain(a=[1.0, 1.0], alpha=[np.pi / 2, 0.0]))
    >>> xyz.round(12).tolist(), (rpy[1].round(12) + 0.0).tolist()
    ([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [1.570796326795, 0.0, 0.0])
    """
    g = to_general(model)
    assert g.placement is not None
    P = g.placement.copy()
    P[0] = g.base @ P[0]
    return P[:, :3, 3].copy(), rpy_from_matrix(P[:, :3, :3])
