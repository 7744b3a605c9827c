"""Benchmark: wall time of a loop-weighted fit, current package vs commit f1da4cf.

What it measures
----------------
The wall time (``time.perf_counter``) of one whole loop-weighted fit of Example 1's
canceller, with the current package and with the previous code, commit ``f1da4cf``
(whose time-domain polish took its Jacobians by central differences; the current one
uses exact modal sensitivities), and the ratio old / new of the median times, measured
in this one run::

    G = fa.plants.example1(); C2 = fa.pid(0.1, kd=0.5)
    C1 = fa.partial_cancel(G, 20)[0]
    a = fa.approximate(C1, order=n, loop=(G, C2), outputs=("y", "u"), horizon=40.0)

for ``n = 7`` and ``n = 10``. If the current package has ``fa.fit_in_loop``, the new
side times ``fa.fit_in_loop(C1, G, C2, n, outputs=("y", "u"), horizon=40.0)`` instead
(the ``api`` column says which call was timed; the old side always times
``approximate``).

How
---
Each timed call runs in its own fresh subprocess of the same interpreter
(``/work/main/.venv/bin/python``) with ``PYTHONPATH`` set to the package root
(``/work/main`` for the new code, the git worktree ``/tmp/old22`` of ``f1da4cf`` for the
old; the subprocess checks that ``fracapprox.__file__`` lies under that root) and
``OPENBLAS_NUM_THREADS=1``. Only the call is timed (imports and building ``G``, ``C2``,
``C1`` are not), so first-call costs inside the package count on both sides alike.
Old and new alternate (old, new, old, new, ...), ``--repeats`` times each (default 3),
and the medians are reported. Before the first timed call the script waits until the
1-minute load average is below 1.5 (up to 15 minutes; it then goes on and says so), and
the load average at the start of each timed call is written to the csv. The CPU time of
the call's process (``time.process_time``, one BLAS thread) is recorded beside the wall
time: on a shared machine a process may get a fraction of a core, and the CPU-time ratio
is then the steadier figure.

Errors are measured independently of the fits' own records: each fit's ``.ss()`` is
saved and one more subprocess with the current package computes
``fa.compare(G, C2, C1, ss, np.linspace(0, 40, 4001))`` for all of them
(``max_abs_error["y"]``, ``["u"]``; the same exact response and ``u`` window for old and
new). The csv also keeps each side's own ``compare`` on its ``Approximation`` and, where
present, ``a.info["polish"]``: iterations, simulations, the polish's own time, why it
stopped and whether it was kept. Timing never fails the script: a failed or timed-out
call is recorded as such.

Writes ``benchmarks/results/bench_polish_speed.csv`` (one row per timed call) and prints
a markdown table of the medians.

Run: ``.venv/bin/python benchmarks/bench_polish_speed.py`` from ``/work/main``
(``--repeats N``, ``--orders 7 10``, ``--old-root /tmp/old22``; create the old tree with
``git -C /work/main worktree add /tmp/old22 f1da4cf``).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from _results import write_csv  # noqa: E402

NEW_ROOT = HERE.parent
OLD_ROOT = pathlib.Path("/tmp/old22")
OLD_COMMIT = "f1da4cf"
PYTHON = NEW_ROOT / ".venv" / "bin" / "python"
MARK = "@@RESULT@@ "
LOAD_QUIET = 1.5
LOAD_WAIT_S = 900.0
CALL_TIMEOUT_S = 1800.0
#: run_all.py hang guard (s): up to 15 min waiting for a quiet machine, then about 7 min
#: of fits on 2 cores (the order-10 fits take 45-75 s each).
HANG_GUARD_S = 2700
T_END = 40.0

WORKER = r"""
import json, os, sys, time, warnings
import numpy as np
root = os.path.realpath(sys.argv[1]); order = int(sys.argv[2]); out = sys.argv[3]
import fracapprox as fa
f = os.path.realpath(fa.__file__)
if not f.startswith(root + os.sep):
    raise SystemExit(f"fracapprox imported from {f}, not under {root}")
G = fa.plants.example1(); C2 = fa.pid(0.1, kd=0.5); C1 = fa.partial_cancel(G, 20)[0]
new_api = os.environ.get("BENCH_SIDE") == "new" and hasattr(fa, "fit_in_loop")
load = os.getloadavg()[0]
with warnings.catch_warnings(record=True) as w:
    warnings.simplefilter("always")
    t0 = time.perf_counter(); c0 = time.process_time()
    if new_api:
        a = fa.fit_in_loop(C1, G, C2, order, outputs=("y", "u"), horizon=40.0)
    else:
        a = fa.approximate(C1, order=order, loop=(G, C2), outputs=("y", "u"),
                           horizon=40.0)
    wall = time.perf_counter() - t0; cpu = time.process_time() - c0
