"""Partial cancellation of an unstable pole: does it help? (docs/unstable-poles.md)

Plant ``fa.plants.unstable_nmp()``: ``G = (1 - s/6) / ((1 - s)(1 + s/2))`` (unstable pole
p = 1, right-half-plane zero z = 6). Controller ``C = C2 * Q_{1,v}`` with
``Q_{1,v} = fa.pole_canceller(1, v)`` (v = 1: no cancellation) and ``C2`` a PI
(``kp + ki/s``) or a PID with derivative filter (``kp + ki/s + kd s/(0.02 s + 1)``).

For each structure and v, two tunings by Nelder-Mead from ``STARTS`` seeded random starts
(plus the gains already found for the neighbouring v and the other structure)
(internally stable loops only; the loop is judged on the exact frequency response on
``OMEGA`` and by ``ClosedLoop.internally_stable``):

* ``minMs``: the smallest peak sensitivity ``Ms = max |S(jw)|`` found;
* ``maxki``: the largest integral gain ``|ki|`` with ``Ms <= 2`` (load-disturbance
  rejection: the integrated error of a unit input-disturbance step is ``1/|ki|``).

For each ``maxki`` design: ``Mt = max |T|``, the margins of ``fa.margins(C G)``, the
noise-to-control gain ``|CS(j 100)|``, and from the exact time responses on
``t = 0..40 s`` (``ClosedLoop.response``): step overshoot / undershoot / settling time, the
peak and the IAE of ``y`` after a unit input-disturbance step. The search is local and
seeded: the figures are what was found, not proven optima.

Run: ``python benchmarks/unstable_poles_table.py`` (about 8 minutes on 2 cores); writes
``benchmarks/results/unstable_poles_table.csv`` and prints the Markdown table of the docs page.
"""

from __future__ import annotations

import csv
import pathlib
import time
import warnings

import numpy as np
from scipy.optimize import minimize

import fracapprox as fa

HERE = pathlib.Path(__file__).resolve().parent
OUT = HERE / "results" / "unstable_poles_table.csv"
OMEGA = np.geomspace(1e-3, 1e4, 3000)
TAU = 0.02
MS_MAX = 2.0
STARTS = 6
VS = (1, 2, 3, 4, 6, 10)
T = np.linspace(0.0, 40.0, 2001)


def loop(x, v: int, structure: str) -> fa.ClosedLoop:
    kp, ki = x[0], x[1]
    kd = x[2] if structure == "PID" else 0.0
    C2 = fa.pid(kp, ki, kd, tau=TAU)
    return fa.closed_loop(fa.plants.unstable_nmp(), C2 * fa.pole_canceller(1.0, v))


def peak_s(L: fa.ClosedLoop) -> float:
    Lw = (L.G * L.C)(1j * OMEGA)
    return float(np.max(np.abs(1.0 / (1.0 + Lw))))


def tune(v: int, structure: str, rng, seeds: list) -> dict:
    def ms_obj(x):
        L = loop(x, v, structure)
        return peak_s(L) if L.internally_stable else 1e3

    def ki_obj(x):
        L = loop(x, v, structure)
        return x[1] + 10 * max(0.0, peak_s(L) - MS_MAX) if L.internally_stable else 1e3

    best = {"minMs": None, "maxki": None}
    starts = []
    for _ in range(STARTS):
        x0 = [-rng.uniform(0.3, 3.0), -rng.uniform(0.01, 1.0)]
        if structure == "PID":
            x0.append(-rng.uniform(0.0, 1.0))
        starts.append(x0)
    n = 3 if structure == "PID" else 2
    starts += [list(x[:n]) + [0.0] * (n - len(x[:n])) for x in seeds]  # continuation
    for x0 in starts:
        for key, fun in (("minMs", ms_obj), ("maxki", ki_obj)):
            if fun(x0) >= 1e3:
                continue
            r = minimize(fun, x0, method="Nelder-Mead",
                         options={"xatol": 1e-4, "fatol": 1e-5, "maxiter": 300})
            if best[key] is None or r.fun < best[key].fun:
                best[key] = r
    return best


