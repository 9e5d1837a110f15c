"""The analysis registry: every analysis omnicert runs, declared once.

The pipeline, the JSON output, the ``--analyses`` option, the report and the sweep iterate
over :data:`REGISTRY` instead of branching on names.  To add an analysis: write one module with
``analyse(spec, ctx) -> AnalysisResult`` (:mod:`omnicert.analyses.context`) and add one
:class:`AnalysisEntry` here (docs/api.md#adding-an-analysis).

Entries are listed in the order the full plan runs them.  The module is imported only when
the analysis runs, which keeps the solver and scipy's integrators off the start-up path of
``--analyses closed_form``; an entry names its record class (:mod:`omnicert.analyses.records`)
the same way, imported on first use, so that reading the registry imports no numpy
(``--help``, and the CLI sets the BLAS threads before numpy starts).  The record's fields
declare its JSON keys and sweep columns.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from omnicert.analyses.records import Record

__all__ = [
    "GROUPS",
    "REGISTRY",
    "AnalysisEntry",
    "entry",
    "record_value",
    "resolve_names",
    "sweep_column",
]


@dataclass(frozen=True, slots=True)
class AnalysisEntry:
    """One analysis.

    Attributes
    ----------
    name
        Its JSON key under ``analyses`` (and an accepted ``--analyses`` name).
    group
        The ``--analyses`` group that selects it with its siblings (``closed_form`` selects
        both closed forms).
    module, function
        Where its ``analyse(spec, ctx)`` lives (imported lazily).
    sound
        Whether it may certify (docs/verdicts.md#analyses).
    label
        Its name in the terminal table and the reports.
    record
        Where its record class lives, ``module:Class`` (imported on first use,
        :attr:`record_class`): its fields are the JSON keys (:attr:`keys`) and the sweep
        columns (:attr:`sweep_columns`).
    may_refute
        Whether its result can refute the case (the verdict plan runs it while nothing
        certifies).
    quick
        A cheap sufficient test in the same module, ``quick(spec, ctx) -> AnalysisResult |
        None``: the verdict plan tries it before the cheaper analyses and the full analysis
        after them.  It certifies only what the full analysis would (docs/verdicts.md).
    """

    name: str
    group: str
    module: str
    function: str
    sound: bool
    label: str
    record: str
    may_refute: bool = False
    quick: str | None = None

    def load(self, function: str | None = None) -> Callable[..., Any]:
        """The analysis function, or another function of its module (imports the module)."""
        module = importlib.import_module(self.module)
        return getattr(module, function or self.function)  # type: ignore[no-any-return]

    @property
    def record_class(self) -> type[Record]:
        """The class of its record (imports its module)."""
        module, _, name = self.record.partition(":")
        found: type[Record] = getattr(importlib.import_module(module), name)
        return found

    @property
    def keys(self) -> tuple[str, ...]:
        """The contract keys of its JSON record (docs/verdicts.md#json), null when skipped."""
        return self.record_class.contract_keys()

    @property
    def sweep_columns(self) -> tuple[tuple[str, str], ...]:
        """Record keys copied into sweep rows as ``<name>_<key>``, with their column type.

        ``float``, ``int``, ``bool``, ``str``; ``max``: the largest entry of a list, a float.
        A dotted key names a value inside a nested object (``a.b``: ``record["a"]["b"]``), and
        its column is ``<name>_b`` (:func:`sweep_column`; the value is
        :meth:`~omnicert.analyses.records.Record.column`).
        """
        return self.record_class.sweep_columns()


_RECORDS = "omnicert.analyses.records"

REGISTRY: tuple[AnalysisEntry, ...] = (
    AnalysisEntry(
        name="closed_form_paper",
        group="closed_form",
        module="omnicert.analyses.closed_form",
        function="analyse_paper",
        sound=False,
        label="Paper (23)/(28), as printed",
        record=f"{_RECORDS}:ClosedFormPaperRecord",
    ),
    AnalysisEntry(
        name="closed_form_corrected",
        group="closed_form",
        module="omnicert.analyses.closed_form",
        function="analyse_corrected",
        sound=True,
        label="Corrected V2 / (23)",
        record=f"{_RECORDS}:ClosedFormCorrectedRecord",
    ),
    AnalysisEntry(
        name="linearised",
        group="linearised",
        module="omnicert.analyses.linearised",
        function="analyse",
        sound=False,
        label="Linearised (Floquet)",
        record=f"{_RECORDS}:LinearisedRecord",
        may_refute=True,
    ),
    AnalysisEntry(
        name="lmi",
        group="lmi",
        module="omnicert.analyses.lyapunov",
        function="analyse",
        quick="quick_test",
        sound=True,
        label="LMI (common / periodic P)",
        record=f"{_RECORDS}:LmiRecord",
    ),
    AnalysisEntry(
        name="robust",
        group="robust",
        module="omnicert.analyses.robust",
        function="analyse",
        sound=True,
        label="Robust (plant: box)",
        record="omnicert.analyses.robust:RobustRecord",
        may_refute=True,
    ),
    AnalysisEntry(
        name="simulation",
        group="simulation",
        module="omnicert.analyses.simulation",
        function="analyse",
        sound=False,
        label="Simulation (model 4)",
        record=f"{_RECORDS}:SimulationRecord",
        may_refute=True,
    ),
)

#: ``--analyses`` groups, in run order.
GROUPS: tuple[str, ...] = tuple(dict.fromkeys(e.group for e in REGISTRY))


def sweep_column(name: str, key: str) -> str:
    """The sweep column of the record key ``key`` of analysis ``name``: ``<name>_<last part>``."""
    return f"{name}_{key.rsplit('.', 1)[-1]}"


def record_value(record: Mapping[str, Any], key: str) -> Any:
    """The value at a (dotted) record key; None where a part is missing or not an object."""
    value: Any = record
    for part in key.split("."):
        value = value.get(part) if isinstance(value, Mapping) else None
    return value


def entry(name: str) -> AnalysisEntry:
    """The entry with JSON key ``name``."""
    for e in REGISTRY:
        if e.name == name:
            return e
    raise KeyError(name)


def resolve_names(names: str | Sequence[str]) -> frozenset[str]:
    """The analyses (JSON keys) that group or analysis names select (comma-separated or a list).

    Raises
    ------
    ValueError
        For a name that is neither a group nor an analysis, with the allowed names.
    """
    items = [n for part in ([names] if isinstance(names, str) else names) for n in part.split(",")]
    out: set[str] = set()
    for raw in items:
        n = raw.strip()
        chosen = {e.name for e in REGISTRY if n in (e.name, e.group)}
        if not chosen:
            allowed = ", ".join(dict.fromkeys([*GROUPS, *(e.name for e in REGISTRY)]))
            raise ValueError(f"unknown analysis {n!r} (allowed: {allowed})")
        out |= chosen
    return frozenset(out)
