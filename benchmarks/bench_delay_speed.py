"""Speed of the exact step of a dead-time loop against python-control's Pade simulation.

``fa.closed_loop(G, C).step(t)`` (``y`` and ``u``, 4000 points over 10 dead times) of three
standard dead-time loops, as a ratio to python-control simulating the same loop with the
delay replaced by ``control.pade(tau, 10)`` (``control.feedback(Gp * C, 1)`` and
``control.feedback(C, Gp)``, two ``control.step_response`` calls at the same points; the
models are built inside the timed call, as a user would):

* ``fopdt-pi``: ``exp(-s) / (s + 1)`` under the SIMC PI ``0.5 (1 + 1/s)`` (its zero cancels
  the lag);
* ``inverse-pi``: ``(1 - s/2) exp(-s) / ((s + 1)(s/2 + 1))`` under ``0.4 (1 + 1/(1.5 s))``;
* ``fractional-p``: ``exp(-0.5 s) / (s^0.5 + 1)`` under ``Kp = 2``. python-control has no
  ``s^0.5``: its side simulates ``fa.approximate(1/(s^0.5 + 1), order=10,
  band=(1e-3, 1e3))`` (built once, outside the timing) times the Pade model, so its error
  is that of both models.

In one run, interleaved (rounds of: exact, python-control), ``REPEATS`` timings each per
round, the medians of all in wall time (``time.perf_counter``) and CPU time
(``time.process_time``; on the shared machine the CPU ratio is the figure to read). Also:
the exact side's largest error estimate (``max(error_y)``, ``max(error_u)``: bounds) and
the Pade simulation's actual largest error against the exact answer.

``--before DIR``: also time another checkout of the package (``DIR`` on ``PYTHONPATH`` in a
child process), alternating children of both checkouts in the same run, and report the
ratio of each (the before/after table of ``docs/dead-time.md``).

Run: ``PYTHONPATH=. python benchmarks/bench_delay_speed.py [--quick] [--before DIR]``
(``--quick``: 1 round of 3 repeats instead of 3 of 5; writes ``results/bench_delay_speed.csv``).
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
QUICK = "--quick" in sys.argv or os.environ.get("FRACAPPROX_BENCH_QUICK") == "1"
REPEATS = 3 if QUICK else 5
ROUNDS = 1 if QUICK else 3
CASES = ("fopdt-pi", "inverse-pi", "fractional-p")


def _case(name: str):
    """``(G, C, tau, pade_side)``: the exact loop and python-control's rational model."""
    import control as ct

    import fracapprox as fa

    s = fa.s
    if name == "fopdt-pi":
        G0, C, tau = 1 / (s + 1), 0.5 * (1 + 1 / s), 1.0
        g_ct, c_ct = ct.tf([1], [1, 1]), ct.tf([0.5, 0.5], [1, 0])
    elif name == "inverse-pi":
        G0, C, tau = (1 - s / 2) / ((s + 1) * (0.5 * s + 1)), 0.4 * (1 + 1 / (1.5 * s)), 1.0
        g_ct = ct.tf([-0.5, 1], np.polymul([1, 1], [0.5, 1]))
        c_ct = ct.tf([0.6, 0.4], [1.5, 0])
    elif name == "fractional-p":
        G0, C, tau = 1 / (s**0.5 + 1), fa.FracTF(2.0, 1), 0.5
        g_ct = fa.approximate(G0, order=10, band=(1e-3, 1e3)).ss()
        c_ct = ct.tf([2.0], [1])
    else:
        raise ValueError(name)
    return fa.delay(tau) * G0, C, tau, (g_ct, c_ct)


def _pade_step(g_ct, c_ct, tau, t):
    import control as ct

    num, den = ct.pade(tau, 10)
    Gp = g_ct * ct.tf(num, den)
    y = ct.step_response(ct.feedback(Gp * c_ct, 1), T=t).outputs
    u = ct.step_response(ct.feedback(c_ct, Gp), T=t).outputs
    return np.asarray(y).ravel(), np.asarray(u).ravel()


def _timed(fn) -> tuple[float, float]:
    t0, c0 = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - t0, time.process_time() - c0


