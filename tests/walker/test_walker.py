"""Walking machines: loading, the quasi-static layer (kernels against brute force, the pose
on the built-in machines, batch == loop), and the MuJoCo layer against independent physics
(leglab's own ``crank_torque``, statics, the quasi-static pose at low speed, energy balance).

Every tolerance below is set from the physics it checks; the value measured when the test
was written is quoted next to it.
"""

import dataclasses

import mujoco
import numpy as np
import pytest

import leglab
from leglab.drive import DCMotor, IdealMotor
from leglab.errors import LeglabError, ModelError
from leglab.io import zoo_path
from leglab.linkage.dynamics import crank_torque
from leglab.linkage.gait import gait_metrics
from leglab.terrain import iso8608, sinusoid
from leglab.walker import Chassis, Leg, Walker, _kernel, quasi_static, walker, walker_metrics
from leglab.walker.mujoco import build, rig, simulate, to_xml
from leglab.walker.quasistatic import feet_and_com, support_margin

from ..models import DOUBLE_ROCKER
from ..walker_checks import rest_on_the_ground, sagittal, twin_pairs

RNG_SEED = 11
MAX_TILT = np.radians(60.0)
BRUTE_RANGE = np.radians(30.0)

WALKED = ("ok", "tipping")
"""A walk that ran to its end: at walking speed these machines rock from one pair of feet to
the next (the supporting-feet margin goes negative for some 50 ms), which is ``tipping``."""


# ---------------------------------------------------------------------------------------
# 1. Loading


@pytest.mark.parametrize("name", ["strandbeest", "mini_beest", "paper_walker"])
def test_builtin_walkers_load_with_mobility_one(name):
    w = leglab.load(name)
    assert isinstance(w, Walker) and w.name == name
    mob = leglab.mobility.of(w)
    assert mob.mobility == 1
    # counted by hand: the body and the crankshaft, then per Jansen leg its 6 other links
    # (j, bcd, k, c, f, efg) and its 9 pins other than the crank bearing (10 in all)
    n = len(w.legs)
    assert (mob.links, mob.joints) == (2 + 6 * n, 1 + 9 * n)
    assert w.drive in (-1.0, 1.0) and w.total_mass > w.chassis.mass > 0


def test_paper_walker_is_the_strandbeest():
    a, b = leglab.load("paper_walker"), leglab.load("strandbeest")
    assert [leg.name for leg in a.legs] == [leg.name for leg in b.legs]
    assert a.total_mass == b.total_mass and a.drive == b.drive


WALKER = """
kind: walker
name: four
units: {length: mm, angle: deg}
leg: @LEG@
foot_radius: 3
body: {mass: @MASS@, size: [120, 90, 25]@BODY@}
legs:
  - {name: L1, y: 25}
  - {name: L2, phase: 180, y: 43@LEGX@}
  - {name: R1, y: -25}
  - {name: R2, phase: 180, y: -43}
"""


def walker_text(leg="x.yaml", mass="0.15", body="", legx=""):
    return WALKER.replace("@LEG@", leg).replace("@MASS@", mass).replace("@BODY@", body).replace("@LEGX@", legx)


@pytest.fixture
def folder(tmp_path):
    """tmp_path/x.yaml a valid leg (the zoo's Jansen leg), tmp_path/cheb.yaml a double rocker,
    tmp_path/sub/ an empty folder."""
    (tmp_path / "x.yaml").write_text(zoo_path("jansen").read_text())
    (tmp_path / "cheb.yaml").write_text(DOUBLE_ROCKER)
    (tmp_path / "sub").mkdir()
    return tmp_path


def load_text(path, text):
    path.write_text(text)
    return leglab.load(path)


def test_walker_file_with_a_leg_beside_it_loads(folder):
    w = load_text(folder / "w.yaml", walker_text())
    assert isinstance(w, Walker) and len(w.legs) == 4 and w.legs[0].linkage.name == "jansen"
    assert w.legs[1].phase == pytest.approx(np.pi) and w.legs[3].y == pytest.approx(-0.043)


@pytest.mark.parametrize(
    "kw, msg",
    [
        (dict(body=", colour: red"), r"body\.colour: unknown key"),
        (dict(legx=", wheel: 3"), r"legs\[1\]\.wheel: unknown key"),
        (dict(mass="-0.1"), r"body\.mass: Input should be greater than 0"),
        (dict(mass="0"), r"body\.mass"),
        (dict(mass=".nan"), r"body\.mass: Input should be a finite number"),
        (dict(mass=".inf"), r"body\.mass: Input should be a finite number"),
    ],
)
def test_malformed_walker_files_name_the_key(folder, kw, msg):
    with pytest.raises(ModelError, match=msg) as info:
        load_text(folder / "w.yaml", walker_text(**kw))
    assert str(info.value).startswith(str(folder / "w.yaml"))


