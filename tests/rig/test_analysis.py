import json
import os
from dataclasses import replace

import numpy as np
import pytest

import leglab
from leglab.drive import ContactLoad, DCMotor, IdealMotor, PrescribedLoad
from leglab.errors import AssemblyError, LeglabError, ModelError
from leglab.io import loads
from leglab.linkage import kinematics
from leglab.linkage.dynamics import (
    com_positions,
    crank_torque,
    equivalent_inertia,
    joint_forces,
    mass_properties,
    simulate_crank,
)
from leglab.rig import analyze
from leglab.terrain import (
    flat,
    fractal,
    from_csv,
    iso8608,
    parse,
    psd,
    sinusoid,
    slope,
    step,
    theoretical_rms,
    uniform_random,
)

from ..cli_helpers import run
from ..models import DOUBLE_ROCKER, SLIDER

RNG = np.random.default_rng(5)


def legs():
    slider = loads(SLIDER.replace("- {name: rod, points: [A, S, P]}", "- {name: rod, points: [A, S, P], mass: 0.02}"))
    return [leglab.load(n) for n in ("jansen", "hoeken", "fourbar")] + [slider]


@pytest.mark.parametrize("model", legs(), ids=lambda m: m.name)
def test_virtual_work_equals_newton_euler(model):
    th = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    w, al = RNG.uniform(1, 8, th.size), RNG.uniform(-20, 20, th.size)
    F = RNG.normal(size=(th.size, 2)) * [3.0, 20.0]
    ext = {model.names[model.foot]: F}
    tau = crank_torque(model, th, w, al, external_forces=ext)
    jf = joint_forces(model, th, w, al, external_forces=ext)
    np.testing.assert_allclose(jf.torque, tau, rtol=1e-9, atol=1e-12 * np.abs(tau).max())


def kinetic_energy(model, th, w):
    """Sum of 1/2 m v.v + 1/2 I w^2 over bodies, from point velocities (independent of I_eq)."""
    kin = kinematics(model, th, w)
    mp = mass_properties(model)
    E = np.zeros(th.size)
    for b, body in enumerate(model.bodies):
        p0, p1 = body.points[:2]
        r = kin.xy[:, p1] - kin.xy[:, p0]
        om = (r[:, 0] * (kin.v[:, p1, 1] - kin.v[:, p0, 1]) - r[:, 1] * (kin.v[:, p1, 0] - kin.v[:, p0, 0])) / np.sum(r * r, -1)
        e = r / np.linalg.norm(r, axis=-1, keepdims=True)
        n = np.stack([-e[:, 1], e[:, 0]], -1)
        q = mp.com_local[b, 0] * e + mp.com_local[b, 1] * n
        vc = kin.v[:, p0] + om[:, None] * np.stack([-q[:, 1], q[:, 0]], -1)
        E += 0.5 * mp.mass[b] * np.sum(vc * vc, -1) + 0.5 * mp.inertia[b] * om**2
    return E


@pytest.mark.parametrize("name", ["jansen", "hoeken"])
def test_energy_balance_over_a_motion(name):
    """Motor work + work of the external force = change in kinetic + potential energy."""
    model = leglab.load(name)
    t = np.linspace(0, 1.0, 20001)
    th = 0.3 + 4.0 * t + 1.5 * np.sin(3 * t)  # an uneven crank motion
    w = 4.0 + 4.5 * np.cos(3 * t)
    al = -13.5 * np.sin(3 * t)
    kin = kinematics(model, np.mod(th, 2 * np.pi), 1.0)
    foot = model.names[model.foot]
    F = np.stack([2.0 * np.sin(5 * t), 5.0 + np.cos(2 * t)], -1)
    tau = crank_torque(model, np.mod(th, 2 * np.pi), w, al, external_forces={foot: F})
    v_foot = kin.v[:, model.foot] * w[:, None]

    def integral(y):
        return np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t))

    W = integral(tau * w) + integral(np.sum(F * v_foot, -1))
    K = kinetic_energy(model, np.mod(th[[0, -1]], 2 * np.pi), w[[0, -1]])
    eq = equivalent_inertia(model, np.mod(th, 2 * np.pi))
    dV = integral(eq.dV * w)
    assert W == pytest.approx(K[1] - K[0] + dV, rel=1e-6, abs=1e-9)
    # the reduced inertia is the kinetic energy at unit speed
    np.testing.assert_allclose(0.5 * equivalent_inertia(model, th[:50] % 6.28).I_eq, kinetic_energy(model, th[:50] % 6.28, 1.0), rtol=1e-10)


