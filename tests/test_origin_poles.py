"""Error estimates of responses whose transform has a pole of order >= 2 at the origin.

The step of ``1/s^2``-type systems inverts ``F`` with a pole of order 3 or more at
``s = 0``; with the parabola's default 16 nodes the error was 700-50000x the estimate
(``1/(s^2 (s + 1))``: 4.8e-9 against an estimate near 1e-12). ``step``, ``impulse`` and
``response`` now use the node rule of ``forced_response`` (``nodes_for``). References:
closed forms evaluated in mpmath, or mpmath's Talbot inversion at 40 digits (its two
parameter choices agreeing to 1e-25 is checked), at three time scales ``s -> s/k``.
"""

from __future__ import annotations

from fractions import Fraction

import mpmath as mp
import numpy as np
import pytest

import fracapprox as fa

T = np.array([0.1, 1.0, 5.0, 20.0])


def _talbot(Fm):
    def ref(t):
        with mp.workdps(40):
            a = mp.invertlaplace(Fm, t, method="talbot")
            b = mp.invertlaplace(Fm, t, method="talbot", degree=60)
            assert abs(a - b) <= mp.mpf(10) ** -25 * max(1, abs(a))
            return a
    return ref


CASES = {
    # step of T: the transform is T(s)/s
    "1/s^3": (fa.FracTF(1.0, {3: 1.0}), lambda t: mp.mpf(t) ** 3 / 6),
    "1/(s^2(s+1))": (fa.FracTF(1.0, {3: 1.0, 2: 1.0}),
                     lambda t: mp.mpf(t) ** 2 / 2 - t + 1 - mp.exp(-mp.mpf(t))),
    "1/(s^2(s^0.5+1))": (fa.FracTF(1.0, {Fraction(5, 2): 1.0, 2: 1.0}),
                         _talbot(lambda s: 1 / (s**3 * (mp.sqrt(s) + 1)))),
    "(s+2)/(s^2(s^1.5+s+1))": (fa.FracTF({1: 1.0, 0: 2.0}, {Fraction(7, 2): 1.0, 3: 1.0, 2: 1.0}),
                               _talbot(lambda s: (s + 2) / (s**3 * (s**1.5 + s + 1)))),
}


@pytest.fixture(scope="module")
def references():
    with mp.workdps(40):  # the closed forms cancel (t^3/6 = t^2/2 - t + 1 - e^-t + ...)
        return {name: np.array([float(ref(mp.mpf(float(t)))) for t in T])
                for name, (_, ref) in CASES.items()}


def _scaled(Tf: fa.FracTF, k: float) -> fa.FracTF:
    return fa.FracTF(Tf.num.scale_variable(1.0 / k), Tf.den.scale_variable(1.0 / k))


@pytest.mark.parametrize("k", [1e-3, 1.0, 1e3])
@pytest.mark.parametrize("name", list(CASES))
def test_step_estimate_bounds_the_true_error(references, name, k):
    Tk = _scaled(CASES[name][0], k)
    r = fa.step(Tk, T / k, method="contour", allow_unstable=True)  # y_k(t/k) = y(t)
    true = np.abs(r.outputs - references[name])
    assert np.all(r.error_estimate >= true), (r.error_estimate, true)
    assert np.all(true <= 1e-11 * np.maximum(1.0, np.abs(references[name])))


def test_response_and_impulse_use_the_same_rule():
    # impulse of 1/s^3 is t^2/2 (transform 1/s^3, order 3 at the origin); response of
    # 1/(s^3 (s + 1)) is the step above
    r = fa.impulse(fa.FracTF(1.0, {3: 1.0}), T, method="contour", allow_unstable=True)
    true = np.abs(r.outputs - T**2 / 2)
    assert np.all(r.error_estimate >= true) and np.max(true) < 1e-11
    F = fa.FracTF(1.0, {4: 1.0, 3: 1.0})
    r = fa.response(F, T, method="contour", allow_unstable=True)
    with mp.workdps(40):
        ref = np.array([float(mp.mpf(t) ** 2 / 2 - t + 1 - mp.exp(-mp.mpf(t))) for t in T])
    assert np.all(r.error_estimate >= np.abs(r.outputs - ref))