def test_body_mass_must_be_positive_and_finite_in_python():
    j = leglab.load("jansen")
    for mass in (-0.1, 0.0, np.nan, np.inf):
        with pytest.raises(ModelError, match="body.mass"):
            walker("w", [Leg("L", j)], Chassis(mass=mass, size=(0.1, 0.05, 0.02)))


def test_a_leg_that_cannot_turn_names_the_dyad(folder):
    with pytest.raises(LeglabError, match=r"leg 'L1'.*cannot turn a full revolution: dyad C cannot close"):
        load_text(folder / "w.yaml", walker_text(leg="cheb.yaml"))


@pytest.mark.parametrize("ref", ["../x.yaml", "../x", "ABS/x.yaml"])
def test_leg_outside_the_walker_folder_is_refused(folder, ref):
    ref = ref.replace("ABS", str(folder))
    with pytest.raises(ModelError, match="neither a built-in model nor a file beside the walker file"):
        load_text(folder / "sub" / "w.yaml", walker_text(leg=ref))


def test_absolute_leg_path_without_suffix_is_refused(folder):
    with pytest.raises(ModelError, match="neither a built-in model nor a file beside the walker file"):
        load_text(folder / "sub" / "w.yaml", walker_text(leg=str(folder / "x")))


# ---------------------------------------------------------------------------------------
# 2. The quasi-static kernels against brute force


def brute_sagittal(Fx, Fz, G, cx, cz, lim=BRUTE_RANGE):
    """The stable resting pitch nearest level by brute force: the COM height
    ``z_c(phi) = max_i (G_i - n(phi) . F_i) + n(phi) . c`` on a pitch grid, its interior local
    minima (a local minimum of the upper envelope is a resting pose with the COM between its
    two feet), the one nearest level refined on a fine grid. Returns (phi, h, fine step) or
    NaNs if there is no interior minimum within +-lim."""

    def zc(phi):
        s, c = np.sin(phi)[:, None], np.cos(phi)[:, None]
        h = np.max(G[None] - (-s * Fx[None] + c * Fz[None]), axis=1)
        return h + (-s[:, 0] * cx + c[:, 0] * cz), h

    phi = np.linspace(-lim, lim, 3001)
    z, _ = zc(phi)
    k = np.flatnonzero((z[1:-1] < z[:-2]) & (z[1:-1] <= z[2:])) + 1
    if k.size == 0:
        return np.nan, np.nan, np.nan
    b = k[np.argmin(np.abs(phi[k]))]
    d = phi[1] - phi[0]
    fine = np.linspace(phi[b] - 2 * d, phi[b] + 2 * d, 4001)
    zf, hf = zc(fine)
    i = int(np.argmin(zf))
    return fine[i], hf[i], fine[1] - fine[0]


def test_sagittal_pose_is_the_nearest_level_minimum_of_the_com_height():
    rng = np.random.default_rng(RNG_SEED)
    compared = 0
    for _ in range(150):
        K = int(rng.integers(4, 8))
        Fx = rng.uniform(-0.1, 0.1, K)
        Fz = rng.uniform(-0.11, -0.09, K)
        G = rng.uniform(-0.005, 0.005, K)  # uneven ground under the feet
        cx, cz = rng.uniform(Fx.min(), Fx.max()), rng.uniform(-0.02, 0.03)
        phi, h, st = np.empty(1), np.empty(1), np.empty(1, np.bool_)
        _kernel.sagittal_pose(Fx[None].copy(), Fz[None].copy(), G[None].copy(), np.array([cx]), np.array([cz]),
                              MAX_TILT, phi, h, st)
        pb, hb, step = brute_sagittal(Fx, Fz, G, cx, cz)
        if np.isnan(pb):
            continue  # no resting pose within +-30 deg: the kernel may look further
        compared += 1
        assert st[0]
        # measured: within 0.93 fine steps (1.2e-7 rad) and 2.5e-8 m
        assert abs(phi[0] - pb) <= 2 * step
        assert abs(h[0] - hb) <= 0.25 * 2 * step + 1e-12  # |dh/dphi| < |F| < 0.25 m
    assert compared >= 120  # measured 127 of 150


