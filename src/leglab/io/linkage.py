"""Linkage files (``kind: linkage``): ground pivots, the crank, dyads, sliders, attached points, links; and writing a linkage back."""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import ConfigDict, Field, ValidationError, field_validator

from .. import yamlread
from ..chain.model import MAX_LENGTH
from ..errors import ModelError
from ..linkage.model import DEFAULT_PIN_FRICTION, Body, Linkage, PinFriction, Step, StepKind
from ._schema import _ANGLE, _LENGTH, Vec2, _ModelSpec, _Strict, _validation_message, warn_bare_lengths

PositiveLength = Field(gt=0.0)


class CrankSpec(_Strict):
    name: str
    pivot: str
    length: float = Field(gt=0.0)
    phase: float = 0.0
    sense: Literal["ccw", "cw"] = "ccw"  # the way the motor turns the crank


class DyadSpec(_Strict):
    """``{name: C, from: [A, B], lengths: [AC, BC], side: left | right}``"""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True, populate_by_name=True)
    name: str
    from_: tuple[str, str] = Field(alias="from")
    lengths: tuple[float, float]
    side: Literal["left", "right"]

    @field_validator("lengths")
    @classmethod
    def _positive(cls, v: tuple[float, float]) -> tuple[float, float]:
        if min(v) <= 0:
            raise ValueError(f"expected two positive lengths, got {list(v)}")
        return v


class SliderLine(_Strict):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True, populate_by_name=True)
    from_: str = Field(alias="from")
    length: float = Field(gt=0.0)
    line: tuple[str, str]


class SliderSpec(_Strict):
    """``{name: P, slider: {from: A, length: r, line: [L1, L2]}, side: ahead | behind}``"""

    name: str
    slider: SliderLine
    side: Literal["ahead", "behind"]


class AttachedSpec(_Strict):
    """``{name: P, frame: [A, C], at: [u, v]}``: P = A + u e + v n."""

    name: str
    frame: tuple[str, str]
    at: Vec2


class LinkSpec(_Strict):
    name: str
    points: list[str] = Field(min_length=2)
    mass: float | None = Field(default=None, ge=0.0)
    com: str | Vec2 | None = None
    inertia: float | None = Field(default=None, ge=0.0)
    density: float | None = Field(default=None, gt=0.0)
    section: float | None = Field(default=None, gt=0.0)
    thickness: float | None = Field(default=None, gt=0.0)


class PinFrictionSpec(_Strict):
    """``pin_friction: {mu, radius, viscous}``: the Coulomb coefficient (-), the pin radius (in
    the file's length unit) and a viscous term (N m s/rad); each missing one is the default
    of :data:`leglab.linkage.model.DEFAULT_PIN_FRICTION`. ``pin_friction: null`` is ideal pins."""

    mu: float = Field(default=DEFAULT_PIN_FRICTION.mu, ge=0.0, le=2.0)
    radius: float | None = Field(default=None, ge=0.0)
    viscous: float = Field(default=DEFAULT_PIN_FRICTION.viscous, ge=0.0, le=10.0)


def pin_friction(spec: PinFrictionSpec | None | str, length_unit: float, key: str = "pin_friction") -> PinFriction | None:
    """The :class:`PinFriction` of a file's ``pin_friction`` key (``"default"`` when absent)."""
    if spec == "default":
        return DEFAULT_PIN_FRICTION
    if spec is None:
        return None
    assert isinstance(spec, PinFrictionSpec)
    r = DEFAULT_PIN_FRICTION.radius if spec.radius is None else spec.radius * length_unit
    if r > 0.05:
        raise ModelError(f"{key}.radius: {r * 1e3:g} mm is no pin of a leg (at most 50 mm)")
    return PinFriction(mu=spec.mu, radius=r, viscous=spec.viscous)


