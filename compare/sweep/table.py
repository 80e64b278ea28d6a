"""The sweep's results table: one CSV row per task, columns in a fixed order, written atomically."""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

__all__ = ["FIXED", "columns", "read_table", "rows_of", "write_table"]

#: Leading columns of every table, then parameters (sorted), observables (sorted), error.
FIXED = ("id", "kind", "status", "replicate", "seed")


def rows_of(records: list[dict]) -> list[dict]:
    """Flatten task records (``result.json`` contents) into table rows, sorted by task id.

    An observable whose name is also a parameter's is renamed ``<name>_out``. Timings and
    tracebacks are left out, so a table depends only on the plan, not on how it was run.
    """
    rows = []
    for rec in sorted(records, key=lambda r: r["id"]):
        row = {k: rec.get(k) for k in FIXED}
        row.update(rec.get("params", {}))
        for k, v in rec.get("observables", {}).items():
            row[f"{k}_out" if k in rec.get("params", {}) or k in FIXED else k] = v
        row["error"] = rec.get("error", "")
        rows.append(row)
    return rows


def columns(rows: list[dict], records: list[dict]) -> list[str]:
    params = sorted({k for r in records for k in r.get("params", {})})
    rest = sorted({k for row in rows for k in row} - set(FIXED) - set(params) - {"error"})
    return [*FIXED, *params, *rest, "error"]


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)  # shortest round-trip form: reading back gives the same double
    return str(v)


def write_table(records: list[dict], path: str | os.PathLike) -> list[dict]:
    """Write the table of ``records`` to ``path`` (CSV) atomically; returns the rows."""
    rows = rows_of(records)
    cols = columns(rows, records)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for row in rows:
        w.writerow([_cell(row.get(c)) for c in cols])
    path = Path(path)
    tmp = path.with_name(f".{path.name}.partial")
    tmp.write_text(buf.getvalue())
    os.replace(tmp, path)
    return rows


def _parse(s: str):
    if s == "":
        return None
    if s in ("true", "false"):
        return s == "true"
    for conv in (int, float):
        try:
            return conv(s)
        except ValueError:
            pass
    return s


def read_table(path: str | os.PathLike) -> list[dict]:
    """Read a table written by :func:`write_table`; numbers and booleans come back typed."""
    with open(path, newline="") as f:
        return [{k: _parse(v) for k, v in row.items()} for row in csv.DictReader(f)]