def test_balanced_crank_has_no_gravity_torque():
    m = loads("""
kind: linkage
name: disc
ground: {O: [0, 0]}
crank: {name: A, pivot: O, length: 0.05}
foot: A
links:
  - {name: disc, points: [O, A], mass: 0.3, com: O, inertia: 2.0e-4}
""")
    th = np.linspace(0, 2 * np.pi, 37)
    np.testing.assert_allclose(crank_torque(m, th, 0.0), 0.0, atol=1e-15)
    # an unbalanced crank: m g r cos(theta) against gravity
    unb = loads("""
kind: linkage
name: arm
ground: {O: [0, 0]}
crank: {name: A, pivot: O, length: 0.05}
foot: A
links:
  - {name: arm, points: [O, A], mass: 0.3, com: A, inertia: 0.0}
""")
    np.testing.assert_allclose(crank_torque(unb, th, 0.0), 0.3 * 9.81 * 0.05 * np.cos(th), atol=1e-14)


def test_ideal_motor_same_kinematics_different_torque():
    j = leglab.load("jansen")
    f = analyze(j, terrain=flat(), motor=IdealMotor(45), cycles=2, steps_per_cycle=360)
    r = analyze(j, terrain=iso8608("C", seed=3), motor=IdealMotor(45), cycles=2, steps_per_cycle=360)
    for k in ("crank_angle", "crank_speed", "foot_x_body", "foot_vy_body", "foot_ay_body"):
        np.testing.assert_array_equal(f.series[k], r.series[k])
    assert np.abs(f.series["crank_torque"] - r.series["crank_torque"]).max() > 1e-3
    assert f.summary["energy_balance_residual_J"] == pytest.approx(0, abs=1e-9)


def test_dc_motor_slows_under_load_and_energy_closes():
    j = leglab.load("jansen")
    light = analyze(j, motor=DCMotor(), load=ContactLoad(weight=0.5), cycles=3, steps_per_cycle=720)
    heavy = analyze(j, motor=DCMotor(), load=ContactLoad(weight=4.0), cycles=3, steps_per_cycle=720)
    assert heavy.summary["crank_speed_mean_rpm"] < light.summary["crank_speed_mean_rpm"] < 60.0
    for r in (light, heavy):
        s = r.summary
        assert abs(s["energy_balance_residual_J"]) < 1e-4 * s["positive_work_per_cycle_J"] * s["cycles"]
        assert s["torque_model_mismatch_Nm"] < 1e-3 * s["torque_peak_Nm"]
    rough = analyze(j, terrain=parse("rough"), motor=DCMotor(), cycles=3, steps_per_cycle=720)
    assert np.abs(rough.series["crank_speed"] - light.series["crank_speed"][: rough.series["t"].size]).max() > 0.01


def test_dc_integration_matches_scipy():
    """The compiled RK4 agrees with SciPy's LSODA on the same reduced equation (prescribed load)."""
    h = leglab.load("hoeken")
    motor = DCMotor()
    load = PrescribedLoad("harmonic", mean=1.0, amplitude=0.5, frequency=2.0)
    r = analyze(h, motor=motor, load=load, cycles=2, steps_per_cycle=720)
    stance = leglab.rig.analysis._body_gait(h, 3600)[2]

    def external(t, th, om):
        k = int(np.mod(th, 2 * np.pi) / (2 * np.pi) * 3600) % 3600
        if not stance[k]:
            return 0.0
        _, v, _ = kinematics(h, [np.mod(th, 2 * np.pi)], 1.0).point("P")
        return float(load.force(np.array([t]))[0] * v[0, 1])

    cm = simulate_crank(h, lambda t, th, om: motor.torque(om), r.series["t"][:200], omega0=float(r.series["crank_speed"][0]),
                        external=external, extra_inertia=motor.reflected_inertia)
    np.testing.assert_allclose(cm.omega, r.series["crank_speed"][:200], rtol=2e-3)