class LinkageSpec(_ModelSpec):
    kind: Literal["linkage"]
    gravity: Vec2 = (0.0, -9.81)
    ground: dict[str, Vec2] = Field(min_length=1)
    crank: CrankSpec
    joints: list[DyadSpec | SliderSpec | AttachedSpec] = []
    foot: str
    links: list[LinkSpec] = []
    pin_friction: PinFrictionSpec | None | Literal["default"] = "default"


def _validate_linkage(data: dict[str, Any]) -> LinkageSpec:
    """Validate, choosing each joint's form by its keys so errors name the right fields."""
    joints = data.get("joints", [])
    errors: list[str] = []
    if isinstance(joints, list):
        for k, j in enumerate(joints):
            if not isinstance(j, dict):
                errors.append(f"joints[{k}]: expected a mapping")
                continue
            form = AttachedSpec if "frame" in j else SliderSpec if "slider" in j else DyadSpec
            try:
                form.model_validate(j)
            except ValidationError as exc:
                errors.append(_validation_message("", exc, prefix=f"joints[{k}]."))
    if errors:  # report the rest of the file's errors too (the crank, the ground, ...)
        try:
            LinkageSpec.model_validate({**data, "joints": []})
        except ValidationError as exc:
            errors.insert(0, _validation_message("", exc))
        raise ModelError("; ".join(errors))
    return LinkageSpec.model_validate(data)


def _build_linkage(spec: LinkageSpec, source: str) -> Linkage:
    """The linkage a validated file describes (lengths in SI, every reference checked)."""
    m = _LinkageBuilder(spec, source).build()
    warn_bare_lengths(spec, m.parameter_names, m.params.tolist(), source or spec.name)
    return m


