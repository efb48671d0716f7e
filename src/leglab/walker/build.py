"""A walking machine (or one leg on a fixed hip) as a MuJoCo model, built with :class:`mujoco.MjSpec`.

:func:`build` composes small steps, each adding one part of the model (never by templating
XML):

- the chassis with a free joint (or welded to the world for a test rig), placed on the
  ground in its quasi-static pose at shaft angle 0;
- one crankshaft body per crank axis on a hinge, carrying every crank of that axis at its
  phase (several axes are tied 1:1 by an ``equality joint``: a lossless chain or timing belt);
- each leg's links as bodies on hinges along the spanning tree of :func:`.leg_tree.leg_tree`;
  every other pin is closed by an ``equality connect``; masses, centres of mass and in-plane
  inertias are exactly :func:`leglab.linkage.mass_properties` (what ``crank_torque`` uses);
  the out-of-plane inertias, which only the machine's roll and yaw feel, are those of a thin
  plate, ``I_xx = I_zz = I_yy / 2``; a bar implied by a dyad but not listed as a link gets
  1e-6 of its leg's mass, 1 mg in a leg without any (MuJoCo needs a mass on every moving body);
- a sphere at every foot that alone touches the ground; the ground (:mod:`.ground`);
- the motor: a DC motor as MuJoCo's stateless ``dcmotor`` law written as a ``general``
  affine actuator, ``tau = f G [(k / R) (V - k G omega) - k i0 s]`` with ``f = eta`` while
  the motor drives the crank and ``1 / eta_back`` while the legs drive the motor (the
  regime is set before every step by :func:`leglab.walker.simulate.simulate`'s motor law,
  :func:`set_dc_regime`; identical to ``dcmotor`` with ``eta = 1``, ``i0 = 0``), with the
  rotor's ``G^2 J`` as the shaft's armature; or, for the paper's constant input, a stiff position-velocity servo tracking
  ``theta = omega t``.

Solver: Newton, implicit-fast integration, equality constraints with ``solref = (2 dt, 1)``
and ``solimp = (0.99, 0.999, 0.001)`` (see :mod:`leglab.walker.mujoco` for the accuracy).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import mujoco
import numpy as np

from .._types import Array
from ..drive import DCMotor, IdealMotor
from ..drive.motors import DriveRegime
from ..errors import ModelError
from ..linkage.assemble import assemble_numpy
from ..linkage.dynamics import com_positions, equivalent_inertia, mass_properties
from ..linkage.model import Linkage
from ..spatial import quat_from_rpy
from ..terrain.tracks import Terrain, Tracks
from .ground import Ground, _terrain_span, add_ground, contact_kw, ground, resolve
from .leg_tree import GROUND, SHAFT, Closure, leg_tree
from .model import Chassis, Leg, Walker, walker
from .rest import RestPose, rest_turn

__all__ = ["Built", "build", "to_xml", "loop_errors", "check_dt", "set_dc_regime"]

_G = mujoco.mjtGeom
_J = mujoco.mjtJoint


@dataclass(frozen=True, eq=False)
class Built:
    """A compiled model and the indices :func:`leglab.walker.simulate.simulate` reads."""

    spec: Any
    model: Any
    walker: Walker
    chassis: int
    shaft_joint: int
    shaft_dof: int
    foot_geoms: tuple[int, ...]
    foot_bodies: tuple[int, ...]
    chassis_geom: int
    connects: tuple[int, ...]
    drive: str  # "dc" or "ideal"
    servo: tuple[float, float] = (0.0, 0.0)  # kp, kv of the ideal motor
    fixed: bool = False


@dataclass(frozen=True)
class _Pose:
    """Where the chassis starts: position (m) and pitch, roll (rad)."""

    x: float
    z: float
    pitch: float
    roll: float


def check_dt(dt: float) -> None:
    if not (np.isfinite(dt) and 1e-6 <= dt <= 0.01):
        raise ModelError(f"dt: expected a time step between 1e-6 and 0.01 s, got {dt}")


def _leg_geometry(leg: Leg, drive: float, props: Any) -> tuple[Array, Array]:
    """Body-frame positions (J, 3) of every point of the leg at shaft angle 0 and the centre
    of mass of each of its links there (L, 3), from its linkage's mass properties."""
    link = leg.linkage
    psi0 = float(np.mod(leg.linkage_angle(np.array([0.0]), drive)[0], 2 * np.pi))
    asm = assemble_numpy(link, [psi0])  # one angle: NumPy, not the compiled kernel
    if not asm.ok[0]:
        raise ModelError(f"leg {leg.name!r} does not assemble at shaft angle 0")
    xy = asm.xy[0]
    return leg.to_body(xy), leg.to_body(com_positions(link, xy, props.com_local))