def test_foot_never_in_contact_gives_no_force():
    r = analyze(leglab.load("hoeken"), terrain=flat(-1.0), cycles=1, steps_per_cycle=180)
    assert np.all(r.series["normal_force"] == 0) and np.all(r.series["ground_force_x"] == 0)
    assert np.all(r.series["torque_ground"] == 0) and r.summary["contact_fraction"] == 0


def test_prescribed_load_torque_follows_the_force():
    j = leglab.load("jansen")
    r = analyze(j, load=PrescribedLoad("harmonic", mean=2.0, amplitude=1.0, frequency=3.0), cycles=1, steps_per_cycle=720)
    s = r.series
    kin = kinematics(j, np.mod(s["crank_angle"], 2 * np.pi), 1.0)
    np.testing.assert_allclose(s["torque_ground"], -s["ground_force_y"] * kin.v[:, j.foot, 1], atol=1e-14)
    assert s["ground_force_y"].max() > 2.5 and (s["ground_force_y"] == 0).any()


HEAVY_ARM = """
kind: linkage
name: heavy_arm
ground: {O: [0, 0]}
crank: {name: A, pivot: O, length: 0.05}
foot: A
links:
  - {name: arm, points: [O, A], mass: 0.5, com: A, inertia: 1.0e-5}
"""


def test_dc_motor_stall_is_reported(capsys, tmp_path):
    """A weak motor cannot lift an unbalanced crank: it stops while the arm rises (0-180 deg)."""
    arm = loads(HEAVY_ARM)
    r = analyze(arm, terrain=flat(-1.0), motor=DCMotor(stall_torque=1e-3), cycles=3)
    assert r.summary["stalled"] and 0 < r.summary["stalled_at_deg"] < 180
    assert r.summary["duration_s"] < 1.0 and np.all(r.series["crank_speed"] >= -1e-9)
    f = tmp_path / "arm.yaml"
    f.write_text(HEAVY_ARM)
    code, _, err = run(capsys, "drag-leg", str(f), "--terrain", "flat", "--motor", "dc:0.001:6000:100",
                       "--out", str(tmp_path / "rep"))
    assert code == 0 and "stalls at crank angle" in err


@pytest.mark.parametrize("method", ["harmonic", "ifft"])
@pytest.mark.parametrize("cls", ["B", "E"])
def test_iso8608_psd_and_rms(method, cls):
    for seed in range(3):
        p = iso8608(cls, seed=seed, method=method, length=40.0, dx=0.005)
        est = psd(p, segments=16)
        band = (est.n > 0.8) & (est.n < 15)
        slope_, _ = np.polyfit(np.log(est.n[band]), np.log(est.G[band]), 1)
        assert slope_ == pytest.approx(-2.0, abs=0.15)
        assert p.rms() == pytest.approx(theoretical_rms(cls, (0.5, 20.0)), rel=0.10)
    a = iso8608(cls, seed=1, method="harmonic")
    b = iso8608(cls, seed=1, method="ifft")
    np.testing.assert_allclose(a.h, b.h, atol=1e-12)  # the two syntheses are the same sum


