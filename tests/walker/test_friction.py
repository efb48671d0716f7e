"""Pin friction in the MuJoCo walk (issue 20, item 2) and the per-step torque metrics (item 4):
the engine's friction on one leg on a fixed hip against the analytic Coulomb model on the
Newton-Euler pin forces, the energy balance with friction, the walk without friction bit for
bit, and the per-step torque peak against a four-times finer time step."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

import leglab
from leglab.drive import IdealMotor
from leglab.linkage.dynamics import crank_torque
from leglab.linkage.model import PinFriction
from leglab.walker.build import build
from leglab.walker.simulate import rig, simulate
from leglab.walker.summary import StepTorques, WalkSummary, motor_requirement

FOOT = (0.0, 5.0)  # N on the foot, upwards in the leg plane: loads every pin


@pytest.fixture(scope="module")
def rig_pair(jansen):
    pf = PinFriction(mu=0.3, radius=1.5e-3)
    with_f = rig(jansen, rpm=30, seconds=2.0, foot_force=FOOT, pin_friction=pf)
    return pf, with_f


def test_rig_friction_matches_coulomb_on_newton_euler_forces(jansen, rig_pair):
    """The friction part of the crank torque: MuJoCo (the recorded torque minus the ideal
    crank_torque at the recorded state) against crank_torque with friction minus without
    (Coulomb on joint_forces' pin forces). Tolerances: the engine applies each step's
    torque one step late and through soft loop closures, and its crank speed ripples about
    the servo's set-point, so the instants where a pin reverses (the smooth sign's band) are
    a step or two apart: the mean within 2 % (measured 0.4 %), the RMS difference within 5 %
    of the friction's RMS (1.9 %), the largest within 15 % of its peak (9.9 %, at a reversal)."""
    pf, r = rig_pair
    drive = build(jansen).walker.drive
    S = r.series
    late = S["t"] > 0.5
    q, w, a = S["crank_angle"][late], S["crank_speed"][late], S["crank_accel"][late]
    psi = np.mod(drive * q - jansen.phase, 2 * np.pi)
    ext = {jansen.names[jansen.foot]: np.broadcast_to(np.array(FOOT), (q.size, 2))}
    ideal = drive * crank_torque(jansen, psi, drive * w, drive * a, external_forces=ext)
    analytic = drive * crank_torque(jansen, psi, drive * w, drive * a, external_forces=ext, friction=pf) - ideal
    engine = S["motor_torque"][late] - ideal
    assert np.mean(analytic) > 0.1 * np.abs(ideal).max()  # the friction is a fifth of the torque here
    assert abs(np.mean(engine) - np.mean(analytic)) < 0.02 * abs(np.mean(analytic))
    assert np.sqrt(np.mean((engine - analytic) ** 2)) < 0.05 * np.sqrt(np.mean(analytic**2))
    assert np.abs(engine - analytic).max() < 0.15 * np.abs(analytic).max()


def test_the_balance_closes_with_friction_and_friction_dissipates(rig_pair, mini):
    _, r = rig_pair
    e = r.summary["energy"]
    assert e["pin_friction_J"] > 0.5 * e["mechanical_work_J"]  # the rig's work goes into the pins
    assert abs(e["mechanical_residual_J"]) < 1e-3 * e["mechanical_work_J"]
    w = simulate(mini, seconds=0.6, settle=0.2)
    e = w.summary["energy"]
    assert w.summary["status"] in ("ok", "tipping")  # the walk ran to its end (the mini rocks from pair to pair)
    assert e["pin_friction_J"] > 0.05 * e["mechanical_work_J"]
    assert abs(e["mechanical_residual_J"]) < 1e-3 * e["mechanical_work_J"]
    # the electrical side books the current at the step's mean speed while the engine's
    # implicit step applies the torque at its end speed: O(dt), 1.0e-3 before this change too
    assert abs(e["electrical_residual_J"]) < 3e-3 * e["electrical_J"]


