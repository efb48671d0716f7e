"""URDF in and out for serial chains (on ``yourdfpy``).

Export (:func:`to_urdf`, :func:`write_urdf`): any leglab chain, DH or general, becomes one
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

Import (:func:`from_urdf`, :func:`load_urdf`): the chain of joints from a root link down to a
tip link. Fixed joints on the way fold into the next joint's placement (and, after the last
moving joint, into the tool); each joint's axis is turned onto the local z of its placement
(``placement = T_origin R_axis``, the child link's frame being ``R_axis^T`` off leglab's
link frame), and the inertias of the links it carries, with everything attached to them by
fixed joints (as Pinocchio lumps them), are summed about their common centre of mass in
that frame. Links below a moving joint that is not on the chain are left out. Refused, in
one line: malformed XML (or XML declaring a DOCTYPE or entities), a joint naming an undefined link, a closed loop (a link with two
parents), a root or tip that does not exist or a tip that is not below the root (on another
branch), several equally long chains when no tip is named, a joint type a chain cannot hold
(floating, planar) or a mimic joint on the chain.
"""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._extras import missing
from ..chain.model import MAX_LENGTH, SerialChain, serial_chain, to_general
from ..errors import ModelError
from ..safefile import atomic_write, check_file_target

__all__ = ["to_urdf", "write_urdf", "from_urdf", "load_urdf"]

Array = NDArray[np.float64]

_MOVING = ("revolute", "continuous", "prismatic")
_NO_LIMIT_RAD = 1e6  # a revolute bound no motion reaches: written for a one-sided limit, read back as none


def _yourdfpy() -> Any:
    try:
        import lxml  # noqa: F401  (yourdfpy's XML library, which the reader uses too)
        import yourdfpy
    except ImportError as exc:
        raise missing("urdf", "URDF files", exc) from None
    return yourdfpy


def to_urdf(model: SerialChain, *, name: str | None = None) -> str:
    """The URDF text of a serial chain (see the module notes).

    >>> import leglab
    >>> text = to_urdf(leglab.load("puma560"))
    >>> text.count("<joint "), text.count("<link ")
    (7, 8)
    """
    y = _yourdfpy()
    g = to_general(model)
    assert g.placement is not None
    n = g.n
    links = list(g.link_names)
    joints = list(g.joint_names)
    tool_link = g.tool_name
    tool_joint = f"{tool_link}_fixed"
    taken = set(links) | set(joints)
    if tool_link in links:
        raise ModelError(f"{g.name}: the tool name {tool_link!r} is also a link name; rename one")
    while tool_joint in taken:
        tool_joint += "_"
    out_links = [y.Link(name=links[0])]
    out_joints = []
    for i in range(n):
        I = _clean(g.inertia[i])
        com = np.eye(4)
        com[:3, 3] = _clean(g.com[i])
        inertial = y.Inertial(origin=com, mass=float(g.mass[i]), inertia=I)
        out_links.append(y.Link(name=links[i + 1], inertial=inertial))
        origin = g.base @ g.placement[i] if i == 0 else g.placement[i]
        lo, hi = (float(v) for v in g.qlim[i])
        if g.prismatic[i]:
            kind = "prismatic"
            lo, hi = max(lo, -MAX_LENGTH), min(hi, MAX_LENGTH)
        else:
            kind = "revolute" if np.isfinite(lo) or np.isfinite(hi) else "continuous"
            lo, hi = max(lo, -_NO_LIMIT_RAD), min(hi, _NO_LIMIT_RAD)  # one side unlimited
        limit = y.Limit(effort=0.0, velocity=0.0, lower=lo, upper=hi) if kind != "continuous" else None
        dyn = None
        if g.viscous[i] or g.coulomb[i]:
            dyn = y.Dynamics(damping=float(g.viscous[i]), friction=float(g.coulomb[i]))
        out_joints.append(y.Joint(name=joints[i], type=kind, parent=links[i], child=links[i + 1],
                                  origin=_clean(origin), axis=np.array([0.0, 0.0, 1.0]),
                                  limit=limit, dynamics=dyn))
    out_links.append(y.Link(name=tool_link))
    out_joints.append(y.Joint(name=tool_joint, type="fixed", parent=links[n], child=tool_link,
                              origin=_clean(g.tool)))
    robot = y.Robot(name=name or model.name, links=out_links, joints=out_joints)
    urdf = y.URDF(robot=robot, build_scene_graph=False, load_meshes=False)
    from lxml import etree  # yourdfpy's own XML library

    return str(etree.tostring(urdf.write_xml(), xml_declaration=True, pretty_print=True, encoding="utf-8").decode())


