"""What the URDF reader (:mod:`leglab.io.urdf`) and writer (:mod:`leglab.export.urdf`) share:
the elements of a URDF that a serial chain needs, read from and written to XML with ``lxml``
(the 'urdf' extra), and the stand-in bound for "no limit".

Why not ``yourdfpy`` (which the tests keep as the second reader, ``tests/io/test_urdf.py``):
it imports trimesh, and with it SciPy's spatial module and networkx, 1.4 s of CPU on every
``leglab export puma560 -o arm.urdf``, a command that should take a fraction of that (it
took 3.4 s in all). A chain needs a dozen elements of URDF, read here as yourdfpy reads
them: a missing ``<origin>`` is no offset (``None``), a missing ``xyz`` or ``rpy`` is zeros,
``rpy`` is ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (about the fixed axes), a missing ``<axis>`` is
``None`` (the reader takes x, as URDF says), a missing attribute of ``<limit>`` or
``<dynamics>`` is ``None``, a missing ``<mass>`` ``value`` is 0. Numbers are written with
Python's shortest round-trip repr, so a file reads back to the same floats.

A private module below both, so that neither imports the other.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ._extras import missing
from ._types import Array
from .errors import ModelError
from .spatial import rotation_rpy, rpy_from_matrix

__all__ = ["Robot", "Link", "Joint", "Limit", "Dynamics", "Mimic", "Inertial", "parse_robot", "etree", "origin_attrib", "numbers_text",
           "NO_LIMIT_RAD"]

NO_LIMIT_RAD = 1e6  # a revolute bound no motion reaches: written for a one-sided limit, read back as none


def etree() -> Any:
    """``lxml.etree``, or leglab's one-line error naming the 'urdf' extra."""
    try:
        from lxml import etree as et
    except ImportError as exc:
        raise missing("urdf", "URDF files", exc) from None
    return et


@dataclass(frozen=True)
class Limit:
    lower: float | None
    upper: float | None


@dataclass(frozen=True)
class Dynamics:
    damping: float | None
    friction: float | None


@dataclass(frozen=True)
class Mimic:
    joint: str | None


@dataclass(frozen=True)
class Inertial:
    """``origin`` (4, 4) or None, ``mass`` (kg) or None, ``inertia`` (3, 3) about the COM or None."""

    origin: Array | None
    mass: float | None
    inertia: Array | None


@dataclass(frozen=True)
class Link:
    name: str
    inertial: Inertial | None


@dataclass(frozen=True)
class Joint:
    """A ``<joint>``: ``origin`` (4, 4) or None, ``axis`` (3,) or None."""

    name: str
    type: str | None
    parent: str | None
    child: str | None
    origin: Array | None
    axis: Array | None
    limit: Limit | None
    dynamics: Dynamics | None
    mimic: Mimic | None


@dataclass(frozen=True)
class Robot:
    name: str
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]


def _numbers(el: Any, attr: str, default: str, n: int, where: str) -> Array:
    text = el.get(attr, default)
    try:
        v = np.array([float(s) for s in text.split()])
    except ValueError:
        raise ModelError(f"{where}: <{el.tag} {attr}={text[:60]!r}> is not {n} numbers") from None
    if v.size != n:
        raise ModelError(f"{where}: <{el.tag} {attr}={text[:60]!r}> needs {n} numbers, got {v.size}")
    return v


def _number(el: Any, attr: str, where: str, default: str | None = None) -> float | None:
    text = el.get(attr, default)
    if text is None:
        return None
    try:
        return float(text)
    except ValueError:
        raise ModelError(f"{where}: <{el.tag} {attr}={text[:60]!r}> is not a number") from None


def _origin(el: Any, where: str) -> Array | None:
    if el is None:
        return None
    T = np.eye(4)
    T[:3, 3] = _numbers(el, "xyz", "0 0 0", 3, where)
    rpy = _numbers(el, "rpy", "0 0 0", 3, where)
    with np.errstate(invalid="ignore"):  # a non-finite angle: NaNs, refused by the reader naming the joint or link
        T[:3, :3] = rotation_rpy(*rpy)
    return T


def _inertial(el: Any, where: str) -> Inertial | None:
    if el is None:
        return None
    m, i = el.find("mass"), el.find("inertia")
    inertia = None
    if i is not None:
        xx, xy, xz, yy, yz, zz = (_number(i, k, where, d) for k, d in
                                  (("ixx", "1"), ("ixy", "0"), ("ixz", "0"), ("iyy", "1"), ("iyz", "0"), ("izz", "1")))
        inertia = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]], float)
    return Inertial(origin=_origin(el.find("origin"), where), mass=None if m is None else _number(m, "value", where, "0"),
                    inertia=inertia)


def _joint(el: Any, label: str) -> Joint:
    name = str(el.get("name"))
    where = f"{label}: joint {name!r}"
    ends = {}
    for role in ("parent", "child"):
        e = el.find(role)
        if e is None or not e.get("link"):
            raise ModelError(f'{where} has no <{role} link="..."/>; URDF requires one')
        ends[role] = str(e.get("link"))
    ax, lim, dyn, mim = el.find("axis"), el.find("limit"), el.find("dynamics"), el.find("mimic")
    return Joint(name=name, type=el.get("type"), parent=ends["parent"], child=ends["child"],
                 origin=_origin(el.find("origin"), where), axis=None if ax is None else _numbers(ax, "xyz", "1 0 0", 3, where),
                 limit=None if lim is None else Limit(_number(lim, "lower", where), _number(lim, "upper", where)),
                 dynamics=None if dyn is None else Dynamics(_number(dyn, "damping", where), _number(dyn, "friction", where)),
                 mimic=None if mim is None else Mimic(mim.get("joint")))


def parse_robot(root: Any, label: str) -> Robot:
    """The links and joints of a ``<robot>`` element (``lxml``), the XML's names already
    checked unique (:func:`leglab.io.urdf._check_xml`); malformed numbers and a joint without a
    parent or child link are refused, naming the file and the joint or link."""
    links = tuple(Link(name=str(e.get("name")), inertial=_inertial(e.find("inertial"), f"{label}: link {e.get('name')!r}"))
                  for e in root.findall("link"))
    return Robot(name=str(root.get("name")), links=links, joints=tuple(_joint(e, label) for e in root.findall("joint")))


def numbers_text(values: Any) -> str:
    """Numbers as URDF attribute text, each in Python's shortest round-trip form."""
    return " ".join(repr(float(v) + 0.0) for v in np.atleast_1d(values))  # + 0.0: no "-0.0"


def origin_attrib(T: Array) -> dict[str, str]:
    """``xyz`` and ``rpy`` of a transform (4, 4) (:func:`leglab.spatial.rpy_from_matrix`: pitch
    in [-pi/2, pi/2], at gimbal lock the yaw 0)."""
    T = np.asarray(T, float)
    return {"xyz": numbers_text(T[:3, 3]), "rpy": numbers_text(rpy_from_matrix(T[:3, :3]))}
