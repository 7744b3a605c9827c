"""forced_response: exact first-order-hold responses against independent references.

References: ``mpmath.invertlaplace`` (Talbot) at 30 digits at two degrees that must agree
(so the reference's own error is seen), python-control's ``forced_response`` (same hold
model, matrix exponential) for integer orders, and the step response for ``u = 1``.
"""

from __future__ import annotations

from fractions import Fraction

import control
import mpmath as mp
import numpy as np
import pytest

import fracapprox as fa
from fracapprox.exceptions import ImproperSystemError, UnstableSystemError
from fracapprox.responses import _forced as forced

HALF = fa.FracTF(1.0, {Fraction(1, 2): 1.0, 0: 1.0})  # 1/(s^0.5 + 1)
DEGREES = (40, 64)


def _talbot(F, t: float) -> float:
    """Talbot at two degrees; they must agree far below the tolerances used here."""
    with mp.workdps(30):
        if t <= 0:
            return 0.0
        a, b = (mp.invertlaplace(F, mp.mpf(t), method="talbot", degree=d) for d in DEGREES)
        assert abs(a - b) < mp.mpf(10) ** -18 * (1 + abs(b))
        return float(b)


def _ramp_half(t: float) -> float:
    return _talbot(lambda s: 1 / (s**2 * (mp.sqrt(s) + 1)), t)


def test_ramp_then_hold_matches_mpmath_to_1e10():
    # u: ramp 0 -> 1 over [0, 2], then hold; exactly piecewise linear on the samples, so
    # y(t) = (r(t) - r(t - 2)) / 2 with r the ramp response (mpmath, independent)
    T1 = 2.0
    t = np.linspace(0.0, 8.0, 81)
    u = np.minimum(t / T1, 1.0)
    r = fa.forced_response(HALF, t, u)
    assert isinstance(r, fa.TimeResponse) and r.method == "contour"
    idx = [0, 3, 20, 21, 37, 80]
    ref = np.array([(_ramp_half(t[k]) - _ramp_half(t[k] - T1)) / T1 for k in idx])
    err = np.abs(r.outputs[idx] - ref)
    assert np.max(err) <= 1e-10
    assert np.all(err <= r.error_estimate[idx])  # the estimate is a bound here


def test_sine_hold_error_against_step_size():
    # y for u = sin t, exact (mpmath of G/(s^2 + 1)); the forced response sees the
    # piecewise-linear interpolant, so the difference is the hold error, O(dt^2)
    tk = np.array([1.0, 5.0, 10.0])
    ref = np.array([_talbot(lambda s: 1 / ((s * s + 1) * (mp.sqrt(s) + 1)), x) for x in tk])
    hold = {}
    for dt in (1e-2, 1e-3):
        t = np.linspace(0.0, 10.0, round(10.0 / dt) + 1)
        r = fa.forced_response(HALF, t, np.sin(t))
        k = np.searchsorted(t, tk - dt / 2)
        hold[dt] = float(np.max(np.abs(r.outputs[k] - ref)))
        assert np.max(r.error_estimate) < 1e-8  # the FOH part itself is exact to this
    print(f"hold error of sin t on 1/(s^0.5+1): dt=1e-2: {hold[1e-2]:.2e}, "
          f"dt=1e-3: {hold[1e-3]:.2e}")
    assert hold[1e-3] <= 1e-6
    assert 50 < hold[1e-2] / hold[1e-3] < 200  # second order in dt


def test_constant_input_equals_step():
    t = np.linspace(0.0, 6.0, 301)
    ref = fa.step(HALF, t)
    for u in (1.0, np.ones_like(t)):
        r = fa.forced_response(HALF, t, u)
        np.testing.assert_allclose(r.outputs, ref.outputs, rtol=0, atol=1e-15)
    r = fa.forced_response(HALF, t, 2.5 * np.ones_like(t))
    np.testing.assert_allclose(r.outputs, 2.5 * ref.outputs, rtol=1e-15, atol=1e-15)


def test_fft_and_direct_convolutions_agree(monkeypatch):
    t = np.linspace(0.0, 10.0, 1001)
    u = np.cos(3 * t) * np.exp(-0.1 * t)
    direct = fa.forced_response(HALF, t, u)
    monkeypatch.setattr(forced, "DIRECT_MAX_WORK", 0)
    fft = fa.forced_response(HALF, t, u)
    diff = np.abs(fft.outputs - direct.outputs)
    assert np.max(diff) < 1e-12
    assert np.all(diff <= fft.error_estimate + direct.error_estimate)


