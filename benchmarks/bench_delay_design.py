"""Dead time in ``fa.design``: the cost of one exact candidate evaluation and of a small design.

Plant ``G0 = (1 - s/2)/((s + 1)(s/2 + 1))`` with and without the dead time ``exp(-s)``,
controller PI (``kp = 0.3``, ``ki = 0.1``), horizon 40 s, cancellation degree ``v = 1`` (no
canceller) and ``v = 3``:

* ``evaluate``: one candidate (stability, exact step, metrics, extrema refined) on the
  coarse screening grid (240 intervals, ``y`` only) and on the fine grid (1200 intervals,
  ``y`` and ``u``); median wall time of 3 repeats, each on a fresh cache;
* ``design``: ``fa.design(G, "pi", v=3, maxfev=6, polish_maxfev=0)`` once: wall time, number
  of candidates evaluated and wall time per candidate;
* ``horizon``: ``fracapprox.tuning._horizon.default_horizon`` of the start (median of 3).

Writes ``results/bench_delay_design.csv`` and prints the table of ``docs/dead-time.md``.
Run: ``python benchmarks/bench_delay_design.py``. Timings on shared cores: compare ratios.
"""

from __future__ import annotations

import pathlib
import statistics
import sys
import time
import warnings

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _results import write_csv  # noqa: E402 (benchmarks/_results.py)

import fracapprox as fa  # noqa: E402
from fracapprox.tuning._evaluator import _Evaluator  # noqa: E402
from fracapprox.tuning._horizon import default_horizon  # noqa: E402

s = fa.s
G0 = (1 - s / 2) / ((s + 1) * (0.5 * s + 1))
START = {"kp": 0.3, "ki": 0.1}
H = 40.0
REPEATS = 3


def _evaluate(G, v, level):
    times = []
    for _ in range(REPEATS):
        ev = _Evaluator(G, tuple(fa.nmp_zeros(G)), "pi", "itae",
                        {"undershoot": 0.01, "overshoot": None, "peak_u": None,
                         "settling_time": None, "phase_margin": None, "delay_margin": None},
                        H, 400, 1.0)
        if level == "coarse":
            ev = ev.coarse()
        ev.canceller((v,))  # built once per v in a design: not timed
        t0 = time.perf_counter()
        c = ev.evaluate((v,), START)
        times.append(time.perf_counter() - t0)
        assert c.status == "ok", c.status
    return statistics.median(times)


def main() -> None:
    rows = []
    warnings.simplefilter("ignore", fa.AccuracyWarning)
    for label, G in (("no delay", G0), ("tau = 1 s", fa.frac(G0, delay=1.0))):
        for v in (1, 3):
            for level in ("coarse", "fine"):
                rows.append(dict(plant=label, what=f"evaluate v={v} {level}",
                                 seconds=round(_evaluate(G, v, level), 3), candidates=1))
        C1, _ = fa.partial_cancel(G, 3)
        ht = []
        for _ in range(REPEATS):
            t0 = time.perf_counter()
            default_horizon(G, fa.pid(START["kp"], START["ki"]) * C1)
            ht.append(time.perf_counter() - t0)
        rows.append(dict(plant=label, what="default horizon v=3",
                         seconds=round(statistics.median(ht), 3), candidates=1))
        t0 = time.perf_counter()
        d = fa.design(G, "pi", v=3, start=START, horizon=H, maxfev=6, polish_maxfev=0,
                      progress=False)
        rows.append(dict(plant=label, what="design pi v=3 maxfev=6",
                         seconds=round(time.perf_counter() - t0, 2), candidates=len(d.history)))
    print("| plant | what | wall s | candidates |")
    print("|---|---|---|---|")
    for r in rows:
        print(f"| {r['plant']} | {r['what']} | {r['seconds']:g} | {r['candidates']} |")
    print(f"wrote {write_csv('bench_delay_design.csv', rows)}")


if __name__ == "__main__":
    main()