def _clean(x: Any) -> Array:
    """Round-off (below 1e-15 of the largest entry) to zero, for a readable file."""
    a = np.array(x, float)
    a[np.abs(a) < 1e-15 * max(1.0, float(np.abs(a).max()))] = 0.0
    return a


def write_urdf(model: SerialChain, path: str | os.PathLike[str], *, name: str | None = None) -> Path:
    """Write :func:`to_urdf` to ``path`` (atomically, never over a folder); returns the path."""
    target = check_file_target(path)
    return atomic_write(target, to_urdf(model, name=name))


def _axis_rotation(axis: Array) -> Array:
    """A rotation taking ``e_z`` onto the unit ``axis`` (algebraic, exact for axis-aligned axes)."""
    a = axis
    if a[2] > 1.0 - 1e-15:
        return np.eye(3)
    if a[2] < -1.0 + 1e-15:
        return np.diag([1.0, -1.0, -1.0])  # Rx(pi)
    v = np.array([-a[1], a[0], 0.0])  # e_z x a
    K = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + K + K @ K / (1.0 + a[2])


def _short(names: list[str], k: int = 8) -> str:
    s = ", ".join(names[:k])
    return s + (f", ... ({len(names)} in all)" if len(names) > k else "")


def _parse(source: str | os.PathLike[str]) -> tuple[Any, str]:
    y = _yourdfpy()
    text: str | None = None
    label = "urdf"
    if isinstance(source, str) and source.lstrip().startswith("<"):
        text = source
    else:
        p = Path(source)
        label = str(p)
        if not p.is_file():
            raise ModelError(f"{p}: no such URDF file")
        if p.stat().st_size > 50_000_000:
            raise ModelError(f"{p}: over 50 MB; not a URDF leglab reads")
        text = p.read_text(encoding="utf-8", errors="replace")
    from lxml import etree

    if "<!DOCTYPE" in text or "<!ENTITY" in text:  # no entity expansion, no external files
        raise ModelError(f"{label}: a URDF with a DOCTYPE or ENTITY declaration is not read")
    try:  # strict XML first (yourdfpy's reader forgives some breakage); no entities, no network
        etree.fromstring(text.encode("utf-8"), etree.XMLParser(resolve_entities=False, no_network=True))
    except etree.XMLSyntaxError as exc:
        msg = " ".join(str(exc).split())[:200]
        raise ModelError(f"{label}: not a readable URDF (malformed XML: {msg})") from None
    try:
        import logging

        log = logging.getLogger("yourdfpy")
        level = log.level
        log.setLevel(logging.CRITICAL)  # its own validation chatter; leglab checks what it needs
        try:
            u = y.URDF.load(io.BytesIO(text.encode("utf-8")), build_scene_graph=False, load_meshes=False,
                            build_collision_scene_graph=False, load_collision_meshes=False)
        finally:
            log.setLevel(level)
    except Exception as exc:  # lxml's XMLSyntaxError, yourdfpy's ValueError/AttributeError
        msg = " ".join(str(exc).split())[:200]
        raise ModelError(f"{label}: not a readable URDF ({type(exc).__name__}: {msg})") from None
    if u.robot is None:
        raise ModelError(f"{label}: not a readable URDF (no <robot> element)")
    return u.robot, label


def _inertial_in(link: Any, T: Array) -> tuple[float, Array, Array] | None:
    """(mass, COM, inertia about the COM) of a URDF link in the frame where the link sits at ``T``."""
    inr = link.inertial
    if inr is None:
        return None
    O = np.eye(4) if inr.origin is None else np.asarray(inr.origin, float)
    I = np.zeros((3, 3)) if inr.inertia is None else np.asarray(inr.inertia, float)
    if not inr.mass and not I.any():
        return None
    R = T[:3, :3] @ O[:3, :3]
    com = T[:3, :3] @ O[:3, 3] + T[:3, 3]
    return float(inr.mass or 0.0), com, R @ I @ R.T


