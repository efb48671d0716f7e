"""Motion analysis: drive a leg linkage over terrain and record its responses.

The body moves forward at constant speed at a fixed height (the paper's assumption 3),
both set from the leg's own gait: the speed makes the stance foot keep still on the
ground on average (``v = -theta' * mean dp_x/dtheta`` over stance), and the height puts
the lowest point of the foot path a static penetration into flat ground, the one at which
the contact law carries the leg's share of the body weight. The foot's world position
meets the terrain; the contact law gives the ground force; the force enters the crank
torque through the mechanical advantage ``dp/dtheta``.

Motors turn the crank in the model's sense (``model.sense``: counter-clockwise unless the
file says ``crank: {sense: cw}``), so the model chooses which way it walks: an ideal speed
source (:class:`IdealMotor`): the crank turns at constant speed whatever the load, so the
kinematics on flat and rough ground are identical and only the torque differs (the paper's
claim that they differ needs a real motor); or a DC gearmotor (:class:`DCMotor`), ``tau =
eta G tau_stall (1 - G omega / omega_0)``, integrated with the reduced equation of motion,
so the crank slows under load and the kinematics change.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ._types import BoolArray
from .errors import ModelError
from .linkage import check_full_rotation, kinematics
from .linkage.dynamics import crank_torque, equivalent_inertia
from .linkage.gait import gait_metrics, stance_mask
from .linkage.model import Linkage
from .terrain import HuntCrossley, KelvinVoigt, Profile, flat

__all__ = ["IdealMotor", "DCMotor", "ContactLoad", "PrescribedLoad", "RecordedLoad", "MotionResult", "analyze"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class IdealMotor:
    """A speed source: the crank turns at ``rpm`` in the model's sense whatever the load."""

    rpm: float = 60.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.rpm) and self.rpm > 0):
            raise ModelError(f"motor speed must be a positive number of rpm, got {self.rpm}")

    @property
    def omega(self) -> float:
        return 2 * np.pi * self.rpm / 60.0

    def describe(self) -> str:
        return f"ideal speed source, {self.rpm:g} rpm"


@dataclass(frozen=True)
class DCMotor:
    """A DC gearmotor: stall torque and no-load speed at the motor shaft, gear ratio,
    gearbox efficiency and rotor inertia (reflected to the crank as ``G^2 J``).

    Crank torque ``eta G tau_stall (1 - G omega / omega_0)``; the default is a small
    6000 rpm, 4 mN m motor with a 100:1 gearbox (60 rpm and 0.28 N m at the crank).
    The electrical side (no inductance) follows from the supply ``voltage``: torque
    constant = back-EMF constant ``k = V / omega_0`` and winding resistance
    ``R = k V / tau_stall``; :meth:`from_electrical` builds a motor from R, k and V instead.
    """

    stall_torque: float = 0.004
    no_load_rpm: float = 6000.0
    gear_ratio: float = 100.0
    efficiency: float = 0.7
    rotor_inertia: float = 1e-7
    voltage: float = 6.0

    @classmethod
    def from_electrical(cls, resistance: float, torque_constant: float, voltage: float, *, gear_ratio: float = 100.0,
                        efficiency: float = 0.7, rotor_inertia: float = 1e-7) -> DCMotor:
        """A motor from its winding resistance (ohm), torque constant (N m/A = V s/rad) and
        supply voltage (V): stall torque ``k V / R``, no-load speed ``V / k``."""
        vals = (resistance, torque_constant, voltage)
        if not all(np.isfinite(v) and v > 0 for v in vals):
            raise ModelError(f"DC motor: resistance, torque constant and voltage must be positive, got {vals}")
        return cls(stall_torque=torque_constant * voltage / resistance,
                   no_load_rpm=voltage / torque_constant * 60 / (2 * np.pi), gear_ratio=gear_ratio,
                   efficiency=efficiency, rotor_inertia=rotor_inertia, voltage=voltage)

    @property
    def torque_constant(self) -> float:
        """N m/A (= back-EMF constant, V s/rad), at the motor shaft."""
        return self.voltage / (2 * np.pi * self.no_load_rpm / 60.0)

    @property
    def resistance(self) -> float:
        """Winding resistance, ohm."""
        return self.torque_constant * self.voltage / self.stall_torque

    def __post_init__(self) -> None:
        vals = (self.stall_torque, self.no_load_rpm, self.gear_ratio)
        if not all(np.isfinite(v) and v > 0 for v in vals):
            raise ModelError(f"DC motor: stall torque, no-load speed and gear ratio must be positive, got {vals}")
        if not 0 < self.efficiency <= 1 or not self.rotor_inertia >= 0:
            raise ModelError("DC motor: efficiency must be in (0, 1] and rotor inertia >= 0")
        if not (np.isfinite(self.voltage) and self.voltage > 0):
            raise ModelError(f"DC motor: voltage must be positive, got {self.voltage}")

    @property
    def no_load_omega(self) -> float:
        """No-load crank speed, rad/s."""
        return 2 * np.pi * self.no_load_rpm / 60.0 / self.gear_ratio

    @property
    def stall_crank_torque(self) -> float:
        return self.efficiency * self.gear_ratio * self.stall_torque

    def torque(self, omega: Any) -> Any:
        return self.stall_crank_torque * (1.0 - omega / self.no_load_omega)

    @property
    def reflected_inertia(self) -> float:
        return self.gear_ratio**2 * self.rotor_inertia

    def describe(self) -> str:
        return (f"DC motor {self.stall_torque:g} N m stall, {self.no_load_rpm:g} rpm no-load, "
                f"{self.gear_ratio:g}:1, efficiency {self.efficiency:g}")


