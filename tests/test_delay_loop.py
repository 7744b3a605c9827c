"""Step and forced responses of loops with a dead time against independent references:
closed forms (mpmath, 60 digits), Prabhakar functions (mpmath), the time-scaling law."""

from __future__ import annotations

import math
from fractions import Fraction

import mpmath as mpm
import numpy as np
import pytest
from delay_ref import pi_u as _pi_u
from delay_ref import pi_y as _pi_y
from hypothesis import given, settings
from hypothesis import strategies as st

import fracapprox as fa

s = fa.s
mpm.mp.dps = 60


@pytest.fixture(scope="module")
def pi_step():
    G = fa.delay(1.0) / (s + 1)
    t = np.linspace(0, 30, 601)
    return t, fa.closed_loop(G, 1 + 1 / s).step(t)


def test_pi_loop_y_within_1e10_and_estimates_bound(pi_step):
    t, r = pi_step
    ref = np.array([float(_pi_y(x)) for x in t])
    err = np.abs(r.outputs["y"] - ref)
    assert err.max() < 1e-10
    assert np.all(r.error_y >= err)
    assert r.final_value == 1.0


def test_pi_loop_u_within_1e10_and_estimates_bound(pi_step):
    t, r = pi_step
    ref = np.array([float(_pi_u(x)) for x in t])
    err = np.abs(r.outputs["u"] - ref)
    assert err.max() < 1e-10
    assert np.all(r.error_u >= err)


def _prabhakar(g, a, b, z):
    """E^g_{a,b}(z) = sum_n (g)_n z^n / (n! Gamma(a n + b)), summed to 1e-32."""
    tot, n, term = mpm.mpf(0), 0, mpm.mpf(1)
    while n < 30 or abs(term) > mpm.mpf(10) ** -32:
        term = mpm.rf(g, n) * z**n / (mpm.factorial(n) * mpm.gamma(a * n + b))
        tot += term
        n += 1
    return tot


def _frac_y(t):
    """exp(-0.5 s)/(s^0.5 + 1), Kp = 2: sum (-1)^(k+1) 2^k tk^(k/2) E^k_{1/2, k/2+1}(-tk^(1/2))."""
    t = mpm.mpf(t)
    y = mpm.mpf(0)
    k = 1
    while k * mpm.mpf("0.5") < t:
        tk = t - k * mpm.mpf("0.5")
        y += (-1) ** (k + 1) * 2**k * tk ** (mpm.mpf(k) / 2) * _prabhakar(
            k, mpm.mpf(1) / 2, mpm.mpf(k) / 2 + 1, -mpm.sqrt(tk))
        k += 1
    return y


def test_fractional_loop_against_prabhakar_functions():
    G = fa.frac(1 / (s**Fraction(1, 2) + 1), delay=0.5)
    t = np.linspace(0, 15, 31)
    r = fa.closed_loop(G, 2.0).step(t)
    with mpm.workdps(40):
        ref = np.array([float(_frac_y(x)) for x in t])
    err = np.abs(r.outputs["y"] - ref)
    assert err.max() < 1e-10
    assert np.all(r.error_y >= err)


def _pd_y(t, c=0.5):
    """exp(-s)/(s+1) under 1 + 0.5 s: L0 = c + (1 - c)/(s + 1), L0^k/s by the binomial
    theorem and regularised gamma functions P(i, t)."""
    t = mpm.mpf(t)
    y = mpm.mpf(0)
    for k in range(1, int(mpm.floor(t)) + 1):
        tk = t - k
        f = sum(mpm.binomial(k, i) * mpm.mpf(c) ** (k - i) * (1 - mpm.mpf(c)) ** i
                * (mpm.gammainc(i, 0, tk, regularized=True) if i else 1) for i in range(k + 1))
        y += (-1) ** (k + 1) * f
    return y


def test_neutral_pd_loop_jumps_at_every_dead_time():
    cl = fa.closed_loop(fa.delay(1.0) / (s + 1), 1 + 0.5 * s)
    assert cl.stability.stable and cl.stability.kind == "neutral"
    k = np.arange(1, 11)
    t = np.unique(np.concatenate([k - 1e-6, k.astype(float), np.linspace(0, 10.5, 43)]))
    r = cl.step(t)
    ref = np.array([float(_pd_y(x)) for x in t])
    err = np.abs(r.outputs["y"] - ref)
    assert err.max() < 1e-10
    assert np.all(r.error_y >= err)
    jumps = r.outputs["y"][np.isin(t, k)] - r.outputs["y"][np.isin(t, k - 1e-6)]
    ref_jumps = np.array([float(_pd_y(x) - _pd_y(x - mpm.mpf("1e-6"))) for x in k])
    np.testing.assert_allclose(jumps, ref_jumps, atol=1e-10)
    # the jump itself is (-1)^(k+1) c^k: the rest is the slope over 1e-6
    np.testing.assert_allclose(jumps, (-1.0) ** (k + 1) * 0.5**k, atol=2e-6)


