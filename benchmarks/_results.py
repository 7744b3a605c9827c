"""Shared output helper of the benchmark scripts (not a benchmark: ``run_all.py`` skips
``_*.py``)."""

from __future__ import annotations

import csv
import pathlib

RESULTS = pathlib.Path(__file__).resolve().parent / "results"


def write_csv(name: str, rows: list[dict]) -> pathlib.Path:
    """Write ``rows`` (dicts with the same keys, in order) to ``results/<name>``."""
    out = RESULTS / name
    out.parent.mkdir(exist_ok=True)
    with out.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return out
