"""Writing URDF for serial chains (the XML by ``lxml``, through :mod:`leglab._urdf`).

:func:`to_urdf` and :func:`write_urdf`: any leglab chain, DH or general, becomes one
URDF link per body and one joint per leglab joint. The chain is first written in the
general form (:func:`leglab.chain.to_general`), so every joint turns about (slides along)
the z axis of its origin; the base transform is folded into the first joint's origin (the
URDF's root frame is leglab's world frame); the tool is a last link on a ``fixed`` joint.
Links carry their mass, centre of mass and inertia about it (``<inertial>``); joints their
origin, axis, limits (a revolute joint without limits is ``continuous``; a prismatic one
without limits gets +-1e4 m, a revolute one with one limit 1e6 rad on the other side; both
read back as unlimited) and ``<dynamics damping
friction>`` from the viscous and Coulomb terms. URDF has no armature and no gravity: both
are left out (leglab reads gravity as -9.81 m/s^2 along the root's z).

Every link gets a simple ``<visual>`` so that a viewer (RViz, yourdfpy, MeshCat) shows the arm:
a cylinder from the link's frame to the next joint's origin (the base link: to the first
joint; the last moving link: to the tool), all of one radius, 1/30 of the chain's reach (the
sum of those segments; 1 cm for a chain without lengths); a link whose segment is shorter than
that radius (joints whose origins coincide, as at a spherical wrist) gets a sphere of the
radius, and the tool link a smaller marker sphere. No ``<collision>``: adjacent cylinders meet
at their joints, and a planner would read that as a self-collision. Visuals carry no physics:
the reader ignores them.

The reader is :func:`leglab.io.urdf.from_urdf` (readers live in :mod:`leglab.io`);
``leglab.export.urdf.from_urdf`` and ``load_urdf`` still work for one release, with a
:class:`DeprecationWarning`.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from .._types import Array
from .._urdf import NO_LIMIT_RAD, etree, numbers_text, origin_attrib
from ..chain.model import MAX_LENGTH, SerialChain, to_general
from ..errors import ModelError
from ..safefile import atomic_write, check_file_target

__all__ = ["to_urdf", "write_urdf"]


def to_urdf(model: SerialChain, *, name: str | None = None) -> str:
    """The URDF text of a serial chain (see the module notes).

    >>> import leglab
    >>> text = to_urdf(leglab.load("puma560"))
    >>> text.count("<joint "), text.count("<link ")
    (7, 8)
    """
    et = etree()
    g = to_general(model)
    assert g.placement is not None
    n = g.n
    links = list(g.link_names)
    joints = list(g.joint_names)
    tool_link = g.tool_name
    tool_joint = f"{tool_link}_fixed"
    taken = set(links) | set(joints)
    # the tool is the last link itself (a chain read from a URDF up to its last moving link):
    # that link's URDF frame is the tool frame, so the last joint is written in it (its origin
    # carries the tool's rotation, its axis is the frame's z seen from there) and no tool link is added
    tool_is_last = tool_link == links[n] and bool(np.all(g.tool[:3, 3] == 0.0))
    if tool_link in links and not tool_is_last:
        raise ModelError(f"{g.name}: the tool name {tool_link!r} is also a link name; rename one")
    while tool_joint in taken:
        tool_joint += "_"
    origins = [g.base @ g.placement[0], *g.placement[1:]]
    visuals = _visuals(g, origins, tool_is_last)
    robot = et.Element("robot", name=name or model.name)
    for mat, rgba in (_LINK_COLOUR, _TOOL_COLOUR):
        et.SubElement(et.SubElement(robot, "material", name=mat), "color", rgba=numbers_text(rgba))
    _link(et, robot, links[0], None, visuals[0])
    for i in range(n):
        R = g.tool[:3, :3] if tool_is_last and i == n - 1 else np.eye(3)  # the link's frame in leglab's
        com = np.eye(4)
        com[:3, 3] = _clean(R.T @ g.com[i])
        _link(et, robot, links[i + 1], (com, float(g.mass[i]), _clean(R.T @ g.inertia[i] @ R)), visuals[i + 1])
        origin = origins[i]
        if tool_is_last and i == n - 1:
            origin = origin @ g.tool
        lo, hi = (float(v) for v in g.qlim[i])
        if g.prismatic[i]:
            kind = "prismatic"
            lo, hi = max(lo, -MAX_LENGTH), min(hi, MAX_LENGTH)
        else:
            kind = "revolute" if np.isfinite(lo) or np.isfinite(hi) else "continuous"
            lo, hi = max(lo, -NO_LIMIT_RAD), min(hi, NO_LIMIT_RAD)  # one side unlimited
        j = _joint(et, robot, joints[i], kind, links[i], links[i + 1], _placement(origin))
        et.SubElement(j, "axis", xyz=numbers_text(R.T @ np.array([0.0, 0.0, 1.0])))
        if kind != "continuous":
            et.SubElement(j, "limit", effort="0.0", velocity="0.0", lower=numbers_text(lo), upper=numbers_text(hi))
        if g.viscous[i] or g.coulomb[i]:
            et.SubElement(j, "dynamics", damping=numbers_text(g.viscous[i]), friction=numbers_text(g.coulomb[i]))
    if not tool_is_last:
        _link(et, robot, tool_link, None, visuals[n + 1])
        _joint(et, robot, tool_joint, "fixed", links[n], tool_link, _placement(g.tool))
    et.indent(robot, space="  ")
    text = str(et.tostring(robot, xml_declaration=True, pretty_print=True, encoding="utf-8").decode())
    _read_back(model, g, text)
    return text


_LINK_COLOUR = ("leglab_link", (0.55, 0.6, 0.68, 1.0))  # name, RGBA of the links' visuals
_TOOL_COLOUR = ("leglab_tool", (0.9, 0.45, 0.1, 1.0))  # the tool marker's

_Visual = tuple[Array | None, str, dict[str, str], str]  # origin (4, 4) or None, shape, its attributes, material


def _link(et: Any, robot: Any, name: str, inertial: tuple[Array, float, Array] | None, visual: _Visual) -> None:
    """A ``<link>`` with its ``<inertial>`` (origin (4, 4), mass, inertia (3, 3) about the COM)
    and its ``<visual>``."""
    link = et.SubElement(robot, "link", name=name)
    if inertial is not None:
        origin, mass, I = inertial
        el = et.SubElement(link, "inertial")
        et.SubElement(el, "origin", **origin_attrib(origin))
        et.SubElement(el, "mass", value=numbers_text(mass))
        et.SubElement(el, "inertia", **{k: numbers_text(I[a, b]) for k, (a, b) in
                                        (("ixx", (0, 0)), ("ixy", (0, 1)), ("ixz", (0, 2)), ("iyy", (1, 1)), ("iyz", (1, 2)),
                                         ("izz", (2, 2)))})
    at, shape, attrib, material = visual
    v = et.SubElement(link, "visual")
    if at is not None:
        et.SubElement(v, "origin", **origin_attrib(at))
    et.SubElement(et.SubElement(v, "geometry"), shape, **attrib)
    et.SubElement(v, "material", name=material)


def _joint(et: Any, robot: Any, name: str, kind: str, parent: str, child: str, origin: Array) -> Any:
    """A ``<joint>`` with its ``<origin>``, parent and child (its axis and limits added by the caller)."""
    j = et.SubElement(robot, "joint", name=name, type=kind)
    et.SubElement(j, "origin", **origin_attrib(origin))
    et.SubElement(j, "parent", link=parent)
    et.SubElement(j, "child", link=child)
    return j


def _visuals(g: SerialChain, origins: list[Array], tool_is_last: bool) -> list[_Visual]:
    """The links' visuals (see the module notes): one per link of the general chain ``g``, the
    base first, then the tool link's marker; ``origins``: the joints' origins (4, 4) in their
    parent links' frames. (The last link's frame is turned by the tool's rotation when the tool
    is that link, but then its segment has no length: a sphere, whatever its axes.)"""
    ends = [o[:3, 3] for o in origins] + [np.zeros(3) if tool_is_last else g.tool[:3, 3]]
    radius = _visual_radius(ends)
    marker: _Visual = (None, "sphere", {"radius": numbers_text(0.6 * radius)}, _TOOL_COLOUR[0])
    return [_link_visual(e, radius) for e in ends] + [marker]


def _visual_radius(ends: list[Array]) -> float:
    """The links' drawing radius (m): 1/30 of the chain's reach, the sum of the segment
    lengths ``|ends[k]|`` (each (3,)); 1 cm when they are all zero."""
    reach = float(sum(np.linalg.norm(e) for e in ends))
    return float(f"{reach / 30.0:.3g}") if reach > 0 else 0.01  # three digits: a readable file


def _link_visual(end: Array, radius: float) -> _Visual:
    """A link's visual in its own frame: a cylinder of ``radius`` from the frame's origin to
    ``end`` (3,), or a sphere of ``radius`` at the origin when ``end`` is nearer than ``radius``."""
    length = float(np.linalg.norm(end))
    if length < radius:
        return None, "sphere", {"radius": numbers_text(radius)}, _LINK_COLOUR[0]
    origin = np.eye(4)
    origin[:3, :3] = _z_onto(np.asarray(end, float) / length)
    origin[:3, 3] = _clean(0.5 * np.asarray(end, float))
    return origin, "cylinder", {"radius": numbers_text(radius), "length": numbers_text(length)}, _LINK_COLOUR[0]


def _z_onto(d: Array) -> Array:
    """A rotation (3, 3) taking the z axis onto the unit vector ``d`` (3,) (the shortest turn;
    half a turn about x for ``d = -z``)."""
    c = float(d[2])
    if c < -1.0 + 1e-12:
        return np.diag([1.0, -1.0, -1.0])
    v = np.array([-d[1], d[0], 0.0])  # z x d
    K = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return _clean(np.eye(3) + K + K @ K / (1.0 + c))


def _read_back(model: SerialChain, g: SerialChain, text: str) -> None:
    """The written text read by leglab's own reader must be the same chain: the same joints,
    limits and names, and the same tool pose and mass matrix at a few configurations (to 1e-12
    of their scale), or nothing is reported written."""
    from ..chain.dynamics import mass_matrix_numpy as mass_matrix  # four poses: NumPy, not numba's start-up
    from ..chain.kinematics import forward_kinematics_numpy as forward_kinematics
    from ..io.urdf import from_urdf

    back = from_urdf(text)
    same = (back.n == model.n and tuple(back.joint_names) == tuple(g.joint_names)
            and bool(np.all(back.prismatic == model.prismatic))
            and np.array_equal(np.clip(back.qlim, -1e300, 1e300), np.clip(model.qlim, -1e300, 1e300)))
    if same:
        lo, hi = np.clip(model.qlim[:, 0], -1.0, 1.0), np.clip(model.qlim[:, 1], -1.0, 1.0)
        q = lo + (hi - lo) * np.array([[0.5], [0.1], [0.9], [0.37]])  # inside every range
        T0, T1 = forward_kinematics(model, q), forward_kinematics(back, q)
        M0, M1 = mass_matrix(model, q), mass_matrix(back, q)
        scale_T = max(1.0, float(np.abs(T0).max()))
        scale_M = max(1e-300, float(np.abs(M0).max()))
        same = bool(np.abs(T1 - T0).max() <= 1e-12 * scale_T and np.abs(M1 - M0).max() <= 1e-12 * scale_M)
    if not same:
        raise ModelError(f"{model.name}: the URDF written does not read back as the same chain; not written")


def _placement(T: Array) -> Array:
    """A joint's origin for the file: its translation cleaned; its rotation as it is (a
    rotation's small entries carry meaning near gimbal lock, where rpy is read from them)."""
    out = np.array(T, float)
    out[:3, 3] = _clean(out[:3, 3])
    return out


def _clean(x: Any) -> Array:
    """Round-off (below 1e-15 of the largest entry) to zero, for a readable file."""
    a = np.array(x, float)
    a[np.abs(a) < 1e-15 * max(1.0, float(np.abs(a).max()))] = 0.0
    return a


def write_urdf(model: SerialChain, path: str | os.PathLike[str], *, name: str | None = None) -> Path:
    """Write :func:`to_urdf` to ``path`` (atomically, never over a folder); returns the path."""
    target = check_file_target(path)
    return atomic_write(target, to_urdf(model, name=name))


_MOVED = ("from_urdf", "load_urdf")


def __getattr__(name: str) -> Any:
    """The reader's old home: ``from_urdf`` and ``load_urdf`` now live in :mod:`leglab.io.urdf`."""
    if name in _MOVED:
        warnings.warn(f"leglab.export.urdf.{name} is deprecated; use leglab.io.urdf.{name}", DeprecationWarning,
                      stacklevel=2)
        from ..io import urdf

        return getattr(urdf, name)
    raise AttributeError(f"module 'leglab.export.urdf' has no attribute {name!r}")
