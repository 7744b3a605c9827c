"""Is forced_response's integer-order error estimate a bound? (issue 11)

Integer-order systems (damping 1e-4 .. 1, orders 2 .. 6, ||A|| up to 1e3) driven by sines
(also at resonance), ramps, pulses, square waves and offset cosines on uniform grids (python-
control's ``forced_response`` with the first-order hold), against the exact response to the
same piecewise-linear input from mpmath partial fractions at 40 digits
(``tests/mpref.py: foh_response``). Prints one row per case (worst true error, worst
estimate, smallest estimate / true error over the sampled times) and writes
``results/bench_forced_accuracy.csv``. ``docs/accuracy.md`` shows the table.
"""

from __future__ import annotations

import pathlib
import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[0] / "tests"))
from _results import write_csv  # noqa: E402 (benchmarks/_results.py)
from mpref import foh_response  # noqa: E402

import fracapprox as fa  # noqa: E402


def _tf(num, den):
    return fa.FracTF({i: c for i, c in enumerate(num[::-1])},
                     {i: c for i, c in enumerate(den[::-1])})


def cases():
    t = np.linspace(0, 60, 1201)
    systems = {
        "2nd z=0.01": ([1.0], [1.0, 0.02, 1.0]),
        "2nd z=1e-3 w=3": ([9.0], [1.0, 0.006, 9.0]),
        "3rd real": ([2.0, 1.0], [1.0, 6.0, 11.0, 6.0]),
        "4th mixed": ([1.0, 0.5, 2.0], [1.0, 1.2, 5.3, 2.1, 4.0]),
    }
    inputs = {"sin t": np.sin(t), "3 sin 3t": 3 * np.sin(3 * t), "ramp": t.copy(),
              "pulse": 5.0 * ((t >= 1) & (t < 2)), "100 + cos t/2": 100 + np.cos(0.5 * t)}
    for s, (num, den) in systems.items():
        for i, u in inputs.items():
            yield s, i, num, den, t, u
    for T1, n, z in ((3000.0, 3001, 1e-4), (2e4, 4001, 1e-4), (3000.0, 30001, 1e-4),
                     (500.0, 50001, 1e-3)):
        t = np.linspace(0, T1, n)
        yield f"2nd z={z:g}", f"sin t, [0, {T1:g}], n={n}", [1.0], [1.0, 2 * z, 1.0], t, np.sin(t)
    p = np.poly([-1, -1 - 1e-5, -2 + 3j, -2 - 3j])
    t = np.linspace(0, 200, 2001)
    yield "near-double poles", "sin 0.7t", [1.0, 1.0], list(np.real(p)), t, np.sin(0.7 * t)
    tb = np.linspace(0, 0.05, 2001)
    b = np.real(np.poly(1e3 * np.exp(1j * np.pi * (2 * np.arange(1, 7) + 5) / 12)))
    yield "butterworth-6 1e3 rad/s", "square 40 Hz", [b[-1]], list(b), tb, np.sign(
        np.sin(2 * np.pi * 40 * tb))
    t = np.linspace(0, 100, 2001)
    yield "gain 1e6", "ramp", [1e6], [1.0, 3.0, 2.0], t, t.copy()


def main() -> None:
    rows = []
    print(f"{'system':24s} {'input':28s} {'max true':>9s} {'max est':>9s} {'min est/true':>12s}")
    for s, i, num, den, t, u in cases():
        r = fa.forced_response(_tf(num, den), t, u)
        idx = list(np.unique(np.linspace(1, t.size - 1, 8).astype(int)))
        ref = np.array(foh_response(num, den, t, u, idx))
        true = np.abs(r.outputs[idx] - ref)
        ratio = float(np.min(r.error_estimate[idx] / np.maximum(true, 1e-300)))
        rows.append({"system": s, "input": i, "method": r.method, "max_true": float(true.max()),
                     "max_estimate": float(r.error_estimate[idx].max()),
                     "min_estimate_over_true": ratio})
        print(f"{s:24s} {i:28s} {true.max():9.2e} {r.error_estimate[idx].max():9.2e} "
              f"{ratio:12.3g}", flush=True)
    worst = min(r["min_estimate_over_true"] for r in rows)
    print(f"\n{len(rows)} cases; smallest estimate / true error: {worst:.3g} "
          f"({'a bound everywhere' if worst >= 1 else 'UNDER-REPORTED'})")
    write_csv("bench_forced_accuracy.csv", rows)


if __name__ == "__main__":
    main()
