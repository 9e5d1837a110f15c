"""Number and date formatting of the report's texts (significant digits, Unicode minus)."""

from __future__ import annotations

import datetime as _dt
import math
from collections.abc import Sequence
from typing import Any

NOT_RUN = "not run"


def fmt(x: Any, sig: int = 4, unit: str = "") -> str:
    """Format a number for display: ``sig`` significant digits, Unicode minus, null "not run".

    Integers print without a decimal point; very small or large magnitudes use ``e`` notation.
    """
    if x is None:
        return NOT_RUN
    if isinstance(x, bool):
        return "yes" if x else "no"
    if not isinstance(x, int | float):
        return str(x)
    v = float(x)
    if not math.isfinite(v):
        return "∞" if v > 0 else ("−∞" if v < 0 else "NaN")
    if v == 0:
        text = "0"
    elif 1e-3 <= abs(v) < 1e6:
        text = f"{v:.{sig}g}"
        if "e" in text:  # .g switched to exponent (e.g. 1e+05 at sig=1): write it out
            text = f"{v:.0f}"
    else:
        mantissa, exponent = f"{v:.{sig - 1}e}".split("e")
        text = f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"
    text = text.replace("-", "−")
    return f"{text} {unit}" if unit else text


def _interval(iv: Any, sig: int = 4) -> str:
    if iv is None:
        return "empty"
    lo, hi = iv
    return f"({fmt(lo, sig)}, {fmt(hi, sig)})"


def _vector(v: Sequence[Any] | None, sig: int = 4) -> str:
    if v is None:
        return NOT_RUN
    return "(" + ", ".join(fmt(x, sig) for x in v) + ")"


def _largest(values: Sequence[float | None]) -> float | None:
    """The largest of the non-null values, or None when there is none."""
    present = [v for v in values if v is not None]
    return max(present) if present else None


def report_date(generated: _dt.datetime) -> str:
    """Format the report's date for its header (UTC, to the minute)."""
    return generated.astimezone(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
