"""Reading gains.yaml: YAML 1.2 text to plain data, with the position of every node.

Steps 1-2 of :mod:`omnicert.input.load`: the text is composed with ruamel.yaml into nodes,
never constructing Python objects from tags, within limits on the file's size, its nesting
depth and its number of nodes after alias expansion; the nodes become plain data, numbers the
exact rationals of their decimal text (docs/input.md#exact-inputs, docs/input-limits.md).
"""

from __future__ import annotations

import io
import math
import sys
import warnings
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

from omnicert.errors import InputError
from omnicert.numeric.numbers import MAX_SIGNIFICANT_DIGITS, parse_decimal

__all__ = ["MAX_DEPTH", "MAX_FILE_BYTES", "MAX_NODES", "read_document"]

#: Largest gains.yaml accepted [bytes] (docs/input.md#number-limits).
MAX_FILE_BYTES = 1 << 20
#: Largest number of nodes after alias expansion; a real gains file has well under 200.
MAX_NODES = 10_000
#: Deepest nesting accepted; the schema itself nests four levels.
MAX_DEPTH = 16

_YAML_TAGS = {
    "tag:yaml.org,2002:str",
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:null",
    "tag:yaml.org,2002:seq",
    "tag:yaml.org,2002:map",
}

Path_ = tuple[str | int, ...]


@dataclass(frozen=True, slots=True)
class _Positions:
    """Line and column (1-based) of every value node, and of every mapping key, by path."""

    values: dict[Path_, tuple[int, int]]
    keys: dict[Path_, tuple[int, int]]

    def of(self, path: Path_, *, key: bool = False) -> tuple[int, int] | None:
        """Position of the node at ``path``, or of its nearest ancestor that has one."""
        table = self.keys if key else self.values
        if path in table:
            return table[path]
        for cut in range(len(path) - 1, -1, -1):
            if path[:cut] in self.values:
                return self.values[path[:cut]]
        return None


def _format_path(path: Path_) -> str:
    out = ""
    for p in path:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += ("." if out else "") + p
    return out


def _scalar_value(node: Any, file: str, path: Path_) -> Any:
    tag, text = node.tag, node.value
    if tag == "tag:yaml.org,2002:null":
        return None
    if tag == "tag:yaml.org,2002:bool":
        return text.lower() == "true"
    if tag in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float"):
        t = text.replace("_", "").lower()
        if t.lstrip("+-") in (".inf", "inf"):
            return -math.inf if t.startswith("-") else math.inf
        if t in (".nan", "nan"):
            return math.nan
        try:
            return _number_text(t)
        except ValueError as exc:
            line, col = node.start_mark.line + 1, node.start_mark.column + 1
            shown = text if len(text) <= 40 else text[:37] + "..."
            raise InputError(
                file, line, col, _format_path(path), f"the number {shown!r} {exc}"
            ) from None
    return str(text)


#: Radix prefixes of YAML integers that are read (as exact integers); binary is YAML 1.1 only.
_RADIX = {"0x": 16, "0o": 8}


def _number_text(t: str) -> Fraction:
    """The exact rational of a YAML number's text, bounded (docs/input-limits.md)."""
    sign = -1 if t.startswith("-") else 1
    body = t.lstrip("+-")
    base = _RADIX.get(body[:2])
    if base is not None:
        digits = body[2:]
        # A hexadecimal digit is worth 1.2 decimal digits: the same bound on the value's size.
        if not digits or len(digits) > MAX_SIGNIFICANT_DIGITS * 5 // 6:
            kind, most = ("hexadecimal" if base == 16 else "octal"), MAX_SIGNIFICANT_DIGITS * 5 // 6
            raise ValueError(
                f"is not a {kind} integer of at most {most} digits "
                f"(allowed: 1 to {most} {kind} digits after {body[:2]})"
            )
        try:
            return Fraction(sign * int(digits, base))
        except ValueError:
            raise ValueError("is not a number (allowed: e.g. 9.58, -0.5, 1e-3)") from None
    return parse_decimal(t)


