"""Numbers as text: table cells and markdown tables (JSON: :func:`compare.outputs.write_json`)."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["fmt", "markdown_table"]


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


