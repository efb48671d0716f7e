"""What every file format shares: strict pydantic models, units, and error messages that name the key."""

from __future__ import annotations

import math
import re
import unicodedata
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, ValidationError, model_validator

from ..yamlread import quote

_LENGTH = {"m": 1.0, "cm": 0.01, "mm": 0.001}
_ANGLE = {"rad": 1.0, "deg": math.pi / 180.0}


def _has_bool(v: Any) -> bool:
    return isinstance(v, bool) or (isinstance(v, (list, tuple)) and any(_has_bool(x) for x in v))


_UNDERSCORED = re.compile(r"\s*[-+]?[\d.]*\d_[\d_.]*(?:[eE][-+]?[\d_]+)?\s*")


def _underscored(v: Any, top: bool) -> str | None:
    """A string such as ``'1_000'`` that Python's float() (and so pydantic) would read as a
    number, inside a list or mapping value (or anywhere when the field takes no string)."""
    if isinstance(v, str):
        return v if not top and _UNDERSCORED.fullmatch(v) else None
    items = v.values() if isinstance(v, dict) else v if isinstance(v, (list, tuple)) else ()
    return next((u for x in items if (u := _underscored(x, False)) is not None), None)


def _control_character(v: Any) -> str | None:
    """The first control character (newlines aside) in a string, or in the strings of a list:
    no file leglab writes (XML above all) can hold one."""
    items = v if isinstance(v, list | tuple) else [v]
    for item in items:
        if isinstance(item, str):
            for ch in item:
                if unicodedata.category(ch) == "Cc" and ch not in "\n\r\t":
                    return ch
    return None


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)

    @model_validator(mode="before")
    @classmethod
    def _no_bool_numbers(cls, data: Any) -> Any:
        """``true``/``false`` where a number is expected is an error, not 1/0."""
        if isinstance(data, dict):
            for name, f in cls.model_fields.items():
                v = data.get(f.alias or name, data.get(name))
                if v is not None and "bool" not in str(f.annotation) and _has_bool(v):
                    raise ValueError(f"{name}: expected a number or a name, not true/false")
                if v is not None and (u := _underscored(v, "str" in str(f.annotation))) is not None:
                    raise ValueError(f"{name}: {u!r} is not a number (a number may not contain underscores)")
                if v is not None and (c := _control_character(v)) is not None:
                    raise ValueError(f"{name}: contains the control character {c!r}; names and texts are printable")
        return data


class Units(_Strict):
    length: Literal["m", "cm", "mm"] = "m"
    angle: Literal["rad", "deg"] = "rad"


Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]
Matrix4 = tuple[tuple[float, float, float, float], ...]


def _inertia_matrix(v: Any) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    if a.shape == (6,):  # [Ixx, Iyy, Izz, Ixy, Iyz, Ixz]
        xx, yy, zz, xy, yz, xz = a
        return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    return a


class _ModelSpec(_Strict):
    """What every mechanism file has: its name, a description, its source and its units."""

    name: str
    description: str = ""
    source: str = ""
    units: Units = Units()


def _format_loc(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part in ("tuple[float, float, float]", "function-after[_psd(), union]") or "[" in str(part):
            continue  # pydantic's union-branch labels are noise to a user
        else:
            out += ("." if out else "") + str(part)
    return out or "(top level)"


def _validation_message(where: str, err: ValidationError, prefix: str = "") -> str:
    lines = []
    seen = set()
    for e in err.errors():
        loc = prefix + _format_loc(tuple(e["loc"]))
        if loc in seen:
            continue
        seen.add(loc)
        msg = e["msg"].replace("Value error, ", "")
        if e["type"] == "literal_error":
            msg = "expected " + msg.removeprefix("Input should be ")
        got = e.get("input")
        extra = "" if e["type"] in ("missing", "extra_forbidden") or isinstance(got, dict) else f" (got {quote(got)})"
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
        lines.append(f"{where}: {loc}: {msg}{extra}" if where else f"{loc}: {msg}{extra}")
    return "; ".join(lines[:4]) + (f"; and {len(lines) - 4} more" if len(lines) > 4 else "")


class AliasSpec(_Strict):
    kind: Literal["alias"]
    name: str
    of: str
    description: str = ""
