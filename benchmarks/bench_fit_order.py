"""Benchmark: approximation error and fit time versus order, for every method (issue 4).

Targets: ``s^0.5``, ``s^0.05``, ``s^-0.5`` on [1e-3, 1e3]; the paper's Example 1
canceller ``C1 = 1/sum_{k=1..20} (s/8.2057)^((k-1)/20)`` on [1e-2, 1e3]; the
Example 2 canceller (three zeros of eq. 12, v = 5) on [1e-1, 1e4] (its zeros
20, 45, 400 rad/s and the plant's poles 7-400 rad/s, with a decade or more
to spare).

Methods: ``lsq``, ``minimax``, ``optimal`` (order = number of poles) and the
term-wise ``oustaloup`` / ``refined-oustaloup`` (order = N, 2N+1 poles per
fractional term, designed on the band itself as the peers do), plus
``oustaloup-wide`` (designed one decade wider on each side, judged on the
band). Orders 2..20. Errors: max |dB| and |deg| over 1201 log points of the
band (``Approximation.error``).

Also times an order-11 fit of ``s^0.5`` on 1000 frequencies (median of 5 after
a warm-up, compiled cvxpy problem reused) for ``minimax`` and ``optimal``.

Writes ``benchmarks/results/bench_fit_order.csv``, ``bench_fit_order.png`` and
``bench_fit_order.md`` (the README tables) and prints a summary. BLAS threads
are limited to 1 (``OPENBLAS_NUM_THREADS``) because the fits are many small
dense problems; timings are for information only.

Run: ``python benchmarks/bench_fit_order.py`` (about 5-10 minutes on 2 cores).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import csv  # noqa: E402
import pathlib  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from fractions import Fraction  # noqa: E402

import numpy as np  # noqa: E402

import fracapprox as fa  # noqa: E402

RESULTS = pathlib.Path(__file__).resolve().parent / "results"
ORDERS = range(2, 21)
FIT_METHODS = ("lsq", "minimax", "optimal")
TERMWISE = ("oustaloup", "oustaloup-wide", "refined-oustaloup")


def targets():
    C1a = fa.canceller(8.2057, 20)
    C1b, _ = fa.partial_cancel(fa.plants.example2(), 5)
    return [
        ("s^0.5", fa.s ** Fraction(1, 2), (1e-3, 1e3)),
        ("s^0.05", fa.s ** Fraction(1, 20), (1e-3, 1e3)),
        ("s^-0.5", fa.s ** Fraction(-1, 2), (1e-3, 1e3)),
        ("C1 ex1 (z=8.2057, v=20)", C1a, (1e-2, 1e3)),
        ("C1 ex2 (3 zeros, v=5)", C1b, (1e-1, 1e4)),
    ]


def fit(H, band, method, order):
    kw = {}
    m = method
    if method == "oustaloup-wide":
        m, kw = "oustaloup", {"design_band": (band[0] / 10, band[1] * 10)}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        t0 = time.perf_counter()
        A = fa.approximate(H, method=m, order=order, band=band, **kw)
        dt = time.perf_counter() - t0
    unstable_warned = any(issubclass(w.category, fa.UnstableFitWarning) for w in caught)
    return A, dt, unstable_warned


def timing():
    H = fa.s ** Fraction(1, 2)
    w = np.geomspace(1e-3, 1e3, 1000)
    out = {}
    for m in ("lsq", "minimax", "optimal"):
        fa.approximate(H, method=m, order=11, band=(1e-3, 1e3), omega=w)  # warm-up/compile
        ts = []
        for _ in range(5):
            t0 = time.perf_counter()
            fa.approximate(H, method=m, order=11, band=(1e-3, 1e3), omega=w)
            ts.append(time.perf_counter() - t0)
        out[m] = statistics.median(ts)
    return out


def markdown(rows, name):
    sel = [r for r in rows if r["target"] == name]
    methods = list(dict.fromkeys(r["method"] for r in sel))
    lines = [f"| order | {' | '.join(methods)} |", "|---|" + "---|" * len(methods)]
    for n in ORDERS:
        cells = []
        for m in methods:
            r = next(x for x in sel if x["method"] == m and x["order"] == n)
            flag = "" if r["stable"] else " (unstable)"
            states = f" [{r['states']}]" if m in TERMWISE else ""
            cells.append(f"{r['max_db']:.3g} / {r['max_deg']:.3g}{states}{flag}")
        lines.append(f"| {n} | {' | '.join(cells)} |")
    return "\n".join(lines)


def main() -> None:
    RESULTS.mkdir(exist_ok=True)
    rows = []
    for name, H, band in targets():
        for method in FIT_METHODS + TERMWISE:
            if method == "refined-oustaloup" and name == "s^-0.5":
                continue  # refused for negative exponents (right-half-plane pole)
            for n in ORDERS:
                A, dt, warned = fit(H, band, method, n)
                rows.append({"target": name, "band": f"{band[0]:g}-{band[1]:g}",
                             "method": method, "order": n, "states": A.order,
                             "max_db": A.error.max_db, "max_deg": A.error.max_deg,
                             "max_rel": A.error.max_rel, "stable": A.is_stable,
                             "unstable_warning": warned, "fit_time_s": dt})
            print(f"{name:26s} {method:18s} done", flush=True)
    with open(RESULTS / "bench_fit_order.csv", "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=list(rows[0]))
        wr.writeheader()
        wr.writerows(rows)
    t11 = timing()
    machine = (f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
               f", numpy {np.__version__}, OPENBLAS_NUM_THREADS="
               f"{os.environ.get('OPENBLAS_NUM_THREADS')}")
    md = [f"Machine: {machine}", "",
          "Order-11 fit of s^0.5 on 1000 frequencies (median of 5, compiled problem reused): "
          + ", ".join(f"{m} {t:.3f} s" for m, t in t11.items()), ""]
    for name, _, band in targets():
        md += [f"### {name} on [{band[0]:g}, {band[1]:g}] rad/s: max dB / max deg error", "",
               markdown(rows, name), ""]
    (RESULTS / "bench_fit_order.md").write_text("\n".join(md))
    print("\n".join(md))
    _plot(rows)


def _plot(rows) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(dict.fromkeys(r["target"] for r in rows))
    fig, axes = plt.subplots(2, len(names), figsize=(4 * len(names), 7), squeeze=False)
    for j, name in enumerate(names):
        for method in FIT_METHODS + TERMWISE:
            sel = [r for r in rows if r["target"] == name and r["method"] == method]
            if not sel:
                continue
            x = [r["order"] for r in sel]
            axes[0, j].semilogy(x, [r["max_deg"] for r in sel], "o-", ms=3, label=method)
            axes[1, j].semilogy(x, [r["fit_time_s"] for r in sel], "o-", ms=3, label=method)
        axes[0, j].set_title(name, fontsize=9)
        axes[0, j].set_ylabel("max phase error (deg)")
        axes[1, j].set_ylabel("fit time (s)")
        axes[1, j].set_xlabel("order (poles; N for Oustaloup)")
        axes[0, j].grid(True, which="both", alpha=0.3)
        axes[1, j].grid(True, which="both", alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(RESULTS / "bench_fit_order.png", dpi=110)


if __name__ == "__main__":
    main()
