"""Benchmark: the same loop fits on other BLAS kernels and thread counts, and no crash.

Runs the default loop-weighted fit, ``fa.approximate(C1, order=n, loop=(G, C2),
outputs=..., horizon=t_end)`` (frequency-domain fit, then the time-domain polish), on the
paper's loops (Example 1, C2 = 0.1 + 0.5 s, [0, 40] s; Example 2, C2 = 5 + 2 s,
[0, 6] s), outputs y and y+u, orders 3 to 12, once per configuration:

* ``OPENBLAS_CORETYPE`` unset (the kernel OpenBLAS picks for this CPU) and each kernel of
  ``KERNELS`` that this build supports and this CPU runs (checked with threadpoolctl in
  the worker: a kernel that does not take is reported, not run);
* ``OPENBLAS_NUM_THREADS`` = 1 and 2 (threads = 2 with the default kernel only).

Each configuration runs in its own subprocess (the kernel is chosen when OpenBLAS
loads). For every fit: the polish's sampled max |dy| and max |du| (``info['polish']
['errors']``), the states, stability and minimum phase, the certified bounds, or the
exception if the fit raised. The report gives, per fit, the largest relative spread of
max |dy| and max |du| over the configurations and says whether every configuration
gave the same states and no exception.

Writes ``benchmarks/results/bench_reproducibility.csv`` and ``bench_reproducibility.md``
(the table of ``docs/reproducibility.md``).

Run: ``python benchmarks/bench_reproducibility.py`` (all v: Example 1 v = 15, 20, 25,
Example 2 v = 4, 5, 6) or ``--quick`` (v = 20 and v = 5 only: 40 fits a configuration,
about 20 CPU-minutes each); ``--orders 4,7,10`` to choose the orders,
``--two-thread-orders`` those of the 2-thread configuration; ``--jobs 2`` runs two
configurations at a time. The table of ``docs/reproducibility.md``:
``--quick --kernels SandyBridge --two-thread-orders 4,7,10``.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve()
RESULTS = HERE.parent / "results"
#: run_all.py hang guard (s).
HANG_GUARD_S = 14400
KERNELS = ("SandyBridge", "Zen")


def cases(quick: bool, orders):
    out = []
    for v in ((20,) if quick else (15, 20, 25)):
        out += [("1", v, o, n) for o in ("y", "yu") for n in orders]
    for v in ((5,) if quick else (4, 5, 6)):
        out += [("2", v, o, n) for o in ("y", "yu") for n in orders]
    return out


def worker(spec: str) -> None:
    """Run the cases of ``spec`` (JSON) and print one JSON line per fit."""
    import warnings

    from threadpoolctl import threadpool_info

    import fracapprox as fa

    job = json.loads(spec)
    arch = sorted({i.get("architecture") for i in threadpool_info()
                   if i.get("internal_api") == "openblas"})
    print(json.dumps({"arch": arch}), flush=True)
    for ex, v, o, n in job["cases"]:
        G = fa.plants.example1() if ex == "1" else fa.plants.example2()
        C2 = fa.pid(0.1, kd=0.5) if ex == "1" else fa.pid(5, kd=2)
        t_end = 40.0 if ex == "1" else 6.0
        C1 = fa.partial_cancel(G, v)[0]
        outputs = ("y",) if o == "y" else ("y", "u")
        row = {"example": ex, "v": v, "outputs": o, "order": n}
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                a = fa.approximate(C1, order=n, loop=(G, C2), outputs=outputs,
                                   horizon=t_end)
            rec = a.info.get("polish") or {}
            errs = rec.get("errors") or {}
            row.update(states=a.order, stable=bool(a.is_stable),
                       minimum_phase=bool(a.is_minimum_phase),
                       dy=errs.get("y", float("nan")), du=errs.get("u", float("nan")),
                       bound_y=float(a.error.bound_y), bound_u=float(a.error.bound_u),
                       stopped=str(rec.get("stopped", rec.get("skipped", ""))),
                       iterations=rec.get("iterations", 0))
        except Exception as exc:  # noqa: BLE001 - the benchmark reports any exception
            row["exception"] = f"{type(exc).__name__}: {exc}"[:200]
        row["fit_s"] = round(time.perf_counter() - t0, 2)
        print(json.dumps(row, default=float), flush=True)


def run(configs, jobs: int):
    procs, out = [], {}
    pending = list(configs)
    while pending or procs:
        while pending and len(procs) < jobs:
            name, env_extra, job_cases = pending.pop(0)
            env = {**os.environ, **env_extra}
            spec = json.dumps({"cases": job_cases})
            p = subprocess.Popen([sys.executable, str(HERE), "--worker", spec], env=env,
                                 stdout=subprocess.PIPE, text=True)
            procs.append((name, p))
        for name, p in list(procs):
            if p.poll() is not None:
                lines = [json.loads(x) for x in p.stdout.read().splitlines() if x.strip()]
                if not lines:  # the worker died before it could name its kernel
                    lines = [{"arch": [f"worker failed (exit {p.returncode})"]}]
                out[name] = lines
                procs.remove((name, p))
                print(f"  {name}: {len(lines) - 1} fits, kernel {lines[0]['arch']}",
                      flush=True)
        time.sleep(1)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--worker")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--orders", default="3,4,5,6,7,8,9,10,11,12")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--two-thread-orders", default=None,
                    help="orders of the 2-thread configuration (default: --orders)")
    ap.add_argument("--kernels", default=",".join(KERNELS),
                    help="OPENBLAS_CORETYPE values to try besides the default")
    args = ap.parse_args()
    if args.worker:
        worker(args.worker)
        return
    orders = [int(x) for x in args.orders.split(",")]
    quick = args.quick or os.environ.get("FRACAPPROX_BENCH_QUICK") == "1"
    job_cases = cases(quick, orders)
    two = ([int(x) for x in args.two_thread_orders.split(",")] if args.two_thread_orders
           else orders)
    base = {"OPENBLAS_NUM_THREADS": "1"}
    configs = [("default, 1 thread", {**base}, job_cases),
               ("default, 2 threads", {"OPENBLAS_NUM_THREADS": "2"}, cases(quick, two))]
    configs += [(f"{k}, 1 thread", {**base, "OPENBLAS_CORETYPE": k}, job_cases)
                for k in args.kernels.split(",") if k]
    env0 = {k: v for k, v in os.environ.items() if k != "OPENBLAS_CORETYPE"}
    os.environ.clear()
    os.environ.update(env0)
    t0 = time.perf_counter()
    res = run(configs, args.jobs)
    report(res, job_cases, time.perf_counter() - t0)


def report(res, job_cases, wall):
    import csv
    import math

    RESULTS.mkdir(exist_ok=True)
    archs = {name: lines[0]["arch"] for name, lines in res.items()}
    # a kernel that runs the same code as the default one is not another machine
    default_arch = archs.get("default, 1 thread")
    rows, table = [], []
    for ex, v, o, n in job_cases:
        cells = {}
        for name, lines in res.items():
            for r in lines[1:]:
                if (r["example"], r["v"], r["outputs"], r["order"]) == (ex, v, o, n):
                    cells[name] = r
                    rows.append({"config": name, "kernel": "/".join(archs[name]), **r})
        exc = [f"{k}: {r['exception']}" for k, r in cells.items() if "exception" in r]
        ok = [r for r in cells.values() if "exception" not in r]

        def spread(key, ok=ok):
            vals = [float(r[key]) for r in ok if math.isfinite(float(r[key]))]
            return (max(vals) - min(vals)) / min(vals) if vals and min(vals) > 0 else 0.0

        states = sorted({r["states"] for r in ok})
        mp = all(r["stable"] and r["minimum_phase"] for r in ok)
        dy = [float(r["dy"]) for r in ok]
        du = [float(r["du"]) for r in ok if o == "yu"]
        table.append(f"| Example {ex}, v = {v} | {'y' if o == 'y' else 'y+u'} | {n} | "
                     + (f"{min(dy):.3e} - {max(dy):.3e}" if dy else "-") + " | "
                     + (f"{spread('dy'):.1e}" if dy else "-") + " | "
                     + (f"{min(du):.3e} - {max(du):.3e} | {spread('du'):.1e}" if du
                        else "- | -") + f" | {states} | {'yes' if mp else 'NO'} | "
                     + ("; ".join(exc) if exc else "none") + " |")
    with (RESULTS / "bench_reproducibility.csv").open("w", newline="") as fh:
        keys = sorted({k for r in rows for k in r})
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    head = ["Configurations (kernel as threadpoolctl reports it):", ""]
    for name, a in archs.items():
        same = " (the default kernel's code: not another machine)" if (
            name != "default, 1 thread" and a == default_arch and "thread" in name
            and "default" not in name) else ""
        head.append(f"- {name}: {'/'.join(a)}{same}")
    head += ["", f"Wall time {wall / 60:.1f} min.", "",
             "| loop | outputs | order | max abs dy (range) | spread dy | max abs du (range) | "
             "spread du | states | stable, MP | exceptions |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    text = "\n".join(head + table) + "\n"
    (RESULTS / "bench_reproducibility.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
