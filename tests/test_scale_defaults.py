"""Defaults that are times come from the loop's own scale (issue 11).

Under ``s -> s/k`` the responses satisfy ``y_k(t/k) = y(t)`` and ``u_k(t/k) = u(t)``
(exact identities), so every default window or grid must move to ``t/k`` and every
derived quantity keep its value (times divided by ``k``; ITAE by ``k^2``, IAE by ``k``).
The references are the same functions on the unscaled loop plus closed forms for the
rules themselves; what is tested is that no default is an absolute number of seconds
(``PEAK_T_MIN = 0.01 s``, ``U_T_MIN = 0.01 s``, ``min(1 s, H/10)``, ``INTEGER_DT = 2.5 ms``
were). ``k`` spans 1e-6 .. 1e6.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fracapprox as fa
from fracapprox.loopfit._loop_weight import BOUND_RTOL
from fracapprox.loopfit._u_window import U_T_MIN_CROSSOVER, u_window_start
from fracapprox.responses._characteristics import PEAK_T_MIN_FRACTION, peak_window_start
from fracapprox.tuning._objectives import step_metrics, time_grid

REL = 1e-10
log_k = st.floats(min_value=-6.0, max_value=6.0, allow_nan=False)
# Example 1's gain crossover with v = 20, C2 = 0.1 + 0.5 s: mpmath findroot of |L(jw)| = 1
WC_EX1 = 0.21734737011724792


def scaled(T, k: float) -> fa.FracTF:
    """``T(s / k)``."""
    T = fa.frac(T)
    return fa.FracTF(T.num.scale_variable(1.0 / k), T.den.scale_variable(1.0 / k))


def _ex1(k):
    G = fa.plants.example1()
    C1, _ = fa.partial_cancel(G, 20)
    return scaled(G, k), scaled(fa.pid(0.1, kd=0.5), k), scaled(C1, k)


def test_rules_on_example1():
    # the documented values: 0.01 s on Example 1's 60 s grid, 0.00998 s for the u window
    assert peak_window_start(np.linspace(0, 60, 7)) == pytest.approx(0.01, rel=1e-15)
    assert PEAK_T_MIN_FRACTION * 60 == pytest.approx(0.01, rel=1e-15)
    assert u_window_start(WC_EX1) == pytest.approx(0.00998401774, rel=1e-9)
    assert u_window_start(None, 20.0) == pytest.approx(0.01, rel=1e-15)
    t, _ = time_grid(60.0)
    assert t[np.searchsorted(t, 0.01)] == pytest.approx(0.01, rel=1e-15)  # the window edge
    # Example 1's grid is release 0.1's: uniform on [0, 60] plus 120 log samples on [0.01, 1]
    old = np.union1d(np.linspace(0, 60, 1201), np.geomspace(0.01, 1.0, 120))
    np.testing.assert_allclose(t, old, rtol=1e-15, atol=0)
    with pytest.raises(ValueError, match="t_end"):
        u_window_start(None)
    with pytest.raises(ValueError, match="wc"):
        u_window_start(-1.0)


@settings(max_examples=3, deadline=None)
@given(lk=log_k)
def test_peak_effort_of_closed_loop_u_is_scale_invariant(lk):
    k = 10.0**lk
    t = np.union1d(np.linspace(0.0, 60.0, 601), np.geomspace(0.01, 1.0, 41))
    G0, C20, C10 = _ex1(1.0)
    Gk, C2k, C1k = _ex1(k)
    r0 = fa.closed_loop(G0, fa.frac(C20) * C10).step(t)
    rk = fa.closed_loop(Gk, fa.frac(C2k) * C1k).step(t / k)
    p0, t0 = fa.peak_effort(r0)
    pk, tk = fa.peak_effort(rk)
    sel = t >= 0.01
    assert t0 == pytest.approx(0.01, rel=1e-12)  # u ~ t^(-1/20): the peak is the window edge
    assert abs(pk - p0) <= REL * np.max(np.abs(r0.outputs["u"][sel]))
    assert tk * k == pytest.approx(t0, rel=1e-12)


@settings(max_examples=3, deadline=None)
@given(lk=log_k)
def test_design_metrics_of_one_candidate_are_scale_invariant(lk):
    # one fixed candidate (no search): ITAE / k^2, IAE / k, settling / k, undershoot,
    # overshoot and peak u unchanged, on the horizon H / k
    k = 10.0**lk
    G0 = fa.plants.example1()
    d0 = fa.evaluate_design(G0, 20, {"kp": 0.1, "kd": 0.5}, horizon=60.0)
    dk = fa.evaluate_design(scaled(G0, k), 20, {"kp": 0.1, "kd": 0.5 / k}, horizon=60.0 / k)
    m0, mk = d0.metrics, dk.metrics
    assert mk["itae"] * k**2 == pytest.approx(m0["itae"], rel=REL)
    assert mk["iae"] * k == pytest.approx(m0["iae"], rel=REL)
    assert mk["settling_time"] * k == pytest.approx(m0["settling_time"], rel=REL)
    for key in ("undershoot", "overshoot", "peak_u"):
        assert abs(mk[key] - m0[key]) <= REL * max(1.0, abs(m0[key])), key
    assert mk["peak_u_time"] * k == pytest.approx(m0["peak_u_time"], rel=1e-12)
    assert m0["peak_u_time"] == pytest.approx(0.01, rel=1e-12)  # Example 1: as in release 0.1


@pytest.mark.parametrize("k", [1e-6, 1.0, 1e6])
def test_step_metrics_closed_form_at_every_scale(k):
    # y = 1 - exp(-k t), u = 2 exp(-3 k t) on the horizon 12 / k: ITAE = (1 - 13 e^-12)/k^2,
    # settling ln(50)/k, peak u at the window edge (12/k)/6000; integer-order grid too
    H = 12.0 / k
    for integer in (False, True):
        t, uni = time_grid(H, integer_order=integer)
        m = step_metrics(t, 1 - np.exp(-k * t), 2 * np.exp(-3 * k * t), uni)
        assert m["itae"] * k**2 == pytest.approx(1 - 13 * math.exp(-12), rel=1e-4)
        assert m["settling_time"] * k == pytest.approx(math.log(50), rel=1e-4)
        assert m["peak_u_time"] * k == pytest.approx(0.002, rel=1e-12)
        assert m["peak_u"] == pytest.approx(2 * math.exp(-0.006), rel=1e-12)


def _same_bound(b0, bk) -> None:
    """``b0`` and ``bk`` (the loop and ``L(s/k)``) agree to the accuracy the bound states.

    Both are split bounds (asserted): ``sup_r + rem``. ``step_sup`` / ``impulse_sup`` return
    the supremum of the rational part's response to within their sampling slack (a value in
    ``[sup, sup + tol]``, ``tol = _SLACK * l1`` for y, ``_U_SLACK * u_ibp`` for u), and the
    samples are placed by R's poles and residues, which rounding moves (R is a 40-pole vector
    fit: equally good fits differ in their representation). Two fits R0, Rk of the same data
    differ by at most the sum of their remainders (each an L1 / integration-by-parts bound of
    ``data - R``), so ``|b0 - bk| <= tol + 2 (rem0 + remk)``. In exact arithmetic the bounds
    are equal: every grid, window and sampling step follows ``s -> s/k``.
    """
    from fracapprox.loopfit._loop_weight import _U_SLACK
    from fracapprox.loopfit._step_split import _SLACK

    for b in (b0, bk):
        assert b.y == b.y_parts["split"] and b.u == b.y_parts["u_split"]
    P0, Pk = b0.y_parts, bk.y_parts
    l1 = abs(b0.dc) + min(P0["abs"], P0["re"], P0["im"])
    tol_y = _SLACK * l1 + 2 * (P0["remainder"] + Pk["remainder"])
    tol_u = _U_SLACK * P0["u_ibp"] + 2 * (P0["u_remainder"] + Pk["u_remainder"])
    assert abs(bk.y - b0.y) <= tol_y, (bk.y, b0.y, tol_y)
    assert abs(bk.u - b0.u) <= tol_u, (bk.u, b0.u, tol_u)
    # the plain L1 bound has no fit in it: the same quadrature, up to its error estimate
    assert Pk["abs"] == pytest.approx(P0["abs"], rel=2 * BOUND_RTOL)


@settings(max_examples=2, deadline=None)
@given(lk=log_k)
def test_step_error_bound_default_u_window_is_scale_invariant(lk):
    k = 10.0**lk
    band = (7.2e-3, 1e3)
    G0, C20, C10 = _ex1(1.0)
    Gk, C2k, C1k = _ex1(k)
    a0 = fa.approximate(C10, order=8, band=band, method="lsq")
    ak = fa.approximate(C1k, order=8, band=(band[0] * k, band[1] * k), method="lsq")
    b0 = fa.step_error_bound(G0, C20, C10, a0)
    bk = fa.step_error_bound(Gk, C2k, C1k, ak)
    assert b0.u_t_min == pytest.approx(U_T_MIN_CROSSOVER / WC_EX1, rel=1e-9)
    assert bk.u_t_min * k == pytest.approx(b0.u_t_min, rel=1e-9)
    # the bounds to their own stated accuracy (_same_bound), not to 1e-3: the u bound of
    # L(s/k) was 0.3% off when vector fitting used the normal equations (cond^2 ~ 1e11), and
    # the y bound 1e-4 off when ceil(240 +- rounding) gave 241 quadrature panels
    _same_bound(b0, bk)


@pytest.mark.parametrize("k", [1e-6, 1e6])
def test_u_bound_of_a_pi_loop_is_finite_at_every_scale(k):
    # with a proper C2 (no derivative) F = dU/(jw) decays like 1/w above the band; whether
    # it "vanishes" was judged against an absolute 1e-12, and F scales as 1/k: u was inf for
    # k <= 1e-3 and 0.00168 for k >= 1
    G, C1 = fa.plants.example1(), fa.partial_cancel(fa.plants.example1(), 20)[0]
    C2 = fa.pid(0.05, ki=0.005)
    band = (7.2e-3, 1e3)
    b = []
    for kk in (1.0, k):
        a = fa.approximate(scaled(C1, kk), order=8, band=(band[0] * kk, band[1] * kk),
                           method="lsq")
        b.append(fa.step_error_bound(scaled(G, kk), scaled(C2, kk), scaled(C1, kk), a))
    assert np.isfinite(b[0].u) and np.isfinite(b[1].u)
    _same_bound(*b)


@pytest.mark.parametrize("k", [1e-6, 1e6])
def test_step_info_window_of_a_system_without_poles_is_scale_invariant(k):
    # 1/(s^0.5 + 1) has no poles on the principal sheet: the window comes from the bandwidth,
    # whose scan was a fixed 1e-8 .. 1e8 rad/s grid (with 1 rad/s as fallback)
    from fractions import Fraction

    def T(kk):
        return fa.FracTF(kk**0.5, {Fraction(1, 2): 1.0, 0: kk**0.5})  # 1/(s^0.5+1) at s/kk

    i0, ik = fa.step_info(T(1.0)), fa.step_info(T(k))
    for key in ("RiseTime", "SettlingTime", "PeakTime"):
        assert ik[key] * k == pytest.approx(i0[key], rel=1e-9), key


@pytest.mark.parametrize("k", [1e-6, 1.0, 1e6])
def test_loop_scale_without_gain_crossover_is_the_loops_own(k):
    # |L| < 1 everywhere (a small PD, no integrator): the loop's scale is the peak of |T S|,
    # found on the margins scan range (set by the loop's corners), not on a fixed
    # 1e-6..1e8 rad/s grid
    from fracapprox.loopfit import LoopData
    from fracapprox.loopfit import highest_crossover as crossover_frequency

    G0 = (1 - fa.s / 2) / (fa.s + 1) ** 2  # no integrator: |L(0)| = 0.1
    C10, _ = fa.partial_cancel(G0, 4)
    C20 = fa.pid(0.1, kd=0.01)
    G, C2, C1 = scaled(G0, k), scaled(C20, k), scaled(C10, k)
    assert crossover_frequency(C2 * C1 * G) is None
    ld = LoopData(G, C2, C1)
    assert np.isfinite(ld.wc) and ld.wc > 0
    # (|T S| of this loop is largest at DC, so wc is the low edge of the scan: a fixed grid
    # put it at 1e-6 rad/s for every k)
    ref = LoopData(G0, C20, C10).wc
    assert ld.wc / k == pytest.approx(ref, rel=1e-10)


@pytest.mark.parametrize("k", [1e-2, 1e2, 10**2.7, 1e5])
def test_log_integral_panel_count_does_not_follow_rounding(k):
    # the bounds' quadrature runs over wc 1e-6 .. wc 1e6: 12 decades of 20 panels, whose count
    # was ceil(240 +- rounding of ln(w_hi) - ln(w_lo)): 241 at these k, 240 at k = 1, and the
    # bounds of L(s/k) moved by up to 1e-4 relative (Example 1, step_error_bound's y)
    from fracapprox.loopfit._log_quadrature import log_integral

    def f(kk):
        def g(w):
            x = w / kk  # a resonance (damping 0.05) and a kink: the panels get bisected
            return np.vstack([np.abs(1.0 / (1.0 + 0.1j * x - x**2)) * x / (1.0 + x),
                              np.abs(np.cos(np.log(x)))])
        return g

    r1 = log_integral(f(1.0), 1e-6, 1e6)
    rk = log_integral(f(k), k * 1e-6, k * 1e6)
    assert rk.panels == r1.panels
    # same nodes up to the rounding of ln w (|ln w| <= 30 here: 30 eps relative in w); the
    # value and the error estimate (sums of the 15 * panels node values, |K15 - G7| rounded
    # to a few eps of |K15|) up to the rounding of such a sum
    np.testing.assert_allclose(rk.omega / k, r1.omega, rtol=100 * np.finfo(float).eps)
    tol = 15 * r1.panels * np.finfo(float).eps
    np.testing.assert_allclose(rk.value, r1.value, rtol=tol)
    assert np.all(np.abs(rk.quad_error - r1.quad_error) <= tol * r1.value)
