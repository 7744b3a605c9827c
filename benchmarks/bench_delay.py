"""Dead time, exactly: accuracy of the delayed-loop responses and stability against references.

Cases (``docs/dead-time.md``):

* ``pi``: ``G = exp(-s)/(s+1)``, ``C = 1 + 1/s`` (``L0 = 1/s``): ``y`` against the closed
  form ``sum_{k<=t} (-1)^(k+1) (t-k)^k / k!`` and ``u = e + int e`` (mpmath, 60 digits), on
  [0, 40] s; also the series alone (no root residues) to show where it stops being enough.
* ``frac``: ``G = exp(-0.5 s)/(s^0.5 + 1)``, ``Kp = 2``: ``y`` against Prabhakar functions
  ``2^k t^(k/2) E^k_{1/2, k/2+1}(-t^(1/2))`` (mpmath, 40 digits) on [0, 15] s.
* ``pd``: ``G = exp(-s)/(s+1)``, ``C = 1 + 0.5 s`` (neutral, ``c = 0.5``): ``y`` against
  the binomial / regularised-gamma closed form (mpmath) on [0, 30] s.
* ``lambert``: ``K exp(-s tau)/s`` under unit feedback, ``K tau`` in 0.2 .. 20: the
  largest relative distance of the reported roots to ``W_k(-K tau)/tau`` and the verdict
  against ``K tau < pi/2``.

For each response: the largest error over the window, the largest error / estimate ratio
(below 1: the estimates are bounds) and the wall time. Prints the table of
``docs/dead-time.md`` and writes ``results/bench_delay.csv``.
Run: ``python benchmarks/bench_delay.py [--quick]`` (``--quick``: fewer times).
"""

from __future__ import annotations

import math
import pathlib
import platform
import sys
import time
from fractions import Fraction

import mpmath as mpm
import numpy as np
from scipy.special import lambertw

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _results import write_csv  # noqa: E402 (benchmarks/_results.py)

import fracapprox as fa  # noqa: E402
from fracapprox.exact._delay import delay_loop  # noqa: E402
from fracapprox.responses._delay_loop import open_loop_poles  # noqa: E402
from fracapprox.responses._delay_series import series_response  # noqa: E402

QUICK = "--quick" in sys.argv
s = fa.s


def pi_y(t):
    t = mpm.mpf(t)
    return sum((-1) ** (k + 1) * (t - k) ** k / mpm.factorial(k)
               for k in range(1, int(mpm.floor(t)) + 1))


def pi_u(t):
    t = mpm.mpf(t)
    iy = sum((-1) ** (k + 1) * (t - k) ** (k + 1) / mpm.factorial(k + 1)
             for k in range(1, int(mpm.floor(t)) + 1))
    return (1 - pi_y(t)) + (t - iy)


def prabhakar(g, a, b, z):
    tot, n, term = mpm.mpf(0), 0, mpm.mpf(1)
    while n < 30 or abs(term) > mpm.mpf(10) ** -32:
        term = mpm.rf(g, n) * z**n / (mpm.factorial(n) * mpm.gamma(a * n + b))
        tot += term
        n += 1
    return tot


def frac_y(t):
    t = mpm.mpf(t)
    y, k = mpm.mpf(0), 1
    while k * mpm.mpf("0.5") < t:
        tk = t - k * mpm.mpf("0.5")
        y += (-1) ** (k + 1) * 2**k * tk ** (mpm.mpf(k) / 2) * prabhakar(
            k, mpm.mpf(1) / 2, mpm.mpf(k) / 2 + 1, -mpm.sqrt(tk))
        k += 1
    return y


def pd_y(t, c=0.5):
    t = mpm.mpf(t)
    y = mpm.mpf(0)
    for k in range(1, int(mpm.floor(t)) + 1):
        tk = t - k
        y += (-1) ** (k + 1) * sum(
            mpm.binomial(k, i) * mpm.mpf(c) ** (k - i) * (1 - mpm.mpf(c)) ** i
            * (mpm.gammainc(i, 0, tk, regularized=True) if i else 1) for i in range(k + 1))
    return y


def windows(t, y, est, ref, edges):
    rows = []
    for lo, hi in edges:
        m = (t >= lo) & (t <= hi)
        err = np.abs(y[m] - ref[m])
        ratio = np.divide(err, est[m], out=np.zeros(err.shape), where=err > 0)
        rows.append((lo, hi, float(err.max()), float(ratio.max()), float(est[m].max())))
    return rows