def _inertial(body: Any, mass: float, com: Array, I_planar: float) -> None:
    body.mass = float(mass)
    body.ipos = [float(v) for v in com]
    body.inertia = [0.5 * I_planar * (1 + 1e-9), I_planar, 0.5 * I_planar * (1 + 1e-9)]
    body.explicitinertial = True


def _capsules(body: Any, pts: list[Array], origin: Array, radius: float, rgba: list[float]) -> None:
    """The link drawn as capsules between its points (visual only); two points in one place
    (a foot on a pin) give no capsule, and a link all in one place is a sphere."""
    drawn = 0
    for a, b in zip(pts, pts[1:] + pts[:1] if len(pts) > 2 else pts[1:], strict=False):
        if np.linalg.norm(b - a) <= 1e-3 * radius:
            continue  # MuJoCo refuses a capsule whose ends meet
        body.add_geom(type=_G.mjGEOM_CAPSULE, fromto=[*(a - origin), *(b - origin)], size=[radius, 0, 0],
                      contype=0, conaffinity=0, rgba=rgba, group=1)
        drawn += 1
    if not drawn:
        body.add_geom(type=_G.mjGEOM_SPHERE, pos=[*(pts[0] - origin)], size=[radius, 0, 0], contype=0, conaffinity=0,
                      rgba=rgba, group=1)


# --- the machine and its pose ---------------------------------------------------------------


def _as_walker(machine: Walker | Linkage, motor: IdealMotor | DCMotor | None, fixed: bool) -> tuple[Walker, bool]:
    """A walker as it is; a linkage as one leg on a fixed hip (then ``fixed`` is True)."""
    if not isinstance(machine, Linkage):
        return machine, fixed
    if any(s.kind.value == "slider" for s in machine.steps):
        raise ModelError(f"{machine.name}: slider (RRP) joints are not supported by the MuJoCo layer yet")
    one = walker(machine.name, [Leg(name="leg", linkage=machine)], Chassis(mass=1.0, size=(0.05, 0.02, 0.02)),
                 motor=motor, foot_radius=0.002)
    # on a fixed hip the shaft turns the way the linkage's own crank does (its sense), as on
    # the test rig of leglab.rig, not the way that would walk a free machine towards +x
    return replace(one, drive=float(machine.sense)), True


def _new_spec(w: Walker, dt: float) -> Any:
    """An empty model with the solver options, the offscreen size and a light."""
    spec = mujoco.MjSpec()
    spec.modelname = w.name
    spec.compiler.degree = False
    opt = spec.option
    opt.timestep = dt
    opt.gravity = [0.0, 0.0, -w.gravity]
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.solver = mujoco.mjtSolver.mjSOL_NEWTON
    opt.iterations = 100
    opt.tolerance = 1e-10
    opt.enableflags |= int(mujoco.mjtEnableBit.mjENBL_ENERGY)
    spec.visual.global_.offwidth = 960
    spec.visual.global_.offheight = 540
    spec.worldbody.add_light(pos=[0, 0, 2], dir=[0, 0, -1])
    return spec