def test_friction_power_is_never_positive(mini):
    """Step by step: the torques the engine applies oppose every pin's rate (T omega <= 0)."""
    import mujoco

    from leglab.walker.friction import PinFrictionForces, leg_frictions

    b = build(mini, distance=0.2)
    d = mujoco.MjData(b.model)
    d.ctrl[0] = mini.motor.voltage
    mujoco.mj_forward(b.model, d)
    f = PinFrictionForces(b, leg_frictions(b), d)
    worst = 0.0
    for _ in range(400):
        f.update(d)
        worst = max(worst, float(np.max(f.torque * f.rate)))
        mujoco.mj_step(b.model, d)
    assert f.n_pins == 8 * 10 and worst <= 0.0
    assert np.all(np.isfinite(f.force)) and f.force.max() > 0


# the same rig before pin friction existed (main at 22c26d8): the sum of its torques and a hash;
# re-pinned when the links' mass properties moved to NumPy's position pass (session 7: the COMs
# moved by ~1e-17 m, the torque sum by 2.5e-13 of itself; was -0.2993498436647095, "3143ddba7b9178a2"),
# and again when the MuJoCo model's link positions did (session 8: assemble_numpy for the one angle
# the model is built at, so an MJCF export needs no numba; the sum moved by 2.5e-13 of itself; was
# -0.29934984366463524, "9ead39f1cec39d4f")
GOLDEN_SUM, GOLDEN_HASH = -0.2993498436647113, "6a5d24dea00f96e0"


@pytest.mark.parametrize("pf", [None, PinFriction(mu=0.0, radius=1.5e-3)], ids=["none", "mu0"])
def test_no_friction_is_the_walk_of_before_bit_for_bit(jansen, pf):
    r = rig(jansen, rpm=30, seconds=0.3, foot_force=(0.0, 2.0), pin_friction=pf)
    tau = np.ascontiguousarray(r.series["motor_torque"])
    assert float(np.sum(tau)) == GOLDEN_SUM
    assert hashlib.sha256(tau.tobytes()).hexdigest()[:16] == GOLDEN_HASH


def test_per_step_peak_against_a_finer_step(jansen):
    """The per-step peak at dt = 0.25 ms equals the maximum over a dt = 0.0625 ms run within
    5 %; the 5 ms samples may miss it (never exceed it)."""
    kw = dict(motor=IdealMotor(rpm=60), seconds=0.8, settle=0.3, foot_force=np.array([0.0, 0.0, 3.0]))
    coarse = simulate(jansen, dt=2.5e-4, **kw).summary
    fine = simulate(jansen, dt=6.25e-5, **kw).summary
    assert abs(coarse["torque_peak_Nm"] - fine["torque_peak_Nm"]) < 0.05 * fine["torque_peak_Nm"]
    assert coarse["torque_peak_sampled_Nm"] <= coarse["torque_peak_Nm"] * (1 + 1e-6)
    assert coarse["torque_p99_Nm"] <= coarse["torque_peak_Nm"] and coarse["torque_band_peak_Nm"] <= coarse["torque_peak_Nm"]
    s = WalkSummary.from_dict(coarse)
    assert motor_requirement(s).startswith(f"needs {s.torque_rms_Nm:.3g} N m continuous (RMS), ")
    assert "band-limited at 10 Hz" in motor_requirement(coarse)


def test_step_torques_by_hand():
    """The low-pass against its analytic step response, the percentile and RMS of a known
    series."""
    dt, f = 1e-3, 5.0
    tau = np.r_[np.zeros(100), np.ones(900)].astype(np.float32)
    st = StepTorques(tau, dt, f)
    t = np.arange(900) * dt
    np.testing.assert_allclose(st.lowpass()[100:], 1 - np.exp(-2 * np.pi * f * (t + dt)), rtol=1e-9, atol=1e-9)
    x = np.linspace(-1.0, 1.0, 2001).astype(np.float32)
    peak, rms, p99, band = StepTorques(x, dt, 1e6).metrics(0)
    assert peak == 1.0 and abs(rms - np.sqrt(np.mean(x.astype(float) ** 2))) < 1e-12
    assert abs(p99 - 0.99) < 1e-3 and abs(band - 1.0) < 1e-6
    with pytest.raises(leglab.errors.ModelError, match="torque_band_hz"):
        StepTorques(x, dt, -1.0)