def test_profile_slopes_match_finite_differences():
    x = np.linspace(-0.5, 2.0, 801)
    for p in (flat(0.01), slope(0.1), step(0.5, 0.02, 0.1), sinusoid(0.003, 0.2, 0.4)):
        h = 1e-7
        np.testing.assert_allclose(p.slope(x), (p.height(x + h) - p.height(x - h)) / (2 * h), atol=1e-5)
    sc = sinusoid(0.003, 0.2).scaled(2.0)
    assert sc.height(0.1) == pytest.approx(2 * sinusoid(0.003, 0.2).height(0.05))
    fr = fractal(0.002, hurst=0.6, seed=2)
    assert fr.rms() == pytest.approx(0.002, rel=1e-9)
    ur = uniform_random(0.001, seed=3)
    assert np.abs(ur.h).max() <= 0.001


def test_terrain_csv_and_bad_specs(tmp_path):
    f = tmp_path / "t.csv"
    f.write_text("x,h\n0,0\n1,0.01\n2,0\n")
    p = from_csv(f)
    assert p.height(0.5) == pytest.approx(0.005) and p.slope(1.5) == pytest.approx(-0.01)
    bad = tmp_path / "bad.csv"
    bad.write_text("x,h\n0,0\n0,1\n")
    with pytest.raises(ModelError, match="increase"):
        from_csv(bad)
    for spec, msg in (("lava", "unknown terrain"), ("iso8608:Z", "A-H"), ("sinusoid:3", "missing"), ("step:x", "not a number")):
        with pytest.raises(ModelError, match=msg):
            parse(spec)


def test_bad_motion_input():
    with pytest.raises(ModelError, match="positive"):
        IdealMotor(-10)
    with pytest.raises(ModelError, match="positive"):
        DCMotor(gear_ratio=0)
    with pytest.raises(AssemblyError):
        analyze(loads(DOUBLE_ROCKER))




def test_cli_analyze_writes_the_report(capsys, tmp_path):
    out = tmp_path / "rep"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    # a folder leglab did not write is refused before any work, and nothing in it is touched
    code, _, err = run(capsys, "drag-leg", "hoeken", "--cycles", "2", "--steps", "180", "--out", str(out))
    assert code == 2 and "not written by leglab" in err and (out / "notes.txt").read_text() == "mine"
    out = tmp_path / "rep2"
    for _ in range(2):  # a report leglab wrote is replaced whole
        code, text, _ = run(capsys, "drag-leg", "hoeken", "--cycles", "2", "--steps", "180", "--out", str(out))
        assert code == 0 and "report:" in text
    names = {p.name for p in out.iterdir()}
    assert not [p for p in tmp_path.iterdir() if "leglab-tmp" in p.name]
    assert {"summary.json", "flat_ideal.csv", "rough_dc.csv", "fig2_flat_ideal.png", "fig3_rough_dc.png",
            "fig4_rough_ideal.png", "foot_path_terrain.png"} <= names
    s = json.loads((out / "summary.json").read_text())
    assert set(s) == {"flat_ideal", "flat_dc", "rough_ideal", "rough_dc"}
    for k in ("torque_peak_Nm", "stroke_m", "step_height_m", "duty_factor", "energy_per_cycle_J", "mean_forward_speed_mps"):
        assert isinstance(s["flat_ideal"][k], float)
    header = (out / "flat_ideal.csv").read_text().splitlines()[0]
    assert header.startswith("t_s,crank_angle_rad") and "crank_torque_Nm" in header


def test_cli_analyze_bad_input(capsys, tmp_path):
    for args, msg in (
        (("drag-leg", "hoeken", "--terrain", "lava"), "unknown terrain"),
        (("drag-leg", "hoeken", "--rpm", "-5"), "positive"),
        (("drag-leg", "hoeken", "--motor", "jet"), "unknown motor"),
        (("drag-leg", "puma560"), "closed linkage"),
    ):
        code, _, err = run(capsys, *args)
        assert code == 2 and msg in err and "Traceback" not in err
    f = tmp_path / "cheb.yaml"
    f.write_text(DOUBLE_ROCKER)
    code, _, err = run(capsys, "drag-leg", str(f))
    assert code == 2 and "cannot turn a full revolution" in err
    locked = tmp_path / "ro"
    locked.mkdir()
    os.chmod(locked, 0o500)
    try:
        if os.access(locked, os.W_OK):  # root ignores permissions: use a path under a file instead
            target = tmp_path / "file.txt"
            target.write_text("x")
            dest = str(target / "rep")
        else:
            dest = str(locked / "rep")
        code, _, err = run(capsys, "drag-leg", "hoeken", "--cycles", "1", "--steps", "72", "--terrain", "flat",
                           "--motor", "ideal", "--out", dest)
        assert code == 2 and "cannot write" in err
    finally:
        os.chmod(locked, 0o700)