def _start_pose(rest: RestPose | None, terrain: Tracks | None, distance: float) -> _Pose:
    """The quasi-static pose at shaft angle 0 (``rest``: the machine's resting turn; None: a
    fixed hip), standing on the ground at the terrain's start."""
    if rest is None:
        return _Pose(0.0, 0.0, 0.0, 0.0)
    z0, pitch0, roll0 = float(rest.height[0]), float(rest.pitch[0]), float(rest.roll[0])
    feet_x = rest.feet_dx
    span = _terrain_span(terrain) if terrain is not None else None
    x0 = (span[0] + 0.05 - float(feet_x.min())) if span is not None else 0.0
    if span is not None and x0 + float(feet_x.max()) + distance > span[1]:
        short = x0 + float(feet_x.max()) + distance - span[1]
        raise ModelError(f"terrain: the profile ends {short:.3g} m short of the walk (covers x = {span[0]:.3g} to "
                         f"{span[1]:.3g} m; the walk needs about {distance:.3g} m ahead of the start): "
                         "generate a longer profile or walk for less time")
    # start on the terrain's height under the body
    if terrain is not None:
        z0 += max(float(np.max(p.height(x0 + feet_x[0]))) for p in terrain.profiles)
    z0 += 2e-4
    return _Pose(x0, z0, pitch0, roll0)


# --- the parts ------------------------------------------------------------------------------


def _add_chassis(spec: Any, ch: Chassis, g: Ground, pose: _Pose, fixed: bool) -> Any:
    """The chassis body (free, or welded to the world when ``fixed``) and its box."""
    # R = Ry(pitch) Rx(roll): the quaternion product q_y q_x
    chassis = spec.worldbody.add_body(name="chassis", pos=[pose.x, 0.0, pose.z],
                                      quat=quat_from_rpy(pose.roll, pose.pitch).tolist())
    if not fixed:
        chassis.add_freejoint(name="root")
    chassis.mass = ch.mass
    chassis.ipos = [*ch.com_point]
    I = ch.inertia_matrix
    chassis.fullinertia = [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]
    chassis.explicitinertial = True
    cg = chassis.add_geom(name="chassis", type=_G.mjGEOM_BOX, size=[s / 2 for s in ch.size], pos=[*ch.center],
                          contype=2, conaffinity=0, rgba=[0.8, 0.6, 0.3, 0.6])
    cg.friction = [g.mu, 0.005, 0.0001]
    return chassis


def _add_shaft(chassis: Any, k: int, piv: Array, w: Walker, motor: IdealMotor | DCMotor) -> tuple[Array, Any]:
    """Crankshaft ``k`` on a hinge at the crank pivot ``piv``; the first carries the rotor."""
    sb = chassis.add_body(name=f"shaft{k}", pos=[piv[0], 0.0, piv[2]])
    sb.add_joint(name=f"shaft{k}", type=_J.mjJNT_HINGE, axis=[0, -w.drive, 0],
                 armature=_rotor_inertia(w, motor) if k == 0 else 0.0)
    _inertial(sb, 1e-9, np.zeros(3), 1e-15)
    return np.array([piv[0], 0.0, piv[2]]), sb


def _add_shafts_and_legs(spec: Any, chassis: Any, w: Walker, motor: IdealMotor | DCMotor) -> list[tuple[str, str, Array]]:
    """One shaft per crank axis, every leg on its shaft, the belts tying the shafts; returns
    the feet (geom name, body name, position in that body)."""
    shafts: list[tuple[Array, Any]] = []
    eqs: dict[str, Any] = {}
    feet: list[tuple[str, str, Array]] = []
    props: dict[int, Any] = {}  # the mass properties of each distinct linkage, computed once
    for leg in w.legs:
        piv = leg.crank_pivot()
        hit = next((s for s in shafts if np.allclose(s[0][[0, 2]], piv[[0, 2]], atol=1e-9)), None)
        if hit is None:
            hit = _add_shaft(chassis, len(shafts), piv, w, motor)
            shafts.append(hit)
        if id(leg.linkage) not in props:
            props[id(leg.linkage)] = mass_properties(leg.linkage)
        _add_leg(spec, chassis, hit[1], hit[0], leg, w, eqs, feet, props[id(leg.linkage)])
    for k in range(1, len(shafts)):
        spec.add_equality(name=f"belt{k}", type=mujoco.mjtEq.mjEQ_JOINT, name1=f"shaft{k}", name2="shaft0",
                          data=[0, 1, 0, 0, 0] + [0] * 7)
    return feet