rec = {"api": "fit_in_loop" if new_api else "approximate", "file": f,
       "load_start": load, "wall_s": wall, "cpu_s": cpu, "states": int(a.ss().nstates),
       "warnings": sorted({type(x.message).__name__ for x in w})}
p = a.info.get("polish") or {}
for k in ("iterations", "simulations", "time_s", "stopped", "kept", "skipped"):
    if k in p:
        rec["polish_" + k] = p[k] if isinstance(p[k], (int, float, bool)) else str(p[k])
c = fa.compare(G, C2, C1, a, np.linspace(0, 40, 4001))
rec["own_err_y"] = float(c.max_abs_error["y"]); rec["own_err_u"] = float(c.max_abs_error["u"])
s = a.ss()
np.savez(out, A=s.A, B=s.B, C=s.C, D=s.D)
print("@@RESULT@@ " + json.dumps(rec))
"""

JUDGE = r"""
import json, os, sys
import control, numpy as np
import fracapprox as fa
root = os.path.realpath(sys.argv[1])
f = os.path.realpath(fa.__file__)
if not f.startswith(root + os.sep):
    raise SystemExit(f"fracapprox imported from {f}, not under {root}")
G = fa.plants.example1(); C2 = fa.pid(0.1, kd=0.5); C1 = fa.partial_cancel(G, 20)[0]
t = np.linspace(0, 40, 4001)
from fracapprox.responses._loop import closed_loop
from fracapprox.exact._fractf import frac
exact = closed_loop(G, frac(C2) * frac(C1)).step(t)
res = {}
for path in sys.argv[2:]:
    try:
        z = np.load(path)
        c = fa.compare(G, C2, C1, control.ss(z["A"], z["B"], z["C"], z["D"]), t,
                       exact=exact)
        res[path] = [float(c.max_abs_error["y"]), float(c.max_abs_error["u"])]
    except Exception as exc:  # a benchmark measures: record, do not fail
        res[path] = repr(exc)
