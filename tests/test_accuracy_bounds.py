"""Error estimates are bounds: a fast subset of the accuracy suite (benchmarks/bench_accuracy.py).

Reference: mpmath Talbot at two degrees on the unit-scale system (``tests/accuracy_cases.py``;
points where the degrees disagree are discarded), fracapprox on ``T(s/k)`` at ``t/k``; and, for
the integer-order path (python-control), residues in mpmath at 40 digits. The estimate must be
at least the true error at every point. Before issue 11 both under-reported: a q = 1/8 system
with two close pairs of damping ~1e-3 had error 2.6e-9 against an estimate 300x smaller (pole
position and residue errors not counted), and lightly damped integer systems at non-uniform
times up to 3.5e4x.
"""

from __future__ import annotations

import numpy as np
import pytest
from accuracy_cases import cases, fracapprox_step, integer_case, reference

import fracapprox as fa

pytestmark = pytest.mark.numeric  # numerically sensitive: rerun under a second BLAS kernel

CASES = cases(5, seed=2)  # one of each kind; the two_pairs one has error ~2.6e-9


@pytest.mark.parametrize("case", CASES, ids=[c.kind for c in CASES])
def test_estimate_bounds_the_true_error(case):
    y_ref, ok = reference(case)
    assert ok.sum() >= 3, "the reference did not converge at enough points"
    y, est = fracapprox_step(case)
    err = np.abs(y - y_ref)[ok]
    assert np.all(est[ok] >= err), (err, est[ok])
    assert np.all(est[ok] <= 1e-6)  # and a useful one


def test_integer_order_estimate_bounds_the_true_error_at_nonuniform_times():
    rng = np.random.default_rng(3)
    for _ in range(3):
        T, t, y_ref = integer_case(rng)
        r = fa.step(T, t)
        assert r.method == "python-control"
        err = np.abs(r.outputs - y_ref)
        assert np.all(r.error_estimate >= err), (err.max(), r.error_estimate.min())