def _negligible_body(leg_mass: float, pts: list[Array], leg_pts: Array) -> tuple[float, float]:
    """(mass, in-plane inertia) of a link without mass: 1e-6 of its leg's mass (1 mg in a leg
    without any), with the inertia of a bar of that mass as long as the link (as the whole leg,
    for a link whose points are all in one place)."""
    m = 1e-6 * leg_mass if leg_mass > 0 else 1e-6
    L = max(float(np.linalg.norm(b - a)) for a in pts for b in pts)
    if L <= 0:
        L = float(np.ptp(leg_pts, axis=0).max())
    return m, m * max(L, 1e-3) ** 2 / 12


def _add_link(parent: Any, parent_origin: Array, leg: Leg, b: int, at: int, hinge: bool, P3: Array, C3: Array,
              props: Any, radius: float) -> tuple[Any, Array]:
    """Link ``b`` of ``leg`` as a body at its point ``at`` (on a hinge there if ``hinge``)."""
    link = leg.linkage
    body = link.bodies[b]
    o = P3[at]
    mb = parent.add_body(name=f"{leg.name}.{body.name}", pos=[*(o - parent_origin)])
    if hinge:
        mb.add_joint(name=f"{leg.name}.{body.name}@{link.names[at]}", type=_J.mjJNT_HINGE, axis=[0, -1, 0])
    m = float(props.mass[b])
    I = float(props.inertia[b])
    if m <= 0:  # MuJoCo needs a mass and an inertia on every moving body: a negligible one
        m, I = _negligible_body(float(np.sum(props.mass)), [P3[i] for i in body.points], P3)
    _inertial(mb, m, C3[b] - o, I)
    _capsules(mb, [P3[i] for i in body.points], o, radius, [0.2, 0.45, 0.8, 1])
    return mb, o


def _add_closure(spec: Any, leg: Leg, c: Closure, anchor: Array, eq: dict[str, Any]) -> None:
    """The ``equality connect`` of one loop closure, anchored at ``anchor`` in its first body."""
    link = leg.linkage
    name1 = f"{leg.name}.{link.bodies[c.body].name}"
    name2 = "chassis" if c.other == GROUND else f"{leg.name}.{link.bodies[c.other].name}"
    e = spec.add_equality(name=f"{leg.name}.loop@{link.names[c.point]}.{len(eq)}", type=mujoco.mjtEq.mjEQ_CONNECT,
                          objtype=mujoco.mjtObj.mjOBJ_BODY, name1=name1, name2=name2)
    e.data[0:3] = [*anchor]
    eq[e.name] = e


def _add_leg(spec: Any, chassis: Any, shaft: Any, shaft_origin: Array, leg: Leg, w: Walker, eq: dict[str, Any],
             feet: list[tuple[str, str, Array]], props: Any) -> None:
    """The leg's links along its spanning tree, its loop closures (named into ``eq``) and its
    foot (appended to ``feet``)."""
    link = leg.linkage
    P3, C3 = _leg_geometry(leg, w.drive, props)
    tree, closures = leg_tree(link, name=leg.name)
    radius = 0.012 * float(np.max(np.ptp(P3[:, [0, 2]], axis=0)))
    mj: dict[int, Any] = {GROUND: chassis, SHAFT: shaft}
    origin: dict[int, Array] = {GROUND: np.zeros(3), SHAFT: shaft_origin}
    for t in tree.edges:
        mj[t.child], origin[t.child] = _add_link(mj[t.parent], origin[t.parent], leg, t.child, t.point, t.hinge,
                                                 P3, C3, props, radius)
    for c in closures:
        _add_closure(spec, leg, c, P3[c.point] - origin[c.body], eq)
    f, fb = link.foot, tree.foot_body
    feet.append((f"{leg.name}.foot", f"{leg.name}.{link.bodies[fb].name}", P3[f] - origin[fb]))


