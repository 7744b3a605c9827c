"""Benchmark: states needed for a closed-loop step accuracy, band vs loop-weighted fits.

For each loop, the smallest order whose approximated loop (python-control simulation of
``.ss()``, :func:`fracapprox.compare`) is within 1e-3 and 1e-4 of the exact fractional
step response over the window, for

* ``band``: 0.1's ``approximate(C1, order=n, band=loop_band(...))`` (method "optimal");
* ``freq-y``: the frequency-domain loop fit alone, ``approximate(C1, order=n,
  loop=(G, C2), outputs=("y",), horizon=t_end, loop_polish=False)``;
* ``loop-y``: the default loop fit, ``approximate(C1, order=n, loop=(G, C2),
  outputs=("y",), horizon=t_end)``: the frequency-domain fit polished in time;
* ``freq-yu`` / ``loop-yu``: the same with ``outputs=("y", "u")``, judged on y and on u
  after the default window of :func:`fracapprox.compare` (passed to the fit as
  ``u_t_min``) (paper loops at the nominal v only, Example 1 v = 20, Example 2 v = 5,
  and G3);
* ``oustaloup``: term-wise Oustaloup (``method="oustaloup"``, N = 1, 2, ... on the loop
  band; states = (2N + 1) x fractional terms).

and for every loop-weighted fit the ratio certified bound / simulated error
(``fa.step_error_bound`` with ``horizon=t_end``; the bound must be >= 1 and, on the
paper's loops, <= 4 times the simulated error). Loops: Example 1 (v = 15, 20, 25,
C2 = 0.1 + 0.5 s, [0, 40] s), Example 2 (v = 4, 5, 6, C2 = 5 + 2 s, [0, 6] s) and a
plant not in the paper, ``G3 = 4 (1 - s/3) / (s (s + 1)(s + 4))`` (v = 4,
C2 = 0.5 + 0.2 s, [0, 30] s). Also ``choose_order`` on Example 1 with tol = 1e-3:
``objective="bound"`` (default) vs ``objective="simulation"`` (0.1), wall-time ratio
measured in this one run.

Writes ``benchmarks/results/bench_loop_fit.csv`` and ``bench_loop_fit.md`` (the tables
of ``docs/loop-weighted-fits.md``). ``--quick``: the nominal v of each paper example.

Run: ``python benchmarks/bench_loop_fit.py`` (about an hour on 2 cores: the polished
fits take 10-120 s each; ``--table-only`` rebuilds the tables from the csv and reruns
``choose_order``).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import csv  # noqa: E402
import pathlib  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402

import fracapprox as fa  # noqa: E402
from fracapprox.validation._comparison import default_u_t_min  # noqa: E402
from fracapprox.validation._order import loop_band  # noqa: E402

RESULTS = pathlib.Path(__file__).resolve().parent / "results"
#: run_all.py hang guard (s): about an hour on a quiet 2-core machine.
HANG_GUARD_S = 7200
TOLS = (1e-3, 1e-4)
MAX_ORDER = {"band": 15, "freq-y": 12, "freq-yu": 13, "loop-y": 12, "loop-yu": 13,
             "oustaloup": 3}
#: First order tried by each sweep (y and u together need more states than y alone).
START = {"oustaloup": 1, "freq-yu": 4, "loop-yu": 4}


def loops(quick: bool):
    g1, g2 = fa.plants.example1(), fa.plants.example2()
    g3 = fa.FracTF([-4 / 3, 4.0], [1, 5, 4, 0])
    out = []
    for v in ((20,) if quick else (15, 20, 25)):
        out.append((f"Example 1, v = {v}", g1, fa.pid(0.1, kd=0.5), v, 40.0, v == 20))
    for v in ((5,) if quick else (4, 5, 6)):
        out.append((f"Example 2, v = {v}", g2, fa.pid(5, kd=2), v, 6.0, v == 5))
    out.append(("G3 = 4(1 - s/3)/(s(s+1)(s+4)), v = 4", g3, fa.pid(0.5, kd=0.2), 4, 30.0, True))
    return out


def fit(kind, C1, G, C2, n, band, t_end, u_t_min):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        if kind == "band":
            return fa.approximate(C1, order=n, band=band)
        if kind == "oustaloup":
            return fa.approximate(C1, method="oustaloup", order=n, band=band)
        outputs = ("y",) if kind.endswith("-y") else ("y", "u")
        return fa.approximate(C1, order=n, loop=(G, C2), outputs=outputs, horizon=t_end,
                              u_t_min=u_t_min, loop_polish=kind.startswith("loop"))


def sweep(kind, name, G, C2, C1, t, exact, band, u_t_min, rows):
    """States needed for each tolerance: orders upward, stop at the first meeting 1e-4.

    Every order is simulated (a python-control step of ``.ss()``: cheap next to a fit);
    loop fits also record their certified bounds, whose ratio to the simulated error
    is reported.
    """
    errs = {}
    n = START.get(kind, 3)
    while n <= MAX_ORDER[kind]:
        t0 = time.perf_counter()
        try:
            a = fit(kind, C1, G, C2, n, band, float(t[-1]), u_t_min)
        except ValueError as exc:
            rows.append({"loop": name, "kind": kind, "order": n, "note": str(exc)[:60]})
            n += 1
            continue
        fit_s = time.perf_counter() - t0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", fa.UnstableFitWarning)
            c = fa.compare(G, C2, C1, a, t, exact=exact, u_t_min=u_t_min)
        ey, eu = c.max_abs_error["y"], c.max_abs_error["u"]
        err = max(ey, eu) if kind.endswith("-yu") else ey
        row = {"loop": name, "kind": kind, "order": n, "states": a.order, "err_y": ey,
               "err_u": eu, "minimum_phase": a.is_minimum_phase, "fit_s": round(fit_s, 2)}
        if kind.startswith(("loop", "freq")):
            by, bu = a.error.bound_y, a.error.bound_u
            row.update(bound_y=by, ratio=by / ey if ey > 0 else float("nan"), bound_u=bu,
                       ratio_u=bu / eu if eu > 0 else float("nan"))
        rows.append(row)
        print(f"  {kind:9s} n={n:2d} states={a.order:4d} dy={ey:.2e} du={eu:.2e}"
              + (f" bound_y={row['bound_y']:.2e} ({row['ratio']:.2f}x) bound_u="
                 f"{row['bound_u']:.2e} ({row['ratio_u']:.2f}x) mp={a.is_minimum_phase}"
                 if "bound_y" in row else "") + f" fit {fit_s:.1f} s", flush=True)
        errs[n] = (err if np.isfinite(err) else float("inf"), a.order)
        if errs[n][0] <= TOLS[-1]:
            break
        n += 1
    need = {}
    for tol in TOLS:
        hits = sorted(m for m, (e, _) in errs.items() if e <= tol)
        if hits:
            need[tol] = errs[hits[0]][1]
    return need


def choose_ratio():
    G, C2 = fa.plants.example1(), fa.pid(0.1, kd=0.5)
    C1 = fa.partial_cancel(G, 20)[0]
    t = np.linspace(0, 40, 4001)
    out = {}
    # each twice: the first run pays cvxpy's compilation of its problem shapes (cold), the
    # second is what a session that already fitted pays (warm); the warm run is reported
    for objective in ("simulation", "bound", "simulation", "bound"):
        if objective in out:
            out[objective + " (cold)"] = out[objective]
        t0, c0 = time.perf_counter(), time.process_time()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            # y alone, as objective="simulation" judges it (the default holds u too)
            oc = fa.choose_order(G, C2, C1, t, 1e-3, objective=objective, outputs=("y",))
        out[objective] = (oc.order, time.perf_counter() - t0, time.process_time() - c0,
                          oc.comparison.max_abs_error["y"])
    return out


KEYS = ["loop", "kind", "order", "states", "err_y", "err_u", "bound_y", "ratio", "bound_u",
        "ratio_u", "minimum_phase", "fit_s", "note"]
KINDS = ("band", "oustaloup", "freq-y", "freq-yu", "loop-y", "loop-yu")
LOOP_KINDS = ("freq-y", "freq-yu", "loop-y", "loop-yu")


def _num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def table_lines(rows) -> list[str]:
    """The states-needed table from the sweep rows (first order whose simulated error,
    max of y and u for y+u fits, is within each tolerance; ``-`` with the best reached)."""
    names = list(dict.fromkeys(r["loop"] for r in rows))
    lines = ["| loop | band 1e-3 | band 1e-4 | Oustaloup 1e-3 | Oustaloup 1e-4 | freq y 1e-3 | "
             "freq y 1e-4 | freq y+u 1e-3 | freq y+u 1e-4 | loop y 1e-3 | loop y 1e-4 | "
             "loop y+u 1e-3 | loop y+u 1e-4 | bound / simulated y (loop fits) | "
             "bound / simulated u (y+u fits) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name in names:
        cells = []
        for kind in KINDS:
            rs = [r for r in rows if r["loop"] == name and r["kind"] == kind
                  and np.isfinite(_num(r.get("err_y")))]
            for tol in TOLS:
                if not rs:
                    cells.append("")
                    continue
                errs = [(max(_num(r["err_y"]), _num(r["err_u"])) if kind.endswith("-yu")
                         else _num(r["err_y"]), int(_num(r["states"]))) for r in rs]
                hits = [n for e, n in errs if e <= tol]
                if hits:
                    cells.append(str(min(hits)))
                else:
                    e, n = min(errs)
                    cells.append(f"- ({n}: {e:.1e})")

        def rng(key, kinds, name=name):
            v = [_num(r.get(key)) for r in rows if r["loop"] == name and r["kind"] in kinds]
            v = [x for x in v if np.isfinite(x)]
            return f"{min(v):.2f}-{max(v):.2f}" if v else "-"

        lines.append(f"| {name} | " + " | ".join(cells) + " | "
                     + rng("ratio", LOOP_KINDS) + " | "
                     + rng("ratio_u", ("freq-yu", "loop-yu")) + " |")
    return lines


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    quick = "--quick" in argv or os.environ.get("FRACAPPROX_BENCH_QUICK") == "1"
    RESULTS.mkdir(exist_ok=True)
    if "--table-only" in argv:  # the sweeps from the csv, choose_order rerun
        with open(RESULTS / "bench_loop_fit.csv", newline="") as f:
            rows = list(csv.DictReader(f))
    else:
        rows = []
        for name, G, C2, v, t_end, with_u in loops(quick):
            print(name, flush=True)
            C1 = fa.partial_cancel(G, v)[0]
            t = np.linspace(0, t_end, int(round(t_end / 0.01)) + 1)
            band = loop_band(G, C2, C1, t)
            exact = fa.closed_loop(G, fa.frac(C2) * C1).step(t)
            u_t_min = default_u_t_min(G, C2, C1, t)  # the window of fa.compare's default
            kinds = ["band", "oustaloup", "freq-y", "loop-y"] + (
                ["freq-yu", "loop-yu"] if with_u else [])
            for k in kinds:
                sweep(k, name, G, C2, C1, t, exact, band, u_t_min, rows)
        with open(RESULTS / "bench_loop_fit.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=KEYS)
            w.writeheader()
            for r in rows:
                w.writerow({k: r.get(k, "") for k in KEYS})
    ch = choose_ratio()
    lines = table_lines(rows)
    (o_s, t_s, c_s, e_s), (o_b, t_b, c_b, e_b) = ch["simulation"], ch["bound"]
    cold = ch["simulation (cold)"][2] / ch["bound (cold)"][2]
    lines += ["", "choose_order, Example 1 (v = 20), tol = 1e-3, [0, 40] s, one process, each "
              "objective run twice (the second, warm, shown):", "",
              "| objective | order | max abs dy | wall time (s) | CPU time (s) |",
              "|---|---|---|---|---|",
              f"| simulation (0.1) | {o_s} | {e_s:.2e} | {t_s:.1f} | {c_s:.1f} |",
              f"| bound (default) | {o_b} | {e_b:.2e} | {t_b:.1f} | {c_b:.1f} |", "",
              f"speed ratio simulation / bound: {t_s / t_b:.2f} (wall), {c_s / c_b:.2f} (CPU); "
              f"cold (first runs, compiling the cvxpy problems): {cold:.2f} (CPU)"]
    text = "\n".join(lines)
    (RESULTS / "bench_loop_fit.md").write_text(text + "\n", encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
