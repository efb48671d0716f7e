"""rpm <-> rad/s in :mod:`leglab.units`: each helper is bit for bit the hand-written formula
it replaced (and those still written by hand where a call site keeps its own order), for
the speeds the code uses and random ones."""

from __future__ import annotations

import numpy as np

from leglab.drive import DCMotor, IdealMotor
from leglab.units import rad_s_to_rpm, rpm_to_rad_s

_RPM = np.concatenate([[1.0, 10.0, 30.0, 45.0, 60.0, 90.0, 120.0, 6000.0, 12000.0],
                       np.random.default_rng(0).uniform(0.1, 20000.0, 20000)])
_W = np.concatenate([rpm_to_rad_s(_RPM), np.random.default_rng(1).uniform(-50.0, 2000.0, 20000)])


def test_rpm_to_rad_s_is_two_pi_rpm_over_sixty():
    assert np.array_equal(rpm_to_rad_s(_RPM), 2 * np.pi * _RPM / 60.0)
    assert all(rpm_to_rad_s(float(r)) == 2 * np.pi * float(r) / 60.0 for r in _RPM[:2000])
    # the crank-sense form a call site writes (synthesis.metrics): the sign is exact
    for sense in (1, -1):
        assert np.array_equal(sense * rpm_to_rad_s(_RPM), sense * 2 * np.pi * _RPM / 60.0)


def test_rad_s_to_rpm_is_omega_sixty_over_two_pi():
    assert np.array_equal(rad_s_to_rpm(_W), _W * 60 / (2 * np.pi))
    assert all(rad_s_to_rpm(float(w)) == float(w) * 60 / (2 * np.pi) for w in _W[:2000])
    assert rad_s_to_rpm(1.0) == 60 / (2 * np.pi)  # the figures' scale factor


def test_the_motors_speeds_are_unchanged():
    m = IdealMotor(rpm=45.0)
    assert m.omega == 2 * np.pi * 45.0 / 60.0
    dc = DCMotor()
    assert dc.no_load_omega == 2 * np.pi * dc.no_load_rpm / 60.0 / dc.gear_ratio
    assert dc.torque_constant == dc.voltage / (2 * np.pi * dc.no_load_rpm / 60.0)
    e = DCMotor.from_electrical(2.0, 0.004, 6.0)
    assert e.no_load_rpm == 6.0 / 0.004 * 60 / (2 * np.pi)
