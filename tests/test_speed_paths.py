"""Correctness of the fast paths of issue 15 against independent references (no timings)."""

from __future__ import annotations

from fractions import Fraction

import control
import numpy as np
import pytest
from scipy.linalg import expm

import fracapprox as fa
from fracapprox.exact._fracpoly import FracPoly
from fracapprox.responses._integer_order import UNIFORM_BLOCK, control_response, simulation_error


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
    assert np.max(np.abs(r.outputs["y"] - ry.outputs)) <= np.max(r.error_y + ry.error_estimate)
    # u = 2 (1 - y) exactly for a unity loop with C = 2
    _, y, u = r
    assert np.max(np.abs(u[1:] - 2 * (1 - y[1:]))) <= np.max(r.error_u[1:] + 2 * r.error_y[1:])


def test_aberth_from_a_nearby_polynomial_finds_every_root():
    import mpmath

    from fracapprox.exact._roots import aberth_from

    rng = np.random.default_rng(3)
    roots = np.concatenate([rng.uniform(0.2, 3, 20) * np.exp(1j * rng.uniform(0, np.pi, 20))])
    roots = np.concatenate([roots, roots.conj(), [-0.2 + 4e-5j, -0.2 - 4e-5j]])  # a near pair
    c = np.real(np.poly(roots))
    start = roots * (1 + 1e-3 * rng.standard_normal(roots.size))  # the previous candidate's
    got = aberth_from(c, start)
    assert got is not None and got.size == c.size - 1
    ref = np.array([complex(r) for r in mpmath.polyroots(c[::-1].tolist(), maxsteps=200,
                                                         extraprec=200, asc=True)])
    d = np.abs(got[:, None] - ref[None, :])
    assert np.all(d.min(axis=1) <= 1e-9 * np.abs(got))  # each found root is a true root
    assert np.all(d.min(axis=0) <= 1e-9 * np.abs(ref))  # and every true root is found


def test_aberth_from_refuses_a_start_it_cannot_certify():
    from fracapprox.exact._roots import aberth_from

    c = np.real(np.poly([1.0, 2.0, 3.0, -1.0 + 1j, -1.0 - 1j]))
    assert aberth_from(c, np.full(5, 1.0 + 0j)) is None  # coincident starts
    assert aberth_from(c, np.ones(4, dtype=complex)) is None  # wrong degree


def test_warm_roots_give_the_cold_poles_and_verdicts():
    from fracapprox.exact._matignon import stability, warm_roots

    G = fa.plants.example1()
    C1, _ = fa.partial_cancel(G, 20)
    loops = [fa.closed_loop(G, fa.pid(kp, kd=kd) * C1)
             for kp, kd in [(0.1, 0.5), (0.11, 0.52), (0.3, 3.0), (2.0, 0.1), (0.12, 0.49)]]
    cold = [stability(lp.T) for lp in loops]
    with warm_roots():
        warm = [stability(lp.T) for lp in loops]
    for a, b in zip(cold, warm):
        assert a.stable == b.stable and a.poles.size == b.poles.size
        np.testing.assert_allclose(b.poles, a.poles, rtol=1e-12)
        assert abs(a.margin - b.margin) <= 1e-12
