"""Design and partial cancellation of plants with a dead time.

References are independent of the code under test: the method of steps written out term by
term with mpmath's Talbot inversion (each term ``L0**(k+1)/s`` is delay-free and smooth),
a DDE integrated by scipy's solve_ivp (integer-order loops), the zeros of the Pade numerator
in closed form (control.pade), and the time-scaling law of the loop.
"""

from __future__ import annotations

import mpmath as mp
import numpy as np

import fracapprox as fa

s = fa.s
TAU = 1.0


def _g0():
    return (1 - s / 2) / ((s + 1) * (0.5 * s + 1))


def _mp_eval(poly, p):
    return mp.fsum(mp.mpf(c) * mp.power(p, mp.mpf(e.numerator) / e.denominator)
                   for c, e in poly.terms())


def _steps_reference(L0, tau, t, dps=30):
    """y(t) = sum_k (-1)**k f_k(t - (k + 1) tau), f_k the inverse of L0**(k+1)/s (mpmath)."""
    with mp.workdps(dps):
        def term(k, x):
            if x <= 0:
                return mp.mpf(0)
            return mp.invertlaplace(
                lambda p: (_mp_eval(L0.num, p) / _mp_eval(L0.den, p)) ** (k + 1) / p, x,
                method="talbot")
        return np.array([float(mp.fsum((-1) ** k * term(k, ti - (k + 1) * tau)
                                       for k in range(int(ti // tau) + 1))) for ti in t])


def test_fractional_delayed_loop_with_real_open_loop_poles_is_exact():
    """The canceller's s**(1/3) makes the poles -1, -2 of G0 points of the branch cut: they
    must not be subtracted as principal-sheet poles (the series gave 0.25 for -0.044)."""
    G = fa.delay(TAU) * _g0()
    C1, _ = fa.partial_cancel(G, 3)
    C = fa.pid(0.3, kd=0.3) * C1
    cl = fa.closed_loop(G, C)
    t = np.array([1.2, 1.9, 2.5, 3.5])
    r = cl.step(t)
    ref = _steps_reference(cl.delay_loop.L0, TAU, t)
    err = np.abs(r.outputs["y"] - ref)
    assert np.all(err <= r.error_y + 4 * np.finfo(float).eps), (err, r.error_y)
