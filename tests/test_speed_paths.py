"""Correctness of the fast paths of issue 15 against independent references (no timings)."""

from __future__ import annotations

from fractions import Fraction

import control
import numpy as np
import pytest
from scipy.linalg import expm

import fracapprox as fa
from fracapprox.exact.fracpoly import FracPoly
from fracapprox.responses.integer_order import UNIFORM_BLOCK, control_response, simulation_error


@pytest.mark.parametrize("kind", ["step", "impulse"])
def test_blocked_recursion_matches_matrix_exponential(kind):
    # lightly damped 4th order, 6001 uniform samples (above UNIFORM_BLOCK: the blocked path)
    sys = control.tf([1.0, 0.5, 3.0], [1.0, 0.07, 40.0, 2.0, 30.0])
    t = np.linspace(0.0, 60.0, 6001)
    assert t.size > UNIFORM_BLOCK
    y = control_response(sys, t, kind)
    err = simulation_error(sys, t, y, kind)
    ss = control.ss(sys)
    A, B, C, D = (np.asarray(x, dtype=float) for x in (ss.A, ss.B, ss.C, ss.D))
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n:] = A, B
    for k in range(0, t.size, 397):  # scipy's expm at each time on its own
        if kind == "step":
            ref = C[0] @ expm(M * t[k])[:n, n] + D[0, 0]
        else:
            ref = C[0] @ expm(A * t[k]) @ B[:, 0]
        assert abs(y[k] - ref) <= err[k]
        assert abs(y[k] - ref) <= 1e-12 * max(1.0, abs(ref))


def test_abs_evaluate_is_the_term_sum():
    p = FracPoly({-2: 1.0, Fraction(-1, 3): -2.0, 0: 3.0, Fraction(7, 2): -1e-3,
                  Fraction(21, 20): 4.5})
    r = np.array([1e-6, 0.3, 1.0, 7.0, 1e5])
    ref = sum(abs(c) * r ** float(e) for c, e in p.terms())
    np.testing.assert_allclose(p.abs_evaluate(r), ref, rtol=1e-14)


def test_loop_y_and_u_match_separate_inversions_and_closed_form():
    # 1/(s^0.5 + 1) plant with a P controller: T = k / (s^0.5 + 1 + k), y(inf) = k / (1 + k);
    # y from the shared decomposition against fa.step of T (an independent single inversion)
    G = fa.FracTF(1.0, {Fraction(1, 2): 1.0, 0: 1.0})
    loop = fa.closed_loop(G, fa.FracTF(2.0))
    t = np.linspace(0.0, 5.0, 301)
    r = loop.step(t)
    ry = fa.step(loop.T, t)
    assert np.max(np.abs(r.y - ry.y)) <= np.max(r.error_y + ry.error_estimate)
    # u = 2 (1 - y) exactly for a unity loop with C = 2
    assert np.max(np.abs(r.u[1:] - 2 * (1 - r.y[1:]))) <= np.max(r.error_u[1:] + 2 * r.error_y[1:])
