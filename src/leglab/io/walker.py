"""Walker files (``kind: walker``): legs (zoo names or files beside the walker file), body and motor."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace as _replace
from pathlib import Path
from typing import Any, Literal

from pydantic import Field, field_validator

from .. import yamlread
from ..drive import DCMotor, IdealMotor
from ..errors import ModelError
from ..linkage.model import Linkage
from ..walker.model import Chassis, Leg, Walker, walker
from ._schema import _ANGLE, _LENGTH, Vec3, _inertia_matrix, _ModelSpec, _Strict
from .linkage import PinFrictionSpec, pin_friction


class BodySpec(_Strict):
    mass: float = Field(gt=0.0)
    size: Vec3
    center: Vec3 = (0.0, 0.0, 0.0)
    com: Vec3 | None = None
    inertia: tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]] | tuple[
        float, float, float, float, float, float
    ] | None = None

    @field_validator("size")
    @classmethod
    def _positive(cls, v: Vec3) -> Vec3:
        if min(v) <= 0:
            raise ValueError(f"expected three positive lengths, got {list(v)}")
        return v


class MotorSpec(_Strict):
    """``{type: ideal, rpm}`` or ``{type: dc, stall_torque, no_load_rpm | resistance,
    torque_constant, voltage, gear_ratio, efficiency, rotor_inertia, no_load_current, eta_back,
    regen}`` (SI, rpm), or ``{preset: NAME}`` (a datasheet gearmotor of
    :data:`leglab.drive.motors.MOTORS`, with ``voltage``, ``eta_back`` or ``regen`` overriding
    its own)."""

    type: Literal["ideal", "dc"] = "dc"
    preset: str | None = None
    rpm: float | None = Field(default=None, gt=0.0)
    stall_torque: float | None = Field(default=None, gt=0.0)
    no_load_rpm: float | None = Field(default=None, gt=0.0)
    resistance: float | None = Field(default=None, gt=0.0)
    torque_constant: float | None = Field(default=None, gt=0.0)
    voltage: float | None = Field(default=None, gt=0.0)
    gear_ratio: float = Field(default=100.0, gt=0.0)
    efficiency: float = Field(default=0.7, gt=0.0, le=1.0)
    rotor_inertia: float = Field(default=1e-7, ge=0.0)
    no_load_current: float = Field(default=0.0, ge=0.0)
    eta_back: float | None = Field(default=None, ge=0.0, le=1.0)
    regen: bool = False


class LegEntry(_Strict):
    name: str
    leg: str | None = None
    phase: float = 0.0
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    mirror: bool = False


class WalkerSpec(_ModelSpec):
    kind: Literal["walker"]
    leg: str | None = None
    body: BodySpec
    foot_radius: float = Field(default=0.0, ge=0.0)
    foot_material: str = "PLA"
    gravity: float = Field(default=9.81, gt=0.0)
    motor: MotorSpec = MotorSpec(type="dc")
    legs: list[LegEntry] = Field(min_length=1)
    pin_friction: PinFrictionSpec | None | Literal["absent"] = "absent"  # absent: each leg's own


def _preset_motor(spec: MotorSpec, preset: str, key: str) -> DCMotor:
    """A datasheet motor by name, with the voltage, eta_back or regen the file gives."""
    extra = sorted(spec.model_fields_set - {"type", "preset", "voltage", "eta_back", "regen"})
    if extra:
        raise ModelError(f"{key}: a preset motor takes only voltage, eta_back and regen besides, got {', '.join(extra)}")
    over = {k: getattr(spec, k) for k in ("voltage", "eta_back", "regen") if k in spec.model_fields_set}
    return _replace(DCMotor.preset(preset), **over)


def _motor(spec: MotorSpec, key: str = "motor") -> IdealMotor | DCMotor:
    if spec.type == "ideal":
        return IdealMotor(rpm=60.0 if spec.rpm is None else spec.rpm)
    if spec.preset is not None:
        return _preset_motor(spec, spec.preset, key)
    common: dict[str, Any] = {"gear_ratio": spec.gear_ratio, "efficiency": spec.efficiency, "rotor_inertia": spec.rotor_inertia,
              "no_load_current": spec.no_load_current, "eta_back": spec.eta_back, "regen": spec.regen}
    if spec.resistance is not None or spec.torque_constant is not None:
        if spec.resistance is None or spec.torque_constant is None or spec.voltage is None:
            raise ModelError(f"{key}: an electrical DC motor needs resistance, torque_constant and voltage")
        if spec.stall_torque is not None or spec.no_load_rpm is not None:
            raise ModelError(f"{key}: give either stall_torque and no_load_rpm or resistance and torque_constant")
        return DCMotor.from_electrical(spec.resistance, spec.torque_constant, spec.voltage, **common)
    d = DCMotor()
    return DCMotor(stall_torque=d.stall_torque if spec.stall_torque is None else spec.stall_torque,
                   no_load_rpm=d.no_load_rpm if spec.no_load_rpm is None else spec.no_load_rpm,
                   voltage=d.voltage if spec.voltage is None else spec.voltage, **common)


Loader = Callable[[str | Path], Any]


def _is_walker_file(path: Path) -> bool:
    """Whether the YAML file at ``path`` says ``kind: walker`` (read without building it)."""
    try:
        data = yamlread.read(path.read_text(encoding="utf-8"), path.name)
    except (OSError, UnicodeDecodeError, ModelError):
        return False  # the loader says what is wrong with it
    return isinstance(data, dict) and data.get("kind") == "walker"


def _leg_model(ref: str, base: Path, key: str, cache: dict[str, Linkage], zoo: list[str], load: Loader,
               src: Path | None = None) -> Linkage:
    """A leg's linkage: a zoo name or a linkage file beside the walker file ``src`` (no other paths)."""
    if ref in cache:
        return cache[ref]
    if ref in zoo:  # a built-in name, never a path
        model = load(ref)
    else:
        try:
            path = (base / ref).resolve()
            beside = base.resolve() in path.parents
        except (OSError, RuntimeError):  # a name too long for the file system, a loop of links
            beside = False
        if not beside:
            raise ModelError(f"{key}: {ref!r} is neither a built-in model nor a file beside the walker file")
        if _is_walker_file(path):  # itself, or a walker naming this one: loading it would recurse
            this = " (this one)" if src is not None and path == src.resolve() else ""
            raise ModelError(f"{key}: {ref!r} is a walker file{this}; a walker's leg must be a linkage")
        model = load(path)
    if not isinstance(model, Linkage):
        raise ModelError(f"{key}: {ref!r} is a {type(model).__name__}, a walker's leg must be a linkage")
    cache[ref] = model
    return model