def _combine(parts: list[tuple[float, Array, Array]]) -> tuple[float, Array, Array]:
    if not parts:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    m = sum(p[0] for p in parts)
    c = sum(p[0] * p[1] for p in parts) / m if m > 0 else np.zeros(3)
    I = np.zeros((3, 3))
    for mi, ci, Ii in parts:
        r = ci - c
        I += Ii + mi * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
    return float(m), np.asarray(c), 0.5 * (I + I.T)


def from_urdf(
    source: str | os.PathLike[str], *, root: str | None = None, tip: str | None = None, name: str | None = None
) -> SerialChain:
    """A leglab chain (general placements) from a URDF file or text.

    Parameters
    ----------
    source
        A path to a ``.urdf`` file, or the URDF text itself.
    root, tip
        The links the chain runs between. By default the root of the URDF's tree and the
        tip of its longest chain (counted in moving joints); if several chains tie with
        different joints, name the tip. When the longest chain ends in fixed links only,
        the chain stops at its last moving joint's link.
    """
    robot, label = _parse(source)
    links = {lk.name: lk for lk in robot.links}
    parent_of: dict[str, Any] = {}
    children: dict[str, list[Any]] = {k: [] for k in links}
    for j in robot.joints:
        for role, ln in (("parent", j.parent), ("child", j.child)):
            if ln not in links:
                raise ModelError(f"{label}: joint {j.name!r}: its {role} link {ln!r} is not defined")
        if j.child in parent_of:
            raise ModelError(f"{label}: link {j.child!r} is the child of joints {parent_of[j.child].name!r} and "
                             f"{j.name!r}: a closed loop, which a serial chain cannot hold")
        parent_of[j.child] = j
        children[j.parent].append(j)
    tops = [k for k in links if k not in parent_of]
    if not links:
        raise ModelError(f"{label}: the URDF has no links")
    if not tops:
        raise ModelError(f"{label}: every link has a parent: the joints form a closed loop")
    for k, what in ((root, "root"), (tip, "tip")):
        if k is not None and k not in links:
            raise ModelError(f"{label}: no link named {k!r} for the {what} (links: {_short(list(links))})")
    if root is None:
        if len(tops) > 1:
            raise ModelError(f"{label}: several root links ({_short(tops)}): not one tree; name the root")
        root = tops[0]
    seen: set[str] = set()
    stack = [root]
    while stack:  # a cycle below the root (every link there has one parent, so only via the root)
        k = stack.pop()
        if k in seen:
            raise ModelError(f"{label}: the joints below {root!r} form a closed loop")
        seen.add(k)
        stack.extend(j.child for j in children[k])

    if tip is None:
        tip = _default_tip(root, children, label)
    path: list[Any] = []
    k = tip
    while k != root:
        j = parent_of.get(k)
        if j is None:
            ancestors = {root}
            r = root
            while r in parent_of:
                r = parent_of[r].parent
                ancestors.add(r)
            t = tip
            while t not in ancestors and t in parent_of:
                t = parent_of[t].parent
            where = f"the path turns at {t!r}" if t in ancestors else "they are in different trees"
            raise ModelError(f"{label}: tip {tip!r} is not below root {root!r} ({where}): a branch, not one chain")
        path.append(j)
        k = j.parent
    path.reverse()
    for j in path:
        if j.type not in _MOVING + ("fixed",):
            raise ModelError(f"{label}: joint {j.name!r} is {j.type}; a serial chain holds revolute, continuous, "
                             "prismatic and fixed joints")
        if j.type in _MOVING and j.mimic is not None:
            raise ModelError(f"{label}: joint {j.name!r} mimics {j.mimic.joint!r}; a chain's joints are independent")
    moving = [j for j in path if j.type in _MOVING]
    if not moving:
        raise ModelError(f"{label}: no moving joint between {root!r} and {tip!r}")

    on_path = {j.name for j in path}
    parts: list[list[tuple[float, Array, Array]]] = [[] for _ in moving]

    def lump(link_name: str, b: int, T: Array) -> None:
        """Add a link and what fixed joints attach to it (off the path) to body ``b``."""
        if b >= 0:
            got = _inertial_in(links[link_name], T)
            if got is not None:
                parts[b].append(got)
        for j in children[link_name]:
            if j.name not in on_path and j.type == "fixed":
                lump(j.child, b, T @ _origin(j))

    place: list[Array] = []
    prismatic, qlim, viscous, coulomb = [], [], [], []
    acc = np.eye(4)  # from leglab's current frame to the current URDF link
    b = -1
    lump(root, b, acc)
    for j in path:
        if j.type == "fixed":
            acc = acc @ _origin(j)
        else:
            ax = np.asarray(j.axis if j.axis is not None else [1.0, 0.0, 0.0], float)
            nrm = float(np.linalg.norm(ax))
            if not np.isfinite(nrm) or nrm < 1e-12:
                raise ModelError(f"{label}: joint {j.name!r} has a zero axis")
            Ra = np.eye(4)
            Ra[:3, :3] = _axis_rotation(ax / nrm)
            place.append(acc @ _origin(j) @ Ra)
            acc = Ra.T.copy()
            b += 1
            prismatic.append(j.type == "prismatic")
            qlim.append(_limits(j, label))
            dyn = j.dynamics
            viscous.append(float(dyn.damping or 0.0) if dyn is not None else 0.0)
            coulomb.append(float(dyn.friction or 0.0) if dyn is not None else 0.0)
        lump(j.child, b, acc)
    body = [_combine(p) for p in parts]
    return serial_chain(
        placement=np.array(place), prismatic=prismatic, qlim=qlim, viscous=viscous, coulomb=coulomb,
        mass=[x[0] for x in body], com=[x[1] for x in body], inertia=[x[2] for x in body], tool=acc,
        joint_names=[j.name for j in moving], link_names=[root] + [j.child for j in moving], tool_name=tip,
        name=name or robot.name or "urdf", source=label,
    )


