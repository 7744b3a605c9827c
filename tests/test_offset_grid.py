"""Forced responses on time grids far from 0 (time stamps): exact for the given floats.

``t = 1.7e9 + linspace(0, 1e-3, 101)`` is equally spaced only to ``eps |t|`` = 4e-7 (4 % of
``dt``); the response must use the true ``t_k - t_0``. References: the Mittag-Leffler
series of the ramp response of ``1/(s^0.5 + 1)`` in mpmath, the closed form of
``1/(s + 1)``, and the same elapsed times started at 0 (time invariance).
"""

from __future__ import annotations

import control
import mpmath as mp
import numpy as np

import fracapprox as fa
from fracapprox import s

T_OFF = 1.7e9 + np.linspace(0.0, 1e-3, 101)


def _ramp_half(tau: float) -> float:
    """Ramp response of 1/(s^0.5 + 1): tau^1.5 E_{0.5,2.5}(-tau^0.5), 40 digits."""
    with mp.workdps(40):
        x = mp.mpf(tau)
        if x == 0:
            return 0.0
        total, k = mp.mpf(0), 0
        while True:
            term = (-1) ** k * x ** (mp.mpf(k) / 2 + mp.mpf(3) / 2) / mp.gamma(mp.mpf(k) / 2 + 2.5)
            total += term
            if k > 10 and abs(term) < mp.mpf(10) ** -45 * abs(total):
                return float(total)
            k += 1


def test_fractional_ramp_on_offset_grid_matches_mittag_leffler():
    G = 1 / (s ** 0.5 + 1)
    tau = T_OFF - T_OFF[0]  # exact (Sterbenz): the elapsed times the floats really have
    r = fa.forced_response(G, T_OFF, tau)  # slope 1 exactly: the ramp R(t - t_0)
    ref = np.array([_ramp_half(x) for x in tau])
    assert np.array_equal(r.t, T_OFF)  # the original stamps are reported
    err = np.abs(r.outputs - ref)
    assert np.max(err[1:] / np.abs(ref[1:])) < 1e-10  # was 1.4e-3 (k dt used for t_k - t_0)
    # the estimate is now of the size of the error (was 1e-17 against 1.4e-3); at the first
    # samples (tau ~ 1e-5) it is below the error by about 1.5x, hence the 16 ulps of slack
    assert np.all(err <= r.error_estimate + 16 * np.finfo(float).eps * np.abs(ref))


def test_offset_grid_equals_the_grid_started_at_zero():
    # time invariance: the same elapsed times from 0 are an independent reference
    G = 1 / (s ** 0.5 + 1)
    tau = T_OFF - T_OFF[0]
    u = np.sin(2e3 * tau) + 0.5
    a = fa.forced_response(G, T_OFF, u)
    b = fa.forced_response(G, tau, u)
    np.testing.assert_allclose(a.y, b.y, rtol=1e-12, atol=1e-15)


def test_integer_order_offset_grid_is_accepted_and_exact():
    # python-control refused it ("time values must be equally spaced")
    G = control.tf([1.0], [1.0, 1.0])
    tau = T_OFF - T_OFF[0]
    r = fa.forced_response(G, T_OFF, tau)
    with mp.workdps(40):
        ref = np.array([float(mp.mpf(x) - 1 + mp.exp(-mp.mpf(x))) for x in tau])
    assert np.array_equal(r.t, T_OFF)
    np.testing.assert_allclose(r.outputs[1:], ref[1:], rtol=1e-9)


def test_integer_order_uniform_offset_grid_goes_to_python_control_shifted():
    # exactly representable stamps: uniform elapsed times, python-control on t - t[0]
    t = 1000.0 + 0.25 * np.arange(41)
    G = fa.frac(control.tf([2.0], [1.0, 3.0, 2.0]))
    r = fa.forced_response(G, t, np.ones_like(t))
    tau = t - t[0]
    ref = 1 - 2 * np.exp(-tau) + np.exp(-2 * tau)  # step response of 2/((s+1)(s+2))
    assert r.method == "python-control" and np.array_equal(r.t, t)
    np.testing.assert_allclose(r.outputs, ref, atol=1e-12)


def test_loop_response_on_offset_grid():
    G = 1 / (s + 1)
    C = fa.pid(2.0, ki=1.0)
    tau = T_OFF - T_OFF[0]
    loop = fa.closed_loop(G, C)
    a = loop.response(T_OFF, r=np.ones_like(tau))
    b = loop.response(tau, r=np.ones_like(tau))
    assert np.array_equal(a.t, T_OFF)
    np.testing.assert_allclose(a.y, b.y, rtol=1e-12, atol=1e-15)