def test_failed_report_keeps_the_old_one(tmp_path, monkeypatch):
    from leglab import plot, report

    out = tmp_path / "rep"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    r = analyze(leglab.load("hoeken"), cycles=1, steps_per_cycle=72)

    def boom(*a, **k):
        raise RuntimeError("disk full")

    monkeypatch.setattr(plot, "save_figure", boom)
    with pytest.raises(LeglabError, match="not written by leglab"):  # the user's folder is never replaced
        report.write_report({"flat_ideal": r}, out)
    assert [p.name for p in out.iterdir()] == ["keep.txt"]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".rep")]
    out2 = tmp_path / "rep2"
    monkeypatch.undo()
    report.write_report({"flat_ideal": r}, out2)
    monkeypatch.setattr(plot, "save_figure", boom)
    with pytest.raises(RuntimeError):  # a failed rewrite keeps the previous report whole
        report.write_report({"flat_ideal": r}, out2)
    assert (out2 / "summary.json").is_file()
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    with pytest.raises(LeglabError, match="cannot write"):
        report.write_report({"flat_ideal": r}, blocker / "rep")


@pytest.mark.parametrize("name", ["jansen", "fourbar"])
def test_crank_forward_dynamics_inverts_crank_torque(name):
    from leglab.linkage import forward_dynamics

    m = leglab.load(name)
    th = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    w, al = RNG.uniform(1, 6, th.size), RNG.uniform(-30, 30, th.size)
    ext = {m.names[m.foot]: RNG.normal(size=(th.size, 2))}
    tau = crank_torque(m, th, w, al, external_forces=ext)
    np.testing.assert_allclose(forward_dynamics(m, th, w, tau, external_forces=ext), al, rtol=1e-8, atol=1e-8)


def test_body_follows_a_slope():
    """Uphill, the body climbs with the ground: the stance foot keeps its load and the motor copes."""
    j = leglab.load("jansen")
    for motor in (IdealMotor(60), DCMotor()):
        up = analyze(j, terrain=slope(np.radians(5)), motor=motor, cycles=3, steps_per_cycle=360)
        flat_r = analyze(j, terrain=flat(), motor=motor, cycles=3, steps_per_cycle=360)
        assert not up.summary["stalled"]
        assert up.summary["peak_normal_force_N"] < 3 * flat_r.summary["peak_normal_force_N"]
        rise = up.series["body_y"][-1] - up.series["body_y"][0]
        assert rise == pytest.approx(np.tan(np.radians(5)) * up.summary["distance_walked_m"], rel=1e-9)


def test_a_record_too_long_to_hold_is_refused_before_work():
    """Issue 22, item 14: cycles=1e7 asked for a 53.6 GiB allocation."""
    import leglab
    from leglab.errors import ModelError
    from leglab.rig import analyze

    with pytest.raises(ModelError, match="samples; at most"):
        analyze(leglab.load("jansen"), cycles=10_000_000)


def _drag_load(model, newtons: float, terrain: str | None = None):
    """A recorded foot force of ``newtons`` against the foot's motion relative to the hip (a drag),
    over one turn of the crank in its turning sense."""
    from leglab.drive import RecordedLoad

    a = np.linspace(0.0, 2 * np.pi, 721)
    _, p1, _ = kinematics(model, a, 1.0).point(model.names[model.foot])
    v = model.sense * p1  # d p / dt per unit crank speed, along the turning sense
    F = -newtons * v / np.linalg.norm(v, axis=-1, keepdims=True)
    return RecordedLoad(angle=a, fx=F[:, 0], fy=F[:, 1], terrain=terrain)


