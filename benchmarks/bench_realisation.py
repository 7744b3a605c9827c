"""Benchmark: realisation accuracy and closed-loop error versus order (issue 5).

1. For fits of the Example 1 canceller (v = 20, ``approximate(..., "optimal")`` on the
   automatic loop band) of orders 6 .. 20: max relative deviation of the
   ``"modal"``, ``"balanced"`` and ``"controllable"`` state-space forms from the
   pole-residue sum over 1e-4 .. 1e5 rad/s (2000 points), and the 2-norm
   condition number of each form's ``A``.
2. Closed-loop max |y_approx - y_exact| (and |u| after 0.01 s) versus order for
   Example 1 (v = 20, C2 = 0.1 + 0.5 s, t in [0, 40] s, dt = 0.01) and
   Example 2 (v = 5, C2 = 5 + 2 s, t in [0, 6] s, dt = 0.001), automatic band.
3. Second-order sections at dt = 1e-3 and 1e-4 (Tustin): max relative error of the
   SOS frequency response against the discrete state space, for fracapprox's
   first-order real sections and for ``scipy.signal.zpk2sos`` pairing.

Writes ``benchmarks/results/bench_realisation.csv`` and prints tables. Timings
are for information only. Run: ``python benchmarks/bench_realisation.py``.
"""

from __future__ import annotations

import csv
import os
import pathlib
import platform
import time
import warnings

import control
import numpy as np
import scipy.signal

import fracapprox as fa
from fracapprox.approx._statespace import pole_residue_response, ss_from_pole_residue
from fracapprox.validation._order import loop_band

OUT = pathlib.Path(__file__).resolve().parent / "results" / "bench_realisation.csv"
W = np.geomspace(1e-4, 1e5, 2000)


def _forms(rows):
    G = fa.plants.example1()
    C1, _ = fa.partial_cancel(G, 20)
    C2 = fa.pid(0.1, kd=0.5)
    t = np.linspace(0, 40, 4001)
    band = loop_band(G, C2, C1, t)
    print(f"1. state-space forms of C1 fits (Example 1, v = 20), band {band}")
    print(f"{'order':>5} {'modal':>9} {'balanced':>9} {'ctrl':>9} {'cond A bal':>11} "
          f"{'cond A ctrl':>11}")
    for n in range(6, 21, 2):
        a = fa.approximate(C1, order=n, band=band)
        ref = pole_residue_response(a.poles, a.residues, a.direct, 1j * W)
        out = {}
        for form in ("modal", "balanced", "controllable"):
            sys = ss_from_pole_residue(a.poles, a.residues, a.direct, form=form)
            h = np.asarray(sys(1j * W)).ravel()
            out[form] = (float(np.max(np.abs(h / ref - 1))), float(np.linalg.cond(sys.A)))
        print(f"{n:>5} {out['modal'][0]:>9.1e} {out['balanced'][0]:>9.1e} "
              f"{out['controllable'][0]:>9.1e} {out['balanced'][1]:>11.1e} "
              f"{out['controllable'][1]:>11.1e}")
        for form, (err, cond) in out.items():
            rows.append({"part": "forms", "case": f"ex1 v=20 {form}", "order": n,
                         "value1": err, "value2": cond, "note": "max rel dev / cond(A)"})


def _loops(rows):
    cases = [
        ("ex1", fa.plants.example1(), 20, fa.pid(0.1, kd=0.5), np.linspace(0, 40, 4001),
         range(6, 17, 2)),
        ("ex2", fa.plants.example2(), 5, fa.pid(5, kd=2), np.linspace(0, 6, 6001),
         range(6, 19, 2)),
    ]
    print("\n2. closed loop, approximated vs exact (automatic band)")
    print(f"{'case':>5} {'order':>5} {'max|dy|':>9} {'max|du|':>9} {'fit s':>6}")
    for name, G, v, C2, t, orders in cases:
        C1, _ = fa.partial_cancel(G, v)
        band = loop_band(G, C2, C1, t)
        exact = fa.closed_loop(G, C2 * C1).step(t)
        for n in orders:
            t0 = time.perf_counter()
            a = fa.approximate(C1, order=n, band=band)
            ft = time.perf_counter() - t0
            c = fa.compare(G, C2, C1, a, t, exact=exact)
            print(f"{name:>5} {n:>5} {c.max_abs_error['y']:>9.2e} {c.max_abs_error['u']:>9.2e} "
                  f"{ft:>6.2f}")
            rows.append({"part": "loop", "case": f"{name} v={v}", "order": n,
                         "value1": c.max_abs_error["y"], "value2": c.max_abs_error["u"],
                         "note": f"max|dy| / max|du| (t>=0.01); band {band[0]:.3g}-{band[1]:.3g}"})


def _sos(rows):
    C1 = fa.canceller(fa.nmp_zeros(fa.plants.example1())[0], 20)
    a = fa.approximate(C1, order=14, band=(7.2e-3, 1e3))
    print("\n3. SOS accuracy (Tustin), max rel error vs discrete state space, w in 1e-3..1e3")
    print(f"{'dt':>7} {'first-order real':>17} {'scipy zpk2sos':>14}")
    w = np.geomspace(1e-3, 1e3, 400)
    for dt in (1e-3, 1e-4):
        sd = fa.discretize(a, dt)
        ref = np.asarray(sd(np.exp(1j * w * dt))).ravel()
        ours = fa.to_sos(sd)
        _, h1 = scipy.signal.sosfreqz(ours, worN=w * dt)
        z = np.asarray(control.zeros(sd))
        p = np.linalg.eigvals(sd.A)
        # scipy pairing of the same zeros and poles, gain matched at mid band
        scipy_sos = scipy.signal.zpk2sos(z, p, 1.0)
        _, h2 = scipy.signal.sosfreqz(scipy_sos, worN=w * dt)
        h2 = h2 * (ref[len(w) // 2] / h2[len(w) // 2])
        e1 = float(np.max(np.abs(h1 / ref - 1)))
        e2 = float(np.max(np.abs(h2 / ref - 1)))
        print(f"{dt:>7.0e} {e1:>17.1e} {e2:>14.1e}")
        rows.append({"part": "sos", "case": f"dt={dt:g}", "order": 14, "value1": e1,
                     "value2": e2, "note": "fracapprox sections / scipy zpk2sos"})


def main() -> None:
    warnings.simplefilter("ignore", UserWarning)
    machine = f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, " \
              f"Python {platform.python_version()}"
    print(f"machine: {machine}\n")
    rows: list[dict] = []
    t0 = time.perf_counter()
    _forms(rows)
    _loops(rows)
    _sos(rows)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    with OUT.open("w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=["part", "case", "order", "value1", "value2", "note"])
        wr.writeheader()
        wr.writerows(rows)
    print(f"\nwrote {OUT} ({time.perf_counter() - t0:.0f} s; {machine})")


if __name__ == "__main__":
    main()
