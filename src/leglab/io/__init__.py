"""Reading mechanisms: YAML files (validated by pydantic), one module per kind of file, and URDF
(:mod:`.urdf`).

One format serves users and the built-in zoo (``src/leglab/models/*.yaml``). Every error
names the file, the key path and what was expected, e.g.
``puma.yaml: joints[2].type: expected 'revolute' or 'prismatic' (got 'slider')``.
Units are converted to SI once, here. Files are written by :mod:`leglab.safefile`.
"""

from __future__ import annotations

import os
import re
from dataclasses import replace
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from .. import yamlread
from ..errors import ModelError
from ..safefile import atomic_write
from ..yamlread import quote
from ._schema import AliasSpec, _validation_message
from .chain import SerialSpec, _build_serial
from .linkage import _build_linkage, _validate_linkage, dumps_in_place, dumps_linkage
from .walker import WalkerSpec, _build_walker

__all__ = ["load", "loads", "dumps", "save", "list_models", "zoo_path", "atomic_write", "MODELS_DIR"]

MODELS_DIR = Path(__file__).parent.parent / "models"


_KINDS = ("serial", "linkage", "walker", "alias")


def loads(text: str, where: str = "<string>") -> Any:
    """Build a model from YAML text; ``where`` names the source in error messages."""
    data = yamlread.read(text, where)
    if not isinstance(data, dict):
        raise ModelError(f"{where}: expected a mapping with a 'kind' key at the top level")
    kind = data.get("kind")
    try:
        if kind == "serial":
            return _build_serial(SerialSpec.model_validate(data), where)
        if kind == "linkage":
            return _build_linkage(_validate_linkage(data), where)
        if kind == "walker":
            return _build_walker(WalkerSpec.model_validate(data), where, MODELS_DIR, list_models(), load)
        if kind == "alias":
            spec = AliasSpec.model_validate(data)
            if spec.of not in list_models():
                raise ModelError(f"of: {quote(spec.of)} is not a built-in model (built-in: {', '.join(list_models())})")
            zp = zoo_path(spec.of)
            if yamlread.read(zp.read_text(encoding="utf-8"), zp.name).get("kind") == "alias":
                raise ModelError(f"of: {spec.of!r} is an alias itself; an alias names a model")
            target = load(spec.of)
            desc = spec.description or getattr(target, "description", "")
            return replace(target, name=spec.name, **({"description": desc} if hasattr(target, "description") else {}))
    except ValidationError as exc:
        raise ModelError(yamlread.shorten(_validation_message(where, exc))) from None
    except ModelError as exc:
        msg = str(exc)
        raise ModelError(yamlread.shorten(msg if msg.startswith(where) else f"{where}: {msg}")) from None
    raise ModelError(f"{where}: kind: expected one of {', '.join(map(repr, _KINDS))} (got {quote(kind)})")


def zoo_path(name: str) -> Path:
    """Path of a built-in model file."""
    return MODELS_DIR / f"{name}.yaml"


def list_models() -> list[str]:
    """Names of the built-in models (the zoo)."""
    return sorted(p.stem for p in MODELS_DIR.glob("*.yaml"))


_URDF = re.compile(r"(?P<path>.+\.urdf)(?::(?P<root>[^:]*)(?::(?P<tip>[^:]*))?)?", re.IGNORECASE)


def _urdf(spec: str) -> Any:
    """``robot.urdf`` or ``robot.urdf:ROOT:TIP`` (either may be left empty): the chain from the
    root link to the tip link (see :func:`leglab.io.urdf.load_urdf`)."""
    from .urdf import load_urdf  # lxml loads only for a URDF

    m = _URDF.fullmatch(spec)
    if m is None:
        raise ModelError(f"{quote(spec)}: expected FILE.urdf or FILE.urdf:ROOT_LINK:TIP_LINK")
    if not Path(m["path"]).is_file():
        raise ModelError(f"{m['path']}: no such URDF file")
    return load_urdf(m["path"], root=m["root"] or None, tip=m["tip"] or None)


