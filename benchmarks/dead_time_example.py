"""PI gains of the dead-time worked example (notebook 05, docs/dead-time-example.md).

Plant: the inverse-response process with dead time
``G(s) = (1 - s) exp(-0.5 s) / ((s + 1)(0.5 s + 1))`` (RHP zero z = 1, dead time 0.5 s).
For each canceller degree ``v`` (1: no canceller, the PI alone) the PI ``kp + ki/s`` in
series with ``C1 = fa.partial_cancel(G, v)[0]`` is tuned by minimising the exact ITAE of the
unit step over ``[0, 40]`` s subject to a phase margin of at least 50 deg and a gain margin
of at least 6 dB (exact margins of the delayed loop, ``fa.margins``); Nelder-Mead in
``(log kp, log ki)`` from ``kp = ki = 0.2``, stopped at 1e-3 relative change in the gains
(well above rounding: the exact step is accurate to about 1e-11).

Usage::

    python benchmarks/dead_time_example.py   # prints the gains and writes
                                             # benchmarks/results/dead_time_example.csv
    python benchmarks/dead_time_example.py --quick   # v = 1, 2 only, 40 evaluations each

About 4 minutes per ``v`` on a quiet 2-core machine (each evaluation is one exact step of
801 points and the exact margins of the delayed loop).
"""

from __future__ import annotations

import argparse
import csv
import pathlib
import time
import warnings

import numpy as np
from scipy.optimize import minimize

import fracapprox as fa

s = fa.s
G = fa.delay(0.5) * (1 - s) / ((s + 1) * (0.5 * s + 1))
T = np.linspace(0.0, 40.0, 801)
PM_MIN, GM_MIN_DB = 50.0, 6.0
#: run_all.py's wall-clock limit for this script (s).
HANG_GUARD_S = 3600
OUT = pathlib.Path(__file__).resolve().parent / "results" / "dead_time_example.csv"


def evaluate(kp: float, ki: float, v: int) -> dict:
    C1 = fa.partial_cancel(G, v)[0] if v > 1 else fa.FracTF(1.0, 1.0)
    C = fa.pid(kp, ki) * C1
    loop = fa.closed_loop(G, C)
    if not loop.stability.stable:
        return {"stable": False}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = fa.margins(G * C)
    r = loop.step(T)
    y = r.outputs["y"]
    itae = float(np.trapezoid(T * np.abs(1.0 - y), T))
    info = fa.step_info(r, final_value=1.0)
    return {"stable": True, "itae": itae, "pm": m.pm_deg, "gm_db": m.gm_db, "dm": m.dm,
            "w_gc": m.w_gc, "undershoot": info["Undershoot"], "overshoot": info["Overshoot"],
            "settling": info["SettlingTime"], "error": float(r.error_y.max())}


def tune(v: int, maxfev: int = 200) -> tuple[float, float, dict]:
    def cost(x):
        kp, ki = np.exp(x)
        e = evaluate(kp, ki, v)
        if not e["stable"]:
            return 1e6
        pen = max(0.0, PM_MIN - e["pm"]) + max(0.0, GM_MIN_DB - e["gm_db"]) * 10
        return e["itae"] + 100 * pen

    res = minimize(cost, np.log([0.2, 0.2]), method="Nelder-Mead",
                   options={"xatol": 1e-3, "fatol": 1e-6, "maxfev": maxfev})
    kp, ki = np.exp(res.x)
    return float(kp), float(ki), evaluate(kp, ki, v)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="v = 1, 2 only, 40 evaluations each")
    args = ap.parse_args(argv)
    rows = []
    for v in ((1, 2) if args.quick else (1, 2, 3, 4)):
        t0 = time.perf_counter()
        kp, ki, e = tune(v, 40 if args.quick else 200)
        rows.append({"v": v, "kp": round(kp, 4), "ki": round(ki, 4),
                     **{k: e[k] for k in ("itae", "pm", "gm_db", "dm", "w_gc", "undershoot",
                                          "overshoot", "settling", "error")},
                     "seconds": time.perf_counter() - t0})
        print({k: (f"{x:.4g}" if isinstance(x, float) else x) for k, x in rows[-1].items()})
    OUT.parent.mkdir(exist_ok=True)
    with OUT.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


if __name__ == "__main__":
    main()