Motor = IdealMotor | DCMotor


@dataclass(frozen=True)
class ContactLoad:
    """The ground pushes on the foot through a contact law; ``weight`` (N) is the leg's
    share of the body weight, which sets the body height (static penetration)."""

    law: HuntCrossley | KelvinVoigt = field(default_factory=HuntCrossley)
    weight: float = 2.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.weight) and self.weight > 0):
            raise ModelError(f"contact load: weight must be positive (N), got {self.weight}")

    def describe(self) -> str:
        return f"terrain contact ({type(self.law).__name__}), {self.weight:g} N per leg"


@dataclass(frozen=True)
class PrescribedLoad:
    """A prescribed upward ground force on the foot in stance (the paper's "input
    function"): ``constant`` (``mean``), ``harmonic`` (``mean + amplitude sin(2 pi f t)``)
    or ``random`` (``mean`` plus a seeded band-limited noise of RMS ``amplitude``)."""

    kind: Literal["constant", "harmonic", "random"] = "constant"
    mean: float = 2.0
    amplitude: float = 0.0
    frequency: float = 5.0
    seed: int = 0

    def __post_init__(self) -> None:
        if self.kind not in ("constant", "harmonic", "random"):
            raise ModelError(f"prescribed load: kind must be constant, harmonic or random, got {self.kind!r}")
        if not all(np.isfinite(v) for v in (self.mean, self.amplitude, self.frequency)):
            raise ModelError("prescribed load: values must be finite")

    def force(self, t: Array) -> Array:
        if self.kind == "constant":
            return np.full(t.shape, self.mean)
        if self.kind == "harmonic":
            return self.mean + self.amplitude * np.sin(2 * np.pi * self.frequency * t)
        rng = np.random.default_rng(self.seed)
        f = np.arange(1, 33) * self.frequency / 8.0
        ph = rng.uniform(0, 2 * np.pi, f.size)
        noise = np.sum(np.cos(2 * np.pi * f[:, None] * t[None, :] + ph[:, None]), axis=0) * np.sqrt(2.0 / f.size)
        return self.mean + self.amplitude * noise

    def describe(self) -> str:
        if self.kind == "constant":
            return f"prescribed constant foot force {self.mean:g} N in stance"
        return f"prescribed {self.kind} foot force {self.mean:g} +- {self.amplitude:g} N in stance"


@dataclass(frozen=True, eq=False)
class RecordedLoad:
    """A recorded ground force on the foot, ``(fx, fy)`` N in the leg's plane, as a function of
    the crank angle ``angle`` (rad, increasing, unwrapped over several turns): for example the
    force the foot felt while the machine walked over rough ground (see
    :func:`leglab.report.rig_load_from_walk`). Outside the record it repeats periodically."""

    angle: Array
    fx: Array
    fy: Array
    description: str = "recorded foot force"

    def __post_init__(self) -> None:
        a, fx, fy = (np.asarray(v, float) for v in (self.angle, self.fx, self.fy))
        if a.ndim != 1 or a.size < 2 or a.shape != fx.shape or a.shape != fy.shape:
            raise ModelError("recorded load: angle, fx and fy must be 1-D arrays of one length (>= 2)")
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(fx)) and np.all(np.isfinite(fy))) or np.any(np.diff(a) <= 0):
            raise ModelError("recorded load: values must be finite and the angles strictly increasing")

    def force(self, theta: Array) -> tuple[Array, Array]:
        a = np.asarray(self.angle, float)
        span = a[-1] - a[0]
        u = a[0] + np.mod(np.asarray(theta, float) - a[0], span)
        return np.interp(u, a, self.fx), np.interp(u, a, self.fy)

    def describe(self) -> str:
        return self.description


