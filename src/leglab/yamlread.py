"""Reading mechanism files safely: YAML with limits, plain YAML 1.2 scalars and no duplicates.

A mechanism file is small. Before anything is built from one, this reader refuses what no
mechanism file needs and what can hang or exhaust a machine: more than ``MAX_BYTES`` of
text, more than ``MAX_ITEMS`` values (estimated from the text, before parsing), NUL bytes,
flow nesting deeper than ``MAX_DEPTH``, more than ``MAX_NODES`` values once aliases are
expanded (an alias "bomb" is a few lines that expand to billions), an alias inside its own
anchor (a value containing itself, which would expand without end), keys given twice. Merge
keys (``<<: *base``) are read as YAML 1.1 defines them (the mapping's own keys win).
Scalars follow YAML 1.2's core schema, not PyYAML's 1.1 one: ``1:20`` is the string "1:20"
(not 80, base 60), ``yes``/``no``/``on``/``off`` are strings, only ``true``/``false`` are
booleans, and an integer has at most 30 digits. libyaml's C parser is used where PyYAML
has it (about 50 times faster than the pure-Python one on large valid files).
"""

from __future__ import annotations

import re
from typing import Any

import yaml

from .errors import ModelError, quote, shorten  # noqa: F401  (re-exported: the readers use them)

__all__ = ["read", "splice", "MAX_BYTES", "MAX_DEPTH", "MAX_NODES", "MAX_ITEMS", "quote", "shorten"]

MAX_BYTES = 4_000_000
MAX_DEPTH = 40
MAX_NODES = 1_000_000
MAX_ITEMS = 200_000
"""Items (values, keys, list entries) a file may have, estimated from its text before it is
parsed: parsing is linear but costs about 10 µs an item, so a list of millions is refused at
once (a 20,000-joint chain or a linkage with 20,000 points has about 100,000)."""

_Base: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Loader(_Base):
    """SafeLoader with YAML 1.2 core-schema scalars and duplicate keys refused."""

    yaml_implicit_resolvers: dict[str, list[Any]] = {}

    def construct_mapping(self, node: Any, deep: bool = False) -> Any:
        seen: dict[Any, Any] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue  # ``<<: *base``: merged by SafeConstructor.flatten_mapping (own keys win)
            key = self.construct_object(key_node, deep=deep)
            try:
                dup = key in seen
            except TypeError:
                raise yaml.constructor.ConstructorError(None, None, "a mapping key must be a plain value",
                                                        key_node.start_mark) from None
            if dup:
                raise yaml.constructor.ConstructorError(None, None, f"key {quote(key)} is given twice", key_node.start_mark)
            seen[key] = True
        return super().construct_mapping(node, deep=deep)


def _resolver(tag: str, regexp: str, first: str) -> None:
    _Loader.add_implicit_resolver(tag, re.compile(regexp, re.X), list(first))


_resolver("tag:yaml.org,2002:bool", r"^(?:true|True|TRUE|false|False|FALSE)$", "tTfF")
_resolver("tag:yaml.org,2002:int", r"^[-+]?[0-9]{1,30}$", "-+0123456789")
_resolver("tag:yaml.org,2002:float",
          r"""^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?
              |[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$""", "-+0123456789.")
_resolver("tag:yaml.org,2002:null", r"^(?:~|null|Null|NULL|)$", "~nN\0")
_resolver("tag:yaml.org,2002:merge", r"^(?:<<)$", "<")


def _flow_depth(text: str) -> int:
    depth = best = 0
    for ch in text:
        if ch in "[{":
            depth += 1
            best = max(best, depth)
        elif ch in "]}":
            depth -= 1
    return best


class _Recursive(Exception):
    """An alias inside its own anchor: a value that contains itself."""


