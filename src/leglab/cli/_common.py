"""What every command shares: the Typer app, the consoles, argument parsing and the checks of a
model's kind. Commands import the library inside their bodies (plain imports, so mypy checks
every call), so that ``leglab --help`` and the light commands start without numba, SciPy,
pydantic or MuJoCo."""

from __future__ import annotations

import json
import re
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from .._json import jsonable
from ..errors import ModelError

if TYPE_CHECKING:  # NumPy loads with the commands that need it: `leglab --help` stays light
    import numpy as np

    from ..chain import SerialChain
    from ..linkage import Linkage
    from ..walker import Walker


app = typer.Typer(
    name="leglab",
    help="Kinematics and dynamics of walking-machine leg mechanisms.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
out = Console()
err = Console(stderr=True)


def _version_string() -> str:
    from .. import __version__

    return str(__version__)


def _version(value: bool) -> None:
    if value:
        from .. import __version__

        out.print(f"leglab {__version__}")
        raise typer.Exit()


@app.callback()
def _root(version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True,
                                                help="Print the version and exit.")] = False) -> None:
    """Kinematics and dynamics of walking-machine leg mechanisms."""

ModelArg = Annotated[str, typer.Argument(help="A built-in model name or a YAML file.")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Machine-readable JSON output.")]
DegOpt = Annotated[bool, typer.Option("--deg", help="Angles on the command line are degrees.")]


def _numbers(text: str, option: str, count: int | None = None) -> np.ndarray:
    import numpy as np
    parts = text.replace(" ", "").split(",")
    if "" in parts:
        raise ModelError(f"{option}: an empty value between commas in {text[:80]!r}")
    try:
        vals = np.array([float(x) for x in parts])
    except ValueError:
        raise ModelError(f"{option}: expected comma-separated numbers, got {text[:80]!r}") from None
    if count is not None and vals.size != count:
        raise ModelError(f"{option}: expected {count} numbers, got {vals.size}")
    if not np.all(np.isfinite(vals)):
        raise ModelError(f"{option}: contains NaN or infinity")
    return vals


def _joint_values(model: Any, text: str, deg: bool, option: str = "--q") -> np.ndarray:
    """Joint values, in order or by name (``elbow=30deg,wrist=5mm``, the others at 0): each may
    carry its unit (``30deg``, ``5mm``); a bare number is rad (deg with ``--deg``) for a
    revolute joint and m for a prismatic one. Positions outside the
    joint limits are warned about."""
    import numpy as np
    parts = text.replace(" ", "").split(",")
    if "" in parts:
        raise ModelError(f"{option}: an empty value between commas in {text[:80]!r}")
    named = ["=" in p for p in parts]
    if any(named):  # NAME=VALUE by the model's joint names; the joints not named are at 0
        if not all(named):
            raise ModelError(f"{option}: give every value as NAME=VALUE or none (got {text[:80]!r})")
        values = ["0"] * model.n
        for p in parts:
            name, _, val = p.partition("=")
            if name not in model.joint_names:
                from difflib import get_close_matches

                close = get_close_matches(name, model.joint_names, n=1)
                hint = f"; did you mean {close[0]!r}?" if close else f" (joints: {', '.join(model.joint_names)})"
                raise ModelError(f"{option}: {name[:60]!r} is not a joint of {model.name}{hint}")
            values[model.joint_names.index(name)] = val
        parts = values
    if len(parts) != model.n:
        raise ModelError(f"{option}: expected {model.n} values, got {len(parts)}")
    from ..units import is_bare_number, quantity

    q = np.empty(model.n)
    for i, (part, pris) in enumerate(zip(parts, model.prismatic, strict=True)):
        if is_bare_number(part):
            q[i] = float(part) if pris or not deg else np.radians(float(part))
        else:
            q[i] = quantity(part, "length" if pris else "angle", f"{option} joint {i + 1}")
    if not np.all(np.isfinite(q)):
        raise ModelError(f"{option}: contains NaN or infinity")
    if option == "--q":
        lo, hi = model.qlim[:, 0], model.qlim[:, 1]
        out_of = np.flatnonzero((q < lo - 1e-12) | (q > hi + 1e-12))
        for j in out_of.tolist():
            unit = "m" if model.prismatic[j] else "rad"
            err.print(f"warning: joint {j + 1} at {q[j]:.4g} {unit} is outside its limits [{lo[j]:.4g}, {hi[j]:.4g}] {unit}",
                      highlight=False)
    return q


def _serial(model: Any, command: str) -> SerialChain:
    from ..chain import SerialChain

    if not isinstance(model, SerialChain):
        raise ModelError(f"{model.name}: '{command}' needs a serial chain (kind: serial)")
    return model


def _dump(data: Any) -> None:
    out.print_json(json.dumps(jsonable(data), allow_nan=False))


def _matrix_table(M: np.ndarray, title: str, rows: list[str] | None = None) -> Table:
    t = Table(title=title, show_header=rows is not None or False, box=None)
    if rows is not None:
        t.add_column("")
    for j in range(M.shape[1]):
        t.add_column(str(j + 1) if rows is not None else "", justify="right")
    for i, r in enumerate(M):
        cells = [f"{v: .6f}" for v in r]
        t.add_row(*([rows[i]] if rows is not None else []), *cells)
    return t


def _linkage(model: Any, command: str) -> Linkage:
    from ..linkage import Linkage

    if not isinstance(model, Linkage):
        raise ModelError(f"{model.name}: '{command}' needs a closed linkage (kind: linkage)")
    return model


def _walker(model: Any, command: str) -> Walker:
    from ..walker import Walker

    if not isinstance(model, Walker):
        raise ModelError(f"{model.name}: '{command}' needs a walking machine (kind: walker)")
    return model


def _quantity(text: str, what: str, dimension: str = "length") -> float:
    """A number with an optional unit, of the given dimension, in SI (see :mod:`leglab.units`)."""
    from ..units import quantity

    return quantity(text, dimension, what)  # type: ignore[arg-type]


def _vary(items: list[str], angles: tuple[str, ...] = ()) -> dict[str, tuple[float, float]]:
    """``--vary NAME=LOW:HIGH`` items in SI: lengths, and angles for the names in ``angles``
    (path synthesis varies ``phase`` and ``rotation``, e.g. rotation=-30deg:30deg)."""
    out = {}
    for it in items:
        if "=" not in it or ":" not in it.split("=", 1)[1]:
            eg = "BC=38mm:45mm" + (f", {angles[-1]}=-30deg:30deg" if angles else "")
            raise ModelError(f"--vary: expected NAME=LOW:HIGH (e.g. {eg}), got {it!r}")
        name, rng = it.split("=", 1)
        name = name.strip()
        lo, hi = rng.split(":", 1)
        dim = "angle" if name in angles else "length"
        out[name] = (_quantity(lo, f"--vary {name}", dim), _quantity(hi, f"--vary {name}", dim))
    return out


def _targets(items: list[str]) -> dict[str, Any]:

    out: dict[str, Any] = {}
    for it in items:
        m = re.fullmatch(r"\s*([A-Za-z_]+)\s*(<=|>=|=)\s*(.+)", it)
        if not m:
            raise ModelError(f"--target: expected NAME=VALUE, NAME<=VALUE, NAME>=VALUE or NAME=min|max, got {it!r}")
        name, op, val = m.groups()
        from ..units import DIMENSION_OF

        dim = DIMENSION_OF.get(name, "length")
        if op == "=" and val.strip() in ("min", "max"):
            out[name] = val.strip()
        elif op == "=":
            out[name] = _quantity(val, f"--target {name}", dim)
        else:
            out[name] = (op, _quantity(val, f"--target {name}", dim))
    return out