def _convert(root: Any, file: str) -> tuple[Any, _Positions]:
    """Convert a composed node tree to plain data, recording positions (iteratively)."""
    values: dict[Path_, tuple[int, int]] = {}
    keys: dict[Path_, tuple[int, int]] = {}
    count = 0

    def pos(node: Any) -> tuple[int, int]:
        return node.start_mark.line + 1, node.start_mark.column + 1

    def build(node: Any, path: Path_, depth: int) -> Any:
        nonlocal count
        count += 1
        if count > MAX_NODES:
            line, col = pos(node)
            raise InputError(
                file,
                line,
                col,
                _format_path(path),
                f"the document expands to more than {MAX_NODES} nodes (YAML aliases?)",
                f"allowed: at most {MAX_NODES} nodes",
            )
        if depth > MAX_DEPTH:
            line, col = pos(node)
            raise InputError(
                file,
                line,
                col,
                _format_path(path),
                "nesting is too deep",
                f"allowed: at most {MAX_DEPTH} levels",
            )
        if node.tag not in _YAML_TAGS:
            line, col = pos(node)
            raise InputError(
                file,
                line,
                col,
                _format_path(path),
                f"the tag {node.tag!r} is not allowed",
                "allowed: plain YAML scalars, lists and mappings only",
            )
        values[path] = pos(node)
        if node.tag == "tag:yaml.org,2002:map":
            out: dict[str, Any] = {}
            first_at: dict[str, int] = {}
            for knode, vnode in node.value:
                if knode.tag != "tag:yaml.org,2002:str":
                    line, col = pos(knode)
                    raise InputError(
                        file,
                        line,
                        col,
                        _format_path(path),
                        "keys must be plain strings",
                        "allowed: text keys, such as mass",
                    )
                key = str(knode.value)
                if key in out:
                    line, col = pos(knode)
                    raise InputError(
                        file,
                        line,
                        col,
                        _format_path((*path, key)),
                        f"duplicate key {key!r} (first given on line {first_at[key]})",
                        "allowed: each key once",
                    )
                first_at[key] = pos(knode)[0]
                keys[(*path, key)] = pos(knode)
                out[key] = build(vnode, (*path, key), depth + 1)
                if vnode.tag == "tag:yaml.org,2002:null" and vnode.value == "":
                    # An empty value has no text: ruamel marks it at the next token, often on
                    # the next line.  Point at its key instead.
                    values[(*path, key)] = pos(knode)
            return out
        if node.tag == "tag:yaml.org,2002:seq":
            return [build(item, (*path, i), depth + 1) for i, item in enumerate(node.value)]
        return _scalar_value(node, file, path)

    return build(root, (), 0), _Positions(values, keys)


def _compose(text: str, file: str) -> Any:
    from ruamel.yaml import YAML
    from ruamel.yaml.error import MarkedYAMLError, YAMLError, YAMLWarning

    yaml = YAML(typ="safe", pure=True)
    yaml.version = (1, 2)
    try:
        with warnings.catch_warnings():
            # ruamel warns (and goes on) on a reused anchor name: an ambiguous file, rejected.
            warnings.simplefilter("error", YAMLWarning)
            return yaml.compose(io.StringIO(text))
    except YAMLWarning as exc:
        lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
        first = " ".join((lines[0] if lines else type(exc).__name__).split())[:200]
        raise InputError(
            file, None, None, "", f"YAML error: {first}", "allowed: each anchor name defined once"
        ) from None
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        col = mark.column + 1 if mark is not None else None
        problem = exc.problem or exc.context or "invalid YAML"
        start = exc.context_mark
        opened_before = start is not None and mark is not None and start.line != mark.line
        if exc.problem and exc.context and opened_before:
            # An unclosed bracket is found where parsing fails; say where it was opened.
            problem += f" ({exc.context} started on line {start.line + 1})"
        raise InputError(file, line, col, "", f"YAML syntax error: {problem}") from None
    except (YAMLError, RecursionError) as exc:
        text_ = "nesting is too deep" if isinstance(exc, RecursionError) else str(exc)
        raise InputError(file, None, None, "", f"YAML error: {text_}") from None


def read_document(path: str | Path) -> tuple[Any, _Positions, str, bytes]:
    """Read and convert a gains.yaml to plain data with positions (steps 1-2).

    Returns
    -------
    data, positions, file, raw
        The plain data, the node positions, the file name as given, and its bytes.
    """
    file = str(path)
    p = Path(path)
    try:
        if file == "-":  # standard input (a pre-commit hook or a pipe); paths are relative to .
            file = "<stdin>"
            raw = sys.stdin.buffer.read(MAX_FILE_BYTES + 1)
        else:
            with p.open("rb") as fh:
                raw = fh.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise InputError(file, None, None, "", "no such file", "the path of a gains.yaml") from None
    except IsADirectoryError:
        raise InputError(
            file, None, None, "", "is a directory", "the path of a gains.yaml"
        ) from None
    except OSError as exc:
        raise InputError(file, None, None, "", f"cannot be read: {exc.strerror}") from None
    if len(raw) > MAX_FILE_BYTES:
        raise InputError(
            file, None, None, "", f"is larger than {MAX_FILE_BYTES} bytes", "allowed: at most 1 MiB"
        )
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        before = raw[: exc.start]
        line, col = before.count(b"\n") + 1, exc.start - (before.rfind(b"\n") + 1) + 1
        raise InputError(
            file, line, col, "", f"is not UTF-8 text (byte {exc.start})", "allowed: UTF-8 text"
        ) from None
    if "\x00" in text:
        raise InputError(file, None, None, "", "contains a NUL character", "allowed: UTF-8 text")
    root = _compose(text, file)
    if root is None:
        raise InputError(
            file, None, None, "", "is empty", "allowed: a mapping with robot, gains, trajectory"
        )
    data, positions = _convert(root, file)
    return data, positions, file, raw