def _origin(j: Any) -> Array:
    return np.eye(4) if j.origin is None else np.asarray(j.origin, float)


def _limits(j: Any, label: str) -> tuple[float, float]:
    if j.type == "continuous" or j.limit is None:
        return (-np.inf, np.inf)
    lo = -np.inf if j.limit.lower is None else float(j.limit.lower)
    hi = np.inf if j.limit.upper is None else float(j.limit.upper)
    big = MAX_LENGTH if j.type == "prismatic" else _NO_LIMIT_RAD  # the exporter's stand-ins for "no limit"
    lo = -np.inf if lo <= -big else lo
    hi = np.inf if hi >= big else hi
    if lo > hi:
        raise ModelError(f"{label}: joint {j.name!r}: lower limit {lo:g} above upper limit {hi:g}")
    return (lo, hi)


def _default_tip(root: str, children: dict[str, list[Any]], label: str) -> str:
    """The tip of the longest chain below ``root`` (see :func:`from_urdf`)."""
    best: list[tuple[tuple[str, ...], str, str]] = []  # (moving joints, leaf, last moving link)
    stack: list[tuple[str, tuple[str, ...], str]] = [(root, (), root)]
    while stack:
        k, mov, last = stack.pop()
        kids = children[k]
        if not kids:
            best.append((mov, k, last))
        for j in kids:
            moving = j.type not in ("fixed",)
            stack.append((j.child, mov + ((j.name,) if moving else ()), j.child if moving else last))
    top = max(len(b[0]) for b in best)
    cands = [b for b in best if len(b[0]) == top]
    if len({c[0] for c in cands}) > 1:
        tips = sorted({c[1] for c in cands})
        raise ModelError(f"{label}: several chains of {top} joints below {root!r} (ending at {_short(tips)}): a branch; "
                         "name the tip link")
    return cands[0][1] if len(cands) == 1 else cands[0][2]


def load_urdf(path: str | os.PathLike[str], *, root: str | None = None, tip: str | None = None) -> SerialChain:
    """:func:`from_urdf` of a file (the function ``leglab.load`` dispatches ``.urdf`` paths to)."""
    return from_urdf(Path(path), root=root, tip=tip)
