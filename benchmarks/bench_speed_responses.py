"""Speed of the exact responses against python-control's simulation of the approximation.

Issue 15, the responses part: ``fa.step`` of Example 1's closed loop (v = 20, C2 = 0.1 + 0.5 s)
at 4000 points of ``[0, 20]`` s, and ``fa.closed_loop(G, C2 * C1).step`` (y and u), each as a
ratio to ``control.step_response`` of the 16-state approximated loop (12-state fitted
canceller ``fa.approximate(C1, order=12)`` through ``fa.compare``'s approximated loop) at the
same points, measured in the same run (median of ``REPEATS`` timings each, interleaved), in
wall time and in CPU time (``time.process_time``; on the shared machine the CPU ratio is the
figure to read, as in ``bench_speed.py``).
Also the accuracy of ``fa.step`` there against the per-time-point contours of release 0.1.0
(``block_ratio=1``), the error estimate, and the evaluations of ``T(s)`` per point.

Run: ``python benchmarks/bench_speed_responses.py`` (writes ``results/bench_speed_responses.csv``;
from a checkout, ``PYTHONPATH=. python benchmarks/...`` so that its ``fracapprox`` is imported:
the script prints which one).
"""

from __future__ import annotations

import csv
import pathlib
import time

import control
import numpy as np

import fracapprox as fa
from fracapprox.responses import _contours as contours
from fracapprox.validation._comparison import approximated_loop

HERE = pathlib.Path(__file__).resolve().parent
REPEATS = 7


def _median_time(fn) -> tuple[float, float]:
    """Median wall and CPU (``time.process_time``) time of ``REPEATS`` calls."""
    wall, cpu = [], []
    for _ in range(REPEATS):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return float(np.median(wall)), float(np.median(cpu))


def main() -> None:
    G = fa.plants.example1()
    C1, _ = fa.partial_cancel(G, 20)
    C2 = fa.pid(0.1, kd=0.5)
    loop = fa.closed_loop(G, C2 * C1)
    t = np.linspace(0.0, 20.0, 4000)
    a = fa.approximate(C1, order=12)
    T_a = approximated_loop(G, C2, a).T
    print(f"fracapprox: {fa.__file__}\napproximated loop: {T_a.nstates} states (canceller "
          f"order {a.order})")

    r = fa.step(loop.T, t)
    ratio = contours.BLOCK_RATIO  # read at call time by the block inversion
    contours.BLOCK_RATIO = 1.0
    try:
        r_old = fa.step(loop.T, t[::20])  # per-time contours (0.1.0), 200 points suffice
    finally:
        contours.BLOCK_RATIO = ratio
    diff = float(np.max(np.abs(r.outputs[::20] - r_old.outputs)))

    times = {"python-control step_response (16 states)": [], "fa.step": [],
             "fa.closed_loop(...).step (y and u)": []}
    fns = {
        "python-control step_response (16 states)": lambda: control.step_response(T_a, T=t),
        "fa.step": lambda: fa.step(loop.T, t),
        "fa.closed_loop(...).step (y and u)": lambda: fa.closed_loop(G, C2 * C1).step(t),
    }
    for _ in range(3):  # interleaved rounds, the median of all
        for k, fn in fns.items():
            times[k].append(_median_time(fn))
    med = {k: (float(np.median([x[0] for x in v])), float(np.median([x[1] for x in v])))
           for k, v in times.items()}
    ref = med["python-control step_response (16 states)"]
    rows = []
    print("| what | wall (ms) | CPU (ms) | ratio wall | ratio CPU |")
    print("|---|---|---|---|---|")
    for k, (w, c) in med.items():
        rows.append({"what": k, "ms": 1e3 * w, "ratio": w / ref[0], "cpu_ms": 1e3 * c,
                     "ratio_cpu": c / ref[1]})
        print(f"| {k} | {1e3 * w:.1f} | {1e3 * c:.1f} | {w / ref[0]:.2f}x | {c / ref[1]:.2f}x |")
    print(f"\nfa.step at 4000 points: max error estimate {r.max_error:.2e}; max |y - y_0.1.0| "
          f"(per-time contours) {diff:.2e}")
    out = HERE / "results" / "bench_speed_responses.csv"
    out.parent.mkdir(exist_ok=True)
    with out.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["what", "ms", "ratio", "cpu_ms", "ratio_cpu"])
        w.writeheader()
        w.writerows(rows)


if __name__ == "__main__":
    main()