def describe(x, v: int, structure: str) -> dict:
    L = loop(x, v, structure)
    Lw = (L.G * L.C)(1j * OMEGA)
    S, PS, CS, Tt = L.gang_of_four()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = fa.margins(L.G * L.C)
    step = L.response(T, r=1.0)
    dist = L.response(T, d=1.0)
    info = fa.step_info(T, step.outputs["y"], final_value=1.0)
    iae = float(np.trapezoid(np.abs(dist.outputs["y"]), T))
    return {
        "Ms": peak_s(L), "Mt": float(np.max(np.abs(Lw / (1 + Lw)))),
        "gm_db": m.gm_db, "pm_deg": m.pm_deg, "w_gc": m.w_gc,
        # fractions of the final value (fa.step_info: python-control's percent)
        "CS_100": float(abs(CS(100j))), "overshoot": info["Overshoot"] / 100,
        "undershoot": info["Undershoot"] / 100, "settling": info["SettlingTime"],
        "d_peak": float(np.max(np.abs(dist.outputs["y"]))), "d_iae": iae,
        "err": float(max(step.error_y.max(), dist.error_y.max())),
    }


def main() -> None:
    rng = np.random.default_rng(14)
    rows = []
    found: dict = {}  # (structure, v) -> tuned gains, used as starts of the neighbours
    for structure in ("PI", "PID"):
        for v in VS:
            t0 = time.perf_counter()
            seeds = [x for (st, vv), xs in found.items() for x in xs
                     if vv == v or (st == structure and vv == VS[max(0, VS.index(v) - 1)])]
            seeds += [[-3.14, -2.37, -1.34], [-1.68, -0.01, -0.8]]  # good v = 1 PIDs seen
            best = tune(v, structure, rng, seeds)
            found[(structure, v)] = [b.x for b in best.values() if b is not None]
            row = {"structure": structure, "v": v,
                   "min_Ms": best["minMs"].fun if best["minMs"] is not None else float("nan")}
            r = best["maxki"]
            ok = r is not None and r.fun < 1e3 and peak_s(loop(r.x, v, structure)) <= MS_MAX + 1e-3
            if ok:
                x = list(r.x) + ([0.0] if structure == "PI" else [])
                row.update({"kp": x[0], "ki": x[1], "kd": x[2]})
                row.update(describe(r.x, v, structure))
            row["seconds"] = time.perf_counter() - t0
            rows.append(row)
            print(f"{structure} v={v}: {row}", flush=True)
    OUT.parent.mkdir(exist_ok=True)
    keys = sorted({k for r in rows for k in r}, key=lambda k: list(rows[-1]).index(k)
                  if k in rows[-1] else 99)
    with OUT.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    print()
    print("| C2 | v | min Ms found | kp, ki, kd at Ms <= 2 | Mt | GM dB | PM deg | w_gc | "
          "abs CS(j100) | step overshoot | step undershoot | settling s | d peak | d IAE |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if "kp" not in r:
            print(f"| {r['structure']} | {r['v']} | {r['min_Ms']:.3g} | Ms <= 2 not reached | "
                  + " | ".join(["-"] * 10) + " |")
            continue
        print(f"| {r['structure']} | {r['v']} | {r['min_Ms']:.3g} | {r['kp']:.3g}, {r['ki']:.3g},"
              f" {r['kd']:.3g} | {r['Mt']:.3g} | {r['gm_db']:.2f} | {r['pm_deg']:.1f} | "
              f"{r['w_gc']:.3g} | {r['CS_100']:.3g} | {r['overshoot']:.3f} | "
              f"{r['undershoot']:.3f} | {r['settling']:.3g} | {r['d_peak']:.3g} | "
              f"{r['d_iae']:.3g} |")
    print(f"\nwrote {OUT.relative_to(HERE.parent)}")


if __name__ == "__main__":
    main()
