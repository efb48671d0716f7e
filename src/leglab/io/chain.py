"""Serial-chain files (``kind: serial``): joints in DH form or placed by an ``origin``
(``{xyz, rpy}``, as a URDF joint, turning about / sliding along the origin's z axis),
converted to SI."""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from pydantic import Field, field_validator

from ..chain.model import SerialChain, serial_chain
from ..errors import ModelError
from ..spatial import rotation_rpy
from ._schema import _ANGLE, _LENGTH, Matrix4, Vec3, _inertia_matrix, _ModelSpec, _Strict


class OriginSpec(_Strict):
    """A joint's placement in the previous link's frame: ``xyz`` (length unit), ``rpy``
    (angle unit; ``R = Rz(yaw) Ry(pitch) Rx(roll)``, as in URDF)."""

    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)


class JointSpec(_Strict):
    type: Literal["revolute", "prismatic"]
    name: str | None = None
    link: str | None = None  # the name of the link the joint moves
    origin: OriginSpec | None = None
    a: float = 0.0
    alpha: float = 0.0
    d: float = 0.0
    theta: float = 0.0
    offset: float = 0.0
    limits: tuple[float, float] | None = None
    mass: float = Field(default=0.0, ge=0.0)
    com: Vec3 = (0.0, 0.0, 0.0)
    inertia: tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]] | tuple[
        float, float, float, float, float, float
    ] | None = None
    armature: float = Field(default=0.0, ge=0.0)
    viscous: float = Field(default=0.0, ge=0.0)
    coulomb: float = Field(default=0.0, ge=0.0)

    @field_validator("limits")
    @classmethod
    def _ordered(cls, v: tuple[float, float] | None) -> tuple[float, float] | None:
        if v is not None and v[0] > v[1]:
            raise ValueError(f"expected [lower, upper] with lower <= upper, got {list(v)}")
        return v

    @field_validator("inertia")
    @classmethod
    def _psd(cls, v: Any) -> Any:
        if v is None:
            return v
        I = _inertia_matrix(v)
        if not np.allclose(I, I.T, atol=1e-12):
            raise ValueError("expected a symmetric 3x3 matrix")
        if np.linalg.eigvalsh(I).min() < -1e-12:
            raise ValueError("expected a positive semi-definite inertia (an eigenvalue is negative)")
        return v


class SerialSpec(_ModelSpec):
    kind: Literal["serial"]
    convention: Literal["standard", "modified", "general"] | None = None
    base_link: str | None = None
    tool_link: str | None = None
    gravity: Vec3 = (0.0, 0.0, -9.81)
    base: Matrix4 | None = None
    tool: Matrix4 | None = None
    joints: list[JointSpec] = Field(min_length=1)


def _matrix(m: Matrix4 | None, key: str, length: float) -> np.ndarray | None:
    if m is None:
        return None
    a = np.asarray(m, dtype=float)
    if a.shape != (4, 4):
        raise ModelError(f"{key}: expected a 4x4 matrix, got shape {a.shape}")
    a = a.copy()
    a[:3, 3] *= length
    return a


def _placements(spec: SerialSpec, L: float, A: float) -> np.ndarray | None:
    """The joints' placements when the file places them by ``origin`` (general convention)."""
    js = spec.joints
    placed = [i for i, j in enumerate(js) if j.origin is not None]
    if not placed and spec.convention != "general":
        return None
    if spec.convention in ("standard", "modified"):
        raise ModelError(f"joints[{placed[0]}].origin: a joint placed by an origin needs convention: general "
                         f"(the file says {spec.convention})")
    out = np.tile(np.eye(4), (len(js), 1, 1))
    for i, j in enumerate(js):
        dh = [k for k in ("a", "alpha", "d", "theta") if getattr(j, k) != 0.0]
        if dh:
            raise ModelError(f"joints[{i}]: {', '.join(dh)} are DH parameters; a joint placed by an origin "
                             "takes none (put the offset in origin)")
        if j.origin is not None:
            out[i, :3, :3] = rotation_rpy(*(x * A for x in j.origin.rpy))
            out[i, :3, 3] = np.asarray(j.origin.xyz) * L
    return out


def _build_serial(spec: SerialSpec, source: str) -> SerialChain:
    L = _LENGTH[spec.units.length]
    A = _ANGLE[spec.units.angle]
    js = spec.joints
    place = _placements(spec, L, A)
    names: dict[str, Any] = {}
    if any(j.name is not None for j in js):
        names["joint_names"] = [j.name or f"joint{i + 1}" for i, j in enumerate(js)]
    if spec.base_link is not None or any(j.link is not None for j in js):
        names["link_names"] = [spec.base_link or "base"] + [j.link or f"link{i + 1}" for i, j in enumerate(js)]
    if spec.tool_link is not None:
        names["tool_name"] = spec.tool_link
    dh: dict[str, Any] = dict(
        convention=spec.convention or "standard",
        a=[j.a * L for j in js],
        alpha=[j.alpha * A for j in js],
        d=[j.d * L for j in js],
        theta=[j.theta * A for j in js],
    ) if place is None else dict(placement=place)
    pris = np.array([j.type == "prismatic" for j in js])
    lim = np.array(
        [
            [-np.inf, np.inf]
            if j.limits is None
            else [x * (L if j.type == "prismatic" else A) for x in j.limits]
            for j in js
        ]
    )
    inertia = np.array(
        [np.zeros((3, 3)) if j.inertia is None else _inertia_matrix(j.inertia) * L**2 for j in js]
    )
    return serial_chain(
        name=spec.name,
        prismatic=pris,
        **dh,
        **names,
        offset=[j.offset * (L if j.type == "prismatic" else A) for j in js],
        qlim=lim,
        mass=[j.mass for j in js],
        com=[np.asarray(j.com) * L for j in js],
        inertia=inertia,
        armature=[j.armature for j in js],
        viscous=[j.viscous for j in js],
        coulomb=[j.coulomb for j in js],
        gravity=np.asarray(spec.gravity),  # always m/s^2, whatever the length unit
        base=_matrix(spec.base, "base", L),
        tool=_matrix(spec.tool, "tool", L),
        source=source,
    )
