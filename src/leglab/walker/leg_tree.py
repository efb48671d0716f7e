"""A leg's links as a tree of bodies and the pins that close its loops (pure graph code).

A closed linkage cannot be a tree of bodies on hinges, which is what a physics engine's
kinematic tree needs: :func:`leg_tree` picks a spanning tree of the leg's pin graph (the
crank fixed to its shaft, then breadth first from the frame and the crank) and lists every
other pin as a loop closure (an ``equality connect`` in MuJoCo). No MuJoCo here, so the
topology is testable on its own; :mod:`leglab.walker.build` turns it into bodies.

Nodes are link indices into ``linkage.bodies``, :data:`GROUND` (the frame: the chassis) and
:data:`SHAFT` (the crankshaft, which turns on a bearing at the crank pivot).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import ModelError
from ..linkage.model import Linkage

__all__ = ["GROUND", "SHAFT", "TreeEdge", "Closure", "LegTree", "leg_tree"]

GROUND = -1  # the frame (the chassis) in the pin graph
SHAFT = -2  # the crankshaft


@dataclass(frozen=True)
class TreeEdge:
    """Link ``child`` hangs from ``parent`` (a link, :data:`GROUND` or :data:`SHAFT`) at pin
    ``point``, its body origin; on a hinge unless it is the crank fixed to the shaft."""

    point: int
    parent: int
    child: int
    hinge: bool


@dataclass(frozen=True)
class Closure:
    """Pin ``point`` joins link ``body`` to ``other`` (a link or :data:`GROUND`) outside the
    tree: one loop-closing constraint, anchored in ``body``'s frame."""

    point: int
    body: int
    other: int


@dataclass(frozen=True)
class LegTree:
    """The spanning tree of a leg's links.

    ``edges``: one per link, in the order of a breadth-first walk (every parent before its
    children; the crank first, on :data:`SHAFT` at ``pivot``). ``members[i]``: the links
    pinned at point ``i``. ``foot_body``: the link that carries the foot (the first declared
    one at the foot point)."""

    crank: int
    pivot: int
    edges: tuple[TreeEdge, ...]
    members: tuple[tuple[int, ...], ...]
    foot_body: int


def _members(linkage: Linkage) -> dict[int, list[int]]:
    members: dict[int, list[int]] = {i: [] for i in range(len(linkage.names))}
    for b, body in enumerate(linkage.bodies):
        for i in body.points:
            members[i].append(b)
    return members


def _crank_link(linkage: Linkage, leg: str) -> int:
    """The link that joins the crank pivot and the crank pin."""
    crank_pin, pivot = linkage.crank.point, linkage.crank.refs[0]
    crank = next((b for b, body in enumerate(linkage.bodies) if pivot in body.points and crank_pin in body.points), None)
    if crank is None:
        raise ModelError(f"leg {leg!r}: no link joins the crank pivot and the crank pin")
    return crank


def _spanning_edges(linkage: Linkage, members: dict[int, list[int]], crank: int, pivot: int) -> list[TreeEdge]:
    """The crank on the shaft, then breadth first from the frame and the crank."""
    edges = [TreeEdge(pivot, SHAFT, crank, hinge=False)]
    placed = {crank}
    queue = [GROUND, crank]
    while queue:
        node = queue.pop(0)
        pts = sorted(set(linkage.ground)) if node == GROUND else list(linkage.bodies[node].points)
        for i in pts:
            for b in members[i]:
                if b in placed:
                    continue
                placed.add(b)
                edges.append(TreeEdge(i, node, b, hinge=True))
                queue.append(b)
    return edges


def _find(root: dict[int, int], b: int) -> int:
    while root[b] != b:
        b = root[b]
    return b


def _closures_at(i: int, ms: list[int], edges: list[TreeEdge], crank: int, pivot: int) -> list[Closure]:
    """At pin ``i`` (joining ``ms``), the constraints that join the clusters the tree leaves apart."""
    root = {b: b for b in ms}
    for e in edges:
        if e.point == i and e.parent in root and e.child in root:
            root[_find(root, e.child)] = _find(root, e.parent)
    if i == pivot and crank in root and GROUND in root:
        root[_find(root, crank)] = _find(root, GROUND)  # the shaft's bearing
    out = []
    first = ms[0]
    for b in ms[1:]:
        if _find(root, b) == _find(root, first):
            continue
        b1, b2 = (b, first) if b != GROUND else (first, b)
        out.append(Closure(i, b1, b2))
        root[_find(root, b)] = _find(root, first)
    return out


def leg_tree(linkage: Linkage, name: str | None = None) -> tuple[LegTree, tuple[Closure, ...]]:
    """The spanning tree of ``linkage``'s links and its loop closures.

    Parameters
    ----------
    linkage
        A closed planar linkage (pins only).
    name
        What error messages call the leg (default the linkage's name).

    Returns
    -------
    (tree, closures)
        ``tree.edges`` has one edge per link; every pin joining ``k`` links (the frame
        counted as one) is ``k - 1`` joints, each either a tree edge, the shaft's bearing at
        the crank pivot, or exactly one of ``closures``, in pin order.
    """
    leg = linkage.name if name is None else name
    pivot = linkage.crank.refs[0]
    members = _members(linkage)
    crank = _crank_link(linkage, leg)
    edges = _spanning_edges(linkage, members, crank, pivot)
    placed = {e.child for e in edges}
    missing = [linkage.bodies[b].name for b in range(len(linkage.bodies)) if b not in placed]
    if missing:
        raise ModelError(f"leg {leg!r}: links {missing} are not connected to the frame")
    ground_pts = set(linkage.ground)
    closures: list[Closure] = []
    for i in range(len(linkage.names)):
        ms = list(members[i]) + ([GROUND] if i in ground_pts else [])
        if len(ms) >= 2:
            closures += _closures_at(i, ms, edges, crank, pivot)
    f = linkage.foot
    foot_body = next((b for b in members[f] if linkage.bodies[b].declared), members[f][0])
    tree = LegTree(crank=crank, pivot=pivot, edges=tuple(edges),
                   members=tuple(tuple(members[i]) for i in range(len(linkage.names))), foot_body=foot_body)
    return tree, tuple(closures)