def _tune_joints(spec: Any, dt: float, joint_damping: float) -> None:
    """The equality constraints' softness (scaled with dt) and the hinges' damping."""
    for e in spec.equalities:
        e.solref = [2 * dt, 1.0]
        e.solimp = [0.99, 0.999, 0.001, 0.5, 2.0]
    if joint_damping > 0:
        for j in spec.joints:
            if j.type == _J.mjJNT_HINGE:
                # MuJoCo 4 gives each joint a damping polynomial (the linear coefficient first,
                # dof_damping); earlier versions one number
                poly = np.atleast_1d(np.asarray(j.damping, float)).copy()
                poly[0] = joint_damping
                j.damping = poly if np.ndim(j.damping) else joint_damping


def _add_feet(spec: Any, feet: list[tuple[str, str, Array]], w: Walker, g: Ground) -> None:
    r = w.foot_radius if w.foot_radius > 0 else 0.002
    for name, body, local in feet:
        b = spec.body(body)
        b.add_geom(name=name, type=_G.mjGEOM_SPHERE, size=[r, 0, 0], pos=[*local], contype=1, conaffinity=0,
                   condim=3, **contact_kw(g), rgba=[0.1, 0.1, 0.1, 1])


def _add_motor(spec: Any, w: Walker, motor: IdealMotor | DCMotor, dt: float) -> tuple[str, tuple[float, float]]:
    """The actuator on ``shaft0``; returns the drive kind and the servo gains (kp, kv)."""
    act = spec.add_actuator(name="motor", target="shaft0", trntype=mujoco.mjtTrn.mjTRN_JOINT)
    act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
    act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
    if isinstance(motor, DCMotor):
        act.gear[0] = motor.gear_ratio
        set_dc_regime(act.gainprm, act.biasprm, motor, motor.regime(0.0))
        act.ctrlrange = [-motor.voltage, motor.voltage]
        return "dc", (0.0, 0.0)
    I_ref = _rotor_inertia(w, motor)
    # a stiff velocity loop (MuJoCo's implicit-fast step integrates the velocity gain
    # implicitly, so it may be as stiff as one step) and a slow position loop against drift
    kv = 10.0 * I_ref / dt
    kp = 2.0 * kv
    act.gainprm[0] = kp
    act.biasprm[:3] = [0.0, -kp, -kv]
    return "ideal", (kp, kv)


def set_dc_regime(gainprm: Any, biasprm: Any, motor: DCMotor, r: DriveRegime) -> None:
    """The actuator's affine law ``G (gain V + b0 + b2 G omega)`` for regime ``r`` of a DC
    gearmotor (:meth:`~leglab.drive.DCMotor.affine`), written into a spec's or a compiled
    model's parameter rows (the engine integrates its velocity term implicitly)."""
    g, b0, b1 = motor.affine(r)
    G = motor.gear_ratio
    gainprm[0] = g / G
    biasprm[0] = b0 / G
    biasprm[2] = b1 / (G * G)


