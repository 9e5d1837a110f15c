"""Numbers and small tables as people read them: the reprs of the public result types.

A result type's ``__repr__`` is one short line and its ``_repr_html_`` a small table (what a
notebook shows); both show rationals as decimals, never as ``Fraction(p, q)``, and a matrix as
its shape or ``diag(...)``, never as its entries' exact text (docs/howto/notebook.md#show).
Standard library only, so that every layer may use it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from fractions import Fraction
from html import escape
from typing import Any

__all__ = [
    "Summarised",
    "count",
    "decimal",
    "html_table",
    "matrix3",
    "numbers",
    "quantity",
    "shorten",
]

#: Significant digits of a decimal that is not exactly short.
DIGITS = 6


def _as_fraction(x: Any) -> Fraction | None:
    """``x`` as a Fraction when it is an exact rational (int, Fraction, FLINT fmpq), else None."""
    if isinstance(x, bool):
        return None
    if isinstance(x, int | Fraction):
        return Fraction(x)
    p, q = getattr(x, "p", None), getattr(x, "q", None)  # flint.fmpq, without importing flint
    if p is not None and q is not None:
        return Fraction(int(p), int(q))
    return None


def decimal(x: Any, digits: int = DIGITS) -> str:
    """A number as a short decimal: exact when it has at most ``digits`` significant digits.

    >>> decimal(Fraction(479, 50)), decimal(Fraction(1, 3)), decimal(2.5e-7), decimal(None)
    ('9.58', '0.333333', '2.5e-07', 'None')
    """
    if x is None:
        return "None"
    q = _as_fraction(x)
    if q is not None and q.denominator == 1 and abs(q.numerator) < 10**digits:
        return str(q.numerator)
    try:
        f = float(x)
    except (TypeError, ValueError, OverflowError):
        return str(x)
    if math.isnan(f) or math.isinf(f):
        return str(f)
    return f"{f:.{digits}g}"


def quantity(x: Any, unit: str = "") -> str:
    """A number and its unit (``0.5 m``), or ``None``."""
    return "None" if x is None else f"{decimal(x)} {unit}".rstrip()


def matrix3(m: Sequence[Sequence[Any]]) -> str:
    """A 3×3 gain as ``diag(200, 200, 100)`` when diagonal, else its rows of decimals."""
    n = len(m)
    if all(m[i][j] == 0 for i in range(n) for j in range(n) if i != j):
        return "diag(" + ", ".join(decimal(m[i][i]) for i in range(n)) + ")"
    return "[" + ", ".join("[" + ", ".join(decimal(v) for v in row) + "]" for row in m) + "]"


def count(n: int, noun: str) -> str:
    """``1 check``, ``2 checks``: a count and its noun, plural unless one."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def numbers(xs: Iterable[Any]) -> str:
    """A sequence of numbers as ``[1, 16.9245]``."""
    return "[" + ", ".join(decimal(x) for x in xs) + "]"


def shorten(text: str, width: int = 72) -> str:
    """``text`` on one line, cut to ``width`` characters with an ellipsis."""
    one = " ".join(text.split())
    return one if len(one) <= width else one[: width - 1].rstrip() + "…"


def html_table(
    rows: Iterable[Sequence[str]], *, title: str = "", header: Sequence[str] = ()
) -> str:
    """A small HTML table of text cells (every cell escaped), with an optional bold title."""
    head = "<tr>" + "".join(f"<th>{escape(h)}</th>" for h in header) + "</tr>" if header else ""
    body = "".join(
        "<tr>" + "".join(f'<td style="text-align:left">{escape(c)}</td>' for c in row) + "</tr>"
        for row in rows
    )
    caption = f"<b>{escape(title)}</b>" if title else ""
    table = f"<table>{head}{body}</table>" if head or body else ""
    return f"<div>{caption}{table}</div>"


class Summarised:
    """A mixin: ``__repr__`` and ``_repr_html_`` from the rows of :meth:`_summary`.

    The repr is ``Name(label=value, ...)`` on one line, from the rows whose label is in
    :attr:`_repr_keys` (all rows when it is empty); the HTML is the table of every row.  For
    frozen dataclasses declared with ``repr=False``, so that the dataclass' own repr (every
    field, every rational in full) does not replace it.
    """

    __slots__ = ()
    #: Labels of the rows the one-line repr shows.
    _repr_keys: tuple[str, ...] = ()

    def _summary(self) -> list[tuple[str, str]]:
        """(label, value) rows, values as people read them."""
        raise NotImplementedError

    def __repr__(self) -> str:
        rows = self._summary()
        keys = self._repr_keys
        shown = [(k, v) for k, v in rows if not keys or k in keys]
        return f"{type(self).__name__}({', '.join(f'{k}={v}' for k, v in shown)})"

    def _repr_html_(self) -> str:
        """The table of every row of the summary."""
        return html_table(self._summary(), title=type(self).__name__)
