"""The loop fits of the paper's loops never raise: Example 1 (v = 15, 20, 25) and Example 2
(v = 4, 5, 6), outputs y and y+u, orders 3 to 12 (120 fits).

Each fit is the default loop-weighted fit with a short polish (``polish_iterations=4``:
the crash once reported came from the polish's first step; the full polish of every one
of these fits, on two BLAS kernels and two thread counts, is measured by
``benchmarks/bench_reproducibility.py``). Every fit must return a stable, minimum-phase
model with finite certified bounds, and its polish record must say why it stopped.

Marker ``sweep``: 120 fits take about 8 CPU-minutes, so ``make test`` leaves them out and
``.ci/run`` runs them (``-m sweep``) after it.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import fracapprox as fa

pytestmark = [pytest.mark.sweep, pytest.mark.numeric]

LOOPS = [("1", v) for v in (15, 20, 25)] + [("2", v) for v in (4, 5, 6)]


@pytest.mark.parametrize("outputs", [("y",), ("y", "u")], ids=["y", "y+u"])
@pytest.mark.parametrize("example,v", LOOPS, ids=[f"ex{e}-v{v}" for e, v in LOOPS])
def test_loop_fits_never_raise(example, v, outputs):
    G = fa.plants.example1() if example == "1" else fa.plants.example2()
    C2 = fa.pid(0.1, kd=0.5) if example == "1" else fa.pid(5, kd=2)
    horizon = 40.0 if example == "1" else 6.0
    C1 = fa.partial_cancel(G, v)[0]
    for n in range(3, 13):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # AccuracyWarning at low orders is expected
            a = fa.approximate(C1, order=n, loop=(G, C2), outputs=outputs, horizon=horizon,
                               polish_iterations=4)
        where = f"order {n}"
        assert a.order == n, where
        assert a.is_stable and a.is_minimum_phase, where
        assert np.isfinite(a.error.bound_y), where
        if "u" in outputs:
            assert np.isfinite(a.error.bound_u), where
        rec = a.info["polish"]
        assert rec is not None and ("stopped" in rec or "skipped" in rec), (where, rec)