def test_spatial_pose_on_mirrored_feet_equals_the_sagittal_pose():
    """Duplicating every foot at -y makes the spatial problem symmetric: the three-foot
    solver in space must find the two-foot solver's pitch, no roll, the same height and the
    same verdict (stable or not)."""
    rng = np.random.default_rng(RNG_SEED + 1)
    M, K = 300, 5
    Fx = rng.uniform(-0.1, 0.1, (M, K))
    Fz = rng.uniform(-0.11, -0.09, (M, K))
    G = rng.uniform(-0.005, 0.005, (M, K))
    Y = rng.uniform(0.02, 0.06, (M, K))
    cx = rng.uniform(Fx.min(axis=1), Fx.max(axis=1))
    cz = rng.uniform(-0.02, 0.03, M)
    phi, h, st = np.empty(M), np.empty(M), np.empty(M, np.bool_)
    _kernel.sagittal_pose(Fx, Fz, G, cx, cz, MAX_TILT, phi, h, st)
    n, h3, st3 = np.empty((M, 3)), np.empty(M), np.empty(M, np.bool_)

    def twice(a):
        return np.ascontiguousarray(np.concatenate([a, a], axis=1))

    _kernel.spatial_pose(twice(Fx), np.ascontiguousarray(np.concatenate([Y, -Y], axis=1)), twice(Fz), twice(G),
                         cx, np.zeros(M), cz, MAX_TILT, n, h3, st3)
    assert 0.8 < st.mean() < 1.0  # both kinds of case occur (measured 0.88)
    np.testing.assert_array_equal(st3, st)
    # resting poses agree (measured: 4e-16 in n, 6e-17 m in h); an unstable machine's
    # lowest-COM pose differs on purpose: in space it also rolls over
    np.testing.assert_allclose(n[st], np.stack([-np.sin(phi), np.zeros(M), np.cos(phi)], axis=-1)[st], atol=1e-9)
    np.testing.assert_allclose(h3[st], h[st], atol=1e-12)


def test_support_margin_analytic_cases():
    sq = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    px, py = sq[:, 0], sq[:, 1]
    on = np.ones(4, bool)

    def margin(q, contact=on, x=px, y=py):
        return float(support_margin(x[None], y[None], contact[None], np.array([q[0]]), np.array([q[1]]))[0])

    assert margin((0.2, 0.5)) == pytest.approx(0.2, abs=1e-12)
    assert margin((0.5, 0.5)) == pytest.approx(0.5, abs=1e-12)
    assert margin((1.5, 0.5)) == pytest.approx(-0.5, abs=1e-12)
    assert margin((2.0, 2.0)) == pytest.approx(-np.sqrt(2.0), abs=1e-12)
    assert margin((1.0, 0.3)) == pytest.approx(0.0, abs=1e-12)
    # only three feet down: the triangle (0,0), (1,0), (0,1)
    tri = np.array([True, True, False, True])
    assert margin((0.2, 0.2), tri) == pytest.approx(0.2, abs=1e-12)
    assert margin((0.6, 0.6), tri) == pytest.approx(-0.2 / np.sqrt(2.0), abs=1e-12)
    # duplicated and collinear feet, a point, none
    x5, y5 = np.array([0.0, 1.0, 1.0, 0.0, 0.5]), np.array([0.0, 0.0, 0.0, 0.0, 0.0])
    assert margin((0.5, 0.3), np.ones(5, bool), x5, y5) == pytest.approx(-0.3, abs=1e-12)
    one = np.array([False, False, True, False])
    assert margin((1.0, 0.0), one) == pytest.approx(-1.0, abs=1e-12)
    assert margin((0.5, 0.5), np.zeros(4, bool)) == -np.inf
    # batched: shape kept, each row its own polygon
    out = support_margin(np.broadcast_to(px, (2, 3, 4)), np.broadcast_to(py, (2, 3, 4)), np.ones((2, 3, 4), bool),
                         np.full((2, 3), 0.2), np.full((2, 3), 0.5))
    assert out.shape == (2, 3)
    np.testing.assert_allclose(out, 0.2, atol=1e-12)


# ---------------------------------------------------------------------------------------
# 3. The quasi-static layer on the built-in machines