class _LinkageBuilder:
    """One file's build, step by step in the file's order: the ground points, the crank, the
    joints, the foot, the declared links, attached points riding on their hosts, then the bars
    that dyads, the crank and sliders imply. Each step checks what it adds, so the first error
    in the file's order is the one reported.

    The state: point names and their indices, the dimension vector with its names (both in
    solve order), the rigid point pairs (dyad, crank and slider bars), the attached points'
    frames and the bodies so far. Lookups are dicts and sets, so a file of 20,000 points builds
    in linear time.
    """

    def __init__(self, spec: LinkageSpec, source: str) -> None:
        self.spec, self.source = spec, source
        self.L = _LENGTH[spec.units.length]
        self.names: list[str] = []
        self.values: list[float] = []
        self.pnames: list[str] = []
        self.index: dict[str, int] = {}  # point name -> index
        self.taken: set[str] = set()  # the dimension names so far
        self.ground: tuple[int, ...] = ()
        self.steps: list[Step] = []
        self.rigid: set[frozenset[int]] = set()
        self.attached_frames: dict[int, tuple[int, int]] = {}
        self.bodies: list[Body] = []

    def build(self) -> Linkage:
        self.add_ground()
        self.add_crank()
        for k, j in enumerate(self.spec.joints):
            self.add_joint(j, f"joints[{k}]")
        foot = self.find_foot()
        for k, ls in enumerate(self.spec.links):
            self.add_link(ls, f"links[{k}]")
        self.add_riders()
        self.add_implied_bars()
        return self.linkage(foot)

    # -- points and dimensions ------------------------------------------------------------

    def add_point(self, name: str, key: str) -> int:
        if name in self.index:
            raise ModelError(f"{key}: duplicate point name {name!r}")
        self.index[name] = len(self.names)
        self.names.append(name)
        return len(self.names) - 1

    def ref(self, name: str, key: str) -> int:
        if name not in self.index:
            raise ModelError(f"{key}: point {name!r} is unknown or used before it is defined")
        return self.index[name]

    def add_param(self, name: str, value: float) -> int:
        if name in self.taken:  # points AB and C, and A and BC, would both name a length ABC
            raise ModelError(f"{name}: two dimensions would share this name; rename a point (names are joined, "
                             "e.g. A and BC give ABC, like AB and C)")
        # checked after the unit conversion: 5e-324 mm is 0 m, 1e308 mm overflows
        if not (math.isfinite(value) and abs(value) <= MAX_LENGTH):
            raise ModelError(f"{name}: {value:g} m is not a mechanism's length (at most {MAX_LENGTH:g} m; check the units)")
        if "." not in name and not value > 0:
            raise ModelError(f"{name}: a length must be positive, got {value:g} m after the unit conversion")
        self.pnames.append(name)
        self.taken.add(name)
        self.values.append(value)
        return len(self.values) - 1

    def _two(self, names: tuple[str, str], key: str) -> tuple[int, int]:
        """Two distinct known points."""
        a, b = self.ref(names[0], key), self.ref(names[1], key)
        if a == b:
            raise ModelError(f"{key}: the two points must differ")
        return a, b

    # -- the steps, in the file's order ---------------------------------------------------

    def add_ground(self) -> None:
        ground = []
        for g, (x, y) in self.spec.ground.items():
            ground.append(self.add_point(g, f"ground.{g}"))
            self.add_param(f"{g}.x", x * self.L)
            self.add_param(f"{g}.y", y * self.L)
        self.ground = tuple(ground)

    def add_crank(self) -> None:
        c = self.spec.crank
        pivot = self.ref(c.pivot, "crank.pivot")
        if pivot not in self.ground:
            raise ModelError(f"crank.pivot: {c.pivot!r} must be a ground point")
        pin = self.add_point(c.name, "crank.name")
        self.steps.append(Step(StepKind.CRANK, pin, (pivot,), (self.add_param(f"{c.pivot}{c.name}", c.length * self.L),)))
        self.rigid.add(frozenset((pivot, pin)))

    def add_joint(self, j: DyadSpec | SliderSpec | AttachedSpec, key: str) -> None:
        L = self.L
        if isinstance(j, DyadSpec):
            p1, p2 = self._two(j.from_, f"{key}.from")
            i = self.add_point(j.name, f"{key}.name")
            prm = (self.add_param(f"{j.from_[0]}{j.name}", j.lengths[0] * L), self.add_param(f"{j.from_[1]}{j.name}", j.lengths[1] * L))
            self.steps.append(Step(StepKind.DYAD, i, (p1, p2), prm, 1.0 if j.side == "left" else -1.0))
            self.rigid |= {frozenset((p1, i)), frozenset((p2, i))}
        elif isinstance(j, SliderSpec):
            a = self.ref(j.slider.from_, f"{key}.slider.from")
            l1, l2 = self._two(j.slider.line, f"{key}.slider.line")
            i = self.add_point(j.name, f"{key}.name")
            slider_len = self.add_param(f"{j.slider.from_}{j.name}", j.slider.length * L)
            self.steps.append(Step(StepKind.SLIDER, i, (a, l1, l2), (slider_len,), 1.0 if j.side == "ahead" else -1.0))
            self.rigid.add(frozenset((a, i)))
        else:
            a, c = self._two(j.frame, f"{key}.frame")
            i = self.add_point(j.name, f"{key}.name")
            prm = (self.add_param(f"{j.name}.u", j.at[0] * L), self.add_param(f"{j.name}.v", j.at[1] * L))
            self.steps.append(Step(StepKind.ATTACHED, i, (a, c), prm))
            self.attached_frames[i] = (a, c)

    def find_foot(self) -> int:
        foot = self.ref(self.spec.foot, "foot")
        if foot in self.ground:
            raise ModelError(f"foot: {self.spec.foot!r} is a ground point; the foot must be a moving point")
        return foot

    def add_link(self, ls: LinkSpec, key: str) -> None:
        pts = [self.ref(p, f"{key}.points") for p in ls.points]
        if len(set(pts)) != len(pts):
            raise ModelError(f"{key}.points: a point is listed twice")
        if not self.is_rigid(pts):
            raise ModelError(
                f"{key} ({ls.name}): points {', '.join(ls.points)} are not rigidly related "
                "(each point must be tied to two others of the link by dyad lengths, or attached)"
            )
        if any(b.name == ls.name for b in self.bodies):
            raise ModelError(f"{key}.name: duplicate link name {ls.name!r}")
        self.bodies.append(_body(ls, pts, self.names, self.L, key))

    def add_riders(self) -> None:
        """Attached points ride on the body through their frame points."""
        names, bodies = self.names, self.bodies
        on_body = {p for b in bodies for p in b.points}
        riders: dict[int, list[int]] = {}  # host body -> attached points it gains (added once: linear time)
        for i, (a, c) in self.attached_frames.items():
            if i in on_body:
                continue
            host = next((n for n, b in enumerate(bodies) if a in b.points and c in b.points), None)
            if host is None:
                if not self.is_rigid([a, c]):
                    raise ModelError(f"{names[i]}: frame points {names[a]}, {names[c]} are not on one rigid link")
                host = len(bodies)
                bodies.append(Body(f"{names[a]}{names[c]}", (a, c), declared=False))
            riders.setdefault(host, []).append(i)
        for host, extra in riders.items():
            bodies[host] = bodies[host].with_points(extra)

    def add_implied_bars(self) -> None:
        """Bars implied by dyads, the crank and sliders that no listed link covers."""
        for pair in sorted(self.rigid, key=lambda s: sorted(s)):
            a, b = sorted(pair)
            if a in self.ground and b in self.ground:
                continue
            if not any(a in body.points and b in body.points for body in self.bodies):
                self.bodies.append(Body(f"{self.names[a]}{self.names[b]}", (a, b), declared=False))

    def linkage(self, foot: int) -> Linkage:
        spec = self.spec
        params = np.array(self.values)
        params.flags.writeable = False
        return Linkage(
            name=spec.name,
            names=tuple(self.names),
            ground=self.ground,
            steps=tuple(self.steps),
            params=params,
            parameter_names=tuple(self.pnames),
            foot=foot,
            bodies=tuple(self.bodies),
            phase=spec.crank.phase * _ANGLE[spec.units.angle],
            sense=-1.0 if spec.crank.sense == "cw" else 1.0,
            gravity=(float(spec.gravity[0]), float(spec.gravity[1])),  # always m/s^2
            description=spec.description,
            source=self.source,
            pin_friction=pin_friction(spec.pin_friction, self.L),
        )

    # -- rigidity ---------------------------------------------------------------------------

    def _pair(self, a: int, b: int) -> bool:
        """A bar between a and b (both ground points count as one)."""
        return frozenset((a, b)) in self.rigid or (a in self.ground and b in self.ground)

    def _frame_pair(self, a: int, b: int) -> bool:
        """One of a, b is attached in a frame through the other."""
        fr_a, fr_b = self.attached_frames.get(a), self.attached_frames.get(b)
        return (fr_a is not None and b in fr_a) or (fr_b is not None and a in fr_b)

    def is_rigid(self, points: list[int]) -> bool:
        """The points move as one body: from the first two (a bar or a frame), each further
        point joins by bars to two points already in, or by its attachment frame."""
        if len(points) < 2 or not (self._pair(points[0], points[1]) or self._frame_pair(points[0], points[1])):
            return False
        done = {points[0], points[1]}
        grew = True
        while grew:
            grew = False
            for p in points:
                if p in done:
                    continue
                fr = self.attached_frames.get(p)
                if (fr is not None and set(fr) <= done) or sum(self._pair(p, q) for q in done) >= 2:
                    done.add(p)
                    grew = True
        return done == set(points)


