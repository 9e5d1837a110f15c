"""Exception types of omnicert (standard library only).

Every failure that reaches a user is one of these, so that the CLI can map it to an exit code
and a one-line message without a traceback (docs/verdicts.md#exit-codes).
"""

from __future__ import annotations

__all__ = ["InputError", "OmnicertError", "SolverFailure", "exception_summary"]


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
        What is allowed instead, shown in parentheses; empty when the message says it already.
    """

    def __init__(
        self,
        file: str,
        line: int | None,
        column: int | None,
        field: str,
        message: str,
        allowed: str = "",
    ) -> None:
        self.file = file
        self.line = line
        self.column = column
        self.field = field
        self.message = message
        self.allowed = allowed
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
        _, sep, tail = self.message.partition("did you mean ")
        if not sep:
            return None
        return tail.rstrip("?").strip().strip("'\"") or None

    def to_json(self) -> dict[str, object]:
        """One problem as a JSON object (docs/verdicts.md#input-errors)."""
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
        where = self.file
        if self.line is not None:
            where += f":{self.line}:{self.column if self.column is not None else 1}"
        text = f"{where}: "
        if self.field:
            text += f"{self.field}: "
        text += self.message
        if self.allowed:
            text += f" ({self.allowed})"
        # One line, always: a message built from user data must not break the contract.
        return " ".join(text.split())


class SolverFailure(OmnicertError):
    """A numerical solve that did not reach a usable optimum (status, warning or exception)."""


class NonFiniteValue(OmnicertError, ValueError):
    """A NaN or infinite float where an exact rational was to be made of it (a solver's lie).

    Raised by the float-to-rational roundings of :mod:`omnicert.exact`; the pipeline records
    it as the failure of the analysis that met it, keeping the other analyses' results.
    """