@pytest.mark.parametrize("name", ["strandbeest", "mini_beest"])
def test_quasi_static_pose_of_the_builtin_machines(name):
    w = leglab.load(name)
    qs = quasi_static(w)
    tol = 1e-4 * w.leg_size  # the layer's default contact tolerance
    z = qs.feet_world[..., 2]
    assert qs.stable.all() and (qs.margin >= 0).all()
    assert qs.feet_in_contact.min() >= 4  # two sagittal feet, each with its twin (measured 4)
    assert z.min() >= -1e-9  # no foot below the ground
    assert np.abs(z[qs.contact]).max() <= tol and (z[~qs.contact] > tol).all()
    np.testing.assert_array_equal(qs.roll, 0.0)  # symmetric machines do not roll
    assert qs.advance_per_cycle > 0  # measured 0.138 m (strandbeest), 0.125 m (mini_beest)
    # the resting pose is a local minimum of the COM height over pitch (flat ground: G = 0)
    F, c, _ = feet_and_com(w, qs.theta)

    def zc(phi):
        s, co = np.sin(phi)[:, None], np.cos(phi)[:, None]
        h = np.max(-(-s * F[..., 0] + co * F[..., 2]), axis=-1)
        return h + (-s[:, 0] * c[:, 0] + co[:, 0] * c[:, 2])

    z0 = zc(qs.pitch)
    np.testing.assert_allclose(z0, qs.com_world[:, 2], atol=1e-12)
    for d in (1e-3, -1e-3):
        assert (zc(qs.pitch + d) > z0).all()


def test_quasi_static_batch_equals_loop(mini):
    j = mini.legs[0].linkage
    k = j.param_index("BC")
    P = np.tile(j.params, (3, 1))
    P[:, k] *= [0.97, 1.0, 1.03]
    qb = quasi_static(mini, params=P)
    assert qb.height.shape == (3, 360) and qb.feet_world.shape == (3, 360, 8, 3)
    assert np.ptp(qb.advance_per_cycle) > 1e-3  # the designs differ (measured 0.116, 0.125, 0.126 m)
    for d in range(3):
        jd = j.with_params(P[d])
        wd = walker(mini.name, [dataclasses.replace(leg, linkage=jd) for leg in mini.legs], mini.chassis,
                    motor=mini.motor, foot_radius=mini.foot_radius)
        one = quasi_static(wd)
        for f in ("height", "pitch", "roll", "body_x", "feet_world", "com_world", "margin", "advance_per_cycle"):
            np.testing.assert_allclose(getattr(qb, f)[d], getattr(one, f), rtol=1e-12, atol=1e-14, err_msg=f)
        np.testing.assert_array_equal(qb.contact[d], one.contact)
        np.testing.assert_array_equal(qb.stable[d], one.stable)
    wm = walker_metrics(mini, params=P)
    np.testing.assert_allclose(wm.advance_per_cycle, qb.advance_per_cycle, rtol=1e-12)


# ---------------------------------------------------------------------------------------
# 4. MuJoCo against leglab's crank_torque on a hip-fixed leg


@pytest.mark.parametrize("foot_force", [None, (0.0, 2.0)], ids=["free", "foot_force"])
def test_rig_torque_matches_crank_torque(foot_force):
    j = leglab.load("jansen")
    drive = build(j).walker.drive  # the shaft sense the rig's one-leg walker uses
    r = rig(j, rpm=60, seconds=1.5, foot_force=foot_force)
    assert r.summary["status"] == "ok"
    S = r.series
    late = S["t"] > 0.5  # after the servo's start
    q, w, a = S["crank_angle"][late], S["crank_speed"][late], S["crank_accel"][late]
    psi = np.mod(drive * q - j.phase, 2 * np.pi)  # the shaft coordinate as the linkage's crank angle
    ext = None if foot_force is None else {j.names[j.foot]: np.broadcast_to(np.array(foot_force), (q.size, 2))}
    tau = drive * crank_torque(j, psi, drive * w, drive * a, external_forces=ext)
    err = np.abs(tau - S["motor_torque"][late]).max() / np.abs(tau).max()
    assert err < 0.01  # measured 0.20 % (free) and 0.61 % (foot force) of the peak


# ---------------------------------------------------------------------------------------
# 5. Statics: the machine at rest with its crank held