def test_nonuniform_grid_equals_uniform_on_the_same_hold_input():
    # the input is piecewise linear with breakpoints on a subset of a uniform grid: both
    # grids describe the same first-order-hold signal, so y agrees at the common times
    tu = np.linspace(0.0, 4.0, 401)
    rng = np.random.default_rng(3)
    keep = np.unique(np.concatenate([[0, 400], rng.choice(401, 60, replace=False)]))
    tn = tu[keep]
    un = np.sin(2 * tn) + 0.3 * tn
    uu = np.interp(tu, tn, un)
    ru = fa.forced_response(HALF, tu, uu)
    rn = fa.forced_response(HALF, tn, un)
    np.testing.assert_allclose(rn.outputs, ru.outputs[keep], rtol=0, atol=1e-12)


def test_integer_order_goes_to_python_control():
    G = control.tf([2.0, 1.0], [1.0, 0.7, 4.0])
    t = np.linspace(0.0, 10.0, 501)
    u = np.sin(t) + (t > 3)
    ref = control.forced_response(G, T=t, U=u).outputs
    for sys in (G, fa.frac(G)):
        r = fa.forced_response(sys, t, u)
        assert r.method == "python-control"
        np.testing.assert_allclose(r.outputs, ref, rtol=0, atol=1e-12)
    # the contour kernels on an integer-order system: the same first-order hold
    rc = fa.forced_response(G, t, u, method="contour")
    assert rc.method == "contour"
    np.testing.assert_allclose(rc.outputs, ref, rtol=0, atol=1e-11)
    # non-uniform times: exact kernels (matrix exponential) at t_k - t_i, checked against
    # python-control on a uniform grid carrying the same piecewise-linear input
    keep = np.unique(np.concatenate([[0, 500], np.arange(0, 501, 7)]))
    rn = fa.forced_response(G, t[keep], np.interp(t[keep], t, u))
    ref2 = control.forced_response(G, T=t, U=np.interp(t, t[keep], np.interp(t[keep], t, u)))
    np.testing.assert_allclose(rn.outputs, ref2.outputs[keep], rtol=0, atol=1e-11)


def test_start_time_above_zero_shifts_the_origin():
    t = np.linspace(2.0, 6.0, 201)
    r = fa.forced_response(HALF, t, 1.0)
    np.testing.assert_allclose(r.outputs, fa.step(HALF, t - 2.0).outputs, rtol=0, atol=1e-14)


def test_relative_degree_between_minus_one_and_zero_is_accepted():
    # H = s^0.5/(s^0.5 + 1)... times s^0.25: relative degree -1/4; a ramp input (u0 = 0)
    H = fa.FracTF({Fraction(3, 4): 1.0}, {Fraction(1, 2): 1.0, 0: 1.0})
    t = np.linspace(0.0, 3.0, 31)
    r = fa.forced_response(H, t, t)
    ref = [_talbot(lambda s: s ** mp.mpf(0.75) / (s**2 * (mp.sqrt(s) + 1)), x) for x in t[1::10]]
    np.testing.assert_allclose(r.outputs[1::10], ref, rtol=1e-11, atol=0)


def test_bad_inputs_are_named():
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(ValueError, match="u: expected one input sample per time"):
        fa.forced_response(HALF, t, np.ones(5))
    with pytest.raises(ValueError, match="u: input samples must be finite"):
        fa.forced_response(HALF, t, np.full(11, np.nan))
    with pytest.raises(ValueError, match="method must be one of"):
        fa.forced_response(HALF, t, 1.0, method="dehoog")
    with pytest.raises(ValueError, match="needs an integer-order"):
        fa.forced_response(HALF, t, 1.0, method="python-control")
    with pytest.raises(ImproperSystemError, match="relative degree"):
        fa.forced_response(fa.s * HALF * fa.s**0.5, t, 1.0)
    with pytest.raises(UnstableSystemError):
        fa.forced_response(fa.FracTF(1.0, {Fraction(1, 2): 1.0, 0: -1.0}), t, 1.0)
    with pytest.raises(ValueError, match="strictly increasing"):
        fa.forced_response(HALF, t[::-1], 1.0)