def main():
    out = []
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"Python {platform.python_version()}, numpy {np.__version__}")
    mpm.mp.dps = 60
    G = fa.delay(1.0) / (s + 1)
    n = 201 if QUICK else 801
    t = np.linspace(0, 40, n)
    t0 = time.perf_counter()
    r = fa.closed_loop(G, 1 + 1 / s).step(t)
    dt = time.perf_counter() - t0
    ry = np.array([float(pi_y(x)) for x in t])
    ru = np.array([float(pi_u(x)) for x in t])
    edges = [(0, 10), (10, 20), (20, 30), (30, 40)]
    for name, y, est, ref in (("pi y", r.outputs["y"], r.error_y, ry),
                                  ("pi u", r.outputs["u"], r.error_u, ru)):
        for lo, hi, e, ratio, em in windows(t, y, est, ref, edges):
            out.append(dict(case=name, t_lo=lo, t_hi=hi, max_error=e, max_error_over_estimate=ratio,
                            max_estimate=em, seconds=dt))
    dl = delay_loop(G, 1 + 1 / s)
    pL = open_loop_poles(dl.L0)
    t0 = time.perf_counter()
    rs = series_response(dl.L0, dl.tau, dl, t, 1, pL, pL, False)
    dts = time.perf_counter() - t0
    for lo, hi, e, ratio, em in windows(t, rs.y, rs.error_estimate, ry, edges):
        out.append(dict(case="pi y, series alone", t_lo=lo, t_hi=hi, max_error=e,
                        max_error_over_estimate=ratio, max_estimate=em, seconds=dts))
    with mpm.workdps(40):
        tf = np.linspace(0, 15, 16 if QUICK else 61)
        Gf = fa.frac(1 / (s**Fraction(1, 2) + 1), delay=0.5)
        t0 = time.perf_counter()
        r = fa.closed_loop(Gf, 2.0).step(tf)
        dt = time.perf_counter() - t0
        ref = np.array([float(frac_y(x)) for x in tf])
    for lo, hi, e, ratio, em in windows(tf, r.outputs["y"], r.error_y, ref,
                                        [(0, 5), (5, 10), (10, 15)]):
        out.append(dict(case="frac y", t_lo=lo, t_hi=hi, max_error=e,
                        max_error_over_estimate=ratio, max_estimate=em, seconds=dt))
    tp = np.unique(np.concatenate([np.linspace(0, 30, 121 if QUICK else 301),
                                   np.arange(1, 31) - 1e-6]))
    t0 = time.perf_counter()
    r = fa.closed_loop(G, 1 + 0.5 * s).step(tp)
    dt = time.perf_counter() - t0
    ref = np.array([float(pd_y(x)) for x in tp])
    for lo, hi, e, ratio, em in windows(tp, r.outputs["y"], r.error_y, ref,
                                        [(0, 10), (10, 20), (20, 30)]):
        out.append(dict(case="pd y (neutral)", t_lo=lo, t_hi=hi, max_error=e,
                        max_error_over_estimate=ratio, max_estimate=em, seconds=dt))
    worst, wrong = 0.0, 0
    t0 = time.perf_counter()
    ktaus = np.geomspace(0.2, 20, 9 if QUICK else 25)
    for kt in ktaus:
        st = fa.closed_loop(fa.frac(kt / s, delay=1.0), 1.0).stability
        refr = np.array([lambertw(-kt, k) for k in range(-80, 80)])
        worst = max(worst, max(float(np.min(np.abs(refr - p)) / abs(p)) for p in st.poles))
        wrong += int(st.stable != (kt < math.pi / 2))
        wrong += int(st.unstable_count != int(np.sum(refr.real > 0)))
    dt = time.perf_counter() - t0
    out.append(dict(case="lambert W roots", t_lo=float(ktaus[0]), t_hi=float(ktaus[-1]),
                    max_error=worst, max_error_over_estimate=float(wrong),
                    max_estimate=float("nan"), seconds=dt))
    print("| case | t (s) | max error | max error / estimate | max estimate | time (s) |")
    print("|---|---|---|---|---|---|")
    for row in out:
        print(f"| {row['case']} | {row['t_lo']:g}-{row['t_hi']:g} | {row['max_error']:.2g} | "
              f"{row['max_error_over_estimate']:.2g} | {row['max_estimate']:.2g} | "
              f"{row['seconds']:.2f} |")
    print("(lambert W roots: 'max error' is the largest relative distance to W_k(-K tau)/tau, "
          "'max error / estimate' the count of wrong verdicts or unstable counts; t is K tau)")
    write_csv("bench_delay.csv", out)


if __name__ == "__main__":
    main()
