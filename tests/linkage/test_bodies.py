"""Mass properties of links from their points: a link whose points are collinear (an attached
point on its frame line) is the bar between its extreme points (issue 24, item 4: NaN and
RuntimeWarnings before, which the suite turns into errors)."""

from __future__ import annotations

import numpy as np
import pytest

from leglab.io import loads
from leglab.linkage.dynamics import crank_torque, equivalent_inertia

FOURBAR = """
kind: linkage
name: {name}
units: {{length: mm}}
ground: {{O: [0, 0], B: [60, 0]}}
crank: {{name: A, pivot: O, length: 20}}
joints:
  - {{name: C, from: [A, B], lengths: [55, 50], side: left}}
  - {{name: P, frame: [A, C], at: [{at}, 0]}}
foot: P
links:
  - {{name: crank, points: [O, A], density: 2700, section: 30}}
  - {{name: coupler, points: {coupler}, {props}}}
  - {{name: rocker, points: [B, C], density: 2700, section: 30}}
"""
TH = np.linspace(0.0, 2 * np.pi, 73)


def _model(at: float, coupler: str, props: str):
    return loads(FOURBAR.format(name="collinear", at=at, coupler=coupler, props=props))


@pytest.mark.parametrize("props", ["mass: 0.02", "mass: 0.02, com: A, inertia: 5.0", "density: 2700, thickness: 3"])
@pytest.mark.parametrize("at", [27.5, 80.0])  # P between A and C, and beyond C
def test_a_collinear_plate_is_the_bar_between_its_extreme_points(at: float, props: str) -> None:
    plate = _model(at, "[A, C, P]", props)
    ends = "[A, C]" if at < 55 else "[A, P]"
    bar_props = "mass: 0" if "density" in props else props  # a plate of no area weighs nothing
    bar = _model(at, ends, bar_props)
    for model in (plate, bar):
        tau = crank_torque(model, TH, 6.0, 1.5)
        assert np.isfinite(tau).all()
    np.testing.assert_allclose(crank_torque(plate, TH, 6.0, 1.5), crank_torque(bar, TH, 6.0, 1.5), rtol=0, atol=1e-15)
    a, b = equivalent_inertia(plate, TH), equivalent_inertia(bar, TH)
    for f in ("I_eq", "dI_eq", "dV"):
        np.testing.assert_allclose(getattr(a, f), getattr(b, f), rtol=1e-12, atol=1e-18)


def test_a_real_plate_is_unchanged() -> None:
    """The same plate off its frame line, against the triangle's closed-form centroid and inertia."""
    m = loads(FOURBAR.format(name="tri", at="27.5, 30", coupler="[A, C, P]", props="mass: 0.03").replace("[27.5, 30, 0]", "[27.5, 30]"))
    from leglab.linkage.dynamics import _plate

    pts = np.array([[0.0, 0.0], [0.055, 0.0], [0.0275, 0.030]])
    area, centroid, unit_inertia = _plate(pts)
    assert area == pytest.approx(0.5 * 0.055 * 0.030, rel=1e-14)
    np.testing.assert_allclose(centroid, pts.mean(axis=0), rtol=1e-14)
    # a triangle's polar inertia per unit mass about its centroid: (a^2 + b^2 + c^2) / 36
    sides = [np.sum((pts[i] - pts[(i + 1) % 3]) ** 2) for i in range(3)]
    assert unit_inertia == pytest.approx(sum(sides) / 36.0, rel=1e-13)
    assert np.isfinite(crank_torque(m, TH, 6.0)).all()