def _body(ls: LinkSpec, pts: list[int], names: list[str], L: float, key: str) -> Body:
    """A declared link; mass properties stay symbolic (resolved against the dimensions)."""
    if ls.density is not None:
        if ls.mass is not None:
            raise ModelError(f"{key}: give either mass or density, not both")
        need = "section" if len(pts) == 2 else "thickness"
        if getattr(ls, need) is None:
            raise ModelError(f"{key}.{need}: required with density for a {len(pts)}-point link")
    com_point = com_local = None
    if isinstance(ls.com, str):
        if ls.com not in [names[p] for p in pts]:
            raise ModelError(f"{key}.com: point {ls.com!r} is not on this link")
        com_point = names.index(ls.com)
    elif ls.com is not None:
        com_local = (ls.com[0] * L, ls.com[1] * L)
    return Body(
        name=ls.name,
        points=tuple(pts),
        mass=0.0 if ls.mass is None else ls.mass,
        com_point=com_point,
        com_local=com_local,
        inertia=None if ls.inertia is None else ls.inertia * L**2,
        density=ls.density,  # always kg/m^3, whatever the length unit
        section=None if ls.section is None else ls.section * L**2,
        thickness=None if ls.thickness is None else ls.thickness * L,
    )


def dumps_linkage(model: Any, *, length: str = "m") -> str:
    """The YAML text of a linkage (lengths in ``length``, angles in rad; it loads back to the
    same model). Values are written to 15 significant digits, so no conversion noise
    (55.00000000000001 mm, 2.9999999999999997e-05 m^2) reaches the file."""
    if not isinstance(model, Linkage):
        raise ModelError(f"dumps: only linkages are written back to YAML, got {type(model).__name__}")
    if length not in _LENGTH:
        raise ModelError(f"dumps: length unit {length!r} is not one of {', '.join(_LENGTH)}")
    L = _LENGTH[length]

    def u(v: float, power: int = 1) -> float:
        return float(f"{float(v) / L**power:.15g}")

    P = dict(zip(model.parameter_names, (u(v) for v in model.params), strict=True))
    names = model.names
    data: dict[str, Any] = {
        "kind": "linkage",
        "name": model.name,
        "description": model.description,
        "units": {"length": length, "angle": "rad"},
        "gravity": [float(g) for g in model.gravity],
        "ground": {names[g]: [P[f"{names[g]}.x"], P[f"{names[g]}.y"]] for g in model.ground},
    }
    joints: list[dict[str, Any]] = []
    for s in model.steps:
        n = names[s.point]
        if s.kind is StepKind.CRANK:
            data["crank"] = {"name": n, "pivot": names[s.refs[0]], "length": P[f"{names[s.refs[0]]}{n}"], "phase": float(model.phase),
                             "sense": "cw" if model.sense < 0 else "ccw"}
        elif s.kind is StepKind.DYAD:
            a, b = (names[r] for r in s.refs)
            joints.append({"name": n, "from": [a, b], "lengths": [P[a + n], P[b + n]], "side": "left" if s.sign > 0 else "right"})
        elif s.kind is StepKind.SLIDER:
            a, l1, l2 = (names[r] for r in s.refs)
            joints.append({"name": n, "slider": {"from": a, "length": P[a + n], "line": [l1, l2]},
                           "side": "ahead" if s.sign > 0 else "behind"})
        else:
            a, c = (names[r] for r in s.refs)
            joints.append({"name": n, "frame": [a, c], "at": [P[f"{n}.u"], P[f"{n}.v"]]})
    data["joints"] = joints
    data["foot"] = names[model.foot]
    links = []
    for body in model.bodies:
        if not body.declared:
            continue
        d: dict[str, Any] = {"name": body.name, "points": [names[i] for i in body.points]}
        if body.density is not None:
            d["density"] = body.density
            d["section" if len(body.points) == 2 else "thickness"] = (
                u(body.section, 2) if len(body.points) == 2 else u(body.thickness))  # type: ignore[arg-type]
        elif body.mass:
            d["mass"] = body.mass
        if body.com_point is not None:
            d["com"] = names[body.com_point]
        elif body.com_local is not None:
            d["com"] = [u(c) for c in body.com_local]
        if body.inertia is not None:
            d["inertia"] = u(body.inertia, 2)
        links.append(d)
    data["links"] = links
    pf = model.pin_friction
    if pf != DEFAULT_PIN_FRICTION:
        data["pin_friction"] = None if pf is None else {"mu": pf.mu, "radius": u(pf.radius), "viscous": pf.viscous}
    head = "# written by leglab (SI units)\n" if length == "m" else f"# written by leglab (lengths in {length}, angles in rad)\n"
    return head + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=120)


