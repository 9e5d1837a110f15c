"""Compare JSON results at the precision that has meaning, and say what changed in words.

A committed artefact (``reports/*.json``, ``certificates/*/certificate.json``) and what the code
computes today differ in digits that mean nothing: a solver release moves a certified rate by
a grid step, and a quantity that is zero in exact arithmetic comes out as 1.4e-14 one day and
3.6e-15 the next.  They must not differ in anything else.  :func:`differences` walks two JSON
trees and returns each difference that matters as one line of text::

    analyses.lmi.decay_rate: 0.1084 → 0.1062 (rel 2.03 % > 1 %)
    analyses.lmi.status: 'certified' → 'not_certified'
    figure_data.speed_curves.lmi_decay_rate: length 25 → 24

The rules:

- strings, booleans, ``None`` and integers exactly (verdicts, exit codes, statuses, methods,
  counts), except that the numbers *printed inside* a string (a reason's "rate 0.1084 1/s") are
  compared as numbers: the words must be equal, the printed numbers within tolerance;
- floats within ``max(rel·max(|a|, |b|), abs)`` of each other (:class:`Tolerance`): by default
  :data:`SOLVER_REL` relative with the :data:`NOISE_ABS` floor;
- keys that measure time or name the installed software (:data:`IGNORED_KEYS`, and every key
  ending in ``_seconds``) are left out wherever they are.

:func:`assert_same` is the assertion the tests use; :data:`RESULT_RULES` and
:func:`certificate_claim` are what the committed-artefact guards and
``tools/regenerate.py --check`` compare.
"""

from __future__ import annotations

import fnmatch
import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

__all__ = [
    "ACROSS_RELEASES_IGNORED",
    "IGNORED_KEYS",
    "NOISE_ABS",
    "RESULT_RULES",
    "SOLVER_REL",
    "Tolerance",
    "assert_same",
    "certificate_claim",
    "differences",
]

#: Relative tolerance of computed numbers.  Every number downstream of an SDP solve (certified
#: rates, speed margins, region levels, |e23| bounds, torque bounds, the speed curves) lands on a
#: bisection grid: the certified rate is α_ub·j/2¹⁰, so one grid step is 2⁻¹⁰ of the upper bound
#: (≈ 0.1 % of the rate, ≈ 0.2 % where the rate is half its bound), and a solver release that
#: moves the solution within its own feasibility tolerance (~1e-8) can move the last feasible
#: grid point by a step or a few.  1 % is about ten grid steps: a solver's wobble passes, a
#: changed method or formula (which moves rates by far more) does not.  The closed forms and
#: integrations are reproducible to ~1e-10 relative and pass a fortiori.
SOLVER_REL = 1e-2
#: Absolute floor [in the quantity's own SI unit]: values this small are round-off of an exact
#: zero (a torque of −2.5e-12 N m at the end of a converged simulation, a residual of 1.4e-14
#: against 3.6e-15), whose digits carry no meaning.  Far below every physical value reported.
NOISE_ABS = 1e-9
#: Keys left out of every comparison, at any depth: wall-clock measurements and the software
#: versions (a fresh install has other versions by design).  Keys ending in ``_seconds`` too.
#: ``rendered_from`` says how a report was made (its footer), not what was computed.
IGNORED_KEYS = frozenset({"timings", "seconds", "versions", "rendered_from"})
#: Also left out when a committed artefact is compared with a fresh run, which may use other
#: releases of the solver: the number of solves (a bisection that meets other float answers
#: takes another path: 95 solves with cvxpy 1.9.3, 108 with 1.9.4, same certified rate) and
#: the float Lyapunov matrices (any feasible P certifies; the solver picks one, and what the
#: report shows of it, the rate, level, |e23| bound, region radius and torque bound, is
#: compared).  Within one install these are compared (``IGNORED_KEYS`` alone).
ACROSS_RELEASES_IGNORED = IGNORED_KEYS | {"solves", "lyapunov_matrix", "P"}


@dataclass(frozen=True, slots=True)
class Tolerance:
    """How close two floats must be: ``|a − b| ≤ max(rel·max(|a|, |b|), abs)``.

    Attributes
    ----------
    rel
        Relative tolerance [1].
    abs
        Absolute floor, in the value's own unit.
    """

    rel: float = SOLVER_REL
    abs: float = NOISE_ABS

    def allows(self, a: float, b: float) -> bool:
        """Whether ``a`` and ``b`` agree (two NaNs or two equal infinities agree)."""
        if math.isnan(a) or math.isnan(b):
            return math.isnan(a) and math.isnan(b)
        if math.isinf(a) or math.isinf(b):
            return a == b
        return abs(a - b) <= max(self.rel * max(abs(a), abs(b)), self.abs)


#: A number printed in prose: not part of a word ("K2", "e23", a hexadecimal digest).
_NUMBER = re.compile(r"(?<![\w.])[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?(?!\w|\.\d)")


#: Tolerances by path of a committed result document (``reports/*.json``).  The simulation's
#: time series are integrated at rtol 1e-9, atol 1e-11 (analyses/simulation/integrate.py) and
#: agree between scipy releases to far better than 1 %; values crossing zero (torques [N m],
#: errors [m, rad]) get a 1e-6 SI floor, 10⁵ times the integrator's atol and far below what a
#: figure can show.
RESULT_RULES: Mapping[str, Tolerance] = {
    "figure_data.simulation.*": Tolerance(rel=SOLVER_REL, abs=1e-6),
}