Load = ContactLoad | PrescribedLoad | RecordedLoad


@dataclass(frozen=True, eq=False)
class MotionResult:
    """Time series (``series``: name -> (T,) array, SI units in the names' docs) and a
    ``summary`` (gait metrics, torque and energy figures), with what produced them."""

    model: str
    terrain: str
    motor: str
    load: str
    series: dict[str, Array]
    summary: dict[str, Any]

    def to_frame(self) -> Any:
        """The series as a pandas DataFrame."""
        import pandas as pd

        return pd.DataFrame(self.series)


SERIES_UNITS = {
    "t": "s", "crank_angle": "rad", "crank_speed": "rad/s", "crank_accel": "rad/s^2",
    "foot_x_body": "m", "foot_y_body": "m", "foot_vx_body": "m/s", "foot_vy_body": "m/s",
    "foot_ax_body": "m/s^2", "foot_ay_body": "m/s^2", "foot_x_world": "m", "foot_y_world": "m",
    "foot_vx_world": "m/s", "foot_vy_world": "m/s", "foot_ax_world": "m/s^2", "foot_ay_world": "m/s^2",
    "body_x": "m", "body_y": "m", "terrain_height": "m", "ground_force_x": "N", "ground_force_y": "N", "normal_force": "N",
    "penetration": "m", "contact": "1", "crank_torque": "N m", "torque_ground": "N m", "motor_power": "W",
}


def _start_x(v_body: float, foot_x: Array) -> float:
    """Body start so that the foot starts 0.1 m into the terrain along the walking direction."""
    direction = 1.0 if v_body >= 0 else -1.0
    fx = np.asarray(foot_x)
    return float(direction * 0.1 - (np.min(fx) if direction > 0 else np.max(fx)))


@dataclass(frozen=True, eq=False)
class _Tables:
    """Tabulated over one revolution (S + 1 samples, periodic): reduced inertia (with the
    motor rotor), its derivative, the gravity moment and the foot's position and dp/dtheta."""

    I: Array
    dI: Array
    dV: Array
    px: Array
    py: Array
    p1x: Array
    p1y: Array
    foot_p1_max: float


def _tables(model: Linkage, g: Any, motor: DCMotor, samples: int) -> _Tables:
    """Over the motor's coordinate ``phi`` (the crank angle is ``theta = sense phi``), so the
    compiled integration always runs forwards: d/dphi = sense d/dtheta."""
    s = model.sense
    grid = np.linspace(0.0, 2 * np.pi, samples + 1)
    th = np.mod(s * grid[:-1], 2 * np.pi)
    eq = equivalent_inertia(model, th, gravity=g)
    kin = kinematics(model, th, s, 0.0)
    xy, v, _ = kin.point(model.names[model.foot])

    def per(x: Array) -> Array:
        return np.ascontiguousarray(np.append(x, x[0]))

    I = per(eq.I_eq) + motor.reflected_inertia
    if np.min(I) <= 0:
        raise ModelError(f"{model.name}: no inertia at the crank; give the links mass or the motor a rotor inertia")
    return _Tables(I, per(s * eq.dI_eq), per(s * eq.dV), per(xy[:, 0]), per(xy[:, 1]), per(v[:, 0]), per(v[:, 1]),
                   float(np.max(np.hypot(v[:, 0], v[:, 1]))))


