"""Reading URDF: the serial chain of joints from a root link down to a tip link (the elements read
by :mod:`leglab._urdf`, on ``lxml``).

Fixed joints on the way fold into the next joint's placement (and, after the last moving
joint, into the tool); each joint's axis is turned onto the local z of its placement
(``placement = T_origin R_axis``, the child link's frame being ``R_axis^T`` off leglab's
link frame), and the inertias of the links it carries, with everything attached to them by
fixed joints (as Pinocchio lumps them), are summed about their common centre of mass in
that frame. Links below a moving joint that is not on the chain are left out. The file is
UTF-8 or UTF-16 (by its byte-order mark), at most 50 MB and :data:`MAX_LINKS` links; the
reading is linear in its size. Refused, in one line naming the file and the link or joint:
malformed XML (or XML declaring a DOCTYPE or entities), a ``<robot>`` without a name, two
links or joints of one name, a joint naming an undefined link, a closed loop (a link with two
parents), a root or tip that does not exist or a tip that is not below the root (on another
branch), several equally long chains when no tip is named, a joint type a chain cannot hold
(floating, planar) or a mimic joint on the chain, and numbers a chain cannot hold (a
non-finite origin, axis, limit, mass or inertia, a negative mass, a body's inertia that is not
positive semi-definite).

Readers live in :mod:`leglab.io`; the writer, :func:`leglab.export.urdf.to_urdf`, is its
inverse (a chain written there reads back here with the same arrays).
"""

from __future__ import annotations

import codecs
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._types import Array
from .._urdf import NO_LIMIT_RAD, etree, parse_robot
from ..chain.model import MAX_LENGTH, SerialChain, serial_chain
from ..errors import ModelError

__all__ = ["from_urdf", "load_urdf", "MAX_LINKS"]

Inertial = tuple[float, Array, Array]  # mass, COM (3,), inertia about the COM (3, 3)

_MOVING = ("revolute", "continuous", "prismatic")
_MAX_BYTES = 50_000_000
MAX_LINKS = 10_000
"""The most links a URDF leglab reads may have (about 10 s of reading here; robots have tens)."""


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
    tree = _tree(robot, label)
    root = _pick_root(tree, root, tip, label)
    _check_no_loop_below(tree, root, label)
    if tip is None:
        tip = _default_tip(root, tree.children, label)
    path = _path(tree, root, tip, label)
    _check_path_joints(path, label)
    return _build_chain(robot, tree, root, tip, path, name, label)


def load_urdf(path: str | os.PathLike[str], *, root: str | None = None, tip: str | None = None) -> SerialChain:
    """:func:`from_urdf` of a file (the function ``leglab.load`` dispatches ``.urdf`` paths to)."""
    return from_urdf(Path(path), root=root, tip=tip)


# --- reading the file ---------------------------------------------------------------------


def _parse(source: str | os.PathLike[str]) -> tuple[Any, str]:
    """The robot (:class:`leglab._urdf.Robot`) of a URDF path or text, and the label errors name it by."""
    text, label = _read_text(source)
    return parse_robot(_check_xml(text, label), label), label


def _read_text(source: str | os.PathLike[str]) -> tuple[str, str]:
    """(text, label): URDF text as it is (label ``urdf``), or a file's text (label its path)."""
    if isinstance(source, str) and source.lstrip().startswith("<"):
        return _without_declaration(source), "urdf"
    p = Path(source)
    if not p.is_file():
        raise ModelError(f"{p}: no such URDF file")
    if p.stat().st_size > _MAX_BYTES:
        raise ModelError(f"{p}: over 50 MB; not a URDF leglab reads")
    return _without_declaration(_decode(p.read_bytes(), str(p))), str(p)


_BOMS = ((codecs.BOM_UTF32_LE, "utf-32"), (codecs.BOM_UTF32_BE, "utf-32"), (codecs.BOM_UTF8, "utf-8-sig"),
         (codecs.BOM_UTF16_LE, "utf-16"), (codecs.BOM_UTF16_BE, "utf-16"))


