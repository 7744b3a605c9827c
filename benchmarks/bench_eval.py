"""Benchmark: exact evaluation throughput and stability-test time (issue 2).

1. Throughput of ``C1(j omega)`` for the paper's canceller with v = 20
   (``canceller(8.2057..., 20)``, 20 fractional terms) on 1e5 log-spaced
   frequencies (1e-4 .. 1e6 rad/s): points per second, median of repeats.
   The Example 2 plant (coefficients to 1e15) and the loop C2 C1 G are timed
   the same way for comparison.
2. Time of ``fracapprox.stability(T)`` for every closed loop of the paper,
   ``T = feedback(C2 * P)`` with ``(C1, P) = partial_cancel(G, v)``:
   Example 1 with v in {15, 20, 25} and C2 = 0.1 + 0.5 s, v = 2 with
   0.05 + 0.05 s and v = 1 (no canceller) with both; Example 2 with v in
   {4, 5, 6} and v = (3, 2, 4), C2 = 5 + 2 s, and v = 1. Median of repeats;
   the verdict, method, degree in w and margin are recorded too.

Writes ``benchmarks/results/bench_eval.csv`` and prints a table. Timings are
for information only (never asserted). Run: ``python benchmarks/bench_eval.py``.
"""

from __future__ import annotations

import csv
import os
import pathlib
import platform
import statistics
import time

import numpy as np

import fracapprox as fa

OUT = pathlib.Path(__file__).resolve().parent / "results" / "bench_eval.csv"
N_FREQ = 100_000
EVAL_REPEATS = 7
STAB_REPEATS = 5

LOOPS = [
    # (example, v, (kp, kd))
    (1, 15, (0.1, 0.5)),
    (1, 20, (0.1, 0.5)),
    (1, 25, (0.1, 0.5)),
    (1, 1, (0.1, 0.5)),
    (1, 2, (0.05, 0.05)),
    (1, 1, (0.05, 0.05)),
    (2, 4, (5.0, 2.0)),
    (2, 5, (5.0, 2.0)),
    (2, 6, (5.0, 2.0)),
    (2, (3, 2, 4), (5.0, 2.0)),
    (2, 1, (5.0, 2.0)),
]


def _median_time(fn, repeats: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def machine() -> str:
    return (f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
            f"Python {platform.python_version()}, numpy {np.__version__}")


def bench_eval() -> list[dict]:
    w = np.logspace(-4, 6, N_FREQ)
    G1 = fa.plants.example1()
    C1, P = fa.partial_cancel(G1, 20)
    G2 = fa.plants.example2()
    systems = [
        ("C1 (Example 1, v=20)", C1),
        ("P = C1 G (Example 1, v=20)", P),
        ("L = C2 C1 G (Example 1, v=20)", fa.pid(0.1, kd=0.5) * P),
        ("G (Example 2)", G2),
        ("C1 (Example 2, v=(3,2,4))", fa.partial_cancel(G2, (3, 2, 4))[0]),
    ]
    rows = []
    for name, H in systems:
        t = _median_time(lambda H=H: H.frequency_response(w), EVAL_REPEATS)
        rows.append({"kind": "eval", "case": name, "n_terms": len(H.num) + len(H.den),
                     "n_points": N_FREQ, "seconds": t, "points_per_second": N_FREQ / t})
    return rows


def bench_stability() -> list[dict]:
    rows = []
    for example, v, (kp, kd) in LOOPS:
        G = fa.plants.example1() if example == 1 else fa.plants.example2()
        _, P = fa.partial_cancel(G, v)
        T = fa.feedback(fa.pid(kp, kd=kd) * P)
        res = fa.stability(T)
        t = _median_time(lambda T=T: fa.stability(T), STAB_REPEATS)
        rhp = res.unstable_poles
        rows.append({
            "kind": "stability", "case": f"Example {example}, v={v}, C2={kp:g}+{kd:g}s",
            "seconds": t, "stable": bool(res.stable), "method": res.method,
            "q": str(res.q), "degree": getattr(res, "degree", ""),
            "margin": float(res.margin),
            "rhp_poles": " ".join(f"{p:.4g}" for p in rhp[:6]),
        })
    return rows


def main() -> None:
    print(f"machine: {machine()}")
    rows = bench_eval() + bench_stability()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    fields = ["kind", "case", "n_terms", "n_points", "seconds", "points_per_second", "stable",
              "method", "q", "degree", "margin", "rhp_poles", "machine"]
    with OUT.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=fields)
        writer.writeheader()
        for r in rows:
            writer.writerow({**r, "machine": machine()})
    print(f"\n{'evaluation on 1e5 frequencies':40s} {'terms':>5s} {'ms':>9s} {'points/s':>12s}")
    for r in rows:
        if r["kind"] == "eval":
            print(f"{r['case']:40s} {r['n_terms']:5d} {1e3 * r['seconds']:9.2f} "
                  f"{r['points_per_second']:12.3e}")
    print(f"\n{'stability test':40s} {'ms':>9s} {'stable':>6s} {'method':>18s} {'q':>5s} "
          f"{'deg':>4s} {'margin':>7s}  rhp poles")
    for r in rows:
        if r["kind"] == "stability":
            print(f"{r['case']:40s} {1e3 * r['seconds']:9.2f} {str(r['stable']):>6s} "
                  f"{r['method']:>18s} {r['q']:>5s} {str(r['degree']):>4s} {r['margin']:7.3f}  "
                  f"{r['rhp_poles']}")
    print(f"\nwrote {OUT}")


if __name__ == "__main__":
    main()