def _integrate_dc(tabs: _Tables, t: Array, w0: float, v_body: float, body_y: Array, x0: float, terrain: Profile,
                  load: Any, motor: DCMotor, stance: Any, sense: float) -> tuple[Array, Array, Array, float | None]:
    """The compiled RK4 integration of the crank under the DC motor (see _motion_kernel), in the
    motor's coordinate ``phi`` of :func:`_tables` (``w0`` >= 0 along it; ``stance`` over crank
    angles); returns the crank angle, speed and acceleration and the angle of a stall."""
    from ._motion_kernel import integrate

    direction = 1.0 if v_body >= 0 else -1.0
    if terrain.x is not None and terrain.h is not None and np.allclose(np.diff(terrain.x), terrain.x[1] - terrain.x[0]):
        # a uniformly sampled profile goes in as it is: the same heights and segment slopes
        ter_x, ter_h = terrain.x, np.ascontiguousarray(terrain.h)
        dx = float(ter_x[1] - ter_x[0])
    else:  # analytic or non-uniform: resampled finely along the stretch the foot can reach
        T = t[-1] - t[0]
        span = abs(v_body) * T * 1.5 + 0.5
        u0 = direction * x0 + min(direction * tabs.px.min(), direction * tabs.px.max()) - 0.2
        dx = 2.5e-4
        ter_x = u0 + np.arange(int(span / dx) + 2) * dx
        ter_h = np.ascontiguousarray(terrain.height(ter_x))
    ter_s = np.ascontiguousarray(np.diff(ter_h) / dx)
    c_motor = motor.stall_crank_torque / motor.no_load_omega
    I_min = float(np.min(tabs.I))
    if isinstance(load, ContactLoad):
        law = load.law
        is_hc = isinstance(law, HuntCrossley)
        if isinstance(law, HuntCrossley):
            k, npow, damp = law.k, law.n, law.alpha
        else:
            k, npow, damp = law.k, 1.0, law.c
        # stiffest plausible contact: penetration five times the static one
        d_max = 5 * law.penetration_for(load.weight)
        k_eff = (k * npow * d_max ** (npow - 1)) * tabs.foot_p1_max**2
        c_eff = law.mu * k * d_max**npow / law.v_eps * tabs.foot_p1_max**2
        law_id, mu, v_eps = (0 if is_hc else 1), law.mu, law.v_eps
        load_t0, load_dt, load_f = 0.0, 1.0, np.zeros(2)
    else:
        law_id, k, npow, damp, mu, v_eps, k_eff, c_eff = 2, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0
        load_t = np.linspace(t[0], t[-1], 8 * t.size)
        load_t0, load_dt, load_f = float(load_t[0]), float(load_t[1] - load_t[0]), np.ascontiguousarray(load.force(load_t))
    rate = max(np.sqrt(k_eff / I_min), (c_motor + c_eff) / I_min, 1e-9)
    dt = float(t[1] - t[0])
    substeps = int(min(max(np.ceil(dt * rate), 1), 5000))  # RK4 is stable to h * rate = 2.8
    th, om, al = (np.empty(t.size) for _ in range(3))
    st_phi = np.asarray(stance)[(sense * np.arange(np.size(stance))).astype(int) % np.size(stance)]  # at theta = sense phi
    st = np.ascontiguousarray(np.append(st_phi, st_phi[0]).astype(float))
    n = integrate(np.ascontiguousarray(t), 0.0, w0, substeps, tabs.I, tabs.dI, tabs.dV, tabs.px, tabs.py, tabs.p1x,
                  tabs.p1y, float(ter_x[0]), dx, ter_h, ter_s, direction, v_body, x0, body_y, law_id, k, npow, damp,
                  mu, v_eps, motor.stall_crank_torque, motor.no_load_omega, load_t0, load_dt, load_f, st, th, om, al)
    stalled = float(np.mod(sense * th[n - 1], 2 * np.pi)) if om[n - 1] <= 0 else None
    return sense * th[:n], sense * om[:n], sense * al[:n], stalled


def _contact(law: Any, terrain: Profile, X: Any, Y: Any, Vx: Any, Vy: Any, direction: float) -> tuple[Array, Array, Array, Array]:
    """Ground force (Fx, Fy), normal force and penetration for foot world states. The
    terrain is laid out along the walking direction (``u = direction * X``)."""
    h = terrain.height(direction * X)
    s = direction * terrain.slope(direction * X)
    cg = 1.0 / np.sqrt(1.0 + s * s)
    delta = (h - Y) * cg
    ddelta = (s * Vx - Vy) * cg
    fn = law.normal(delta, ddelta)
    vt = (Vx + s * Vy) * cg
    ft = law.friction(fn, vt)
    fx = (-s * fn + ft) * cg
    fy = (fn + s * ft) * cg
    return fx, fy, fn, delta