def _build_walker(spec: WalkerSpec, source: str, models_dir: Path, zoo: list[str], load: Loader) -> Walker:
    """The walker of a validated file; legs are read with ``load`` from the zoo (``zoo``, in
    ``models_dir``) or beside the file."""
    L = _LENGTH[spec.units.length]
    A = _ANGLE[spec.units.angle]
    src = Path(source)
    base = src.parent if src.is_file() else models_dir
    cache: dict[str, Linkage] = {}
    legs = []
    for k, e in enumerate(spec.legs):
        ref = e.leg or spec.leg
        if ref is None:
            raise ModelError(f"legs[{k}].leg: no leg linkage given (set 'leg' at the top level or per entry)")
        model = _leg_model(ref, base, f"legs[{k}].leg" if e.leg else "leg", cache, zoo, load, src)
        if spec.pin_friction != "absent":  # the walker's pins, for every leg
            model = _replace(model, pin_friction=pin_friction(spec.pin_friction, L))
        legs.append(Leg(name=e.name, linkage=model, phase=e.phase * A, x=e.x * L, y=e.y * L, z=e.z * L, mirror=e.mirror))
    b = spec.body
    inertia = None if b.inertia is None else tuple(tuple(float(v) * L**2 for v in row) for row in _inertia_matrix(b.inertia))
    chassis = Chassis(mass=b.mass, size=tuple(v * L for v in b.size), center=tuple(v * L for v in b.center),  # type: ignore[arg-type]
                      com=None if b.com is None else tuple(v * L for v in b.com), inertia=inertia)  # type: ignore[arg-type]
    return walker(spec.name, legs, chassis, motor=_motor(spec.motor), foot_radius=spec.foot_radius * L,
                  foot_material=spec.foot_material, gravity=spec.gravity, description=spec.description, source=spec.source or source)


def dumps_walker_in_place(text: str, *, name: str, description: str, leg: str) -> str:
    """The walker file ``text`` with its ``name``, ``description`` and every ``leg`` reference
    (top-level and per leg) set to these, its comments and layout kept
    (:func:`leglab.yamlread.splice`); a ``name`` or ``description`` the file lacks is added on top."""
    import json

    import yaml

    root = yaml.compose(text, Loader=yaml.SafeLoader)
    top = {k.value: v for k, v in getattr(root, "value", [])}  # a walker file is a mapping (it loaded)
    values = {"name": name, "description": description, "leg": leg}
    nodes = [(top.get(k), v) for k, v in values.items()] + [(n, leg) for n in _leg_nodes(top.get("legs"))]
    text = yamlread.splice(text, [(n.start_mark.index, n.end_mark.index, json.dumps(v, ensure_ascii=False))
                                  for n, v in nodes if isinstance(n, yaml.ScalarNode)])
    missing = [k for k in ("name", "description") if not isinstance(top.get(k), yaml.ScalarNode)]
    return "".join(f"{k}: {json.dumps(values[k], ensure_ascii=False)}\n" for k in missing) + text


def _leg_nodes(legs: Any) -> list[Any]:
    """The value nodes of the ``leg`` keys of a walker file's ``legs`` entries (a YAML node or None)."""
    return [v for entry in getattr(legs, "value", []) for k, v in getattr(entry, "value", []) if k.value == "leg"]