@pytest.mark.parametrize("sense", ["ccw", "cw"])
def test_one_torque_sign_an_ideal_motor_driving_against_a_load_has_positive_torque(sense):
    """Positive drives the crank in its turning sense, whichever way it turns: against a drag on the
    foot the motor's mean torque and power are positive (and equal turning either way)."""
    j = leglab.load("jansen")
    model = j if sense == "ccw" else replace(j, sense=-1.0)
    r = analyze(model, load=_drag_load(model, 1.5), cycles=2, steps_per_cycle=720)
    s, sm = r.series, r.summary
    assert np.all(s["crank_speed"] * model.sense > 0)  # it turns its own way
    assert sm["torque_mean_Nm"] > 0 and np.mean(s["motor_power"]) > 0 and sm["energy_per_cycle_J"] > 0
    # the mean torque times a turn is the motor's work per turn (the power is torque times speed along the sense)
    assert sm["torque_mean_Nm"] * 2 * np.pi == pytest.approx(sm["energy_per_cycle_J"], rel=1e-3)
    np.testing.assert_allclose(s["motor_power"], s["crank_torque"] * model.sense * s["crank_speed"], rtol=1e-12, atol=1e-15)
    assert sm["load_work_per_cycle_J"] < 0  # the drag takes work from the leg


def test_a_fixed_hip_has_rig_fields_only_and_the_recorded_terrain():
    """A recorded (or prescribed) force on the fixed hip: no speed, distance or rail work (they
    would be silently 0 or made up), the terrain the force was recorded on, and the force split
    into its normal (world z) and tangential parts."""
    j = leglab.load("jansen")
    load = _drag_load(j, 0.8, terrain="iso8608 class C, seed 1")
    r = analyze(j, load=load, cycles=1, steps_per_cycle=360)
    sm = r.summary
    for k in ("mean_forward_speed_mps", "distance_walked_m", "imposed_motion_work_J"):
        assert k not in sm and k not in r.summary_typed.to_dict()
    with pytest.raises(KeyError):
        sm["mean_speed_mps"]  # the old name of a field that a fixed hip does not have
    assert sm["hip"] == "fixed" and r.terrain == "iso8608 class C, seed 1"
    assert np.ptp(r.series["body_x"]) == 0 and np.ptp(r.series["body_y"]) == 0
    s = r.series
    assert sm["peak_normal_force_N"] == pytest.approx(np.max(s["ground_force_y"]))
    assert sm["peak_tangential_force_N"] == pytest.approx(np.max(np.abs(s["ground_force_x"])))
    assert sm["peak_normal_force_N"] < np.max(np.hypot(s["ground_force_x"], s["ground_force_y"]))  # not the magnitude
    assert analyze(j, load=PrescribedLoad(mean=1.0), cycles=1, steps_per_cycle=360).terrain.startswith("none")
    moving = analyze(j, cycles=1, steps_per_cycle=360)  # a contact load: the hip is carried over the ground
    assert moving.summary["hip"] == "moving" and moving.summary["mean_forward_speed_mps"] > 0


def test_contact_forces_split_into_normal_and_tangential_on_a_slope():
    """On a slope the contact's normal and tangential parts rebuild the world force: F = fn n + ft t."""
    r = analyze(leglab.load("jansen"), terrain=slope(np.radians(8)), cycles=1, steps_per_cycle=360)
    s = r.series
    a = np.radians(8) * gait_dir(r)  # the ground rises along the walking direction
    n, t = np.array([-np.sin(a), np.cos(a)]), np.array([np.cos(a), np.sin(a)])
    on = s["contact"] > 0
    assert on.any()
    F = s["normal_force"][on, None] * n + s["tangential_force"][on, None] * t
    np.testing.assert_allclose(F[:, 0], s["ground_force_x"][on], atol=1e-9)
    np.testing.assert_allclose(F[:, 1], s["ground_force_y"][on], atol=1e-9)


