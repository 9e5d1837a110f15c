"""Design-space sweeps: a cartesian grid of gains.yaml variants, checked point by point.

A sweep takes one gains.yaml and a few axes ``--vary PATH=VALUES``, builds every point of the
cartesian grid by editing the file's plain data (:func:`omnicert.input.load.read_document`), and
validates each point with :func:`omnicert.input.load.spec_from_data` *before any work starts*, so
every point gets exactly ``omnicert check``'s validation and an invalid one stops the sweep with
its coordinates (exit 2).  Values are exact: a linear axis ``lo:hi:n`` has the rationals
lo + i(hi − lo)/(n − 1), a log axis short decimals, a list the decimals as written; the spec of a
point is the spec ``check`` builds from the same data, number for number.

Two metrics, both through the one pipeline that ``omnicert check`` uses
(:func:`omnicert.pipeline.check`, docs/verdicts.md#one-answer-per-input):

``verdict`` (default; a CI-style gate: is every point certified at its declared requirement?)
    The verdict plan: the Floquet check first (a refutation ends the point), then the sound
    analyses from the cheapest until one certifies (one LMI solve at the required rate, proved
    exactly, is usually enough), the simulation only while nothing certifies.  A point's
    verdict and exit code are ``check``'s; only the work differs.
``full``
    The full plan: every number ``check`` reports (certified rate, local rate, speed margins),
    identical to ``check``'s.

The paper's closed forms of the whole grid are computed at once by the same functions as
``check``'s (:func:`omnicert.analyses.closed_form.paper_columns`), as map overlays.

Outputs in the folder (:data:`FILES`): rows journalled as JSON lines while running (appended and
flushed per batch, so an interrupt loses nothing that finished), consolidated into Parquet and
CSV sorted by point at the end or on resume; ``sweep.json`` with the inputs, versions and
summary; ``report.html`` with maps.  ``--resume`` recomputes nothing the journal holds.  The
table does not depend on the number of workers or the backend: every point is computed alone
from its own data, and rows are sorted by point index (the grid's lexicographic order of the
axes' ascending values); only the timing columns (:data:`TIMING_COLUMNS`) differ between runs.

Work is spread over local processes (``--jobs N``: processes forked from the sweep's own after it
has imported the analyses, so they start warm, :func:`~omnicert.sweeps.executors.local_executor`;
joblib's loky where fork is unavailable, and loky reuses its workers across batches, so each
worker pays its imports once) or over a Dask cluster (``dask.distributed``, the optional extra
``omnicert[cluster]``).

Modules: :mod:`~omnicert.sweeps.axes` (``--vary`` axes), :mod:`~omnicert.sweeps.plan` (the
validated grid and its closed forms), :mod:`~omnicert.sweeps.evaluate` (one point),
:mod:`~omnicert.sweeps.executors` (joblib, Dask), :mod:`~omnicert.sweeps.table` (columns,
journal, Parquet and CSV) and :mod:`~omnicert.sweeps.run` (running into a folder).
"""

from __future__ import annotations

from omnicert.numeric.numbers import exact_text
from omnicert.sweeps.axes import Axis, parse_vary
from omnicert.sweeps.evaluate import evaluate_spec
from omnicert.sweeps.executors import (
    DaskExecutor,
    Executor,
    ForkExecutor,
    JoblibExecutor,
    dask_executor,
    local_executor,
)
from omnicert.sweeps.plan import (
    METRICS,
    ClosedFormInputs,
    SweepPlan,
    closed_form_columns,
    closed_form_inputs,
    plan_sweep,
    point_spec,
)
from omnicert.sweeps.run import (
    SweepInterrupted,
    SweepOutcome,
    interrupt_on_sigterm,
    progress_display,
    run_sweep,
    sweep_exit_code,
)
from omnicert.sweeps.table import FILES, TIMING_COLUMNS, read_table

__all__ = [
    "FILES",
    "METRICS",
    "TIMING_COLUMNS",
    "Axis",
    "ClosedFormInputs",
    "DaskExecutor",
    "Executor",
    "ForkExecutor",
    "JoblibExecutor",
    "SweepInterrupted",
    "SweepOutcome",
    "SweepPlan",
    "closed_form_columns",
    "closed_form_inputs",
    "dask_executor",
    "evaluate_spec",
    "exact_text",
    "interrupt_on_sigterm",
    "local_executor",
    "parse_vary",
    "plan_sweep",
    "point_spec",
    "progress_display",
    "read_table",
    "run_sweep",
    "sweep_exit_code",
]