def certificate_claim(document: Mapping[str, Any]) -> dict[str, Any]:
    """What a certificate claims, as comparable JSON: its exact rationals as floats.

    The method, the input (path and SHA-256), the speed factors and every number of the claim;
    not the matrices that prove it (P, Y, multipliers, pieces, margins), whose exact rationals
    differ with every solver release while the claim stands.
    """

    def number(x: Any) -> Any:
        return float(Fraction(x)) if isinstance(x, str) else x

    claim = document["claim"]
    return {
        "method": document["method"],
        "input": document["input"],
        **{
            k: ([number(v) for v in claim[k]] if isinstance(claim[k], list) else number(claim[k]))
            for k in claim
            if k != "statement"
        },
        "statement": claim["statement"],
    }


def _ignored(key: str, ignore: frozenset[str]) -> bool:
    return key in ignore or key.endswith("_seconds")


def _text(value: Any) -> str:
    return repr(value) if isinstance(value, str) else f"{value:.6g}"


def _tolerance(path: str, default: Tolerance, rules: Mapping[str, Tolerance]) -> Tolerance:
    for pattern, tol in rules.items():
        if fnmatch.fnmatchcase(path, pattern):
            return tol
    return default


def _float_change(path: str, a: float, b: float, tol: Tolerance) -> str:
    scale = max(abs(a), abs(b))
    if scale > 0 and math.isfinite(scale) and abs(a - b) > tol.abs:
        why = f"rel {100 * abs(a - b) / scale:.3g} % > {100 * tol.rel:.3g} %"
    else:
        why = f"abs {abs(a - b):.3g} > {tol.abs:.3g}"
    return f"{path}: {_text(a)} → {_text(b)} ({why})"


def _strings(path: str, a: str, b: str, tol: Tolerance) -> list[str]:
    if a == b:
        return []
    if not (" " in a and " " in b):  # a name, a path or a digest: no printed numbers
        return [f"{path}: {a!r} → {b!r}"]
    words_a, words_b = _NUMBER.split(a), _NUMBER.split(b)
    nums_a, nums_b = _NUMBER.findall(a), _NUMBER.findall(b)
    if words_a == words_b and len(nums_a) == len(nums_b):
        moved = [
            (x, y)
            for x, y in zip(nums_a, nums_b, strict=True)
            if not tol.allows(float(x), float(y))
        ]
        if not moved:
            return []
        what = ", ".join(f"{x} → {y}" for x, y in moved)
        return [f"{path}: a printed number moved beyond tolerance ({what}) in {b!r}"]
    return [f"{path}: {a!r} → {b!r}"]


def _walk(
    path: str,
    a: Any,
    b: Any,
    default: Tolerance,
    rules: Mapping[str, Tolerance],
    ignore: frozenset[str],
) -> Iterable[str]:
    where = path or "(top)"
    if isinstance(a, Mapping) and isinstance(b, Mapping):
        for key in list(a) + [k for k in b if k not in a]:
            if _ignored(str(key), ignore):
                continue
            sub = f"{path}.{key}" if path else str(key)
            if key not in b:
                yield f"{sub}: missing now (was {_short(a[key])})"
            elif key not in a:
                yield f"{sub}: new (now {_short(b[key])})"
            else:
                yield from _walk(sub, a[key], b[key], default, rules, ignore)
        return
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            yield f"{where}: length {len(a)} → {len(b)}"
            return
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            yield from _walk(f"{path}[{i}]", x, y, default, rules, ignore)
        return
    a_float = isinstance(a, float) or (isinstance(a, int) and isinstance(b, float))
    b_float = isinstance(b, float) or (isinstance(b, int) and isinstance(a, float))
    if a_float and b_float and not isinstance(a, bool) and not isinstance(b, bool):
        tol = _tolerance(path, default, rules)
        if not tol.allows(float(a), float(b)):
            yield _float_change(where, float(a), float(b), tol)
        return
    if isinstance(a, str) and isinstance(b, str):
        yield from _strings(where, a, b, _tolerance(path, default, rules))
        return
    if type(a) is not type(b) or a != b:
        yield f"{where}: {_short(a)} → {_short(b)}"


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def differences(
    committed: Any,
    fresh: Any,
    *,
    tolerance: Tolerance = Tolerance(),
    rules: Mapping[str, Tolerance] | None = None,
    ignore: Iterable[str] = IGNORED_KEYS,
) -> list[str]:
    """The differences that matter between two JSON trees, one line of words each.

    Parameters
    ----------
    committed, fresh
        Parsed JSON (dicts, lists, strings, numbers, booleans, None): the artefact as committed
        and as computed now.
    tolerance
        The float tolerance where no rule applies.
    rules
        Tolerances by dotted path pattern (``fnmatch``: ``"figure_data.simulation.*"``; list
        items as ``name[3]``), first match wins.  Also applied to the numbers printed in a string.
    ignore
        Keys left out at any depth (and always every key ending in ``_seconds``).

    Returns
    -------
    list of str
        ``"path: old → new (why)"`` for each difference, in the committed document's order;
        empty when the two agree.
    """
    return list(_walk("", committed, fresh, tolerance, rules or {}, frozenset(ignore)))


def assert_same(
    committed: Any,
    fresh: Any,
    *,
    what: str = "the committed artefact",
    fix: str = "python tools/regenerate.py",
    **options: Any,
) -> None:
    """Fail with the list of :func:`differences`, if any, and how to regenerate.

    ``options`` are those of :func:`differences`.
    """
    changed = differences(committed, fresh, **options)
    if changed:
        lines = "\n".join(f"  {line}" for line in changed)
        raise AssertionError(
            f"{what} is not what the code computes now ({len(changed)} differences):\n"
            f"{lines}\nIf the change is intended: `{fix}` and commit the result."
        )