def load(name_or_path: str | os.PathLike[str]) -> Any:
    """Load a mechanism: a built-in zoo name (see :func:`list_models`), a YAML file path, or a
    URDF file (``robot.urdf``, or ``robot.urdf:ROOT_LINK:TIP_LINK`` for the chain between two
    links), which becomes a serial chain with general joint placements.

    >>> load("puma560").name
    'puma560'
    """
    spec = str(name_or_path)
    if spec.lower().endswith(".urdf") or ".urdf:" in spec.lower():
        return _urdf(spec)
    p = Path(name_or_path)
    try:
        exists, is_file = p.exists(), p.is_file()
    except OSError as exc:  # a name too long for the file system, a loop of links, ...
        raise ModelError(f"{quote(str(name_or_path))}: not a file and not a built-in model ({exc.strerror})") from None
    if p.suffix in (".yaml", ".yml") or exists:
        if not is_file:
            raise ModelError(f"{p}: no such mechanism file")
        try:
            text = p.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ModelError(f"{p}: cannot read: {exc}") from None
        return loads(text, str(p))
    name = str(name_or_path)
    if name in list_models():
        zp = zoo_path(name)
        return loads(zp.read_text(encoding="utf-8"), zp.name)
    import difflib

    close = difflib.get_close_matches(name, list_models(), n=1)
    hint = f"; did you mean {close[0]!r}?" if close else f" (built-in: {', '.join(list_models())})"
    raise ModelError(f"{quote(name)}: not a file and not a built-in model{hint}")


def dumps(model: Any, *, length: str = "m") -> str:
    """The YAML text of a linkage (lengths in ``length``: m, cm or mm; it loads back to the same model)."""
    return dumps_linkage(model, length=length)


def save(model: Any, path: str | os.PathLike[str], *, length: str = "m", like: str | None = None,
         force: bool = False) -> Path:
    """Write a linkage to a YAML file atomically (see :func:`dumps`) and read it back.

    ``like``: the text of the file the model came from; its comments, layout and units are kept
    and only the values rewritten (:func:`leglab.io.linkage.dumps_in_place`) where the model
    still fits it. The file's ``name`` becomes the model's; when it is not the old file's, a line
    above the old file's comments says that they were written for that design (its name), not
    for these values. ``force``: replace a file leglab did not write.

    The text is read back with :func:`loads` before the file is placed, and the file with
    :func:`load` after: both must give the model's point names, dimensions (to 1e-12
    relative), crank sense and phase (to 1e-12 rad), or the file is never placed (or is
    removed) and a :class:`~leglab.errors.ModelError` names the difference."""
    text = dumps_in_place(model, like) if like is not None else None
    text = dumps(model, length=length) if text is None else _renamed(text, model.name)
    where = str(path)
    _same_design(model, loads(text, where), where)
    out = atomic_write(path, text, force=force)
    try:
        _same_design(model, load(out), where)
    except ModelError:
        out.unlink(missing_ok=True)
        raise
    return out


def _same_design(model: Any, back: Any, where: str) -> None:
    """A :class:`ModelError` naming the first way ``back`` (a design read back) differs from
    ``model`` (the one reported): its kind, point names, dimensions, crank sense or phase."""
    import math

    import numpy as np

    def fail(what: str) -> None:
        raise ModelError(f"{where}: the design read back differs from the one written: {what}; the file is not kept")

    if type(back) is not type(model):
        fail(f"a {type(back).__name__}, not a {type(model).__name__}")
    if back.names != model.names or back.parameter_names != model.parameter_names:
        fail(f"points {', '.join(back.names)} where {', '.join(model.names)} were written")
    a, b = np.asarray(back.params, float), np.asarray(model.params, float)
    bad = ~np.isclose(a, b, rtol=1e-12, atol=0.0)
    if np.any(bad):
        k = int(np.flatnonzero(bad)[0])
        fail(f"{model.parameter_names[k]} = {a[k]!r} m, {b[k]!r} m written")
    if back.sense != model.sense:
        word = {1.0: "ccw", -1.0: "cw"}
        fail(f"crank sense {word.get(back.sense, back.sense)}, {word.get(model.sense, model.sense)} written")
    if not math.isclose(back.phase, model.phase, rel_tol=0.0, abs_tol=1e-12):
        fail(f"crank phase {back.phase!r} rad, {model.phase!r} rad written")


def _name_node(text: str) -> Any:
    """The scalar node of the top-level ``name`` of the YAML ``text`` (None where there is none)."""
    import yaml

    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError:
        return None
    node = next((v for k, v in getattr(root, "value", ()) if getattr(k, "value", None) == "name"), None)
    return node if isinstance(node, yaml.ScalarNode) else None


def _renamed(text: str, name: str) -> str:
    """``text`` (a file rewritten in place) with its top-level ``name`` set to ``name``; when the
    name changes, a line above the first comment says whose the comments are."""
    import json

    old = _name_node(text)
    if old is None or old.value == name:
        return text
    spelled = name if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_.\-]*", name) else json.dumps(name, ensure_ascii=False)
    lines = (text[: old.start_mark.index] + spelled + text[old.end_mark.index:]).split("\n")
    k = 1 if lines[0].startswith("# written by leglab") else 0
    if k < len(lines) and lines[k].startswith("#"):  # the old file's own header: say whose it is
        lines.insert(k, f"# (the comments below were written for {old.value}, the design this one was made from; "
                        "the values are this design's)")
    return "\n".join(lines)
