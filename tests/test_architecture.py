"""The import graph keeps the documented rule (docs/architecture.md, "The rooms"): a module
imports only rooms of lower layers and its own room. Function-local (lazy) imports count too:
laziness is for start-up time, never a way around the rule.

The rule is read from the page itself, so the page and the code cannot drift apart.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "src" / "leglab"
PAGE = ROOT / "docs" / "architecture.md"


def _layers() -> dict[str, int]:
    rooms: dict[str, int] = {}
    for m in re.finditer(r"^layer (\d+): (.+)$", PAGE.read_text(encoding="utf-8"), re.MULTILINE):
        for name in m.group(2).split():
            assert name not in rooms, f"{name} is in two layers of {PAGE.name}"
            rooms[name] = int(m.group(1))
    return rooms


def _shims() -> set[str]:
    m = re.search(r"^deprecated: (.+)$", PAGE.read_text(encoding="utf-8"), re.MULTILINE)
    return set(m.group(1).split()) if m else set()


def _room(module: str) -> str:
    """leglab.walker.build -> walker; leglab.errors -> errors; leglab -> ''."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _imports(path: Path, pkg: Path = PKG) -> list[tuple[int, str, list[str]]]:
    """(line, absolute module, imported names) for every leglab import in a file, lazy ones included."""
    rel = path.relative_to(pkg.parent).with_suffix("")
    module = ".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            names = [a.name for a in node.names]
            if target == "leglab":  # `from .. import x`: x is a room (or the package's version)
                found += [(node.lineno, f"leglab.{n}" if n != "__version__" else "leglab", [n]) for n in names]
            elif target.startswith("leglab."):
                found.append((node.lineno, target, names))
        elif isinstance(node, ast.Import):
            found += [(node.lineno, a.name, []) for a in node.names if a.name.startswith("leglab.")]
    return found


def _rooms_on_disk() -> set[str]:
    names = {p.stem for p in PKG.glob("*.py")} | {p.name for p in PKG.iterdir() if p.is_dir() and p.name != "__pycache__"}
    return names - {"__init__", "__main__"}


def test_every_room_is_in_the_rule() -> None:
    documented = set(_layers()) | _shims()
    assert _rooms_on_disk() <= documented, f"rooms missing from {PAGE.name}: {sorted(_rooms_on_disk() - documented)}"
    assert documented <= _rooms_on_disk(), f"{PAGE.name} names rooms that do not exist: {sorted(documented - _rooms_on_disk())}"


def _violations(pkg: Path = PKG) -> list[str]:
    layers, shims = _layers(), _shims()
    bad = []
    for path in sorted(pkg.rglob("*.py")):
        rel = path.relative_to(pkg)
        if rel.parts[0] in ("__init__.py", "__main__.py"):
            continue  # the package's facade loads any room lazily; `python -m leglab` is the CLI
        src_room = rel.parts[0].removesuffix(".py")
        if src_room in shims:
            continue  # a deprecated path re-exports the room that replaced it
        for line, target, _names in _imports(path, pkg):
            dst = _room(target)
            if dst == "" or dst == src_room:
                continue  # the version string; the room itself
            if dst in shims:
                bad.append(f"{rel}:{line} imports the deprecated {target}")
            elif dst not in layers:
                bad.append(f"{rel}:{line} imports {target}, which no layer lists")
            elif layers[dst] >= layers[src_room]:
                bad.append(f"{rel}:{line}: {src_room} (layer {layers[src_room]}) imports {target} (layer {layers[dst]})")
    return bad


def test_imports_only_go_down() -> None:
    bad = _violations()
    assert not bad, "imports against docs/architecture.md:\n" + "\n".join(bad)


@pytest.mark.parametrize(("room", "snippet"), [
    ("terrain", "from ..cli import app"),            # lazy, inside a function: still counted
    ("walker", "from ..report import write_walk_report"),
    ("linkage", "from leglab.walker.model import Walker"),
    ("io", "from .. import export"),
])
def test_the_check_sees_an_upward_import(tmp_path: Path, room: str, snippet: str) -> None:
    """The checker itself, on a planted package: an upward import in a low room is reported."""
    fake = tmp_path / "leglab" / room
    fake.mkdir(parents=True)
    (fake / "__init__.py").write_text("", encoding="utf-8")
    (fake / "planted.py").write_text(f"def f():\n    {snippet}\n", encoding="utf-8")
    bad = _violations(tmp_path / "leglab")
    assert len(bad) == 1 and bad[0].startswith(f"{room}/planted.py:2"), bad