def _compiled(spec: Any, w: Walker, feet: list[tuple[str, str, Array]], drive: str, servo: tuple[float, float],
              fixed: bool) -> Built:
    try:
        model = spec.compile()
    except Exception as exc:  # mujoco raises ValueError with its compiler's message
        raise ModelError(f"{w.name}: MuJoCo cannot compile the model: {exc}") from None
    foot_geoms = tuple(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, n) for n, _, _ in feet)
    foot_bodies = tuple(int(model.geom_bodyid[gid]) for gid in foot_geoms)
    connects = tuple(i for i in range(model.neq) if model.eq_type[i] == mujoco.mjtEq.mjEQ_CONNECT)
    sj = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "shaft0")
    return Built(spec=spec, model=model, walker=w, chassis=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "chassis"),
                 shaft_joint=sj, shaft_dof=int(model.jnt_dofadr[sj]), foot_geoms=foot_geoms, foot_bodies=foot_bodies,
                 chassis_geom=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "chassis"),
                 connects=connects, drive=drive, servo=servo, fixed=fixed)


def build(
    machine: Walker | Linkage,
    *,
    terrain: Terrain | None = None,
    ground_preset: str | Ground = "hard_floor",
    motor: IdealMotor | DCMotor | None = None,
    dt: float = 2.5e-4,
    fixed: bool = False,
    distance: float = 1.0,
    joint_damping: float = 0.0,
) -> Built:
    """The MuJoCo model of a machine (or of one linkage on a fixed hip, ``fixed=True``).

    ``terrain``: a profile, or ``(left, right)`` profiles for two independent tracks
    (:class:`~leglab.terrain.Tracks`);
    ``distance``: the length of ground (m) the walk needs ahead of its start (sampled
    terrains must cover it: a shorter one is an error that says by how much)."""
    w, fixed = _as_walker(machine, motor, fixed)
    motor = w.motor if motor is None else motor
    check_dt(dt)
    rest = None if fixed else rest_turn(w)  # one resting turn: the start pose and the feet that carry it
    g = resolve(ground(ground_preset), w, dt, rest=rest)
    tracks = None if terrain is None else Tracks.of(terrain)
    spec = _new_spec(w, dt)
    pose = _start_pose(rest, tracks, distance)
    chassis = _add_chassis(spec, w.chassis, g, pose, fixed)
    feet = _add_shafts_and_legs(spec, chassis, w, motor)
    _tune_joints(spec, dt, joint_damping)
    _add_feet(spec, feet, w, g)
    if not fixed:
        add_ground(spec, tracks, g, w, pose.x, distance)
    drive, servo = _add_motor(spec, w, motor, dt)
    return _compiled(spec, w, feet, drive, servo, fixed)


def _rotor_inertia(w: Walker, motor: IdealMotor | DCMotor) -> float:
    """The shaft's rotor: a DC motor's ``G^2 J``; for the ideal speed source a flywheel as
    large as the legs' largest reduced inertia (it steadies the servo; the torque reported
    is the one delivered to the legs, rotor excluded)."""
    if isinstance(motor, DCMotor):
        return motor.reflected_inertia
    th = np.linspace(0, 2 * np.pi, 90, endpoint=False)
    return max(sum(float(np.max(equivalent_inertia(leg.linkage, th, gravity=(0.0, -w.gravity)).I_eq)) for leg in w.legs), 1e-9)


def to_xml(machine: Walker | Linkage, **kwargs: Any) -> str:
    """The MJCF text of :func:`build`'s model (a walker, or a linkage on a fixed hip)."""
    return str(build(machine, **kwargs).spec.to_xml())


def loop_errors(b: Built, d: Any) -> Array:
    """Distance (m) between the two anchors of every loop-closing constraint."""
    m = b.model
    idx = np.array(b.connects, int)
    if idx.size == 0:
        return np.zeros(0)
    b1, b2 = m.eq_obj1id[idx], m.eq_obj2id[idx]
    p1 = d.xpos[b1] + np.einsum("kij,kj->ki", d.xmat[b1].reshape(-1, 3, 3), m.eq_data[idx, 0:3])
    p2 = d.xpos[b2] + np.einsum("kij,kj->ki", d.xmat[b2].reshape(-1, 3, 3), m.eq_data[idx, 3:6])
    return np.linalg.norm(p1 - p2, axis=-1)