def _decode(raw: bytes, label: str) -> str:
    """A file's text: UTF-8, or UTF-16/32 by its byte-order mark (or, without one, by the
    zero bytes around the first ``<``); anything else is refused, naming where it breaks."""
    enc = next((e for bom, e in _BOMS if raw.startswith(bom)), None)
    if enc is None:
        enc = "utf-16-le" if raw[:2] == b"<\0" else "utf-16-be" if raw[:2] == b"\0<" else "utf-8"
    try:
        return raw.decode(enc)
    except UnicodeDecodeError as exc:
        raise ModelError(f"{label}: not a readable URDF (not {enc.upper().replace('-SIG', '')} text: "
                         f"byte {exc.start} is {raw[exc.start:exc.start + 1]!r})") from None


def _without_declaration(text: str) -> str:
    """The text without its ``<?xml ...?>`` declaration (it is read as Unicode text already, so
    a declared encoding such as UTF-16 no longer applies)."""
    return re.sub(r"^\s*<\?xml[^>]*\?>", "", text, count=1)


def _check_xml(text: str, label: str) -> Any:
    """The ``<robot>`` element of strict XML: no DOCTYPE, no entities, no network; a named
    ``<robot>`` of at most :data:`MAX_LINKS` links, link and joint names unique."""
    et = etree()

    if "<!DOCTYPE" in text or "<!ENTITY" in text:  # no entity expansion, no external files
        raise ModelError(f"{label}: a URDF with a DOCTYPE or ENTITY declaration is not read")
    if (count := len(re.findall(r"<link[\s/>]", text))) > MAX_LINKS:  # before a tree is built (1e5 links: ~0.5 GB)
        raise ModelError(f"{label}: {count:,} links; leglab reads URDFs of at most {MAX_LINKS:,} links")
    try:
        root = et.fromstring(text.encode("utf-8"), et.XMLParser(resolve_entities=False, no_network=True))
    except et.XMLSyntaxError as exc:
        msg = " ".join(str(exc).split())[:200]
        raise ModelError(f"{label}: not a readable URDF (malformed XML: {msg})") from None
    if root.tag != "robot":
        raise ModelError(f"{label}: not a readable URDF (the top element is <{str(root.tag)[:40]}>, not <robot>)")
    if not root.get("name"):
        raise ModelError(f'{label}: the <robot> element has no name; URDF requires one (<robot name="...">)')
    _check_names(root.findall("link"), "link", label)
    _check_names(root.findall("joint"), "joint", label)
    return root


def _check_names(elements: list[Any], kind: str, label: str) -> None:
    """Every ``<link>`` (or ``<joint>``) named, no name twice."""
    seen: set[str] = set()
    for k, e in enumerate(elements):
        n = e.get("name")
        if not n:
            raise ModelError(f"{label}: {kind} number {k + 1} has no name; URDF requires one (<{kind} name=\"...\">)")
        if n in seen:
            raise ModelError(f"{label}: {kind} {n!r} is defined twice; each {kind} needs its own name")
        seen.add(n)


# --- the tree and the chain through it ----------------------------------------------------


@dataclass(frozen=True)
class _Tree:
    """A URDF's links by name, each link's parent joint and each link's child joints."""

    links: dict[str, Any]
    parent_of: dict[str, Any]
    children: dict[str, list[Any]]


def _tree(robot: Any, label: str) -> _Tree:
    """The links and joints as a tree; a joint naming an undefined link or a link with two
    parents (a closed loop) is refused."""
    links = {lk.name: lk for lk in robot.links}
    parent_of: dict[str, Any] = {}
    children: dict[str, list[Any]] = {k: [] for k in links}
    for j in robot.joints:
        for role, ln in (("parent", j.parent), ("child", j.child)):
            if ln not in links:
                raise ModelError(f"{label}: joint {j.name!r}: its {role} link {ln!r} is not defined")
        if j.child in parent_of:
            raise ModelError(f"{label}: link {j.child!r} is the child of joints {parent_of[j.child].name!r} and "
                             f"{j.name!r}: a closed loop, which leglab does not support (a serial chain cannot hold one)")
        parent_of[j.child] = j
        children[j.parent].append(j)
    return _Tree(links, parent_of, children)


