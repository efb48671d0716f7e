"""MJCF (MuJoCo) files: serial chains, linkages on a fixed hip, walkers; built with ``MjSpec``.

- A serial chain (:func:`chain_spec`) becomes one body per link, nested, in the general
  form of the chain (:func:`leglab.chain.to_general`): body ``i`` sits at ``placement[i]``
  in its parent (the base transform joins the first), so MuJoCo's body frames are leglab's
  link frames; each joint is a ``hinge`` or ``slide`` along the body's z axis with its range,
  armature, damping (viscous) and frictionloss (Coulomb); each body carries its mass, centre
  of mass and full inertia; a site marks the tool frame (and one the base). Gravity is
  leglab's, rotated into the world. MuJoCo asks every moving body for a mass and an inertia
  that could be a rigid body's (``A + B >= C``): bodies that have none get 1e-9 of each
  (``compiler.boundmass`` / ``boundinertia``) and ``balanceinertia`` evens out the rest,
  which leaves the kinematics exact and the dynamics of physical inertias unchanged.
- A linkage (:func:`to_mjcf` of a :class:`~leglab.linkage.Linkage`) is the hip-fixed test rig
  that :func:`leglab.walker.mujoco.build` makes (its links as bodies on hinges along a
  spanning tree, every other pin closed by an ``equality connect``, the crank on a servo);
  :func:`linkage_qpos` gives the joint positions of leglab's own solution at a shaft angle.
- A walker is :func:`leglab.walker.mujoco.to_xml`'s machine.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from .._extras import missing
from .._types import Array
from ..chain.model import MAX_LENGTH, SerialChain, to_general
from ..errors import ModelError
from ..safefile import atomic_write, check_file_target

__all__ = ["chain_spec", "to_mjcf", "write_mjcf", "linkage_qpos"]


def _quat(R: Array) -> list[float]:
    import mujoco

    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, float).ravel())
    return [float(v) for v in q]


def chain_spec(model: SerialChain) -> Any:
    """The :class:`mujoco.MjSpec` of a serial chain (see the module notes)."""
    import mujoco

    g = to_general(model)
    assert g.placement is not None
    spec = mujoco.MjSpec()
    spec.modelname = g.name
    spec.compiler.degree = False
    spec.compiler.balanceinertia = True
    spec.compiler.boundmass = 1e-9
    spec.compiler.boundinertia = 1e-9
    spec.option.gravity = [float(v) for v in g.base[:3, :3] @ g.gravity]
    wb = spec.worldbody
    wb.add_site(name=g.link_names[0], pos=[float(v) for v in g.base[:3, 3]], quat=_quat(g.base[:3, :3]))
    parent = wb
    for i in range(g.n):
        T = g.base @ g.placement[0] if i == 0 else g.placement[i]
        body = parent.add_body(name=g.link_names[i + 1], pos=[float(v) for v in T[:3, 3]], quat=_quat(T[:3, :3]))
        pris = bool(g.prismatic[i])
        kw: dict[str, Any] = dict(name=g.joint_names[i], axis=[0.0, 0.0, 1.0], armature=float(g.armature[i]),
                                  damping=float(g.viscous[i]), frictionloss=float(g.coulomb[i]),
                                  type=mujoco.mjtJoint.mjJNT_SLIDE if pris else mujoco.mjtJoint.mjJNT_HINGE)
        lo, hi = (float(v) for v in g.qlim[i])
        if lo == hi:  # a zero-width range (a URDF's lower = upper): MuJoCo's way to hold a joint is an equality
            kw.update(limited=mujoco.mjtLimited.mjLIMITED_FALSE)
            spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=g.joint_names[i], data=[lo] + [0.0] * 11)
        elif np.isfinite(lo) or np.isfinite(hi):
            big = MAX_LENGTH if pris else 1e6
            kw.update(range=[max(lo, -big), min(hi, big)], limited=mujoco.mjtLimited.mjLIMITED_TRUE)
        else:
            kw.update(limited=mujoco.mjtLimited.mjLIMITED_FALSE)
        body.add_joint(**kw)
        I = g.inertia[i]
        body.mass = float(g.mass[i])
        body.ipos = [float(v) for v in g.com[i]]
        body.fullinertia = [float(I[0, 0]), float(I[1, 1]), float(I[2, 2]), float(I[0, 1]), float(I[0, 2]), float(I[1, 2])]
        body.explicitinertial = True
        parent = body
    parent.add_site(name=g.tool_name, pos=[float(v) for v in g.tool[:3, 3]], quat=_quat(g.tool[:3, :3]))
    return spec


def _compile_check(spec: Any, name: str) -> Any:
    try:
        return spec.compile()
    except Exception as exc:  # MuJoCo's compiler raises ValueError with its message
        raise ModelError(f"{name}: MuJoCo cannot compile the model: {' '.join(str(exc).split())[:300]}") from None


def _full_precision(xml: str, m: Any) -> str:
    """MuJoCo's writer keeps six significant digits; put back every number that places a
    body, joint, site, named geom, loop-closing anchor or the actuator, from the compiled model
    ``m`` (shortest round-trip form), so the file's kinematics are leglab's to round-off."""
    import mujoco

    try:
        from lxml import etree
    except ImportError as exc:
        raise missing("export", "MJCF export", exc) from None

    root = etree.fromstring(xml.encode())
    obj = mujoco.mjtObj

    def put(el: Any, attr: str, values: Any, always: bool = False) -> None:
        vals = np.atleast_1d(np.asarray(values, float))
        old = el.get(attr)
        if old is None and not always:
            return
        k = len(old.split()) if old is not None else vals.size
        el.set(attr, " ".join(repr(float(v)) for v in vals[:k]))

    def ident(kind: Any, el: Any) -> int:
        name = el.get("name")
        return -1 if name is None else int(mujoco.mj_name2id(m, kind, name))

    for el in root.iter("body"):
        i = ident(obj.mjOBJ_BODY, el)
        if i < 0:
            continue
        if np.any(m.body_pos[i] != 0):
            put(el, "pos", m.body_pos[i], always=True)
        if np.any(m.body_quat[i] != [1, 0, 0, 0]):
            put(el, "quat", m.body_quat[i], always=True)
        for inr in el.findall("inertial"):
            put(inr, "pos", m.body_ipos[i])
            put(inr, "quat", m.body_iquat[i])
            put(inr, "mass", m.body_mass[i])
            put(inr, "diaginertia", m.body_inertia[i])
    for el in root.iter("joint"):
        i = ident(obj.mjOBJ_JOINT, el)
        if i >= 0:
            dof = m.jnt_dofadr[i]
            for attr, val in (("pos", m.jnt_pos[i]), ("axis", m.jnt_axis[i]), ("range", m.jnt_range[i]),
                              ("armature", m.dof_armature[dof]), ("damping", m.dof_damping[dof]),
                              ("frictionloss", m.dof_frictionloss[dof])):
                put(el, attr, val)
    for el in root.iter("site"):
        i = ident(obj.mjOBJ_SITE, el)
        if i >= 0:
            put(el, "pos", m.site_pos[i])
            put(el, "quat", m.site_quat[i])
    for el in root.iter("geom"):
        i = ident(obj.mjOBJ_GEOM, el)
        if i >= 0:
            for attr, val in (("pos", m.geom_pos[i]), ("quat", m.geom_quat[i]), ("size", m.geom_size[i])):
                put(el, attr, val)
    for el in root.iter("connect"):
        i = ident(obj.mjOBJ_EQUALITY, el)
        if i >= 0:
            put(el, "anchor", m.eq_data[i][:3])
            put(el, "solref", m.eq_solref[i])
            put(el, "solimp", m.eq_solimp[i])
    for el in root.iter("general", "motor", "position", "velocity"):
        i = ident(obj.mjOBJ_ACTUATOR, el)
        if i >= 0:
            for attr, val in (("gear", m.actuator_gear[i]), ("gainprm", m.actuator_gainprm[i]),
                              ("biasprm", m.actuator_biasprm[i]), ("ctrlrange", m.actuator_ctrlrange[i])):
                put(el, attr, val)
    for el in root.iter("option"):
        put(el, "timestep", m.opt.timestep)
        put(el, "gravity", m.opt.gravity)
    return str(etree.tostring(root, pretty_print=True).decode())


def _read_back(xml: str, name: str) -> None:
    """The written text compiled by MuJoCo, as a user's viewer will read it: a file MuJoCo
    refuses is never reported written."""
    import mujoco

    try:
        mujoco.MjModel.from_xml_string(xml)
    except ValueError as exc:
        raise ModelError(f"{name}: MuJoCo cannot read the MJCF written: {' '.join(str(exc).split())[:300]}") from None


def to_mjcf(model: Any, **kwargs: Any) -> str:
    """The MJCF text of a serial chain, of a linkage on a fixed hip, or of a walker.

    ``kwargs`` go to :func:`leglab.walker.mujoco.build` for linkages and walkers
    (``terrain``, ``motor``, ``dt``, ...).
    """
    if isinstance(model, SerialChain):
        if kwargs:
            raise ModelError(f"a serial chain's MJCF takes no options, got {sorted(kwargs)}")
        spec = chain_spec(model)
        compiled = _compile_check(spec, model.name)
        xml = _full_precision(str(spec.to_xml()), compiled)
        _read_back(xml, model.name)
        return xml
    from ..linkage.model import Linkage
    from ..walker.model import Walker

    if isinstance(model, (Linkage, Walker)):
        from ..walker.build import build

        b = build(model, **kwargs)
        xml = _full_precision(str(b.spec.to_xml()), b.model)
        _read_back(xml, model.name)
        return xml
    raise ModelError(f"MJCF export takes a serial chain, a linkage or a walker, got {type(model).__name__}")


def write_mjcf(model: Any, path: str | os.PathLike[str], **kwargs: Any) -> Path:
    """Write :func:`to_mjcf` to ``path`` (checked before the model is built); returns the path."""
    target = check_file_target(path)
    return atomic_write(target, to_mjcf(model, **kwargs))


def linkage_qpos(built: Any, shaft_angle: float) -> Array:
    """MuJoCo joint positions ``(nq,)`` of a hip-fixed linkage model
    (:func:`leglab.walker.mujoco.build`) that put every link where leglab's assembly puts it
    at ``shaft_angle`` (rad): each hinge turns by the change of its body's angle in the leg
    plane relative to its parent's, from the shaft angle 0 at which the model was built."""
    import mujoco

    from ..linkage import assemble

    m = built.model
    w = built.walker
    if not built.fixed or len(w.legs) != 1:
        raise ModelError("linkage_qpos: expects the model of one linkage on a fixed hip")
    leg = w.legs[0]
    link = leg.linkage

    def angles(theta: float) -> Array:
        psi = float(np.mod(leg.linkage_angle(np.array([theta]), w.drive)[0], 2 * np.pi))
        asm = assemble(link, [psi])
        if not asm.ok[0]:
            raise ModelError(f"{link.name}: does not assemble at shaft angle {theta:.6g} rad")
        P = leg.to_body(asm.xy[0])
        out = np.empty(len(link.bodies))
        for b, body in enumerate(link.bodies):
            v = P[body.points[1]] - P[body.points[0]]
            out[b] = np.arctan2(v[2], v[0])  # angle in the x-z plane (a hinge about -y turns it positive)
        return out

    dphi = angles(float(shaft_angle)) - angles(0.0)
    by_name = {f"{leg.name}.{body.name}": b for b, body in enumerate(link.bodies)}
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, k) for k in range(m.nbody)]
    crank = next(b for b, body in enumerate(link.bodies)
                 if link.crank.refs[0] in body.points and link.crank.point in body.points)

    def turn(body_id: int) -> float:
        nm = names[body_id]
        if nm in by_name:
            return float(dphi[by_name[nm]])
        if nm is not None and nm.startswith("shaft"):
            return float(dphi[crank])  # the crank is welded to its shaft
        return 0.0  # the chassis (fixed) and the world

    q = np.array(m.qpos0, float)
    for j in range(m.njnt):
        if m.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE:
            continue
        child = int(m.jnt_bodyid[j])
        sign = -float(m.jnt_axis[j][1])  # the leg plane is x-z; hinges are about -y or +y
        q[m.jnt_qposadr[j]] = sign * (turn(child) - turn(int(m.body_parentid[child])))
    return q