def _body_gait(model: Linkage, samples: int) -> tuple[float, float, BoolArray, Any, float]:
    """Mean dp_x/dtheta in stance, the ground level, the stance mask over a revolution, gait
    metrics and the mean foot x in stance (body frame)."""
    th = np.linspace(0.0, 2 * np.pi, samples, endpoint=False)
    kin = kinematics(model, th, 1.0)
    xy, v, _ = kin.point(model.names[model.foot])
    mask, _ = stance_mask(xy[:, 0], xy[:, 1], "band", None)
    return (float(np.mean(v[mask, 0])), float(np.min(xy[:, 1])), mask, gait_metrics(model, samples=samples),
            float(np.mean(xy[mask, 0])))


def _grade(terrain: Profile) -> float:
    """The large-scale rise per unit length the body follows: a slope's; 0 for every other profile
    (they are level on average, and the body keeps its height over them)."""
    return float(np.tan(terrain.params[0])) if terrain.kind == "slope" else 0.0


def _body_height(terrain: Profile, y0: float, v_body: float, x0: float, x_stance: float) -> float:
    """Body height at t = 0: over a slope, raised to the slope's height under the stance foot."""
    if terrain.kind != "slope":
        return y0
    direction = 1.0 if v_body >= 0 else -1.0
    return y0 + float(terrain.height(direction * (x0 + x_stance)))