def _pick_root(tree: _Tree, root: str | None, tip: str | None, label: str) -> str:
    """The root link: the one named (checked, with the tip), else the tree's one top link."""
    links = tree.links
    tops = [k for k in links if k not in tree.parent_of]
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
    return root


def _check_no_loop_below(tree: _Tree, root: str, label: str) -> None:
    """A cycle below the root (every link there has one parent, so only via the root) is refused."""
    seen: set[str] = set()
    stack = [root]
    while stack:
        k = stack.pop()
        if k in seen:
            raise ModelError(f"{label}: the joints below {root!r} form a closed loop")
        seen.add(k)
        stack.extend(j.child for j in tree.children[k])


def _path(tree: _Tree, root: str, tip: str, label: str) -> list[Any]:
    """The joints from ``root`` down to ``tip``, in order; a tip not below the root is refused."""
    path: list[Any] = []
    k = tip
    while k != root:
        j = tree.parent_of.get(k)
        if j is None:
            raise ModelError(f"{label}: tip {tip!r} is not below root {root!r} ({_where_apart(tree, root, tip)}): "
                             "a branch, not one chain")
        path.append(j)
        k = j.parent
    path.reverse()
    return path


def _where_apart(tree: _Tree, root: str, tip: str) -> str:
    """Where the way up from ``tip`` leaves the root's ancestors (or that it never meets them)."""
    parent_of = tree.parent_of
    ancestors = {root}
    r = root
    while r in parent_of:
        r = parent_of[r].parent
        ancestors.add(r)
    t = tip
    while t not in ancestors and t in parent_of:
        t = parent_of[t].parent
    return f"the path turns at {t!r}" if t in ancestors else "they are in different trees"


def _check_path_joints(path: list[Any], label: str) -> None:
    """Joint types a chain holds, no mimic joint on it."""
    for j in path:
        if j.type not in _MOVING + ("fixed",):
            raise ModelError(f"{label}: joint {j.name!r} is {j.type}; a serial chain holds revolute, continuous, "
                             "prismatic and fixed joints")
        if j.type in _MOVING and j.mimic is not None:
            raise ModelError(f"{label}: joint {j.name!r} mimics {j.mimic.joint!r}; a chain's joints are independent")


def _default_tip(root: str, children: dict[str, list[Any]], label: str) -> str:
    """The tip of the longest chain below ``root`` (see :func:`from_urdf`). Linear in the
    links: each leaf carries its count of moving joints and its last moving joint's link (in a
    tree, two leaves share their moving joints exactly when they share that link)."""
    best: list[tuple[int, str, str]] = []  # (moving joints, leaf, last moving link)
    stack: list[tuple[str, int, str]] = [(root, 0, root)]
    while stack:
        k, mov, last = stack.pop()
        kids = children[k]
        if not kids:
            best.append((mov, k, last))
        for j in kids:
            moving = j.type not in ("fixed",)
            stack.append((j.child, mov + moving, j.child if moving else last))
    top = max(b[0] for b in best)
    cands = [b for b in best if b[0] == top]
    if len({c[2] for c in cands}) > 1:
        tips = sorted({c[1] for c in cands})
        raise ModelError(f"{label}: several chains of {top} joints below {root!r} (ending at {_short(tips)}): a branch; "
                         "name the tip link")
    return cands[0][1] if len(cands) == 1 else cands[0][2]


# --- the chain's arrays -------------------------------------------------------------------


def _build_chain(robot: Any, tree: _Tree, root: str, tip: str, path: list[Any], name: str | None,
                 label: str) -> SerialChain:
    """Placements, joint data and lumped bodies along ``path`` as a :class:`SerialChain`."""
    moving = [j for j in path if j.type in _MOVING]
    if not moving:
        raise ModelError(f"{label}: no moving joint between {root!r} and {tip!r}")
    place, qlim, tool, parts = _walk_path(tree, root, path, len(moving), label)
    mass, com, inertia = _bodies(parts)
    _check_semidefinite(inertia, moving, label)
    viscous, coulomb = _friction(moving, label)
    try:
        return serial_chain(
            placement=np.array(place), prismatic=[j.type == "prismatic" for j in moving], qlim=qlim, viscous=viscous,
            coulomb=coulomb, mass=mass, com=com, inertia=inertia, tool=tool,
            joint_names=[j.name for j in moving], link_names=[root] + [j.child for j in moving], tool_name=tip,
            name=name or robot.name or "urdf", source=label,
        )
    except ModelError as exc:  # what the links' own checks above let through, with the file's name
        raise ModelError(f"{label}: {exc}") from None