def test_statics_at_rest(mini):
    pairs = twin_pairs(mini)
    W = mini.total_mass * mini.gravity
    shares = []
    for dx in (0.0, 0.012):
        ch = dataclasses.replace(mini.chassis, com=tuple(mini.chassis.com_point + np.array([dx, 0.0, 0.0])))
        w = dataclasses.replace(mini, chassis=ch)
        b, d, fn, cx = rest_on_the_ground(w)
        assert np.abs(d.qvel).max() < 1e-5  # settled (measured 5e-8)
        assert fn.sum() == pytest.approx(W, rel=1e-4)  # measured 4e-9
        for i, j in pairs:  # twins share the load equally
            assert fn[i] == pytest.approx(fn[j], rel=1e-6)  # measured 1e-10
        down = fn > 0
        assert sagittal(down, pairs).sum() == 2  # resting on two sagittal feet
        xf, xr = cx[down].max(), cx[down].min()
        front = fn[down & (cx > 0.5 * (xf + xr))].sum() / W
        com = d.subtree_com[b.chassis]
        # the lever rule of a rigid body on two lines of feet (measured to 1e-9)
        assert front == pytest.approx((com[0] - xr) / (xf - xr), abs=1e-4)
        # and the same from the quasi-static layer alone, before any simulation
        qs = quasi_static(w, [0.0, 0.01])
        on = qs.contact[0]
        np.testing.assert_array_equal(on, down)
        qx = qs.feet_world[0, on, 0]
        assert front == pytest.approx((qs.com_world[0, 0] - qx.min()) / (qx.max() - qx.min()), abs=1e-4)  # measured 4e-6
        shares.append(front)
    assert shares[1] > shares[0] + 0.05  # COM forward -> load forward (measured 0.366 -> 0.451)


# ---------------------------------------------------------------------------------------
# 6. The quasi-static pose against a slow dynamic walk


@pytest.mark.parametrize("terrain", [None, sinusoid(0.003, 0.4)], ids=["flat", "sinusoid"])
def test_slow_walk_follows_the_quasi_static_pose(strandbeest, terrain):
    """At 6 rpm the Strandbeest is quasi-static: MuJoCo's body height and pitch, the feet down
    and the distance walked follow the quasi-static layer over a whole gait period (the
    pattern repeats every 120 deg of the shaft: three throws).

    The Strandbeest rather than mini_beest: at this speed mini_beest falls over (see
    test_mini_beest_slow_walk_keeps_the_quasi_static_pose)."""
    w = strandbeest
    r = simulate(w, motor=IdealMotor(rpm=6), seconds=3.6, dt=1e-3, record_every=0.02, terrain=terrain)
    assert r.summary["status"] == "ok"
    S = r.series
    assert np.ptp(S["crank_angle"]) > np.radians(120)  # measured 126 deg
    late = S["t"] >= 0.3  # after the servo's start and the drop of 0.2 mm onto the ground
    qs = quasi_static(w, S["crank_angle"], terrain=terrain, body_x=S["x"])
    step_height = gait_metrics(w.legs[0].linkage).step_height  # 22.5 mm
    # height: the feet sink 5-9 um into the hard floor; measured 0.026 mm (flat), 0.039 mm (sinusoid)
    assert np.abs(S["z"] - qs.height)[late].max() < 0.01 * step_height
    # pitch: measured 0.013 deg (flat), 0.16 deg (sinusoid; MuJoCo's height field is linear
    # between 2 mm samples), against a swing of 0.3 / 0.7 deg
    assert np.degrees(np.abs(S["pitch"] - qs.pitch))[late].max() < 0.5
    pairs = twin_pairs(w)
    same = np.all(sagittal(r.feet["contact"][late] > 0, pairs) == sagittal(qs.contact[late], pairs), axis=1)
    assert same.mean() > 0.9  # measured 99 % (flat), 95 % (sinusoid)
    # the distance walked: the no-slip advance from MuJoCo's x at 0.3 s (the start on the
    # sinusoid, placed at the flat-ground pitch, rocks the body origin back and forth by 7 mm)
    x = S["x"][late]
    qa = quasi_static(w, S["crank_angle"][late], terrain=terrain, x0=float(x[0]))
    walked = x[-1] - x[0]
    assert walked > 0.04  # measured 47 mm
    assert np.abs(qa.body_x - x).max() < 0.05 * walked  # measured 3.0 % (flat), 1.2 % (sinusoid)


