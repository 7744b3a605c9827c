"""forced_response: accuracy against mpmath, hold error against dt, and cost against n.

System ``1/(s^0.5 + 1)`` (fractional) and the loop of the paper's Example 1 (v = 20,
``C2 = 0.1 + 0.5 s``, input-disturbance channel ``G/(1 + G C)``).

* accuracy: ramp-then-hold input (exactly piecewise linear on the samples), error against
  ``mpmath.invertlaplace`` (Talbot, 30 digits) of the ramp response, with the estimate;
* hold error: ``u = sin t`` on ``[0, 10]`` for dt = 1e-1 .. 1e-3, error against the exact
  response (mpmath of ``G/(s^2 + 1)``) at t = 1, 5, 10;
* cost: wall time (median of 3; one run at n = 1e5) for n samples on a uniform grid (FFT
  convolution; the direct sum where the input is sparse) and on a non-uniform grid
  (kernel at every ``t_k - t_i``), dense input ``sin(3 t)``.

Run: ``python benchmarks/bench_forced.py`` (a few minutes on a shared 2-core machine); writes
``benchmarks/results/bench_forced.csv`` and prints the tables of ``docs/unstable-poles.md``.
"""

from __future__ import annotations

import csv
import pathlib
import time
from fractions import Fraction

import mpmath as mp
import numpy as np

import fracapprox as fa

OUT = pathlib.Path(__file__).resolve().parent / "results" / "bench_forced.csv"
HALF = fa.FracTF(1.0, {Fraction(1, 2): 1.0, 0: 1.0})


def talbot(F, t):
    with mp.workdps(30):
        return float(mp.invertlaplace(F, mp.mpf(t), method="talbot", degree=64)) if t > 0 else 0.0


def median_time(fn, repeats=3):
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


def main() -> None:
    rows = []
    # accuracy: ramp 0 -> 1 over [0, 2] then hold
    t = np.linspace(0.0, 8.0, 81)
    r = fa.forced_response(HALF, t, np.minimum(t / 2.0, 1.0))
    ramp = lambda x: talbot(lambda s: 1 / (s**2 * (mp.sqrt(s) + 1)), x)  # noqa: E731
    for k in (5, 20, 40, 80):
        ref = (ramp(t[k]) - ramp(t[k] - 2.0)) / 2.0
        rows.append({"case": "ramp-then-hold", "t": t[k], "error": abs(r.outputs[k] - ref),
                     "estimate": r.error_estimate[k]})
    # hold error of sin t
    tk = np.array([1.0, 5.0, 10.0])
    ref = np.array([talbot(lambda s: 1 / ((s * s + 1) * (mp.sqrt(s) + 1)), x) for x in tk])
    for dt in (1e-1, 1e-2, 1e-3):
        tt = np.linspace(0.0, 10.0, round(10 / dt) + 1)
        rr = fa.forced_response(HALF, tt, np.sin(tt))
        k = np.searchsorted(tt, tk - dt / 2)
        rows.append({"case": "sin t hold error", "dt": dt,
                     "error": float(np.max(np.abs(rr.outputs[k] - ref))),
                     "estimate": float(np.max(rr.error_estimate)),
                     "bound dt^2/8": dt * dt / 8})
    # cost
    G = fa.plants.example1()
    C = fa.pid(0.1, kd=0.5) * fa.partial_cancel(G, 20)[0]
    PS = fa.feedback(G, C)
    for name, sys, nmax in (("1/(s^0.5+1)", HALF, 1_000), ("Ex.1 G/(1+GC), v=20", PS, 200)):
        for n in (1_000, 10_000, 100_000):
            tt = np.linspace(0.0, 40.0, n)
            sec = median_time(lambda sys=sys, tt=tt: fa.forced_response(sys, tt, np.sin(3 * tt)),
                              3 if n < 100_000 else 1)
            rows.append({"case": f"uniform, {name}", "n": n, "seconds": sec})
        rng = np.random.default_rng(0)
        for n in sorted({200, nmax}):
            tt = np.sort(np.concatenate([[0.0], rng.uniform(0, 40, n - 1)]))
            sec = median_time(lambda sys=sys, tt=tt: fa.forced_response(sys, tt, np.sin(3 * tt)),
                              1)
            rows.append({"case": f"non-uniform, {name}", "n": n, "seconds": sec})
    OUT.parent.mkdir(exist_ok=True)
    keys = ["case", "t", "dt", "n", "error", "estimate", "bound dt^2/8", "seconds"]
    with OUT.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    for row in rows:
        print(" | ".join(f"{k} = {v:.3g}" if isinstance(v, float) else f"{k} = {v}"
                         for k, v in row.items()))
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
