"""Margins of the paper's loops with and without the canceller (README table, issue 2).

For each loop ``L = C2 * P`` with ``(C1, P) = fracapprox.partial_cancel(G, v)``
(``v = 1``: no canceller, ``P = G``) this prints the gain and phase margins of
:func:`fracapprox.margins` (exact frequency response, smallest-in-magnitude
margins as python-control reports them), the number of crossings, and the
closed-loop verdict of :func:`fracapprox.stability`. Rows marked "retuned" are
the plain PD loop ``k C2 G`` with ``k`` chosen so that its low-frequency gain
crossover equals that of the canceller loop they follow: a comparison at equal
bandwidth, not only at equal C2.

Writes ``benchmarks/results/margins_table.csv`` and prints a Markdown table.
Run: ``python benchmarks/margins_table.py``.
"""

from __future__ import annotations

import csv
import math
import pathlib

import fracapprox as fa

OUT = pathlib.Path(__file__).resolve().parent / "results" / "margins_table.csv"

CASES = [
    # (example, v, (kp, kd), add a retuned v = 1 row after it)
    (1, 1, (0.1, 0.5), False),
    (1, 15, (0.1, 0.5), True),
    (1, 20, (0.1, 0.5), True),
    (1, 25, (0.1, 0.5), True),
    (1, 1, (0.05, 0.05), False),
    (1, 2, (0.05, 0.05), True),
    (2, 1, (5.0, 2.0), False),
    (2, 4, (5.0, 2.0), True),
    (2, 5, (5.0, 2.0), True),
    (2, 6, (5.0, 2.0), True),
    (2, (3, 2, 4), (5.0, 2.0), False),
]


def _row(example, v, c2_text, L) -> dict:
    m = fa.margins(L)
    st = fa.stability(fa.feedback(L))
    return {"example": example, "v": str(v), "C2": c2_text, "gm_db": m.gm_db,
            "pm_deg": m.pm_deg, "w_pc": m.w_pc, "w_gc": m.w_gc,
            "n_crossings": len(m.crossings), "closed_loop_stable": bool(st.stable)}


def rows() -> list[dict]:
    out = []
    for example, v, (kp, kd), retune in CASES:
        G = fa.plants.example1() if example == 1 else fa.plants.example2()
        C2 = fa.pid(kp, kd=kd)
        _, P = fa.partial_cancel(G, v)
        r = _row(example, v, f"{kp:g} + {kd:g}s", C2 * P)
        out.append(r)
        if retune:
            # plain PD with the gain scaled so that |k C2 G(j w_gc)| = 1 at the
            # canceller loop's gain crossover w_gc (same bandwidth, no canceller)
            k = 1.0 / abs(complex((C2 * G)(1j * r["w_gc"])))
            out.append(_row(example, f"1 (retuned to v={v})",
                            f"{k:.4g} ({kp:g} + {kd:g}s)", k * (C2 * G)))
    return out


def _fmt(x: float, digits: int) -> str:
    if math.isinf(x):
        return "inf"
    if math.isnan(x):
        return "-"
    return f"{x:.{digits}f}"


def markdown(table: list[dict]) -> str:
    lines = ["| Example | v | C2 | GM (dB) | PM (deg) | w_pc (rad/s) | w_gc (rad/s) "
             "| crossings | closed loop |",
             "|---|---|---|---:|---:|---:|---:|---:|---|"]
    for r in table:
        lines.append(
            f"| {r['example']} | {r['v']} | {r['C2']} | {_fmt(r['gm_db'], 2)} "
            f"| {_fmt(r['pm_deg'], 1)} | {_fmt(r['w_pc'], 3)} | {_fmt(r['w_gc'], 4)} "
            f"| {r['n_crossings']} | {'stable' if r['closed_loop_stable'] else 'unstable'} |")
    return "\n".join(lines)


def main() -> None:
    table = rows()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    with OUT.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(table[0]))
        writer.writeheader()
        writer.writerows(table)
    print(markdown(table))
    print(f"\nwrote {OUT}")


if __name__ == "__main__":
    main()
