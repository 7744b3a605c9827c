"""Reproduce the paper's time-domain claims (Merrikh-Bayat & Bayat, Figs. 3-5).

Prints, for every loop of the paper and the same loops without the canceller
(v = 1), the stability verdict, and for stable loops the undershoot,
overshoot (percent of the final value 1), 2% settling and 10-90 % rise times
(``fa.step_info``: python-control's keys, units and sample times) and the peak
control effort |u| over t >= 0.01 s, from the exact responses of
``fracapprox.closed_loop(G, C2 * C1).step(t)``. Writes
``benchmarks/results/paper_table.csv``. Run: ``python benchmarks/paper_table.py``.
"""

from __future__ import annotations

import csv
import pathlib
import platform

import numpy as np

import fracapprox as fa

CASES = [
    # (example, v, (kp, kd), t_end)
    (1, 15, (0.1, 0.5), 60.0),
    (1, 20, (0.1, 0.5), 60.0),
    (1, 25, (0.1, 0.5), 60.0),
    (1, 1, (0.1, 0.5), 60.0),
    (1, 2, (0.05, 0.05), 60.0),
    (1, 1, (0.05, 0.05), 60.0),
    (2, 4, (5.0, 2.0), 10.0),
    (2, 5, (5.0, 2.0), 10.0),
    (2, 6, (5.0, 2.0), 10.0),
    (2, (3, 2, 4), (5.0, 2.0), 10.0),  # dissimilar degrees for z = 400.03, 45.00, 20.00
    (2, 1, (5.0, 2.0), 10.0),
]


def run_case(example: int, v: int, gains, t_end: float, n: int = 6001) -> dict:
    G = fa.plants.example1() if example == 1 else fa.plants.example2()
    C1 = fa.canceller(fa.nmp_zeros(G), v)
    C = fa.pid(gains[0], kd=gains[1]) * C1
    loop = fa.closed_loop(G, C)
    st = loop.stability
    row = {"example": example, "v": "(" + ", ".join(map(str, v)) + ")" if isinstance(v, tuple)
           else v, "C2": f"{gains[0]:g} + {gains[1]:g}s",
           "stable": st.stable, "margin": st.margin}
    if not st.stable:
        unstable = st.poles[st.poles.real >= 0]
        row["note"] = "unstable: poles " + " ".join(f"{p:.4g}" for p in unstable[:4])
        return row
    t = np.linspace(0.0, t_end, n)
    r = loop.step(t)
    info = fa.step_info(r.t, r.outputs["y"], final_value=1.0)
    # the paper table's window; on the grid
    peak_u, t_u = fa.peak_effort(r.t, r.outputs["u"], t_min=0.01)
    late_u, _ = fa.peak_effort(r.t, r.outputs["u"], t_min=1.0)
    k = int(np.argmin(r.outputs["y"]))
    row.update(
        undershoot=info["Undershoot"], overshoot=info["Overshoot"],  # percent
        settling_time=info["SettlingTime"], rise_time=info["RiseTime"],
        peak_u=peak_u, peak_u_time=t_u, impulse_u=r.impulse_u, peak_u_after_1s=late_u,
        undershoot_time=float(r.t[k]),
        max_error=float(max(np.max(r.error_y), np.max(r.error_u[1:]))),
        method=r.method, note="",
    )
    return row


def main() -> list[dict]:
    rows = [run_case(*c) for c in CASES]
    out = pathlib.Path(__file__).parent / "results"
    out.mkdir(exist_ok=True)
    keys = sorted({k for r in rows for k in r})
    with open(out / "paper_table.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    print(f"machine: {platform.processor() or platform.machine()}, "
          f"python {platform.python_version()}, numpy {np.__version__}")
    print("| loop | v | C2 | stable (Matignon margin) | undershoot % (at t) | overshoot % "
          "| settling 2% (s) | rise 10-90% (s) | peak abs(u), t >= 0.01 s | peak abs(u), t >= 1 s "
          "| est. error |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        head = (f"| Ex. {r['example']} | {r['v']} | {r['C2']} | "
                f"{'yes' if r['stable'] else 'no'} ({r['margin']:.4f}) |")
        if not r["stable"]:
            print(head + f" {r['note']} | | | | | | |")
            continue
        imp = f" (+ {r['impulse_u']:g} delta(t))" if r["impulse_u"] else ""
        print(head + f" {r['undershoot']:.2f} ({r['undershoot_time']:.3f} s) | "
              f"{r['overshoot']:.1f} | {r['settling_time']:.2f} | {r['rise_time']:.3f} | "
              f"{r['peak_u']:.3f} at {r['peak_u_time']:.2f} s{imp} | {r['peak_u_after_1s']:.4f} "
              f"| {r['max_error']:.1e} |")
    return rows


if __name__ == "__main__":
    main()
