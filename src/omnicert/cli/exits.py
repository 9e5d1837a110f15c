"""Exit codes of ``omnicert`` (docs/verdicts.md#exit-codes), and the one of several files."""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["EXIT_INPUT", "EXIT_INTERNAL", "exit_summary", "worst_exit_code"]

EXIT_INPUT = 2
EXIT_INTERNAL = 4

#: Severity of exit codes when several files are checked: the worst one is the exit code.
_SEVERITY = {4: 4, 2: 3, 1: 2, 3: 1, 0: 0}
#: What each exit code of ``omnicert check`` means, in words.
_MEANINGS = {0: "certified", 1: "refuted", 2: "input error", 3: "not certified", 4: "internal"}


def worst_exit_code(codes: Sequence[int]) -> int:
    """The exit code of several files: the worst of theirs, in the order 4, 2, 1, 3, 0.

    An unknown code is worse than any; no files is 0.
    """
    return max(codes, key=lambda c: _SEVERITY.get(c, 5)) if codes else 0


def exit_summary(codes: Sequence[int]) -> str:
    """The last line of a check of several files: how many ended with each code, and the exit."""
    counts: dict[int, int] = {}
    for c in codes:
        counts[c] = counts.get(c, 0) + 1
    summary = ", ".join(f"{n} {_MEANINGS[c]}" for c, n in sorted(counts.items()))
    return f"{len(codes)} files: {summary}; exit {worst_exit_code(codes)}"