def test_mini_beest_slow_walk_keeps_the_quasi_static_pose(mini):
    """Half a shaft turn (the whole gait pattern of two throws) at 6 rpm."""
    r = simulate(mini, motor=IdealMotor(rpm=6), seconds=5.0, dt=1e-3, record_every=0.02)
    S = r.series
    late = S["t"] >= 0.3
    qs = quasi_static(mini, S["crank_angle"], body_x=S["x"])
    # up to 98 deg the two agree to 0.02 deg; at 104 deg: MuJoCo -2.94 deg, quasi_static +0.24 deg
    dp = np.degrees(np.abs(S["pitch"] - qs.pitch))
    bad = np.flatnonzero(late & qs.stable & (dp >= 1.0))
    assert bad.size == 0, (f"pitch differs by {dp[bad[0]]:.1f} deg from shaft angle {np.degrees(S['crank_angle'][bad[0]]):.0f} deg "
                           f"(MuJoCo {np.degrees(S['pitch'][bad[0]]):.2f}, quasi_static {np.degrees(qs.pitch[bad[0]]):.2f})")
    # the static verdict agrees with the walk (it does not fall); at the hand-over near 104 deg the
    # walk pivots on one pair of feet for a moment (the pitch above), which the supporting-feet
    # margin reports as ``tipping``
    assert (r.summary["status"] in ("ok", "tipping")) == bool(walker_metrics(mini).ok), r.summary["status_detail"]


# ---------------------------------------------------------------------------------------
# 7-8. A walk with the DC motor: energy balance and physical sense


@pytest.fixture(scope="module")
def dc_walk(mini):
    return simulate(mini, seconds=3.0)


@pytest.fixture(scope="module")
def dc_walk_rough(mini):
    return simulate(mini, seconds=2.0, terrain=iso8608("C", length=3, seed=1))


@pytest.mark.parametrize("which", ["dc_walk", "dc_walk_rough"])
def test_energy_balance_of_a_walk(request, which):
    r = request.getfixturevalue(which)
    assert r.summary["status"] in WALKED
    e = r.summary["energy"]
    # mechanical: actuator work = change of MuJoCo's energy + what contacts and loop
    # constraints dissipate; measured 2.1e-4 (flat, 3 s) and 1.6e-4 (rough, 2 s) of the work
    assert abs(e["mechanical_residual_J"]) <= 1e-3 * e["mechanical_work_J"]
    # electrical: V i = R i^2 + gearbox loss + actuator work; measured 1.5e-3 and 1.5e-3
    # (a fixed 2.0e-4 J from the start, when the stalled motor draws V / R)
    assert abs(e["electrical_residual_J"]) <= 1e-2 * e["electrical_J"]
    assert e["winding_loss_J"] > 0 and e["gearbox_loss_J"] > 0 and e["contact_dissipation_J"] > 0
    assert e["loop_constraint_dissipation_J"] >= 0
    # a second integration, of the recorded 5 ms samples (measured 0.4 % and 1.2 % / 0.6 %)
    S = r.series

    def integral(y):
        return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(S["t"])))

    assert integral(S["electrical_power"]) == pytest.approx(e["electrical_J"], rel=0.02)
    assert integral(S["mechanical_power"]) == pytest.approx(e["mechanical_work_J"], rel=0.03)


def test_dc_walk_on_flat_ground_makes_physical_sense(mini, dc_walk):
    s, S = dc_walk.summary, dc_walk.series
    assert s["status"] in WALKED and (s["status"] == "ok") == (s["status_detail"] == "")
    assert s["mean_forward_speed_mps"] > 0.05  # measured 0.146 m/s
    assert 0 < s["crank_speed_mean_rpm"] < 60.0  # below the no-load 60 rpm (measured 59.5)
    assert s["loop_error_max_rel"] < 1e-4  # measured 5.6e-5
    assert s["max_penetration_m"] < 1e-3  # measured 0.1 mm
    mot = mini.motor
    i = (mot.voltage - mot.torque_constant * mot.gear_ratio * S["crank_speed"]) / mot.resistance
    i = np.maximum(i, 0.0)  # the supply is a battery behind a diode (regen off, issue 20): no current back
    np.testing.assert_allclose(S["current"], i, rtol=1e-12)
    np.testing.assert_allclose(S["electrical_power"], mot.voltage * i, rtol=1e-12)


def test_recorded_motor_torque_follows_the_dc_motor_law(mini, dc_walk):
    """The torque the shaft receives (the rotor's J alpha added back) is the DC motor's at
    the recorded crank speed, ``eta G k (V - k G omega) / R``."""
    S, mot = dc_walk.series, mini.motor
    shaft = S["motor_torque"] + mot.reflected_inertia * S["crank_accel"]
    err = np.abs(shaft - mot.crank_torque(S["crank_speed"]))[S["t"] > 0.1]  # every regime (issue 20)
    # the torque recorded is the one applied over the step (the implicit step evaluates the
    # motor's speed term at the step's end speed), so the law holds to rounding
    assert err.max() < 1e-3 * mot.stall_crank_torque  # 2.8e-4 N m


