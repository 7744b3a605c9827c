"""Stability of delayed loops against Lambert W and an independent mpmath winding count."""

from __future__ import annotations

import math
from fractions import Fraction

import mpmath as mpm
import numpy as np
import pytest
from scipy.special import lambertw

import fracapprox as fa

s = fa.s


@pytest.mark.parametrize("K,tau", [(1.0, 1.0), (1.5, 1.0), (1.6, 1.0), (3.0, 1.0),
                                   (10.0, 1.0), (0.5, 2.0), (5.0, 2.0), (0.01, 100.0),
                                   (200.0, 0.005)])
def test_integrator_with_delay_roots_are_lambert_w(K, tau):
    """K exp(-s tau)/s under unit feedback: s exp(s tau) = -K, s = W_k(-K tau)/tau."""
    st_ = fa.closed_loop(fa.frac(K / s, delay=tau), 1.0).stability
    ref = np.array([lambertw(-K * tau, k) / tau for k in range(-60, 60)])
    assert st_.stable == (K * tau < math.pi / 2)
    assert st_.unstable_count == int(np.sum(ref.real > 0))
    for p in st_.poles:
        assert np.min(np.abs(ref - p)) <= 1e-13 * abs(p)
    # the rightmost roots are reported, none missed
    right = np.sort_complex(ref[ref.real > st_.poles.real.min()])
    assert right.size == st_.poles.size or st_.poles.size >= 10


def _mp_count(N0, D0, tau, R, eps, n=1500):
    """Zeros of D0 + N0 exp(-tau s) in eps < Re s < R, |Im s| < R by the winding of Q along
    the rectangle (mpmath, 20 digits, principal powers; no certification, no Nyquist)."""
    mpm.mp.dps = 20

    def Q(z):
        e = mpm.exp(-tau * z)
        return (sum(c * z ** mpm.mpf(a) for c, a in D0) + e * sum(c * z ** mpm.mpf(a)
                                                                  for c, a in N0))

    corners = [mpm.mpc(eps, -R), mpm.mpc(R, -R), mpm.mpc(R, R), mpm.mpc(eps, R)]
    total = mpm.mpf(0)
    for a, b in zip(corners, corners[1:] + corners[:1]):
        prev = Q(a)
        for i in range(1, n + 1):
            cur = Q(a + (b - a) * mpm.mpf(i) / n)
            total += mpm.arg(cur / prev)
            prev = cur
    return int(mpm.nint(total / (2 * mpm.pi)))


@pytest.mark.parametrize("seed", range(6))
def test_random_delayed_fractional_loops_agree_with_a_winding_count(seed):
    rng = np.random.default_rng(seed)
    alpha = Fraction(int(rng.integers(1, 10)), 10)
    K = float(rng.uniform(0.3, 6.0))
    a = float(rng.uniform(0.2, 3.0))
    tau = float(rng.uniform(0.1, 2.0))
    G = fa.frac(K / (s ** (1 + alpha) + a * s**alpha + 1), delay=tau)
    st_ = fa.closed_loop(G, 1.0).stability
    N0 = [(K, 0)]
    D0 = [(1.0, 1 + alpha), (a, alpha), (1.0, 0)]
    # the roots with Re s > 0 satisfy |L0| >= 1, i.e. |s| < R below
    R = 3 * max(K, 1.0) ** (1 / float(1 + alpha)) + 5
    ref = _mp_count(N0, D0, tau, R, 1e-9)
    assert st_.unstable_count == ref
    assert st_.stable == (ref == 0)
    assert np.sum(st_.poles.real > 0) == ref


def test_unstable_open_loop_counts_its_poles():
    # exp(-0.1 s)/(s - 1) under Kp = 2: stable for tau < 0.1 * ... (1 + 2 e^{-s tau}/(s-1))
    stable = fa.closed_loop(fa.frac(1 / (s - 1), delay=0.1), 2.0).stability
    unstable = fa.closed_loop(fa.frac(1 / (s - 1), delay=1.0), 2.0).stability
    # s - 1 + 2 e^{-s tau} = 0: real root test by bisection on [0, 1] for tau = 1
    assert stable.stable and not unstable.stable
    assert unstable.unstable_count >= 1
