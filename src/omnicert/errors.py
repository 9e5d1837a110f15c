"""Exception types of omnicert (standard library only).

Every failure that reaches a user is one of these, so that the CLI can map it to an exit code
and a one-line message without a traceback (docs/verdicts.md#exit-codes).
"""

from __future__ import annotations

import json
from dataclasses import dataclass

__all__ = [
    "InputError",
    "InputWarning",
    "OmnicertError",
    "SolverFailure",
    "exception_summary",
    "warnings_error",
]


def exception_summary(exc: BaseException, limit: int = 300) -> str:
    """``Type: message`` of an exception on one line, at most ``limit`` characters."""
    return " ".join(f"{type(exc).__name__}: {exc}".split())[:limit]


class OmnicertError(Exception):
    """Base class of every error omnicert raises on purpose."""


class InputError(OmnicertError):
    """A problem with a user's file, reported as ``FILE:LINE:COL: field.path: what (allowed)``.

    Parameters
    ----------
    file
        The file the problem is in (as the user named it).
    line, column
        1-based position of the offending node, or ``None`` when the problem is the whole file.
    field
        Dotted path of the field (``robot.wheel_radius``, ``gains.K1[2]``); empty for the file.
    message
        What is wrong.
    allowed
        What is allowed instead, shown in parentheses.  A ``message`` that ends in
        ``(allowed: …)`` gives it when ``allowed`` is empty.
    suggestion
        The likely intended value, when the message's "did you mean" names more than it.
    """

    def __init__(
        self,
        file: str,
        line: int | None,
        column: int | None,
        field: str,
        message: str,
        allowed: str = "",
        *,
        suggestion: str | None = None,
    ) -> None:
        if not allowed and message.endswith(")"):
            head, sep, tail = message.rpartition(" (allowed: ")
            if sep:
                message, allowed = head, f"allowed: {tail[:-1]}"
        self.file = file
        self.line = line
        self.column = column
        self.field = field
        self.message = message
        self.allowed = allowed
        self._suggestion = suggestion
        #: Further problems found in the same input, in file order (all are reported).
        self.others: tuple[InputError, ...] = ()
        super().__init__(self.one_line())

    @property
    def problems(self) -> tuple[InputError, ...]:
        """Every problem found in the same input, this one first."""
        return (self, *self.others)

    @property
    def suggestion(self) -> str | None:
        """The "did you mean" suggestion of the message, if any."""
        if self._suggestion is not None:
            return self._suggestion
        _, sep, tail = self.message.partition("did you mean ")
        if not sep:
            return None
        return tail.rstrip("?").strip().strip("'\"") or None

    def to_json(self, indent: int | None = None) -> str:
        """The JSON text of :meth:`to_dict`, ``indent`` as for :func:`json.dumps`."""
        return json.dumps(self.to_dict(), indent=indent)

    def to_dict(self) -> dict[str, object]:
        """One problem as a JSON object (docs/verdicts.md#input-errors), as plain data."""
        return {
            "file": self.file,
            "line": self.line,
            "column": self.column,
            "field": self.field,
            "message": self.message,
            "allowed": self.allowed or None,
            "suggestion": self.suggestion,
        }

    def one_line(self) -> str:
        """Return the single line shown to the user."""
        return _one_line(self.file, self.line, self.column, self.field, self.message, self.allowed)


def _one_line(
    file: str,
    line: int | None,
    column: int | None,
    field: str,
    message: str,
    allowed: str,
    kind: str = "",
) -> str:
    """``FILE:LINE:COL: [kind: ]field.path: message (allowed)``, on one line."""
    where = file
    if line is not None:
        where += f":{line}:{column if column is not None else 1}"
    text = f"{where}: "
    if kind:
        text += f"{kind}: "
    if field:
        text += f"{field}: "
    text += message
    if allowed:
        text += f" ({allowed})"
    # One line, always: a message built from user data must not break the contract.
    return " ".join(text.split())


@dataclass(frozen=True, slots=True)
class InputWarning:
    """A valid input that is probably not what was meant (docs/input.md#plausibility).

    The fields and the one-line form are those of :class:`InputError`, so that ``--strict``
    reports a warning as the input error :meth:`as_error` makes of it, on the same line.

    Parameters
    ----------
    file, line, column, field
        Where, as for :class:`InputError`.
    message
        What looks wrong, with the "did you mean" of ``suggestion`` when there is one.
    allowed
        The plausible range, shown in parentheses.
    suggestion
        The likely intended value (``0.03812 m``), or None.
    """

    file: str
    line: int | None
    column: int | None
    field: str
    message: str
    allowed: str = ""
    suggestion: str | None = None

    def one_line(self, kind: str = "") -> str:
        """The single line shown to the user; ``kind`` (``warning``) follows the position."""
        return _one_line(
            self.file, self.line, self.column, self.field, self.message, self.allowed, kind
        )

    def __str__(self) -> str:
        return self.one_line()

    def as_error(self) -> InputError:
        """The same problem as an input error (``--strict``), with the same one line."""
        return InputError(
            self.file,
            self.line,
            self.column,
            self.field,
            self.message,
            self.allowed,
            suggestion=self.suggestion,
        )

    def to_json(self, indent: int | None = None) -> str:
        """As :meth:`InputError.to_json`."""
        return self.as_error().to_json(indent)

    def to_dict(self) -> dict[str, object]:
        """As :meth:`InputError.to_dict`."""
        return self.as_error().to_dict()


def warnings_error(warnings: tuple[InputWarning, ...]) -> InputError:
    """One input error holding every warning as a problem, in order (``--strict``)."""
    if not warnings:
        raise ValueError("no warnings to report as an error")
    first = warnings[0].as_error()
    first.others = tuple(w.as_error() for w in warnings[1:])
    return first


class SolverFailure(OmnicertError):
    """A numerical solve that did not reach a usable optimum (status, warning or exception)."""


class NonFiniteValue(OmnicertError, ValueError):
    """A NaN or infinite float where an exact rational was to be made of it (a solver's lie).

    Raised by the float-to-rational roundings of :mod:`omnicert.numeric.exact`; the pipeline records
    it as the failure of the analysis that met it, keeping the other analyses' results.
    """
