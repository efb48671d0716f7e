"""The NumPy resting pose that building a MuJoCo model uses (leglab.walker.rest) against the
compiled quasi-static layer: the two find the lower hull differently (pairs of feet with every
other foot above them, against a monotone chain) and must agree on every zoo machine, on one
that tips, and on one that is not symmetric."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

import leglab
from leglab.errors import ModelError
from leglab.walker.quasistatic import _feet_and_com, feet_and_com, quasi_static, symmetric_twins
from leglab.walker.rest import _edges, rest_turn

WALKERS = ["strandbeest", "mini_beest", "klann_walker", "trotbot_walker", "strider_walker"]


def _agree(w, samples: int = 72) -> None:
    r = rest_turn(w, samples)
    q = quasi_static(w, np.linspace(0, 2 * np.pi, samples, endpoint=False))
    s = w.leg_size
    assert np.max(np.abs(r.height - q.height)) < 1e-12 * s
    assert np.max(np.abs(r.pitch - q.pitch)) < 1e-12 and np.max(np.abs(r.roll - q.roll)) < 1e-12
    assert np.max(np.abs(r.feet_dx - q.feet_dx)) < 1e-12 * s
    assert np.array_equal(r.contact, q.contact)


@pytest.mark.parametrize("name", WALKERS)
def test_rest_turn_is_the_kernels_pose(name):
    _agree(leglab.load(name))


def test_rest_turn_agrees_where_the_body_tips_and_rolls(mini):
    """The centre of mass moved far ahead: at some angles no support carries it (the lowest
    centre of mass is taken) and the body rolls between supports."""
    ch = dataclasses.replace(mini.chassis, com=tuple(mini.chassis.com_point + np.array([0.06, 0.0, 0.0])))
    w = dataclasses.replace(mini, chassis=ch)
    q = quasi_static(w, np.linspace(0, 2 * np.pi, 72, endpoint=False))
    assert not q.stable.all() and np.ptp(q.pitch) > 0.05  # the case this test is for
    _agree(w)


def test_a_machine_that_is_not_symmetric_falls_back_to_the_kernels(mini):
    """One leg mounted 3 mm lower than its twin: the body rolls, a pose in space."""
    legs = [dataclasses.replace(mini.legs[0], z=mini.legs[0].z - 0.003), *mini.legs[1:]]
    w = dataclasses.replace(mini, legs=tuple(legs))
    assert symmetric_twins(w) is None
    r = rest_turn(w)
    q = quasi_static(w, np.linspace(0, 2 * np.pi, 72, endpoint=False))
    assert np.max(np.abs(r.roll)) > 1e-4 and np.array_equal(r.roll, q.roll) and np.array_equal(r.height, q.height)


def test_feet_and_com_by_numpy_equals_the_kernels_over_designs(strandbeest):
    link = strandbeest.legs[0].linkage
    rng = np.random.default_rng(3)
    p = link.params * (1 + 0.002 * rng.standard_normal((5, link.params.size)))
    th = np.linspace(0, 2 * np.pi, 36, endpoint=False)
    F, C, M = feet_and_com(strandbeest, th, params=p)
    Fn, Cn, Mn = _feet_and_com(strandbeest, th, p, compiled=False)
    s = strandbeest.leg_size
    assert F.shape == Fn.shape == (5, 36, 12, 3) and C.shape == Cn.shape == (5, 36, 3)
    assert np.max(np.abs(F - Fn)) < 1e-13 * s and np.max(np.abs(C - Cn)) < 1e-13 * s and np.allclose(M, Mn, rtol=1e-15)


def test_lower_hull_edges_skip_collinear_feet():
    x, z = np.array([0.0, 1.0, 2.0, 3.0, 1.5]), np.array([0.0, 0.0, 0.0, 1.0, 2.0])
    a, b = _edges(x, z)
    assert [(int(i), int(j)) for i, j in zip(a, b, strict=True)] == [(0, 2), (2, 3)]


def test_rest_turn_refuses_a_bad_sample_count(mini):
    for bad in (1, 2.5):
        with pytest.raises(ModelError, match="samples"):
            rest_turn(mini, bad)


def test_exporting_a_walker_loads_neither_numba_nor_scipy(tmp_path):
    """`leglab export WALKER -o x.xml` is a light command: no compiled kernel, no optimizer."""
    code = ("import sys, leglab; from leglab.export.mjcf import write_mjcf; "
            f"write_mjcf(leglab.load('strandbeest'), {str(tmp_path / 'sb.xml')!r}); "
            "print(sorted(m for m in ('numba', 'scipy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"
    assert (tmp_path / "sb.xml").stat().st_size > 10_000
