"""Speed of ``fa.design`` and ``fa.choose_order`` against release 0.1.0, in the same run.

Each timed call runs in a fresh subprocess (``python -c``), once with this checkout's
``fracapprox`` (child working directory: the repository root) and once with release
0.1.0's (commit ``421eb0f``: ``$FRACAPPROX_OLD`` if set, else extracted by ``git archive``
into a temporary folder), old and new interleaved so that both see the same load. A
child reports its wall time and its CPU time (``time.process_time``: all threads of
the process), and the result it found; the ratios old / new are printed and written
to ``benchmarks/results/bench_speed.csv``. On a shared machine the CPU-time ratio is
the steadier figure; both are reported, neither is judged.

* ``design``: ``fa.design(fa.plants.example1(), controller="pd")`` (defaults), with the
  found design's ITAE, 2 % settling time, undershoot and evaluation count.
* ``choose_order``: Example 1 (``v = 20``, ``C2 = 0.1 + 0.5 s``, ``t = linspace(0, 40,
  4001)``), ``tol = 1e-3``, on ``y`` alone (``outputs=("y",)`` where the code has it: 0.1.0
  judged ``y`` only), defaults otherwise; the order found and the fit times.

Run: ``python benchmarks/bench_speed.py [--quick] [--repeats N]`` (``--quick``: one
choose_order pair, design with ``v=20, maxfev=10, polish_maxfev=10`` -- not the
figure of ``docs/speed.md``). The fa.step / closed_loop figures are in
``benchmarks/bench_speed_responses.py``.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import pathlib
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parent
RESULTS = HERE / "results"
OLD_COMMIT = "421eb0f"
#: run_all.py hang guard (s): 0.1.0's design alone takes 4-5 min idle, 15 on a loaded machine.
HANG_GUARD_S = 5400

_CHILD = r"""
import json, time, warnings, numpy as np, fracapprox as fa
warnings.simplefilter("ignore")
kind, quick = {kind!r}, {quick!r}
G = fa.plants.example1()
w0, c0 = time.perf_counter(), time.process_time()
if kind == "design":
    kw = dict(v=20, maxfev=10, polish_maxfev=10) if quick else {{}}
    d = fa.design(G, controller="pd", **kw)
    m = d.metrics
    out = dict(itae=m["itae"], settling_time=m["settling_time"], undershoot=m["undershoot"],
               v=list(d.v), params={{k: float(x) for k, x in d.params.items()}},
               feasible=bool(d.feasible),
               evaluations=sum(1 for c in d.history if c.status == "ok"),
               fine_evaluations=sum(1 for c in d.history
                                    if c.status == "ok" and getattr(c, "grid", "fine") == "fine"))
else:
    C1, P = fa.partial_cancel(G, 20)
    C2 = fa.pid(0.1, kd=0.5)
    t = np.linspace(0, 40, 4001)
    # y alone, as 0.1.0 judged it (the default now holds u too; 0.1.0 has no outputs=)
    import inspect
    kw = ({"outputs": ("y",)} if "outputs" in inspect.signature(fa.choose_order).parameters
          else {})
    ch = fa.choose_order(G, C2, C1, t, tol=1e-3, **kw)
    out = dict(order=int(ch.order), met=bool(ch.met), err_y=float(ch.table[-1]["err_y"]),
               fit_time_s=float(sum(r["fit_time_s"] for r in ch.table)),
               orders_tried=[int(r["order"]) for r in ch.table])
out["wall_s"] = time.perf_counter() - w0
out["cpu_s"] = time.process_time() - c0
out["fracapprox"] = fa.__file__
print("RESULT " + json.dumps(out))
"""


def old_checkout() -> pathlib.Path:
    """Release 0.1.0's source tree (``$FRACAPPROX_OLD`` or a ``git archive`` of 421eb0f)."""
    env = os.environ.get("FRACAPPROX_OLD")
    if env:
        return pathlib.Path(env)
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="fracapprox-0.1.0-"))
    archive = subprocess.run(["git", "-C", str(REPO), "archive", OLD_COMMIT],
                             check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(tmp)], input=archive, check=True)
    return tmp