def measure(name: str, rounds: int = ROUNDS, repeats: int = REPEATS) -> dict:
    """Both sides of one case in this process (module docstring)."""
    import warnings

    import fracapprox as fa

    G, C, tau, (g_ct, c_ct) = _case(name)
    t = np.linspace(0.0, 10 * tau, 4000)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = fa.closed_loop(G, C).step(t)  # also warms the caches of both sides
    yp, up = _pade_step(g_ct, c_ct, tau, t)
    ex, pc = [], []
    for _ in range(rounds):
        for _ in range(repeats):
            ex.append(_timed(lambda: fa.closed_loop(G, C).step(t)))
        for _ in range(repeats):
            pc.append(_timed(lambda: _pade_step(g_ct, c_ct, tau, t)))
    y, u = np.asarray(r.outputs["y"]), np.asarray(r.outputs["u"])
    return {
        "case": name, "fracapprox": fa.__file__,
        "exact_wall_s": float(np.median([w for w, _ in ex])),
        "exact_cpu_s": float(np.median([c for _, c in ex])),
        "pade_wall_s": float(np.median([w for w, _ in pc])),
        "pade_cpu_s": float(np.median([c for _, c in pc])),
        "max_est_y": float(np.max(r.error_y)), "max_est_u": float(np.max(r.error_u)),
        "pade_err_y": float(np.max(np.abs(yp - y))), "pade_err_u": float(np.max(np.abs(up - u))),
        "warnings": len(caught),
    }


def _child(path: str, name: str, rounds: int) -> dict:
    env = dict(os.environ, PYTHONPATH=path)
    out = subprocess.run([sys.executable, __file__, "--child", name, str(rounds)], env=env,
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _ratio(row: dict) -> tuple[float, float]:
    return row["exact_wall_s"] / row["pade_wall_s"], row["exact_cpu_s"] / row["pade_cpu_s"]


def main() -> None:
    from _results import write_csv

    before = sys.argv[sys.argv.index("--before") + 1] if "--before" in sys.argv else None
    here = str(HERE.parent)
    sides = [("before", before), ("after", os.environ.get("PYTHONPATH") or here)] if before \
        else [("this", os.environ.get("PYTHONPATH") or here)]
    rows = []
    for name in CASES:
        got: dict[str, list[dict]] = {k: [] for k, _ in sides}
        for _ in range(ROUNDS):  # children alternate: before, after, before, after, ...
            for label, path in sides:
                got[label].append(_child(path, name, 1))
        for label, _ in sides:
            rs = got[label]
            row = dict(rs[0])
            for key in ("exact_wall_s", "exact_cpu_s", "pade_wall_s", "pade_cpu_s"):
                row[key] = float(np.median([x[key] for x in rs]))
            row["side"] = label
            row["ratio_wall"], row["ratio_cpu"] = _ratio(row)
            rows.append(row)
    print("| loop | side | exact wall / CPU (s) | Pade wall / CPU (s) | ratio wall | ratio CPU "
          "| exact max estimate y / u | Pade actual max error y / u | warnings |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['case']} | {r['side']} | {r['exact_wall_s']:.3f} / {r['exact_cpu_s']:.3f} "
              f"| {r['pade_wall_s']:.3f} / {r['pade_cpu_s']:.3f} | {r['ratio_wall']:.2f}x "
              f"| {r['ratio_cpu']:.2f}x | {r['max_est_y']:.1e} / {r['max_est_u']:.1e} "
              f"| {r['pade_err_y']:.1e} / {r['pade_err_u']:.1e} | {r['warnings']} |")
    print(f"\n(medians of {ROUNDS} rounds x {REPEATS} repeats; each round a fresh process per "
          f"side; load average {os.getloadavg()[0]:.1f} at the end)")
    keys = ["case", "side", "exact_wall_s", "exact_cpu_s", "pade_wall_s", "pade_cpu_s",
            "ratio_wall", "ratio_cpu", "max_est_y", "max_est_u", "pade_err_y", "pade_err_u",
            "warnings", "fracapprox"]
    write_csv("bench_delay_speed.csv", [{k: r[k] for k in keys} for r in rows])


if __name__ == "__main__":
    if "--child" in sys.argv:
        i = sys.argv.index("--child")
        print(json.dumps(measure(sys.argv[i + 1], int(sys.argv[i + 2]))))
    else:
        main()
