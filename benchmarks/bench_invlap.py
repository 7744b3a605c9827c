"""Accuracy and cost of the inverse Laplace methods on the paper's loops.

Methods: the default (pole subtraction + Weideman-Trefethen parabola,
``fracapprox.step``), ``dehoog`` (invlap.m, the paper's tool), fixed
``talbot`` (M = 24), and ``mpmath.invertlaplace`` (Talbot, 25 digits,
degree 1.7 |Im p| t + 40) as the outside reference. Cases: Example 1
(v = 20, C2 = 0.1 + 0.5s) on [0, 40], Example 2 (v = 5, C2 = 5 + 2s) on
[0, 6], and the lightly damped rational step 1/(s (s^2 + 0.35 s + 140)) on
[0, 20] (closed form). The reference for the paper's loops is an mpmath
evaluation (residues at the poles refined by ``mpmath.findroot`` plus the
branch-cut integral by ``mpmath.quad``), built from the paper's printed
coefficients, at a handful of times including large t.

Writes ``benchmarks/results/bench_invlap.csv``; prints a summary table.
Run: ``python benchmarks/bench_invlap.py``. Never fails on timing.
"""

from __future__ import annotations

import csv
import pathlib
import platform
import sys
import time

import mpmath as mp
import numpy as np

import fracapprox as fa
from fracapprox.responses._timeresp import invert_fractf

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests"))
from mpref import EX1_DEN, EX1_NUM, EX2_DEN, EX2_NUM  # noqa: E402
from test_timeresp import _mp_loop, _mp_step  # noqa: E402

RESULTS = pathlib.Path(__file__).parent / "results"


def paper_case(example: int):
    """Loop, times, reference values (mpmath Talbot at small t, residues + cut integral else)."""
    if example == 1:
        G, v, kp, kd = fa.plants.example1(), 20, 0.1, 0.5
        small, large = [0.05, 0.5], [0.5, 2.0, 5.0, 10.0, 20.0, 40.0]
        num, den = EX1_NUM, EX1_DEN
    else:
        G, v, kp, kd = fa.plants.example2(), 5, 5.0, 2.0
        small, large = [0.02, 0.1, 0.3], [0.3, 1.0, 2.0, 4.0, 6.0]
        num, den = EX2_NUM, EX2_DEN
    _, P = fa.partial_cancel(G, v)
    T = fa.feedback(fa.pid(kp, kd=kd) * P)
    char, numer = _mp_loop(num, den, v, kp, kd)
    poles = fa.stability(T).poles
    imax = float(np.max(abs(poles.imag)))
    mp.mp.dps = 25
    cut = _mp_step(char, numer, poles, large)

    def Fmp(s):
        return numer(s) / char(s) / s

    t0 = time.perf_counter()
    degs = [int(1.7 * imax * tt + 40) for tt in small]
    tal = [float(mp.invertlaplace(Fmp, tt, method="talbot", degree=d))
           for tt, d in zip(small, degs)]
    mp_secs = (time.perf_counter() - t0) / len(small)
    # the two references overlap at small[-1] == large[0]: their agreement is reported
    agree = abs(tal[-1] - cut[0])
    ts = np.array(small + large[1:])
    ref = np.array(tal + list(cut[1:]))
    return T, ts, ref, {"secs": mp_secs, "deg": int(np.mean(degs)), "agree": agree}


def count_evaluations(F, poles, t: np.ndarray, method: str) -> str:
    """Measured evaluations of ``F`` per time point (F wrapped in a counter, public API).

    The contour gets the residues ``N(p)/D'(p)`` as ``fracapprox.step`` computes them (circle
    quadrature only for clusters), so the count is that of the default path.
    """
    calls = [0]

    def counted(s):
        calls[0] += np.size(s)
        return F(s)

    p = np.asarray(poles, dtype=complex)
    p = p[p != 0]
    res = F.num(p) / F.den.derivative()(p)
    if method == "contour":
        fa.response(counted, t, poles=p, residues=res)
    else:
        fa.response(counted, t, method=method)
    per = calls[0] / t.size
    return f"{per:.3g}" + (" (41 per decade block)" if method == "dehoog" else "")