def dumps_in_place(model: Linkage, text: str) -> str | None:
    """``text``, the linkage file ``model`` was made from, with the model's dimensions, crank
    phase and description written in place of the file's: its comments, key order, layout and
    units stay (PyYAML keeps no comments, so the values are spliced into the text at the
    positions its composer reports). None where the model no longer fits the file (another
    structure, an alias shared by two values, a phase the file does not spell out)."""
    import json

    from . import loads

    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError:
        return None

    def entries(node: Any) -> dict[str, Any]:
        if not isinstance(node, yaml.MappingNode):
            return {}
        return {k.value: v for k, v in node.value if isinstance(k, yaml.ScalarNode)}

    def scalars(node: Any, n: int) -> list[Any]:
        ok = isinstance(node, yaml.SequenceNode) and len(node.value) == n and all(isinstance(v, yaml.ScalarNode) for v in node.value)
        return list(node.value) if ok else []

    top = entries(root)
    units = entries(top.get("units"))
    L = _LENGTH.get(units["length"].value if "length" in units else "m")
    A = _ANGLE.get(units["angle"].value if "angle" in units else "rad")
    crank = entries(top.get("crank"))
    if L is None or A is None or "length" not in crank or not isinstance(top.get("joints"), yaml.SequenceNode):
        return None
    nodes: list[Any] = []  # one per dimension, in the loader's order (model.params)
    for _, xy in entries(top.get("ground")).items():
        nodes += scalars(xy, 2) or [None]
    nodes.append(crank["length"])
    for j in top["joints"].value:
        e = entries(j)
        if "lengths" in e:
            nodes += scalars(e["lengths"], 2) or [None]
        elif "slider" in e:
            nodes.append(entries(e["slider"]).get("length"))
        elif "at" in e:
            nodes += scalars(e["at"], 2) or [None]
    if len(nodes) != len(model.params) or not all(isinstance(v, yaml.ScalarNode) for v in nodes):
        return None
    def span(node: Any) -> tuple[int, int]:
        return node.start_mark.index, node.end_mark.index

    spans = [(span(node), f"{float(v) / L:.15g}") for node, v in zip(nodes, model.params, strict=True)]  # (where, new text)
    if "phase" in crank:
        spans.append((span(crank["phase"]), f"{model.phase / A:.15g}"))
    elif model.phase != 0.0:
        return None
    if "description" in top:
        spans.append((span(top["description"]), json.dumps(model.description, ensure_ascii=False)))
    elif model.description:  # a new line under the name: an empty span at the end of its line
        name = top.get("name")
        if name is None or getattr(root, "flow_style", True):
            return None
        end = text.find("\n", name.end_mark.index)
        at = len(text) if end < 0 else end
        spans.append(((at, at), "\ndescription: " + json.dumps(model.description, ensure_ascii=False)))
    if len(dict(spans)) != len(spans):
        return None  # two values on one node (an alias)
    out = yamlread.splice(text, [(a, b, v) for (a, b), v in spans])
    try:
        back = loads(out)
    except ModelError:
        return None
    same = (isinstance(back, Linkage) and back.parameter_names == model.parameter_names and back.sense == model.sense
            and np.allclose(back.params, model.params, rtol=1e-12, atol=0.0) and math.isclose(back.phase, model.phase, abs_tol=1e-12)
            and back.description == model.description and back.names == model.names)
    if not same:
        return None
    mark = "# written by leglab (the values rewritten in place; the rest as it was)\n"
    return out if out.startswith("# written by leglab") else mark + out