def run(kind: str, cwd: pathlib.Path, quick: bool) -> dict:
    code = _CHILD.format(kind=kind, quick=quick)
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONDONTWRITEBYTECODE="1")
    env.pop("PYTHONPATH", None)
    p = subprocess.run([sys.executable, "-c", code], cwd=cwd, env=env, capture_output=True,
                       text=True)
    line = [x for x in p.stdout.splitlines() if x.startswith("RESULT ")]
    if p.returncode or not line:
        raise RuntimeError(f"{kind} in {cwd} failed:\n{p.stdout}\n{p.stderr}")
    out = json.loads(line[-1][7:])
    if not out["fracapprox"].startswith(str(cwd)):
        raise RuntimeError(f"{kind}: imported {out['fracapprox']}, expected one under {cwd}")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--repeats", type=int, default=None,
                    help="old/new pairs of choose_order (default 3, quick 1); design: 1 pair")
    ap.add_argument("--only", choices=("design", "choose_order"), default=None)
    args = ap.parse_args()
    quick = args.quick or os.environ.get("FRACAPPROX_BENCH_QUICK") == "1"
    reps = args.repeats or (1 if quick else 3)
    old = old_checkout()
    print(f"old (0.1.0): {old}\nnew: {REPO}\nquick: {quick}", flush=True)
    rows = []
    plan = [("choose_order", reps), ("design", 1)]
    for kind, n in plan:
        if args.only and kind != args.only:
            continue
        for i in range(n):
            for label, cwd in (("0.1.0", old), ("new", REPO)) if i % 2 == 0 else \
                    (("new", REPO), ("0.1.0", old)):
                r = run(kind, cwd, quick)
                r.update(kind=kind, version=label, pair=i)
                rows.append(r)
                print(f"{kind:12s} {label:6s} pair {i}: wall {r['wall_s']:7.1f} s  cpu "
                      f"{r['cpu_s']:7.1f} s  " + ", ".join(
                          f"{k}={r[k]}" for k in ("order", "itae", "settling_time",
                                                   "undershoot", "evaluations") if k in r),
                      flush=True)
    RESULTS.mkdir(exist_ok=True)
    csv_path = RESULTS / "bench_speed.csv"
    if args.only and csv_path.exists():  # keep the other call's rows of an earlier run
        with open(csv_path, newline="") as f:
            kept = [r for r in csv.DictReader(f) if r["kind"] != args.only]
        for r in kept:
            for k in ("wall_s", "cpu_s", "itae", "settling_time", "undershoot", "err_y"):
                if r.get(k):
                    r[k] = float(r[k])
        rows = kept + rows
    keys = ["kind", "version", "pair", "wall_s", "cpu_s", "order", "met", "err_y",
            "fit_time_s", "itae", "settling_time", "undershoot", "v", "params", "feasible",
            "evaluations", "fine_evaluations"]
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in keys})
    print("\n| call | 0.1.0 wall / cpu (s) | new wall / cpu (s) | ratio wall | ratio cpu | "
          "result 0.1.0 | result new |")
    print("|---|---|---|---|---|---|---|")
    for kind in ("design", "choose_order"):
        o = [r for r in rows if r["kind"] == kind and r["version"] == "0.1.0"]
        n = [r for r in rows if r["kind"] == kind and r["version"] == "new"]
        if not o or not n:
            continue
        ow, oc = sum(r["wall_s"] for r in o), sum(r["cpu_s"] for r in o)
        nw, nc = sum(r["wall_s"] for r in n), sum(r["cpu_s"] for r in n)

        def res(r, kind=kind):
            if kind == "design":
                return (f"ITAE {r['itae']:.2f}, settling {r['settling_time']:.1f} s, "
                        f"undershoot {100 * r['undershoot']:.2f} %, v={r['v']}, "
                        f"{r['evaluations']} evals")
            return f"order {r['order']}, err_y {r['err_y']:.2e}"

        print(f"| {kind} (sum of {len(o)}) | {ow:.1f} / {oc:.1f} | {nw:.1f} / {nc:.1f} | "
              f"{ow / nw:.2f}x | {oc / nc:.2f}x | {res(o[0])} | {res(n[0])} |")


if __name__ == "__main__":
    main()