def gait_dir(r) -> float:
    """+1 if the hip moved towards +x."""
    return float(np.sign(r.series["body_x"][-1] - r.series["body_x"][0]))


def test_rig_pins_carry_the_models_friction_which_only_dissipates():
    """The rig with the ideal motor applies the model's pin friction (as the MuJoCo walk does):
    the torque is crank_torque with that friction at the rig's own motion, and the friction's
    share of the motor's power is never negative (it only dissipates), the energy per turn
    exceeding the ideal pins' by it."""
    from leglab.linkage.model import PinFriction

    model = leglab.load("jansen")
    load = PrescribedLoad(mean=5.0)
    ideal = analyze(model, motor=IdealMotor(rpm=30.0), load=load, cycles=2, friction=None)
    real = analyze(model, motor=IdealMotor(rpm=30.0), load=load, cycles=2)
    assert model.pin_friction is not None and model.pin_friction.mu > 0
    s = model.sense
    th, w, a = real.series["crank_angle"], real.series["crank_speed"], real.series["crank_accel"]
    np.testing.assert_array_equal(th, ideal.series["crank_angle"])  # the same imposed crank motion
    F = np.stack([real.series["ground_force_x"], real.series["ground_force_y"]], -1)
    foot = model.names[model.foot]
    direct = crank_torque(model, np.mod(th, 2 * np.pi), w, a, external_forces={foot: F}, friction=model.pin_friction)
    np.testing.assert_allclose(real.series["crank_torque"], s * direct, rtol=1e-9, atol=1e-12)
    p_friction = (real.series["crank_torque"] - ideal.series["crank_torque"]) * s * w  # the friction's power
    assert np.all(p_friction >= -1e-12) and p_friction.mean() > 0
    assert real.summary["energy_per_cycle_J"] > ideal.summary["energy_per_cycle_J"]
    # twice the friction coefficient, about twice the loss (Coulomb: linear in mu, pin forces nearly unchanged)
    double = analyze(model, motor=IdealMotor(rpm=30.0), load=load, cycles=2,
                     friction=PinFriction(mu=2 * model.pin_friction.mu, radius=model.pin_friction.radius))
    e0, e1, e2 = (r.summary["energy_per_cycle_J"] for r in (ideal, real, double))
    assert (e2 - e0) / (e1 - e0) == pytest.approx(2.0, rel=0.05)
    with pytest.raises(ModelError, match="ideal motor only"):
        analyze(model, motor=DCMotor(), cycles=1, friction=model.pin_friction)


def test_com_positions_are_the_bars_midpoints_and_move_with_the_linkage(jansen):
    """Every Jansen body is a uniform bar or plate: a bar's centre of mass is the midpoint of its
    two points, a plate's the centroid of its polygon (shoelace, computed here); and the
    positions turn and shift with the whole linkage."""
    xy = kinematics(jansen, np.array([0.7, 2.9]), 1.0).xy  # (2, J, 2)
    com = com_positions(jansen, xy, mass_properties(jansen).com_local)
    for b, body in enumerate(jansen.bodies):
        P = xy[:, list(body.points)]
        if len(body.points) == 2:
            want = P.mean(axis=1)
        else:
            x, y = P[..., 0], P[..., 1]
            xs, ys = np.roll(x, -1, axis=-1), np.roll(y, -1, axis=-1)
            cr = x * ys - xs * y
            A = cr.sum(-1) / 2
            want = np.stack([((x + xs) * cr).sum(-1), ((y + ys) * cr).sum(-1)], -1) / (6 * A[:, None])
        np.testing.assert_allclose(com[:, b], want, atol=1e-15)
    c, s_ = np.cos(0.4), np.sin(0.4)
    R, t = np.array([[c, -s_], [s_, c]]), np.array([0.3, -0.2])
    moved = com_positions(jansen, xy @ R.T + t, mass_properties(jansen).com_local)
    np.testing.assert_allclose(moved, com @ R.T + t, atol=1e-15)
