"""Numbers as text: markdown tables and strict JSON (NaN and infinities become null)."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["fmt", "jsonable", "markdown_table"]


def jsonable(obj):
    """Scalars and nested containers with NaN and infinities turned into None (strict JSON)."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items() if not isinstance(v, np.ndarray)}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    return obj


def fmt(v) -> str:
    """A table cell: 3 significant digits (scientific outside [1e-3, 1e4)), "–" for None and non-finite."""
    if v is None:
        return "–"
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        if not math.isfinite(v):
            return "–"
        a = abs(v)
        return f"{v:.3g}" if a == 0 or 1e-3 <= a < 1e4 else f"{v:.2e}"
    return str(v)


def markdown_table(rows: list[dict], columns: list[str], headers: list[str] | None = None) -> str:
    """A markdown table of ``rows`` (dicts) restricted to ``columns``."""
    headers = headers or columns
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(columns)]
    for r in rows:
        lines.append("| " + " | ".join(fmt(r.get(c)) for c in columns) + " |")
    return "\n".join(lines) + "\n"