def _expanded_size(data: Any) -> int:
    """Values in ``data`` with every alias expanded (shared objects counted each time they
    are reached), stopping as soon as the count passes the limit.

    Raises
    ------
    _Recursive
        If a list or mapping contains itself (an alias inside its own anchor), which would
        expand without end.
    """
    memo: dict[int, int] = {}
    open_: set[int] = set()  # on the current path from the root: reaching one again is a cycle
    stack: list[tuple[Any, bool]] = [(data, False)]
    while stack:
        obj, done = stack.pop()
        key = id(obj)
        if key in memo:
            continue
        kids = list(obj.keys()) + list(obj.values()) if isinstance(obj, dict) else obj if isinstance(obj, list) else ()
        if not done:
            if key in open_:
                raise _Recursive
            open_.add(key)
            stack.append((obj, True))
            for k in kids:
                if isinstance(k, (dict, list)) and id(k) not in memo:
                    if id(k) in open_:
                        raise _Recursive
                    stack.append((k, False))
            continue
        open_.discard(key)
        total = 1 + sum(memo.get(id(k), 1) for k in kids)
        memo[key] = total
        if total > MAX_NODES:
            return total
    return memo.get(id(data), 1)


def _syntax_problem(exc: yaml.YAMLError, text: str) -> str:
    """PyYAML's problem, saying "tab" where a tab character is what it cannot read."""
    mark = getattr(exc, "problem_mark", None)
    problem = str(getattr(exc, "problem", None) or str(exc).splitlines()[0])[:200]
    if mark is not None and "\t" in text:
        lines = text.splitlines()
        line = lines[mark.line] if mark.line < len(lines) else ""
        if "\t" in line[: mark.column + 1] and "tab" not in problem:
            return f"{problem} (a tab character: YAML indents with spaces, not tabs)"
    return problem


def read(text: str, where: str) -> Any:
    """The data of a YAML mechanism file, within the limits above; :class:`ModelError`
    naming ``where`` (and the line) otherwise."""
    if len(text) > MAX_BYTES:
        raise ModelError(f"{where}: {len(text):,} characters is too large for a mechanism file (at most {MAX_BYTES:,})")
    if "\0" in text:
        raise ModelError(f"{where}: contains NUL bytes: not a YAML text file")
    items = text.count(",") + text.count("\n") + text.count("- ")
    if items > MAX_ITEMS:
        raise ModelError(f"{where}: about {items:,} values is too many for a mechanism file (at most {MAX_ITEMS:,})")
    if _flow_depth(text) > MAX_DEPTH:
        raise ModelError(f"{where}: nested more than {MAX_DEPTH} levels deep")
    try:
        data = yaml.load(text, Loader=_Loader)  # noqa: S506 - a safe loader (SafeConstructor)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        pos = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        what = "YAML error" if isinstance(exc, yaml.constructor.ConstructorError) else "YAML syntax error"
        raise ModelError(f"{where}: {what}{pos}: {_syntax_problem(exc, text)}") from None
    except RecursionError:
        raise ModelError(f"{where}: nested too deeply") from None
    except (ValueError, OverflowError, MemoryError) as exc:
        raise ModelError(f"{where}: a value cannot be read: {str(exc)[:200]}") from None
    try:
        size = _expanded_size(data)
    except _Recursive:
        raise ModelError(f"{where}: an alias is used inside its own anchor (a value that contains itself)") from None
    if size > MAX_NODES:
        raise ModelError(f"{where}: more than {MAX_NODES:,} values once aliases are expanded (an alias bomb or a huge list)")
    return data


def splice(text: str, edits: list[tuple[int, int, str]]) -> str:
    """``text`` with each span ``[start, end)`` replaced by its new text: how a file is rewritten
    with its comments and layout kept (PyYAML keeps no comments, so values go in at the positions
    its composer's marks give). Applied from the end of the text, so the earlier positions stay
    valid; the spans must not overlap."""
    for a, b, new in sorted(edits, reverse=True):
        text = text[:a] + new + text[b:]
    return text