def test_dc_walk_speed_matches_the_quasi_static_advance(mini, dc_walk):
    s = dc_walk.summary
    v_qs = float(quasi_static(mini).advance_per_cycle) * s["crank_speed_mean_rpm"] / 60.0
    assert s["mean_forward_speed_mps"] == pytest.approx(v_qs, rel=0.15)  # measured +3.6 %


def test_rough_ground_costs_more_than_flat_over_five_seeds(mini):
    """Physical sense: over ISO 8608 class C ground (mean over five seeds) the body pitches and
    heaves more, the torque peaks are higher and the cost of transport is higher than on flat
    ground, with the same machine and motor. Measured here: pitch x10.4, heave x3.3, torque
    peak x1.56, cost of transport x1.33 (on the Strandbeest, docs/walker.md: x17, x36, x1.7, x1.4)."""
    keys = ("body_pitch_rms_rad", "body_heave_rms_m", "torque_peak_Nm", "cost_of_transport")
    flat = simulate(mini, seconds=3.0, dt=5e-4).summary
    rough = [simulate(mini, seconds=3.0, dt=5e-4, terrain=iso8608("C", length=2.0, seed=s)).summary for s in range(1, 6)]
    assert flat["status"] in WALKED and all(r["status"] in WALKED for r in rough)
    for k in keys:
        mean = float(np.mean([r[k] for r in rough]))
        assert mean > 1.1 * flat[k], (k, flat[k], mean)


# ---------------------------------------------------------------------------------------
# 9. Bad input and failure modes


def test_terrain_shorter_than_the_walk_is_refused(mini):
    with pytest.raises(ModelError, match="short"):
        simulate(mini, seconds=5.0, terrain=iso8608("C", length=0.2, seed=1))


def test_a_machine_that_falls_reports_it(mini):
    ch = dataclasses.replace(mini.chassis, com=(0.3, 0.0, 0.005))  # far ahead of every foot
    r = simulate(dataclasses.replace(mini, chassis=ch), seconds=2.0)
    assert r.summary["status"] == "fell"
    assert "tipped over" in r.summary["status_detail"] or "touched the ground" in r.summary["status_detail"]
    assert r.summary["duration_s"] < 2.0  # the walk stops there (measured: tipped at 0.27 s)


def test_a_machine_that_cannot_stand_is_refused_before_the_engine():
    """One foot in the sagittal plane (a single leg, or a left-right pair) has no resting
    pose: simulate says so with a ModelError rather than starting MuJoCo."""
    j = leglab.load("jansen")
    for legs in ([Leg("L", j)], [Leg("L", j, y=0.02), Leg("R", j, y=-0.02)]):
        w = walker("one", legs, Chassis(mass=0.1, size=(0.1, 0.05, 0.02)))
        with pytest.raises(ModelError, match="the feet cannot carry the body"):
            simulate(w, seconds=1.0)


@pytest.mark.parametrize(
    "dt",
    [0.0, -1e-3, 1e-7,
     0.02],
)
def test_dt_out_of_range_is_refused(mini, dt):
    with pytest.raises(ModelError, match=r"^dt: expected a time step between"):
        simulate(mini, seconds=1.0, dt=dt)


def test_build_refuses_dt_out_of_range(mini):
    for dt in (0.05, 0.0, np.nan):
        with pytest.raises(ModelError, match=r"^dt: expected a time step between"):
            build(mini, dt=dt)


def test_to_xml_loads_back_as_the_same_model(mini):
    b = build(mini)
    m = mujoco.MjModel.from_xml_string(to_xml(mini))
    for f in ("nq", "nv", "neq", "nbody", "ngeom", "nu"):
        assert getattr(m, f) == getattr(b.model, f), f
    # MuJoCo's MJCF writer keeps 6 significant digits (measured 3.6e-6 relative in the masses)
    np.testing.assert_allclose(m.body_mass, b.model.body_mass, rtol=1e-5)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    assert np.all(np.isfinite(d.qacc))


# ---------------------------------------------------------------------------------------
# The DC motor