def test_neutral_loop_with_high_frequency_gain_one_or_more_is_refused():
    G = fa.delay(1.0) / (s + 1)
    cl = fa.closed_loop(G, 1 + 2 * s)
    st_ = cl.stability
    assert not st_.stable and st_.unstable_count == -1
    assert st_.chain_abscissa == pytest.approx(math.log(2.0))
    with pytest.raises(fa.UnstableSystemError, match="every delay"):
        cl.step(np.linspace(0, 5, 11))


def test_advanced_loop_is_refused():
    with pytest.raises(fa.ImproperSystemError, match="advanced"):
        fa.closed_loop(fa.delay(1.0) / (s + 1), 1 + s + s**2)


def test_delayed_loop_transfers_are_not_fractfs():
    cl = fa.closed_loop(fa.delay(1.0) / (s + 1), 1 + 1 / s)
    with pytest.raises(AttributeError, match="not FracTFs"):
        _ = cl.T
    assert cl.delay == 1.0


def test_delay_in_the_controller_delays_u_only():
    t = np.linspace(0, 12, 97)
    a = fa.closed_loop(fa.delay(1.0) / (s + 1), 1 + 1 / s).step(t)
    b = fa.closed_loop(1 / (s + 1), fa.frac(1 + 1 / s, delay=1.0)).step(t)
    np.testing.assert_allclose(a.outputs["y"], b.outputs["y"], atol=1e-13)
    ua = np.interp(t - 1.0, t, a.outputs["u"], left=0.0)
    np.testing.assert_allclose(b.outputs["u"][t >= 1][::8], ua[t >= 1][::8], atol=1e-12)
    assert np.all(b.outputs["u"][t < 1] == 0)


def test_gang_of_four_responses():
    G, C = fa.delay(1.0) / (s + 1), 1 + 1 / s
    S, PS, CS, T = fa.gang_of_four(G, C)
    t = np.linspace(0, 20, 81)
    rT, rS = fa.step(T, t), fa.step(S, t)
    np.testing.assert_allclose(rS.outputs + rT.outputs, 1.0, atol=1e-12)
    ref = np.array([float(_pi_y(x)) for x in t])
    np.testing.assert_allclose(rT.outputs, ref, atol=1e-12)
    lr = fa.closed_loop(G, C).response(t, r=1.0, d=0.5)
    np.testing.assert_allclose(lr.outputs["y"], ref + 0.5 * fa.step(PS, t).outputs, atol=1e-12)
    # the impulse of T is the derivative of the step (closed form)
    tt = t[t != np.round(t)]
    ri = fa.impulse(T, tt)
    dref = np.array([float(sum((-1) ** (k + 1) * (mpm.mpf(x) - k) ** (k - 1) / mpm.factorial(k - 1)
                               for k in range(1, int(x) + 1))) for x in tt])
    assert np.all(np.abs(ri.outputs - dref) <= ri.error_estimate)
    assert fa.stability(T).stable


def test_step_info_of_a_delayed_loop():
    r = fa.closed_loop(fa.delay(1.0) / (s + 1), 1 + 1 / s).step(np.linspace(0, 40, 4001))
    info = fa.step_info(r)
    # y = 1 + ... : the peak is at t = 3, y(3) = 2 - 1/2 + 0 = 1.5 (closed form)
    assert info["Peak"] == pytest.approx(1.5, abs=1e-12)
    assert info["PeakTime"] == pytest.approx(3.0)


@settings(max_examples=8, deadline=None)
@given(st.floats(min_value=-2, max_value=2))
def test_time_scaling(logk):
    """G(k s), C(k s): the delay and the time scale by k, y_k(k t) = y(t)."""
    k = 10.0**logk
    t = np.array([0.5, 1.7, 4.2, 9.9])
    y = fa.closed_loop(fa.delay(1.0) / (s + 1), 1 + 1 / s).step(t)
    yk = fa.closed_loop(fa.delay(k) / (k * s + 1), 1 + 1 / (k * s)).step(k * t)
    assert np.all(np.abs(yk.outputs["y"] - y.outputs["y"]) <= yk.error_y + y.error_y)