def analyze(
    model: Linkage,
    *,
    terrain: Profile | None = None,
    motor: Motor | None = None,
    load: Load | None = None,
    cycles: int = 3,
    steps_per_cycle: int = 720,
    gravity: tuple[float, float] | None = None,
) -> MotionResult:
    """Drive ``model`` for ``cycles`` crank revolutions over ``terrain`` and record it.

    Parameters
    ----------
    terrain : a profile (flat ground by default)
    motor : :class:`IdealMotor` (default, 60 rpm) or :class:`DCMotor`
    load : :class:`ContactLoad` (default) or :class:`PrescribedLoad`
    cycles, steps_per_cycle : length and resolution of the record
    gravity : (2,) m/s^2; the model's own by default

    A DC motor that stalls stops the record there: ``summary["stalled"]`` is True and
    ``summary["stalled_at_deg"]`` gives the crank angle.
    """
    if not isinstance(model, Linkage):
        raise ModelError("analyze: needs a closed linkage (kind: linkage)")
    if isinstance(load, RecordedLoad) and isinstance(motor, DCMotor):
        raise ModelError("analyze: a recorded load is applied on the test rig at constant speed (IdealMotor)")
    if int(cycles) != cycles or cycles < 1 or int(steps_per_cycle) != steps_per_cycle or steps_per_cycle < 36:
        raise ModelError(f"cycles must be a whole number >= 1 and steps_per_cycle >= 36 (got {cycles}, {steps_per_cycle})")
    check_full_rotation(model)
    terrain = flat() if terrain is None else terrain
    motor = IdealMotor() if motor is None else motor
    load = ContactLoad() if load is None else load
    g = model.gravity if gravity is None else gravity
    foot = model.names[model.foot]
    dxdth_stance, ground_level, stance_rev, gait, x_stance = _body_gait(model, 3600)

    if isinstance(load, ContactLoad):
        body_y0 = -ground_level - load.law.penetration_for(load.weight)
    else:
        body_y0 = -ground_level

    def ground_force(t: Any, X: Any, Y: Any, Vx: Any, Vy: Any, th: Any) -> tuple[Any, Any, Any, Any]:
        if isinstance(load, ContactLoad):
            return _contact(load.law, terrain, X, Y, Vx, Vy, 1.0 if v_body >= 0 else -1.0)
        if isinstance(load, RecordedLoad):
            rfx, rfy = load.force(th)
            return rfx, rfy, np.hypot(rfx, rfy), np.zeros_like(rfx)
        idx = (np.mod(th, 2 * np.pi) / (2 * np.pi) * stance_rev.size).astype(int) % stance_rev.size
        on = stance_rev[idx]
        fy = np.where(on, load.force(np.atleast_1d(np.asarray(t, float))).reshape(np.shape(t)), 0.0)
        return np.zeros_like(fy), fy, fy, np.zeros_like(fy)

    stalled_at: float | None = None
    sense = model.sense
    if isinstance(motor, IdealMotor):
        omega = motor.omega
        T = cycles * 2 * np.pi / omega
        t = np.linspace(0.0, T, cycles * steps_per_cycle + 1)
        theta = sense * omega * t
        w = np.full(t.shape, sense * omega)
        a = np.zeros(t.shape)
        v_body = -sense * omega * dxdth_stance
    else:
        # operating point: the DC curve against the mean load torque at the no-load speed
        w_nl = motor.no_load_omega
        probe = analyze(model, terrain=flat(), motor=IdealMotor(rpm=w_nl * 60 / (2 * np.pi)), load=load,
                        cycles=1, steps_per_cycle=360, gravity=g)
        tau_mean = probe.summary["energy_per_cycle_J"] / (2 * np.pi)
        w_op = max(w_nl * (1.0 - tau_mean / motor.stall_crank_torque), 0.05 * w_nl)
        tabs = _tables(model, g, motor, 3600)
        for _ in range(3):  # the body speed follows the crank's mean speed on this ground
            v_body = -sense * w_op * dxdth_stance
            T = cycles * 2 * np.pi / w_op
            t = np.linspace(0.0, T, cycles * steps_per_cycle + 1)
            x0 = _start_x(v_body, tabs.px)
            by = np.array([_body_height(terrain, body_y0, v_body, x0, x_stance), abs(v_body) * _grade(terrain)])
            theta, w, a, stalled_at = _integrate_dc(tabs, t, w_op, v_body, by, x0, terrain, load, motor, stance_rev, sense)
            if stalled_at is not None or theta.size < 2:
                break
            w_mean = sense * (theta[-1] - theta[0]) / (t[theta.size - 1] - t[0])
            converged = abs(w_mean - w_op) < 5e-3 * w_op
            w_op = w_mean
            if converged:
                break
        t = t[: theta.size]
        if t.size < 2:
            raise ModelError(f"{model.name}: the motor stalls at once ({motor.describe()}); it cannot start this leg")

    kin = kinematics(model, np.mod(theta, 2 * np.pi), 1.0, 0.0)
    p, p1, p2 = kin.point(foot)
    v_rel = w[:, None] * p1
    a_rel = a[:, None] * p1 + (w * w)[:, None] * p2
    x0 = _start_x(v_body, p[:, 0])
    body_x = x0 + v_body * t
    body_y = _body_height(terrain, body_y0, v_body, x0, x_stance) + abs(v_body) * _grade(terrain) * t
    X, Y = body_x + p[:, 0], body_y + p[:, 1]
    Vx, Vy = v_body + v_rel[:, 0], abs(v_body) * _grade(terrain) + v_rel[:, 1]
    fx, fy, fn, delta = ground_force(t, X, Y, Vx, Vy, theta)
    F = np.stack([fx, fy], axis=-1)
    tau = crank_torque(model, np.mod(theta, 2 * np.pi), w, a, external_forces={foot: F}, gravity=g)
    tau_ground = -np.sum(F * p1, axis=-1)
    if isinstance(motor, DCMotor):  # delivered to the linkage: the rotor takes G^2 J alpha of the motor's torque
        tau_dc = sense * motor.torque(sense * w)  # the motor's curve along its own sense of rotation
        tau_motor = tau_dc - motor.reflected_inertia * a
        power = tau_dc * w
    else:
        tau_motor = tau
        power = tau * w
    series = {
        "t": t, "crank_angle": theta, "crank_speed": w, "crank_accel": a,
        "foot_x_body": p[:, 0], "foot_y_body": p[:, 1], "foot_vx_body": v_rel[:, 0], "foot_vy_body": v_rel[:, 1],
        "foot_ax_body": a_rel[:, 0], "foot_ay_body": a_rel[:, 1], "foot_x_world": X, "foot_y_world": Y,
        "foot_vx_world": Vx, "foot_vy_world": Vy, "foot_ax_world": a_rel[:, 0], "foot_ay_world": a_rel[:, 1],
        "body_x": body_x, "body_y": body_y, "terrain_height": terrain.height((1.0 if v_body >= 0 else -1.0) * X),
        "ground_force_x": fx, "ground_force_y": fy,
        "normal_force": fn, "penetration": delta, "contact": (fn > 0).astype(float),
        "crank_torque": tau_motor, "torque_ground": tau_ground, "motor_power": power,
    }
    summary = _summary(model, series, gait, motor, stalled_at, g, tau)
    desc = terrain.description
    return MotionResult(model=model.name, terrain=desc, motor=motor.describe(), load=load.describe(),
                        series={k: np.asarray(v, float) for k, v in series.items()}, summary=summary)


