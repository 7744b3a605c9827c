"""Benchmark: a polished loop fit on the paper's Example 1 at three time scales.

``fa.approximate(C1(s/k), order=5, loop=(G(s/k), C2(s/k)), outputs=("y", "u"),
horizon=40/k)`` for ``k`` = 1e-3, 1, 1e3 (Example 1, v = 20, C2 = 0.1 + 0.5 s). The
loop ``L(s/k)`` is the loop ``L`` on a time axis divided by ``k``, so the sampled errors
and the certified bounds must not depend on ``k``; the report gives each and their
largest relative spread over ``k``. Writes ``benchmarks/results/bench_loop_fit_scale.csv``.

Run: ``python benchmarks/bench_loop_fit_scale.py`` (three fits, about 2 minutes).
"""

from __future__ import annotations

import time
import warnings

from _results import write_csv

import fracapprox as fa

KS = (1e-3, 1.0, 1e3)


def _scaled(T, k):
    T = fa.frac(T)
    return fa.FracTF(T.num.scale_variable(1.0 / k), T.den.scale_variable(1.0 / k))


def main() -> None:
    G = fa.plants.example1()
    C2 = fa.frac(fa.pid(0.1, kd=0.5))
    C1 = fa.partial_cancel(G, 20)[0]
    rows = []
    for k in KS:
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            a = fa.approximate(_scaled(C1, k), order=5, loop=(_scaled(G, k), _scaled(C2, k)),
                               outputs=("y", "u"), horizon=40.0 / k)
        p = a.info["polish"]
        rows.append({"k": k, "sampled_dy": p["errors"]["y"], "sampled_du": p["errors"]["u"],
                     "bound_y": a.error.bound_y, "bound_u": a.error.bound_u,
                     "polish_kept": p["kept"], "iterations": p["iterations"],
                     "time_s": round(time.perf_counter() - t0, 1)})
        print(rows[-1], flush=True)
    for key in ("sampled_dy", "sampled_du", "bound_y", "bound_u"):
        vals = [r[key] for r in rows]
        print(f"{key}: spread over k {(max(vals) - min(vals)) / min(vals):.1e}")
    print("wrote", write_csv("bench_loop_fit_scale.csv", rows))


if __name__ == "__main__":
    main()
