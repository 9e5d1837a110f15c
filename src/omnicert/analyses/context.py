"""What an analysis is given besides the spec: the plan, and facts shared within one check.

Every analysis is a function ``analyse(spec, ctx) -> AnalysisResult``.  Two things make its
answer a function of the input file alone (docs/verdicts.md#one-answer-per-input):

- **The plan** says how much work the caller wants, never what the answer is.
  :attr:`Plan.FULL` computes every number ``omnicert check`` reports; :attr:`Plan.VERDICT`
  (``sweep --metric verdict``) may skip work that cannot change the analysis' *status*
  (speed-margin searches, frozen-time poles, report data), and the pipeline may skip analyses
  whose outcome cannot change the verdict.  A status never depends on the plan.
- **Shared facts** (:class:`Context`) are quantities several analyses need, computed on first
  use from the spec alone and then remembered for the rest of the check: today the true
  linearised decay rate (Floquet or eigenvalue rate), which sets the simulation's horizon and
  triggers the periodic Lyapunov search.  An analysis asks for it whether or not the
  ``linearised`` analysis was requested, so ``--analyses lmi`` and the full check give the
  same ``lmi`` record.

Budgets are counted in work (solves, intervals, evaluations), never in seconds.
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

__all__ = ["Context", "Plan"]


class Plan(enum.StrEnum):
    """How much of each analysis to compute (the module docstring)."""

    FULL = "full"
    VERDICT = "verdict"


_UNSET = object()


@dataclass(slots=True, eq=False)
class Context:
    """The plan and the lazily computed facts of one check.

    Attributes
    ----------
    plan
        :class:`Plan` of the caller.
    linearised_provider
        Computes the spec's true linearised rate (an object with ``decay_rate`` [1/s] and
        ``error_estimate`` [1/s] attributes); called at most once, by the first analysis that
        asks (:meth:`linearised_rate`).  None: the fact is not available (unit tests of one
        analysis).
    options
        Extra keyword options for analyses that accept them (report curves), read-only.
    """

    plan: Plan = Plan.FULL
    linearised_provider: Callable[[], Any] | None = None
    options: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    #: Analyses whose quick test (``AnalysisEntry.quick``) the verdict plan tried, and failed.
    quick_failed: set[str] = field(default_factory=set)
    _linearised: Any = field(default=_UNSET, repr=False)

    def linearised_rate(self) -> Any:
        """The true linearised rate record, or the exception that computing it raised.

        Returns None when no provider is set.  The value is computed once per check, so every
        analysis that reads it sees the same number.
        """
        if self._linearised is _UNSET:
            if self.linearised_provider is None:
                self._linearised = None
            else:
                try:
                    self._linearised = self.linearised_provider()
                except Exception as exc:  # reported by the analysis that needs the number
                    self._linearised = exc
        return self._linearised

    def linearised_decay_rate(self) -> float | None:
        """The true linearised decay rate α [1/s], or None when it is not known."""
        lr = self.linearised_rate()
        if lr is None or isinstance(lr, Exception):
            return None
        rate = getattr(lr, "decay_rate", None)
        return float(rate) if rate is not None else None