print("@@RESULT@@ " + json.dumps(res))
"""


def _env(root: pathlib.Path, side: str) -> dict:
    env = dict(os.environ)
    env.update(PYTHONPATH=str(root), OPENBLAS_NUM_THREADS="1", BENCH_SIDE=side)
    return env


def _run(code: str, args: list[str], root: pathlib.Path, side: str, timeout: float):
    """Run ``code`` in a subprocess; its ``MARK`` line as a dict, or ``{"error": ...}``."""
    try:
        p = subprocess.run([str(PYTHON), "-c", code, str(root), *args], env=_env(root, side),
                           capture_output=True, text=True, timeout=timeout,
                           cwd=tempfile.gettempdir())
    except subprocess.TimeoutExpired:
        return {"error": f"timed out after {timeout:g} s"}
    for line in reversed(p.stdout.splitlines()):
        if line.startswith(MARK):
            return json.loads(line[len(MARK):])
    tail = (p.stderr.strip().splitlines() or ["no output"])[-1]
    return {"error": f"exit {p.returncode}: {tail}"}


def wait_quiet(limit: float = LOAD_QUIET, max_wait: float = LOAD_WAIT_S) -> tuple[float, float]:
    """Poll the 1-minute load average until below ``limit``: (waited s, load)."""
    t0 = time.monotonic()
    while True:
        load = os.getloadavg()[0]
        waited = time.monotonic() - t0
        if load < limit or waited >= max_wait:
            return waited, load
        time.sleep(10.0)


def _git(root: pathlib.Path, *args: str) -> str:
    try:
        return subprocess.run(["git", "-C", str(root), *args], capture_output=True,
                              text=True, timeout=30).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "?"


def _fmt(x, spec: str) -> str:
    return format(x, spec) if isinstance(x, (int, float)) else "-"


def _median(rows: list[dict], key: str):
    vals = [r[key] for r in rows if isinstance(r.get(key), (int, float))
            and not isinstance(r.get(key), bool)]
    return statistics.median(vals) if vals else None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--orders", type=int, nargs="+", default=[7, 10])
    ap.add_argument("--old-root", type=pathlib.Path, default=OLD_ROOT)
    ap.add_argument("--max-wait", type=float, default=LOAD_WAIT_S)
    args = ap.parse_args(argv)
    roots = {"old": args.old_root.resolve(), "new": NEW_ROOT}
    head = _git(NEW_ROOT, "rev-parse", "--short", "HEAD")
    dirty = _git(NEW_ROOT, "status", "--porcelain", "--", "fracapprox")
    old_head = _git(roots["old"], "rev-parse", "--short", "HEAD")
    print(f"new: {NEW_ROOT} at {head}" + (" (fracapprox/ has uncommitted changes)"
                                           if dirty else ""))
    print(f"old: {roots['old']} at {old_head} (expected {OLD_COMMIT})")

    waited, load = wait_quiet(max_wait=args.max_wait)
    print(f"load average {load:.2f} after waiting {waited:.0f} s"
          + ("" if load < LOAD_QUIET else f" (still >= {LOAD_QUIET}: timing anyway)"))

    rows: list[dict] = []
    with tempfile.TemporaryDirectory() as tmp:
        for order in args.orders:
            for rep in range(args.repeats):
                for side in ("old", "new"):
                    npz = os.path.join(tmp, f"{side}_{order}_{rep}.npz")
                    r = _run(WORKER, [str(order), npz], roots[side], side, CALL_TIMEOUT_S)
                    row = {"order": order, "side": side, "repeat": rep,
                           "commit": old_head if side == "old" else head,
                           "tree_dirty": bool(dirty) if side == "new" else False,
                           "api": r.get("api", ""), "load_start": r.get("load_start"),
                           "wall_s": r.get("wall_s"), "cpu_s": r.get("cpu_s"),
                           "states": r.get("states"),
                           "polish_iterations": r.get("polish_iterations"),
                           "polish_simulations": r.get("polish_simulations"),
                           "polish_time_s": r.get("polish_time_s"),
                           "polish_stopped": r.get("polish_stopped", ""),
                           "polish_kept": r.get("polish_kept", ""),
                           "err_y": None, "err_u": None,
                           "own_err_y": r.get("own_err_y"), "own_err_u": r.get("own_err_u"),
                           "warnings": " ".join(r.get("warnings", [])),
                           "error": r.get("error", ""), "_npz": npz}
                    rows.append(row)
                    print(f"  order {order} {side} #{rep}: "
                          f"{_fmt(row['wall_s'], '.2f')} s wall, "
                          f"{_fmt(row['cpu_s'], '.2f')} s CPU "
                          f"(load {_fmt(row['load_start'], '.2f')})"
                          + (f" ERROR {row['error']}" if row["error"] else ""), flush=True)
        done = [r["_npz"] for r in rows if not r["error"]]
        judged = _run(JUDGE, done, NEW_ROOT, "new", CALL_TIMEOUT_S) if done else {}
    for r in rows:
        v = judged.get(r.pop("_npz"))
        if isinstance(v, list):
            r["err_y"], r["err_u"] = v
        elif v is not None:
            r["error"] = (r["error"] + "; " if r["error"] else "") + f"compare: {v}"
    out = write_csv("bench_polish_speed.csv", rows)

    lines = ["| order | side | api | states | median wall (s) | old/new wall | "
             "median CPU (s) | old/new CPU | max abs dy | max abs du | polish it. | "
             "polish sims |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for order in args.orders:
        med = {s: _median([r for r in rows if r["order"] == order and r["side"] == s],
                          "wall_s") for s in ("old", "new")}
        ratio = med["old"] / med["new"] if med["old"] and med["new"] else None
        cpu = {s: _median([r for r in rows if r["order"] == order and r["side"] == s],
                          "cpu_s") for s in ("old", "new")}
        cratio = cpu["old"] / cpu["new"] if cpu["old"] and cpu["new"] else None
        for side in ("old", "new"):
            sel = [r for r in rows if r["order"] == order and r["side"] == side]
            api = ", ".join(sorted({r["api"] for r in sel if r["api"]})) or "-"
            states = ", ".join(sorted({str(r["states"]) for r in sel if r["states"]})) or "-"
            lines.append(
                f"| {order} | {side} | {api} | {states} | {_fmt(med[side], '.2f')} | "
                f"{_fmt(ratio, '.2f') if side == 'new' else ''} | "
                f"{_fmt(cpu[side], '.2f')} | {_fmt(cratio, '.2f') if side == 'new' else ''} | "
                f"{_fmt(_median(sel, 'err_y'), '.2e')} | {_fmt(_median(sel, 'err_u'), '.2e')} | "
                f"{_fmt(_median(sel, 'polish_iterations'), 'g')} | "
                f"{_fmt(_median(sel, 'polish_simulations'), 'g')} |")
    print()
    print("\n".join(lines))
    print(f"\n(medians of {args.repeats} alternated runs; errors by the current "
          f"fa.compare on np.linspace(0, 40, 4001); wrote {out})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
