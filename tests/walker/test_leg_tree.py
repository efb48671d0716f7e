"""The leg's spanning tree and loop closures (leglab.walker.leg_tree), checked without MuJoCo.

Independent checks: the tree is connected with one edge fewer than its nodes (a tree); at every pin the tree's edges, the
shaft's bearing and the closures join the pin's links pairwise exactly once (a spanning tree
of the pin's members); the number of closures is the number of independent loops
``joints - (links - 1)`` of the linkage's own topology, whose Gruebler mobility is 1.
"""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import pytest

import leglab
from leglab.errors import ModelError
from leglab.linkage.model import Linkage
from leglab.mobility import of
from leglab.walker.leg_tree import GROUND, SHAFT, leg_tree

# a Klann-type leg (6 links, 7 pins, two loops); its rocker B-C is a bar implied by a dyad
KLANN = """\
kind: linkage
name: klann
description: Klann-type leg (topology test)
units: {length: mm}
ground:
  O: [0, 0]
  D: [-40, -20]
  B: [-50, 30]
crank: {name: A, pivot: O, length: 15}
joints:
  - {name: E, from: [A, D], lengths: [50, 35], side: right}
  - {name: F, frame: [A, E], at: [70, -10]}
  - {name: C, from: [F, B], lengths: [45, 40], side: left}
  - {name: P, frame: [F, C], at: [80, 20]}
foot: P
links:
  - {name: crank, points: [O, A], mass: 0.01}
  - {name: coupler, points: [A, E, F], mass: 0.02}
  - {name: rocker2, points: [D, E], mass: 0.01}
  - {name: leg, points: [F, C, P], mass: 0.02}
"""


def _zoo() -> list[tuple[str, Linkage]]:
    """Every closed linkage of the built-in models, and every leg of every built-in walker."""
    out = []
    for name in leglab.list_models():
        m = leglab.load(name)
        if isinstance(m, Linkage):
            out.append((name, m))
        for leg in getattr(m, "legs", ()):
            out.append((f"{name}.{leg.name}", leg.linkage))
    return out


ZOO = _zoo()


@pytest.fixture
def klann(tmp_path: Path) -> Linkage:
    p = tmp_path / "klann.yaml"
    p.write_text(KLANN)
    m = leglab.load(str(p))
    assert isinstance(m, Linkage)
    return m


def _is_tree(nodes: set[int], edges: list[tuple[int, int]]) -> bool:
    """Connected (depth first from any node) with one edge fewer than nodes."""
    if len(edges) != len(nodes) - 1 or not {n for e in edges for n in e} <= nodes:
        return False
    adj: dict[int, set[int]] = {n: set() for n in nodes}
    for a, b in edges:
        adj[a].add(b)
        adj[b].add(a)
    start = next(iter(nodes))
    seen, stack = {start}, [start]
    while stack:
        for n in adj[stack.pop()] - seen:
            seen.add(n)
            stack.append(n)
    return seen == nodes


def _pin_members(link: Linkage, i: int) -> set[int]:
    return {b for b, body in enumerate(link.bodies) if i in body.points} | ({GROUND} if i in link.ground else set())


def _check(link: Linkage) -> None:
    tree, closures = leg_tree(link)
    B = len(link.bodies)
    # one edge per link, every link a child once, every parent placed before its children
    assert sorted(e.child for e in tree.edges) == list(range(B))
    placed = {GROUND, SHAFT}
    for e in tree.edges:
        assert e.parent in placed
        placed.add(e.child)
        assert e.point in link.bodies[e.child].points
        if e.parent == SHAFT:
            assert (e.child, e.point, e.hinge) == (tree.crank, tree.pivot, False)
        elif e.parent == GROUND:
            assert e.point in link.ground and e.hinge
        else:
            assert e.point in link.bodies[e.parent].points and e.hinge
    # the tree (the shaft on its bearing at the frame) is connected and acyclic
    assert _is_tree({SHAFT, GROUND, *range(B)}, [(SHAFT, GROUND)] + [(e.parent, e.child) for e in tree.edges])
    # the crank joins the pivot and the crank pin
    assert {tree.pivot, link.crank.point} <= set(link.bodies[tree.crank].points)
    # at every pin: tree edges + the bearing + closures span the pin's members, each joint once
    joints = 0
    for i in range(len(link.names)):
        ms = _pin_members(link, i)
        assert set(tree.members[i]) == ms - {GROUND}
        pairs = [(e.parent, e.child) for e in tree.edges if e.point == i and e.parent != SHAFT]
        if i == tree.pivot:
            pairs.append((tree.crank, GROUND))  # the crank on its shaft, the shaft in its bearing
        pairs += [(c.body, c.other) for c in closures if c.point == i]
        assert len(pairs) == max(len(ms) - 1, 0)
        assert not ms or _is_tree(ms, pairs)
        joints += max(len(ms) - 1, 0)
    for c in closures:
        assert c.body != GROUND and c.body != c.other
        assert c.point in link.bodies[c.body].points
    # loops = joints - bodies, against the linkage's own topology and its mobility
    mob = of(link)
    assert mob.joints == joints and mob.links == B + 1
    assert len(closures) == mob.joints - (mob.links - 1)
    assert mob.mobility == 1
    # the foot rides on a link through the foot point
    assert link.foot in link.bodies[tree.foot_body].points


@pytest.mark.parametrize("name,link", ZOO, ids=[n for n, _ in ZOO])
def test_zoo_tree_and_closures(name: str, link: Linkage) -> None:
    _check(link)


def test_loop_counts() -> None:
    loops = {name: len(leg_tree(link)[1]) for name, link in ZOO}
    assert loops["fourbar"] == 1
    assert loops["hoeken"] == 1
    assert loops["jansen"] == 3  # 8 links, 10 pins


def test_klann(klann: Linkage) -> None:
    _check(klann)
    tree, closures = leg_tree(klann)
    assert len(closures) == 2  # 6 links, 7 pins
    assert not klann.bodies[-1].declared  # the implied rocker is a tree link like the others
    assert len(tree.edges) == len(klann.bodies) == 5


def test_deterministic() -> None:
    link = leglab.load("jansen")
    assert leg_tree(link) == leg_tree(link)


def test_no_crank_link() -> None:
    link = leglab.load("fourbar")
    assert isinstance(link, Linkage)
    no_crank = dataclasses.replace(link, bodies=tuple(b for b in link.bodies if b.name != "crank"))
    with pytest.raises(ModelError, match="leg 'front': no link joins the crank pivot and the crank pin"):
        leg_tree(no_crank, name="front")


def test_no_mujoco_import() -> None:
    code = "import sys, leglab.walker.leg_tree; print('mujoco' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
