"""The analysis registry: every analysis omnicert runs, declared once.

The pipeline, the JSON output, the ``--analyses`` option, the report and the sweep iterate
over :data:`REGISTRY` instead of branching on names.  To add an analysis: write one module with
``analyse(spec, ctx) -> AnalysisResult`` (:mod:`omnicert.analyses.context`) and add one
:class:`AnalysisEntry` here (docs/api.md#adding-an-analysis).

Entries are listed in the order the full plan runs them.  The module is imported only when
the analysis runs, which keeps the solver and scipy's integrators off the start-up path of
``--analyses closed_form``.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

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
    keys
        The keys of its JSON record (docs/verdicts.md#json), null when it is skipped.
    sweep_columns
        Record keys copied into sweep rows as ``<name>_<key>``, with their column type
        (``float``, ``int``, ``bool``, ``str``; ``max``: the largest entry of a list, a float).
        A dotted key names a value inside a nested record (``a.b``: ``record["a"]["b"]``), and
        its column is ``<name>_b`` (:func:`sweep_column`, :func:`record_value`).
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
    keys: tuple[str, ...]
    sweep_columns: tuple[tuple[str, str], ...] = ()
    may_refute: bool = False
    quick: str | None = None

    def load(self, function: str | None = None) -> Callable[..., Any]:
        """The analysis function, or another function of its module (imports the module)."""
        module = importlib.import_module(self.module)
        return getattr(module, function or self.function)  # type: ignore[no-any-return]


REGISTRY: tuple[AnalysisEntry, ...] = (
    AnalysisEntry(
        name="closed_form_paper",
        group="closed_form",
        module="omnicert.analyses.closed_form",
        function="analyse_paper",
        sound=False,
        label="Paper (23)/(28), as printed",
        keys=(
            "eq23_bound",
            "eq23_holds",
            "gamma1",
            "gamma2",
            "gamma2_half_restored",
            "gamma3",
            "epsilon_interval",
            "eq23_speed_margin",
            "gamma3_speed_margin",
            "speed_margin",
        ),
    ),
    AnalysisEntry(
        name="closed_form_corrected",
        group="closed_form",
        module="omnicert.analyses.closed_form",
        function="analyse_corrected",
        sound=True,
        label="Corrected V2 / (23)",
        keys=(
            "eq23_bound",
            "pointwise_margin",
            "epsilon",
            "epsilon_interval",
            "decay_rate",
            "region_level",
            "initial_error_inside",
            "speed_margin",
            "speed_margin_capped",
            "verified",
        ),
        sweep_columns=(
            ("decay_rate", "float"),
            ("speed_margin", "float"),
            ("pointwise_margin", "float"),
        ),
    ),
    AnalysisEntry(
        name="linearised",
        group="linearised",
        module="omnicert.analyses.linearised",
        function="analyse",
        sound=False,
        label="Linearised (Floquet)",
        keys=("decay_rate", "method"),
        sweep_columns=(("decay_rate", "float"), ("method", "str"), ("error_estimate", "float")),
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
        keys=(
            "method",
            "local_decay_rate",
            "decay_rate",
            "speed_margin",
            "speed_margin_capped",
            "region_level",
            "initial_error_inside",
            "certified_peak_wheel_torque",
            "verified",
            "min_pivot",
            "certificate",
        ),
        sweep_columns=(
            ("method", "str"),
            ("decay_rate", "float"),
            ("proved_rate", "float"),
            ("local_decay_rate", "float"),
            ("speed_margin", "float"),
            ("speed_margin_capped", "bool"),
            ("region_level", "float"),
            ("e23_bound", "float"),
            ("solves", "int"),
        ),
    ),
    AnalysisEntry(
        name="robust",
        group="robust",
        module="omnicert.analyses.robust",
        function="analyse",
        sound=True,
        label="Robust (plant: box)",
        keys=("robust_stability", "ultimate_bound"),
        sweep_columns=(
            ("robust_stability.decay_rate", "float"),
            ("ultimate_bound.position_error_mm", "float"),
            ("ultimate_bound.heading_error_deg", "float"),
            ("cross_check.conservatism_ratio", "float"),
        ),
        may_refute=True,
    ),
    AnalysisEntry(
        name="simulation",
        group="simulation",
        module="omnicert.analyses.simulation",
        function="analyse",
        sound=False,
        label="Simulation (model 4)",
        keys=(
            "converged",
            "final_error",
            "peak_wheel_torque",
            "peak_wheel",
            "peak_time",
            "comparison",
        ),
        sweep_columns=(("final_error", "float"), ("peak_wheel_torque", "max")),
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