def time_call(fn, repeat: int = 3) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> list[dict]:
    rows = []
    # lightly damped rational (closed form)
    wn = np.sqrt(140.0)
    z = 0.35 / (2 * wn)
    wd = wn * np.sqrt(1 - z * z)
    t_ld = np.array([1.0, 5.0, 10.0, 20.0])
    ref_ld = (1 - np.exp(-z * wn * t_ld) * (np.cos(wd * t_ld) + z / np.sqrt(1 - z * z)
                                             * np.sin(wd * t_ld))) / 140.0
    T_ld = fa.FracTF([1.0], [1.0, 0.35, 140.0])
    cases = [("rational 1/(s(s^2+0.35s+140))", T_ld, t_ld, ref_ld, None)]
    for ex in (1, 2):
        T, ts, ref, mpinfo = paper_case(ex)
        cases.append((f"Example {ex} (v = {20 if ex == 1 else 5})", T, ts, ref, mpinfo))
    for name, T, ts, ref, mpinfo in cases:
        F = fa.FracTF(T.num, T.den.shift(1))
        scale = float(np.max(np.abs(ref)))
        for method in ("contour", "dehoog", "talbot"):
            r = invert_fractf(F, ts, method=method)
            err = np.abs(r.outputs - ref) / scale
            dense = np.linspace(ts[0], ts[-1], 4000)
            secs = time_call(lambda m=method, F=F, d=dense: invert_fractf(F, d, method=m))
            evals = count_evaluations(F, fa.stability(T).poles, dense, method)
            rows.append({
                "case": name, "method": method, "max_rel_error": float(err.max()),
                "times": " ".join(f"{x:g}" for x in ts),
                "rel_error_per_t": " ".join(f"{e:.1e}" for e in err),
                "error_estimate_max": float(np.nanmax(r.error_estimate / scale))
                if method == "contour" else float("nan"),
                # smallest (estimate / actual error) over the times: >= 1 means it bounds it
                "estimate_over_error_min": float(np.min(r.error_estimate / np.maximum(
                    np.abs(r.outputs - ref), 1e-300))) if method == "contour" else float("nan"),
                "evals_per_point": evals, "us_per_point": 1e6 * secs / dense.size,
            })
        if mpinfo is not None:
            rows.append({
                "case": name, "method": "mpmath talbot (reference, small t)",
                "max_rel_error": mpinfo["agree"] / scale, "times": "",
                "rel_error_per_t": "agreement with the residue + cut-integral reference",
                "error_estimate_max": float("nan"), "estimate_over_error_min": float("nan"),
                "evals_per_point": str(mpinfo["deg"]),
                "us_per_point": 1e6 * mpinfo["secs"],
            })
    # 4000 points of Example 1 through the public API (stability + residues + contour)
    T1 = cases[1][1]
    t4000 = np.linspace(0, 40, 4000)
    secs_api = time_call(lambda: fa.step(T1, t4000))
    mp_row = next(r for r in rows if r["case"].startswith("Example 1") and "mpmath" in r["method"])
    RESULTS.mkdir(exist_ok=True)
    with open(RESULTS / "bench_invlap.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"machine: {platform.machine()} {platform.processor()}, python "
          f"{platform.python_version()}, numpy {np.__version__}, 2 shared cores")
    print("| case | method | max rel. error | rel. error at t = (times) | max error estimate "
          "| min estimate/error | F evals / point | time / point (us) |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        at = f"{r['rel_error_per_t']} ({r['times']})" if r["times"] else r["rel_error_per_t"]
        print(f"| {r['case']} | {r['method']} | {r['max_rel_error']:.1e} | {at} "
              f"| {r['error_estimate_max']:.1e} | {r['estimate_over_error_min']:.1f} "
              f"| {r['evals_per_point']} "
              f"| {r['us_per_point']:.1f} |")
    print(f"\nfracapprox.step(T, linspace(0, 40, 4000)) for Example 1 (v = 20), stability "
          f"included: {secs_api:.3f} s ({1e6 * secs_api / 4000:.1f} us/point); mpmath Talbot "
          f"reference: {mp_row['us_per_point'] / 1e6:.2f} s/point at small t (and growing with t),"
          f" ratio {mp_row['us_per_point'] / (1e6 * secs_api / 4000):.0f}x")
    return rows


if __name__ == "__main__":
    main()
