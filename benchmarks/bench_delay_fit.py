"""Dead time in the loop fit: certified step-error bounds against the true errors, orders 3-8.

Loop: ``G = (1 - s/2) exp(-s) / ((s + 1)(0.5 s + 1))`` (inverse response and dead time),
``C1 = 1 / (1 + (s/2)^(1/2))`` (partial cancellation of the zero at 2, v = 2),
``C2 = 0.3 (1 + 1/(1.5 s))``. For each order, two models of ``C1``:

* ``band``: ``fa.approximate(C1, order=n, band=(1e-3, 1e3))`` (no loop weight);
* ``loop``: ``fa.fit_in_loop(C1, G, C2, n, outputs=("y",))`` (frequency-domain rounds; no
  time-domain polish with a dead time), with its wall time.

For each model: ``fa.step_error_bound`` (delay exact) and the true ``max |y_a - y|`` over
``T_REF`` (for the band fit also ``u``'s bound and ``max |u_a - u|`` over ``T_U`` from the
bound's ``u_t_min``): the exact ``y`` by mpmath's de Hoog inversion at 30 digits (its error taken as
the distance to mpmath's Talbot inversion), ``y_a`` by ``fa.closed_loop(G, C2 *
frac(model.tf())).step`` (delay exact, rational loop); the reported true error is the
sampled maximum less both error estimates (a lower bound on the supremum). Prints the
table of ``docs/dead-time.md`` and writes ``results/bench_delay_fit.csv``.
Run: ``python benchmarks/bench_delay_fit.py`` (about 2.5 minutes on 2 shared cores).
"""

from __future__ import annotations

import pathlib
import platform
import sys
import time
import warnings

import mpmath as mpm
import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _results import write_csv  # noqa: E402 (benchmarks/_results.py)

import fracapprox as fa  # noqa: E402
from fracapprox.exceptions import AccuracyWarning  # noqa: E402

s = fa.s
G0 = (1 - s / 2) / ((s + 1) * (0.5 * s + 1))
G = fa.delay(1.0) * G0
C1 = fa.partial_cancel(G0, 2)[0]
C2 = 0.3 * (1 + 1 / (1.5 * s))
#: between the kinks at t = k (the dead time) in the transient, then the slow tail
T_REF = np.concatenate([np.arange(1.25, 15.0, 0.25), [17.5, 20.5, 25.5, 30.5, 40.5]])
T_REF = T_REF[np.abs(T_REF - np.round(T_REF)) > 0.1]
ORDERS = range(3, 9)


#: u: from just after its window start (0.013 s) through the transient
T_U = np.concatenate([[0.02, 0.05, 0.1, 0.2, 0.4, 0.7], np.arange(1.25, 12.0, 0.5)])


def mp_step(c1, t, output="y"):
    """``L^-1[L/(s(1+L))]`` (or ``C2 C1/(s(1+L))``) at ``t`` (de Hoog) and its distance to
    Talbot, in mpmath."""

    def Y(x):
        g0 = (1 - x / 2) / ((x + 1) * (mpm.mpf("0.5") * x + 1))
        c2 = mpm.mpf("0.3") * (1 + 1 / (mpm.mpf("1.5") * x))
        L = c2 * c1(x) * g0 * mpm.exp(-x)
        return (L if output == "y" else c2 * c1(x)) / (1 + L) / x

    with mpm.workdps(30):
        v = np.array([[float(mpm.re(mpm.invertlaplace(Y, float(tt), method=m))) for tt in t]
                      for m in ("dehoog", "talbot")])
    return v[0], np.abs(v[0] - v[1])


def true_error(a, y, ey, t=T_REF, output="y", t_min=0.0) -> float:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AccuracyWarning)
        r = fa.closed_loop(G, C2 * fa.frac(a.tf())).step(t)
    ya = np.asarray(r.outputs[output])
    ea = np.asarray(r.error_y if output == "y" else r.error_u)
    return float(np.max((np.abs(ya - y) - ey - ea)[t >= t_min]))


def main() -> None:
    print(f"# {platform.platform()}, Python {platform.python_version()}, "
          f"numpy {np.__version__}, {len(T_REF)} sample times in [{T_REF[0]}, {T_REF[-1]}] s")
    t0 = time.perf_counter()
    y, ey = mp_step(lambda x: 1 / (1 + mpm.sqrt(x / 2)), T_REF)
    u, eu = mp_step(lambda x: 1 / (1 + mpm.sqrt(x / 2)), T_U, "u")
    print(f"# exact reference: {time.perf_counter() - t0:.1f} s, max |de Hoog - Talbot| "
          f"{np.max(ey):.2g}")
    rows = []
    for n in ORDERS:
        band = fa.approximate(C1, order=n, band=(1e-3, 1e3))
        t0 = time.perf_counter()
        fit = fa.fit_in_loop(C1, G, C2, n, outputs=("y",))
        t_fit = time.perf_counter() - t0
        a = fit.approximation
        bb = fa.step_error_bound(G, C2, C1, band)
        b_band = bb.y
        e_band, e_loop = true_error(band, y, ey), true_error(a, y, ey)
        eu_band = true_error(band, u, eu, T_U, "u", bb.u_t_min)
        rows.append({"order": n, "band_bound": b_band, "band_true": e_band,
                     "band_u_bound": bb.u, "band_u_true": eu_band,
                     "loop_bound": fit.bound_y, "loop_true": e_loop, "fit_time_s": t_fit,
                     "stable_mp": bool(a.is_stable and a.is_minimum_phase),
                     "true_ratio_band_over_loop": e_band / e_loop})
        print(rows[-1], flush=True)
    write_csv("bench_delay_fit.csv", rows)
    print("\n| order | band fit: bound | band fit: true error | band fit: u bound | "
          "band fit: true u error | loop fit: bound | "
          "loop fit: true error | bound / true (loop) | true error band / loop | "
          "fit time (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['order']} | {r['band_bound']:.2g} | {r['band_true']:.2g} | "
              f"{r['band_u_bound']:.2g} | {r['band_u_true']:.2g} | "
              f"{r['loop_bound']:.2g} | {r['loop_true']:.2g} | "
              f"{r['loop_bound'] / r['loop_true']:.2g} | "
              f"{r['true_ratio_band_over_loop']:.2g} | {r['fit_time_s']:.1f} |")


if __name__ == "__main__":
    main()