def _check_semidefinite(inertia: list[Array], moving: list[Any], label: str) -> None:
    """Each body's inertia positive semi-definite, as :func:`serial_chain` checks it but naming
    the body's link (one eigenvalue call for every body)."""
    low = np.linalg.eigvalsh(np.array(inertia).reshape(-1, 3, 3)).min(axis=1)
    if (low < -1e-12).any():
        k = int(np.argmax(low < -1e-12))
        raise ModelError(f"{label}: link {moving[k].child!r} (with what is fixed to it): its inertia is not positive "
                         "semi-definite")


def _walk_path(tree: _Tree, root: str, path: list[Any], n: int, label: str
               ) -> tuple[list[Array], list[tuple[float, float]], Array, list[list[Inertial]]]:
    """Down the path: each moving joint's placement (fixed joints folded in) and limits, the
    tool (what follows the last moving joint) and the inertial parts each of the ``n`` bodies carries."""
    on_path = {j.name for j in path}
    parts: list[list[Inertial]] = [[] for _ in range(n)]
    place: list[Array] = []
    qlim: list[tuple[float, float]] = []
    acc = np.eye(4)  # from leglab's current frame to the current URDF link
    b = -1
    _lump(tree, on_path, root, acc, None, label)
    for j in path:
        if j.type == "fixed":
            acc = acc @ _origin(j, label)
        else:
            Ra = _axis_frame(j, label)
            place.append(acc @ _origin(j, label) @ Ra)
            acc = Ra.T.copy()
            b += 1
            qlim.append(_limits(j, label))
        _lump(tree, on_path, j.child, acc, parts[b] if b >= 0 else None, label)
    return place, qlim, acc, parts


def _friction(moving: list[Any], label: str) -> tuple[list[float], list[float]]:
    """The joints' viscous and Coulomb terms from their ``<dynamics damping friction>`` (0 without)."""
    terms: list[tuple[float, float]] = []
    for j in moving:
        d = j.dynamics
        pair = (0.0, 0.0) if d is None else (float(d.damping or 0.0), float(d.friction or 0.0))
        if not all(np.isfinite(v) and v >= 0 for v in pair):
            raise ModelError(f"{label}: joint {j.name!r}: <dynamics> damping and friction must be finite and >= 0, "
                             f"got {pair[0]:g} and {pair[1]:g}")
        terms.append(pair)
    return [t[0] for t in terms], [t[1] for t in terms]


def _bodies(parts: list[list[Inertial]]) -> tuple[list[float], list[Array], list[Array]]:
    """Each body's mass, centre of mass and inertia about it (:func:`_combine` of its parts)."""
    body = [_combine(p) for p in parts]
    return [x[0] for x in body], [x[1] for x in body], [x[2] for x in body]


def _lump(tree: _Tree, on_path: set[str], link_name: str, T: Array, into: list[Inertial] | None, label: str) -> None:
    """Add a link and what fixed joints attach to it (off the path) to the body list ``into``
    (None: the links before the first moving joint, which no body carries); iterative, so a
    long fixed branch cannot overflow the stack."""
    stack = [(link_name, T)]
    while stack:
        name, Tk = stack.pop()
        if into is not None:
            got = _inertial_in(tree.links[name], Tk, label)
            if got is not None:
                into.append(got)
        stack.extend((j.child, Tk @ _origin(j, label)) for j in reversed(tree.children[name])
                     if j.name not in on_path and j.type == "fixed")