def _trapz(y: Array, x: Array) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


def _summary(model: Linkage, s: dict[str, Array], gait: Any, motor: Motor, stalled_at: float | None,
             g: Any, tau_required: Array) -> dict[str, Any]:
    t, th, w, tau = s["t"], s["crank_angle"], s["crank_speed"], s["crank_torque"]
    revs = abs(th[-1] - th[0]) / (2 * np.pi)
    work = _trapz(s["motor_power"], t)
    pos = _trapz(np.maximum(s["motor_power"], 0.0), t)
    ground_work = -_trapz(s["torque_ground"] * w, t)  # work of the ground force on the leg (body frame)
    # the hip is moved at an imposed velocity: the rails carrying it do the work that the ground
    # force does against that velocity, -int F . v_body dt (zero on a fixed hip)
    v_body = np.stack([np.gradient(s["body_x"], t), np.gradient(s["body_y"], t)], axis=-1) if t.size > 1 else np.zeros((t.size, 2))
    imposed = -_trapz(np.sum(np.stack([s["ground_force_x"], s["ground_force_y"]], axis=-1) * v_body, axis=-1), t)
    eq = equivalent_inertia(model, np.mod(th[[0, -1]], 2 * np.pi), gravity=g)
    extra = motor.reflected_inertia if isinstance(motor, DCMotor) else 0.0
    ke = 0.5 * (eq.I_eq + extra) * w[[0, -1]] ** 2
    # potential energy change from dV/dtheta integrated along the motion
    eqs = equivalent_inertia(model, np.mod(th, 2 * np.pi), gravity=g)
    dV = _trapz(eqs.dV * w, t)
    mean_abs = float(np.mean(np.abs(tau)))
    out: dict[str, Any] = {
        "model": model.name,
        "stance_definition": gait.stance,
        "stroke_m": float(gait.stroke),
        "stride_length_m": float(gait.stride_length),
        "step_height_m": float(gait.step_height),
        "path_width_m": float(gait.path_width),
        "duty_factor": float(gait.duty_factor),
        "stance_straightness_rms_m": float(gait.stance_straightness_rms),
        "stance_speed_cv": float(gait.stance_speed_cv),
        "min_transmission_angle_deg": float(np.degrees(gait.min_transmission_angle)),
        "duration_s": float(t[-1] - t[0]),
        "cycles": float(revs),
        "torque_peak_Nm": float(np.max(np.abs(tau))),
        "torque_max_Nm": float(np.max(tau)),
        "torque_min_Nm": float(np.min(tau)),
        "torque_mean_Nm": float(np.mean(tau)),
        "torque_rms_Nm": float(np.sqrt(np.mean(tau**2))),
        "torque_ripple": float((np.max(tau) - np.min(tau)) / mean_abs) if mean_abs > 0 else 0.0,
        "energy_per_cycle_J": work / revs if revs > 0 else 0.0,
        "positive_work_per_cycle_J": pos / revs if revs > 0 else 0.0,
        "ground_work_J": ground_work,
        "imposed_motion_work_J": imposed,
        "energy_balance_residual_J": work + ground_work - (float(ke[1] - ke[0]) + dV),
        "peak_power_W": float(np.max(s["motor_power"])),
        "mean_crank_speed_rpm": float(model.sense * np.mean(w) * 60 / (2 * np.pi)),  # along the crank's sense
        "crank_sense": "counter-clockwise" if model.sense > 0 else "clockwise",
        "mean_speed_mps": float(abs(s["body_x"][-1] - s["body_x"][0]) / max(t[-1] - t[0], 1e-300)),
        "distance_walked_m": float(abs(s["body_x"][-1] - s["body_x"][0])),
        "contact_fraction": float(np.mean(s["contact"])),
        "peak_normal_force_N": float(np.max(s["normal_force"])),
        "stalled": stalled_at is not None,
        "stalled_at_deg": None if stalled_at is None else float(np.degrees(stalled_at)),
    }
    if isinstance(motor, DCMotor):
        # the torque the motor delivers against the one the motion needs (integration and tabulation error)
        out["torque_model_mismatch_Nm"] = float(np.max(np.abs(tau_required - tau)))
    return out
