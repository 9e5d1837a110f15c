"""The files of a sweep folder: columns, rows, the JSON-lines journal, Parquet and CSV."""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from omnicert.errors import InputError
from omnicert.numeric.numbers import exact_text
from omnicert.sweeps.evaluate import analysis_columns
from omnicert.sweeps.plan import SweepPlan

#: Files of a sweep folder.
FILES: Mapping[str, str] = {
    "journal": "rows.jsonl",
    "parquet": "rows.parquet",
    "csv": "rows.csv",
    "meta": "sweep.json",
    "report": "report.html",
    "lock": ".sweep.lock",
}
#: Version of sweep.json and of the row columns.
SWEEP_SCHEMA_VERSION = 1
#: Columns that measure time, left out when two runs' tables are compared.
TIMING_COLUMNS = ("seconds", "cpu_seconds", "lmi_seconds", "solver_seconds")

# -------------------------------------------------------------------------------------------
# Rows, journal and tables
# -------------------------------------------------------------------------------------------

#: Result columns after the coordinates: (name, type) with type float, int, bool or str.
RESULT_COLUMNS: tuple[tuple[str, str], ...] = (
    ("verdict", "str"),
    ("exit_code", "int"),
    ("reason", "str"),
    ("failure", "str"),
    ("certified_decay_rate", "float"),
    ("speed_margin", "float"),
    ("rate_ratio", "float"),
    ("max_speed_norm", "float"),
    ("max_planar_speed", "float"),
    ("paper_eq23_bound", "float"),
    ("paper_eq23_holds", "bool"),
    ("paper_gamma1", "float"),
    ("paper_gamma2", "float"),
    ("paper_gamma2_half_restored", "float"),
    ("paper_gamma3", "float"),
    ("paper_epsilon_lo", "float"),
    ("paper_epsilon_hi", "float"),
    ("paper_eq23_speed_margin", "float"),
    ("paper_gamma3_speed_margin", "float"),
    ("paper_speed_margin", "float"),
    ("corrected_eq23_bound", "float"),
    ("corrected_eq23_holds", "bool"),
    ("pointwise_speed_bound", "float"),
    ("pointwise_holds", "bool"),
    ("solves", "int"),
    *analysis_columns(),
    ("seconds", "float"),
    ("cpu_seconds", "float"),
    ("lmi_seconds", "float"),
    ("solver_seconds", "float"),
)


def columns_of(plan: SweepPlan) -> list[tuple[str, str]]:
    """All columns of a sweep's table, in order: point, the coordinates, the results."""
    cols: list[tuple[str, str]] = [("point", "int")]
    for a in plan.axes:
        cols += [(a.path, "float"), (f"{a.path}_exact", "str")]
    return cols + list(RESULT_COLUMNS)


def _plain(value: Any, kind: str) -> Any:
    if value is None:
        return None
    if kind == "float":
        f = float(value)
        return f if math.isfinite(f) else None
    if kind == "int":
        return int(value)
    if kind == "bool":
        if isinstance(value, float) and math.isnan(value):
            return None
        return bool(value)
    return str(value)


def _base_row(plan: SweepPlan, index: int) -> dict[str, Any]:
    row: dict[str, Any] = {"point": index}
    for a, v in zip(plan.axes, plan.coordinates(index), strict=True):
        row[a.path] = float(v)
        row[f"{a.path}_exact"] = exact_text(v)
    for name, values in plan.closed_forms.items():
        row[name] = values[index]
    return row


def _complete_row(plan: SweepPlan, result: Mapping[str, Any]) -> dict[str, Any]:
    row = _base_row(plan, int(result["point"]))
    row.update({k: v for k, v in result.items() if k != "point"})
    return {name: _plain(row.get(name), kind) for name, kind in columns_of(plan)}


def _read_journal(plan: SweepPlan, path: Path) -> dict[int, dict[str, Any]]:
    """Rows of the journal by point (the first row of a point wins).

    Rows are written whole, each ending with a newline, so only an interrupted write can leave
    a tail without one: that tail is dropped and cut off the file.  A complete line that is
    not a row of this sweep is an error (the folder holds something else).
    """
    rows: dict[int, dict[str, Any]] = {}
    if not path.exists():
        return rows
    raw = path.read_bytes()
    complete = raw[: raw.rfind(b"\n") + 1]
    for lineno, line in enumerate(complete.split(b"\n")[:-1], start=1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except ValueError:
            row = None
        if not isinstance(row, dict) or not isinstance(row.get("point"), int):
            raise InputError(
                str(path),
                lineno,
                1,
                "",
                "is not a JSON row of this sweep",
                "one JSON object per line",
            )
        i = row["point"]
        if not 0 <= i < plan.size:
            raise InputError(
                str(path), lineno, 1, "point", f"{i} is outside the grid", f"0 to {plan.size - 1}"
            )
        for a, v in zip(plan.axes, plan.coordinates(i), strict=True):
            if row.get(f"{a.path}_exact") != exact_text(v):
                raise InputError(
                    str(path),
                    lineno,
                    1,
                    a.path,
                    f"point {i} has {row.get(f'{a.path}_exact')!r} "
                    f"but the grid has {exact_text(v)!r}",
                    "the journal of this sweep",
                )
        rows.setdefault(i, row)
    if len(complete) < len(raw):
        with path.open("r+b") as fh:
            fh.truncate(len(complete))
    return rows


def _arrow_table(
    plan: SweepPlan, rows: Iterable[Mapping[str, Any]], meta: Mapping[str, Any]
) -> Any:
    import pyarrow as pa

    types = {"float": pa.float64(), "int": pa.int64(), "bool": pa.bool_(), "str": pa.string()}
    cols = columns_of(plan)
    ordered = sorted(rows, key=lambda r: int(r["point"]))
    arrays = [pa.array([r.get(n) for r in ordered], type=types[k]) for n, k in cols]
    schema = pa.schema([pa.field(n, types[k]) for n, k in cols]).with_metadata(
        {"omnicert.sweeps": json.dumps(meta, sort_keys=True)}
    )
    return pa.Table.from_arrays(arrays, schema=schema)


def _csv_text(plan: SweepPlan, rows: Iterable[Mapping[str, Any]]) -> str:
    cols = columns_of(plan)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([n for n, _ in cols])
    for r in sorted(rows, key=lambda r: int(r["point"])):
        out = []
        for n, k in cols:
            v = r.get(n)
            out.append(
                ""
                if v is None
                else ("true" if v else "false")
                if k == "bool"
                else repr(v)
                if k == "float"
                else str(v)
            )
        w.writerow(out)
    return buf.getvalue()


def _write_parquet(tmp: Path, table: Any) -> None:
    import pyarrow.parquet as pq

    pq.write_table(table, tmp)


def read_table(folder: str | Path) -> Any:
    """The consolidated table of a sweep folder (a pyarrow Table, sorted by point)."""
    import pyarrow.parquet as pq

    return pq.read_table(Path(folder) / FILES["parquet"])