def _axis_frame(j: Any, label: str) -> Array:
    """``R_axis`` (4, 4): the rotation taking the placement's z onto the joint's axis."""
    ax = np.asarray(j.axis if j.axis is not None else [1.0, 0.0, 0.0], float)
    nrm = float(np.linalg.norm(ax))
    if not np.isfinite(nrm):
        raise ModelError(f"{label}: joint {j.name!r}: its axis is not finite ({' '.join(str(v) for v in ax)})")
    if nrm < 1e-12:
        raise ModelError(f"{label}: joint {j.name!r} has a zero axis")
    Ra = np.eye(4)
    Ra[:3, :3] = _axis_rotation(ax / nrm)
    return Ra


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


def _inertial_in(link: Any, T: Array, label: str) -> Inertial | None:
    """(mass, COM, inertia about the COM) of a URDF link in the frame where the link sits at
    ``T``; a mass, inertia or origin a body cannot have is refused, naming the link."""
    inr = link.inertial
    if inr is None:
        return None
    O = np.eye(4) if inr.origin is None else np.asarray(inr.origin, float)
    I = np.zeros((3, 3)) if inr.inertia is None else np.asarray(inr.inertia, float)
    mass = float(inr.mass or 0.0)
    _check_inertial(f"{label}: link {link.name!r}: <inertial>", mass, I, O)
    if not mass and not I.any():
        return None
    R = T[:3, :3] @ O[:3, :3]
    com = T[:3, :3] @ O[:3, 3] + T[:3, 3]
    return mass, com, R @ I @ R.T


def _check_inertial(where: str, mass: float, I: Array, O: Array) -> None:
    """A link's mass finite and >= 0, its inertia and inertial origin finite."""
    if not (np.isfinite(mass) and mass >= 0):
        raise ModelError(f"{where} mass must be a finite number >= 0, got {mass:g}")
    if not (np.isfinite(I).all() and np.isfinite(O).all()):
        raise ModelError(f"{where} {'inertia' if not np.isfinite(I).all() else 'origin'} is not finite")


def _combine(parts: list[Inertial]) -> Inertial:
    """One body from parts: the total mass, their centre of mass, the inertia about it."""
    if not parts:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    m = sum(p[0] for p in parts)
    c = sum(p[0] * p[1] for p in parts) / m if m > 0 else np.zeros(3)
    I = np.zeros((3, 3))
    for mi, ci, Ii in parts:
        r = ci - c
        I += Ii + mi * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
    return float(m), np.asarray(c), 0.5 * (I + I.T)


def _origin(j: Any, label: str) -> Array:
    """A joint's ``<origin>`` (4, 4); a non-finite one is refused, naming the joint and its child link."""
    T = np.eye(4) if j.origin is None else np.asarray(j.origin, float)
    if not np.isfinite(T).all():
        raise ModelError(f"{label}: joint {j.name!r} (to link {j.child!r}): its <origin> xyz or rpy is not finite")
    return T


def _limits(j: Any, label: str) -> tuple[float, float]:
    """A joint's (lower, upper), the writer's stand-ins for "no limit" read back as infinite."""
    if j.type == "continuous" or j.limit is None:
        return (-np.inf, np.inf)
    lo, hi = _limit_values(j, label)
    big = MAX_LENGTH if j.type == "prismatic" else NO_LIMIT_RAD  # the exporter's stand-ins for "no limit"
    lo = -np.inf if lo <= -big else lo
    hi = np.inf if hi >= big else hi
    if lo > hi:
        raise ModelError(f"{label}: joint {j.name!r}: lower limit {lo:g} above upper limit {hi:g}")
    return (lo, hi)


def _limit_values(j: Any, label: str) -> tuple[float, float]:
    """A joint's ``<limit>`` lower and upper as written (a missing one infinite); NaN is refused."""
    lo = -np.inf if j.limit.lower is None else float(j.limit.lower)
    hi = np.inf if j.limit.upper is None else float(j.limit.upper)
    if np.isnan(lo) or np.isnan(hi):
        raise ModelError(f"{label}: joint {j.name!r}: its <limit> lower and upper must be numbers, got {lo:g} and {hi:g}")
    return lo, hi


def _short(names: list[str], k: int = 8) -> str:
    s = ", ".join(names[:k])
    return s + (f", ... ({len(names)} in all)" if len(names) > k else "")
