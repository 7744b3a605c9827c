"""Accuracy suite: are fracapprox's error estimates bounds? (issue 11)

Over ``N_CASES`` = 200 random stable fractional systems (``tests/accuracy_cases.py``: lightly
damped pairs of damping 1e-4 .. 1e-2, q = 1/8 systems with two close pairs of damping ~1e-3,
poles near the branch cut, near-double pairs 1e-6 .. 1e-3 apart, relative degree 0.3 .. 3),
each at a random time scale ``k`` in 1e-6 .. 1e6 (fracapprox inverts ``T(s/k)`` at ``t/k``),
5 times each: the true error against mpmath Talbot at two degrees (40 digits; points where the
degrees disagree by more than 1e-17 are discarded) and the ratio estimate / true error. Plus
the integer-order path (python-control) on 40 random lightly damped sixth-order systems at 25
random non-uniform times each, against residues in mpmath at 40 digits.

Prints the table of ``docs/accuracy.md`` and writes ``results/bench_accuracy.csv``.
Run: ``python benchmarks/bench_accuracy.py [--quick]`` (``--quick``: 40 cases).
"""

from __future__ import annotations

import os
import pathlib
import sys
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[0] / "tests"))
from _results import write_csv  # noqa: E402 (benchmarks/_results.py)
from accuracy_cases import KINDS, cases, fracapprox_step, integer_case, reference  # noqa: E402

import fracapprox as fa  # noqa: E402

QUICK = "--quick" in sys.argv or os.environ.get("FRACAPPROX_BENCH_QUICK") == "1"
N_CASES = 40 if QUICK else 200
N_INTEGER = 10 if QUICK else 40


def _integer_rows(rng):
    rows = []
    for i in range(N_INTEGER):
        T, t, y_ref = integer_case(rng)
        r = fa.step(T, t)
        err = np.abs(r.outputs - y_ref)
        for tt, e, est in zip(t, err, r.error_estimate):
            rows.append({"kind": "integer", "case": i, "k": 1.0, "t": tt, "error": e,
                         "estimate": est})
    return rows


def main() -> None:
    t0 = time.perf_counter()
    rows = []
    discarded = 0
    for i, c in enumerate(cases(N_CASES, seed=11)):
        y_ref, ok = reference(c)
        y, est = fracapprox_step(c)
        discarded += int((~ok).sum())
        for tt, yy, yr, e, good in zip(c.t, y, y_ref, est, ok):
            if good:
                rows.append({"kind": c.kind, "case": i, "k": c.k, "t": tt,
                             "error": abs(yy - yr), "estimate": e})
    rows += _integer_rows(np.random.default_rng(5))
    write_csv("bench_accuracy.csv", rows)
    print(f"{N_CASES} fractional systems ({discarded} points discarded: Talbot degrees "
          f"disagree), {N_INTEGER} integer-order systems; {time.perf_counter() - t0:.0f} s\n")
    print("| kind | points | worst error | min estimate/error |"
          " median estimate/error | points under-reported |")
    print("|---|---|---|---|---|---|")
    for kind in (*KINDS, "integer", "all"):
        sel = [r for r in rows if kind == "all" or r["kind"] == kind]
        if not sel:
            continue
        err = np.array([r["error"] for r in sel])
        est = np.array([r["estimate"] for r in sel])
        ratio = est / np.maximum(err, 1e-300)
        under = int(np.sum(est < err))
        print(f"| {kind} | {len(sel)} | {err.max():.2e} | {ratio.min():.3g} | "
              f"{np.median(ratio):.3g} | {under} |")
    allr = np.array([r["estimate"] / max(r["error"], 1e-300) for r in rows])
    print(f"\nworst error {max(r['error'] for r in rows):.3e}; worst estimate / true error "
          f"{allr.min():.3g} (>= 1: never under-reported); deciles of estimate / error: "
          + ", ".join(f"{q:.3g}" for q in np.quantile(allr, np.linspace(0.1, 0.9, 9))))


if __name__ == "__main__":
    main()