def test_dc_motor_from_electrical_round_trip():
    R, k, V = 2.5, 0.0075, 6.0
    m = DCMotor.from_electrical(R, k, V, gear_ratio=50.0, efficiency=0.8)
    assert m.stall_torque == pytest.approx(k * V / R, rel=1e-12)
    assert m.no_load_rpm == pytest.approx(V / k * 60 / (2 * np.pi), rel=1e-12)
    assert (m.resistance, m.torque_constant) == (pytest.approx(R, rel=1e-12), pytest.approx(k, rel=1e-12))
    assert m.torque(0.0) == pytest.approx(0.8 * 50.0 * k * V / R, rel=1e-12)
    assert m.torque(m.no_load_omega) == pytest.approx(0.0, abs=1e-15)
    d = DCMotor()
    back = DCMotor.from_electrical(d.resistance, d.torque_constant, d.voltage, gear_ratio=d.gear_ratio,
                                   efficiency=d.efficiency, rotor_inertia=d.rotor_inertia)
    for f in ("stall_torque", "no_load_rpm", "gear_ratio", "efficiency", "rotor_inertia", "voltage"):
        assert getattr(back, f) == pytest.approx(getattr(d, f), rel=1e-12), f
    for bad in ((0.0, k, V), (R, -k, V), (R, k, np.nan)):
        with pytest.raises(ModelError, match="positive"):
            DCMotor.from_electrical(*bad)


def test_independent_tracks_roll_the_body(mini):
    """The same rough profile under both sides keeps the symmetric machine level in roll;
    a rough right track beside a flat left one rolls it (measured roll RMS 2.6e-5 against
    0.021 rad)."""
    rough = iso8608("C", length=2.0, seed=3)
    same = simulate(mini, seconds=1.5, dt=5e-4, terrain=rough)
    tracks = simulate(mini, seconds=1.5, dt=5e-4, terrain=(sinusoid(0.0, 1.0), rough))
    assert same.summary["status"] in WALKED and tracks.summary["status"] in WALKED
    assert np.std(same.series["roll"]) < 1e-3 < np.std(tracks.series["roll"])


def test_mujoco_warnings_are_collected_not_logged_into_the_users_folder(tmp_path, monkeypatch):
    """Issue 22: MuJoCo wrote MUJOCO_LOG.TXT into the working folder on unstable walks; a run
    MuJoCo warned about is reported `diverged` (simulate checks the list this collects)."""
    import mujoco

    from leglab.walker.simulate import _engine_warnings

    monkeypatch.chdir(tmp_path)
    m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><body><freejoint/><geom size='0.1'/></body></worldbody></mujoco>")
    d = mujoco.MjData(m)
    d.qpos[0] = np.nan
    before = mujoco.get_mju_user_warning()
    with _engine_warnings() as warned:
        mujoco.mj_step(m, d)
    assert warned and "QPOS" in warned[0]
    assert mujoco.get_mju_user_warning() is before
    assert list(tmp_path.iterdir()) == []


def test_a_body_beyond_physical_ranges_is_refused():
    from leglab.errors import ModelError

    j = leglab.load("jansen")
    huge = ((1e300, 0, 0), (0, 1e300, 0), (0, 0, 1e300))
    with pytest.raises(ModelError, match="body.inertia entries must be finite"):
        walker("w", [Leg("L", j)], Chassis(mass=0.15, size=(0.1, 0.1, 0.1), inertia=huge))
    with pytest.raises(ModelError, match="body.mass over"):
        walker("w", [Leg("L", j)], Chassis(mass=1e30, size=(0.1, 0.1, 0.1)))


def test_joint_damping_is_set_on_every_hinge_and_its_work_is_booked(mini):
    """``joint_damping`` (N m s/rad) on the legs' hinges: MuJoCo's dof damping there (MuJoCo 4
    gives joints a damping polynomial, the linear coefficient first), and the energy it takes
    appears in the balance as the passive work, which still closes."""
    from leglab.walker.build import build

    b = build(mini, joint_damping=2e-4)
    hinges = [j for j in range(b.model.njnt) if b.model.jnt_type[j] == 3]  # mjJNT_HINGE
    assert np.all(b.model.dof_damping[b.model.jnt_dofadr[hinges]] == 2e-4)
    r = simulate(mini, seconds=1.0, settle=0.2, joint_damping=2e-4)
    e = r.summary["energy"]
    assert e["joint_damping_J"] > 1e-6 * e["mechanical_work_J"]
    assert abs(e["mechanical_residual_J"]) <= 1e-3 * e["mechanical_work_J"]
