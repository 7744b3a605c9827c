"""Delayed rational loops against the series in exp(-s tau) term by term in closed form
(mpmath partial fractions at 50 digits, :mod:`delay_ref`): every reported error estimate
is a bound, the series and the root residues hand over without an AccuracyWarning."""

from __future__ import annotations

import warnings

import delay_ref
import numpy as np
from delay_ref import rational, series_reference
from hypothesis import HealthCheck, Phase, assume, example, given, settings
from hypothesis import strategies as st
from numpy.polynomial import polynomial as npp

import fracapprox as fa
from fracapprox.exceptions import AccuracyWarning

s = fa.s
EPS = np.finfo(float).eps
#: The reference's own error (50 digits, terms of size about 1): its t = k tau values are
#: residue sums that vanish to 1e-50, not exactly.
REF_ERR = 1e-40


def _loop(K, L, z, T1, T2, integ, Kp, Ti, Td=0.0, N=10.0):
    """Plant ``K (1 - s/z) exp(-L s) / ((T1 s + 1)(T2 s + 1) s**integ)`` (``z = inf``: no
    zero, ``T2 = 0``: first order) under ``Kp (1 + 1/(Ti s) + Td s / (Td/N s + 1))``:
    the fracapprox loop and the references of ``L0`` and ``C0`` (ascending numerators,
    factored denominators)."""
    num_g = [1.0] if z == np.inf else [1.0, -1.0 / z]
    G0 = fa.FracTF(K, 1) if z == np.inf else K * (1 - s / z)
    poles_g, gain_g = [], K
    for T in (T1, T2):
        if T:
            G0 = G0 / (T * s + 1)
            poles_g.append((-1.0 / T, 1))
            gain_g /= T
    if integ:
        G0 = G0 / s
        poles_g.append((0.0, 1))
    # C0 = Kp ((Ti s + 1)(Td/N s + 1) + Ti Td s^2) / (Ti s (Td/N s + 1))
    if Td:
        f = Td / N
        num_c = npp.polyadd(npp.polymul([1.0, Ti], [1.0, f]), [0.0, 0.0, Ti * Td]).tolist()
        C0 = Kp * (1 + 1 / (Ti * s) + Td * s / (f * s + 1))
        poles_c, gain_c = [(0.0, 1), (-1.0 / f, 1)], Kp / (Ti * f)
    else:
        num_c = [1.0, Ti]
        C0 = Kp * (1 + 1 / (Ti * s))
        poles_c, gain_c = [(0.0, 1)], Kp / Ti
    loop = fa.closed_loop(fa.delay(L) * G0, C0)
    L0 = rational(npp.polymul(num_c, num_g).tolist(), poles_c + poles_g, gain_c * gain_g)
    Cr = rational(num_c, poles_c, gain_c)
    return loop, L0, Cr


def _check(loop, L0, Cr, L, t):
    with warnings.catch_warnings():
        warnings.simplefilter("error", AccuracyWarning)
        r = loop.step(t)
    y_ref, y_ref_err = _reference(L0, L0, L, L, t)
    u_ref, u_ref_err = _reference(Cr, L0, 0.0, L, t)
    for v, e, ref, ref_err in ((r.outputs["y"], r.error_y, y_ref, y_ref_err),
                               (r.outputs["u"], r.error_u, u_ref, u_ref_err)):
        err = np.abs(v - ref)
        assert np.all(ref_err < 1e-13)  # the reference is good enough to judge the estimate
        assert np.all(err <= e + 2 * EPS * np.abs(ref) + ref_err + REF_ERR), \
            t[np.argmax(err - e)]
    return r, y_ref, u_ref


#: Digits of the reference. Its terms cancel like exp(sigma t): on a lag loop with L = 3.5,
#: sum |f_k| reached about 1e44 at t = 10 L, so 50 digits left the reference 3e-3 off there.
REF_DPS = 100


def _reference(A, L0, a, tau, t):
    """The series reference at ``REF_DPS`` digits, with its own error: its change from
    ``REF_DPS - 30`` digits (the cancellation of its terms, measured, not assumed)."""
    old = delay_ref.DPS
    try:
        delay_ref.DPS = REF_DPS
        hi = np.array([float(x) for x in series_reference(A, L0, a, tau, t)])
        delay_ref.DPS = REF_DPS - 30
        lo = np.array([float(x) for x in series_reference(A, L0, a, tau, t)])
    finally:
        delay_ref.DPS = old
    return hi, np.abs(hi - lo)


def _times(L, n=4000, every=10):
    """Every ``every``-th of ``n`` points on [0, 10 L], plus those next to each k L."""
    t = np.linspace(0, 10 * L, n)
    idx = set(range(0, n, every)) | {n - 1}
    for k in range(1, 11):
        i = int(np.searchsorted(t, k * L))
        idx |= {max(i - 1, 0), min(i, n - 1)}
    return t, np.array(sorted(idx))


def test_inverse_response_plant_under_pi():
    """(1 - s/2) e^{-s} / ((s + 1)(s/2 + 1)) under 0.4 (1 + 1/(1.5 s)): the series' estimate
    once left out the round-off of subtracting its high-order principal parts (1e8 times
    |F| on the contour at k = 6) and was 12 times below its error at t = 9.3, so the two
    methods "disagreed"; now y and u lie within their estimates of the closed form on the
    whole 4000-point grid over 10 dead times, with no warning."""
    loop, L0, Cr = _loop(1.0, 1.0, 2.0, 1.0, 0.5, 0, 0.4, 1.5)
    t, idx = _times(1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", AccuracyWarning)
        r = loop.step(t)
    y_ref = np.array(series_reference(L0, L0, 1.0, 1.0, t[idx]))
    u_ref = np.array(series_reference(Cr, L0, 0.0, 1.0, t[idx]))
    for v, e, ref in ((r.outputs["y"][idx], r.error_y[idx], y_ref),
                      (r.outputs["u"][idx], r.error_u[idx], u_ref)):
        err = np.abs(v - ref)
        assert np.all(err <= e + 2 * EPS * np.abs(ref) + REF_ERR)
        assert err.max() < 1e-12 and e.max() < 1e-9


def test_each_method_bounds_its_own_error_on_the_inverse_response_loop():
    """The series alone and the root residues alone (not only the one kept at each t)."""
    from fracapprox.responses._delay_loop import open_loop_poles
    from fracapprox.responses._delay_series import series_response
    from fracapprox.responses._root_residues import root_residue_response

    loop, L0, Cr = _loop(1.0, 1.0, 2.0, 1.0, 0.5, 0, 0.4, 1.5)
    dl = loop.delay_loop
    C0 = loop.C.without_delay()
    pL, pC = open_loop_poles(dl.L0), open_loop_poles(C0)
    t = np.linspace(0.05, 10, 97)
    for A, a, pA, ref in ((dl.L0, 1.0, pL, L0), (C0, 0.0, pC, Cr)):
        x_ref = np.array(series_reference(ref, L0, a, 1.0, t))
        rs = series_response(A, a, dl, t, 1, pA, pL, False)
        assert np.all(np.abs(rs.y - x_ref) <= rs.error_estimate + REF_ERR)
        late = t >= a + 2.0
        yb, eb = root_residue_response(dl, A, a, t[late], 1)
        assert np.all(np.abs(yb - x_ref[late]) <= eb + REF_ERR)


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.filter_too_much],
          phases=[Phase.explicit, Phase.generate])  # an example takes seconds: no shrinking
@given(kind=st.sampled_from(["inverse", "lag", "integrating"]),
       pid=st.booleans(),
       L=st.floats(0.2, 5.0),
       T1=st.floats(0.2, 3.0), T2=st.floats(0.1, 2.0), z=st.floats(0.5, 4.0),
       gain=st.floats(0.2, 0.7), Ti=st.floats(0.5, 3.0), Td=st.floats(0.05, 0.5))
@example(kind="inverse", pid=True, L=1.0, T1=1.0, T2=1.0, z=1.0, gain=0.5, Ti=1.0, Td=0.5)
def test_random_dead_time_loops_within_estimates_of_the_closed_form(kind, pid, L, T1, T2, z,
                                                                    gain, Ti, Td):
    """Inverse-response, lag and integrating plants with PI or filtered PID, in units of
    the lag (times scaled by T1): y and u within their estimates on [0, 10 L]. The
    example (a double lag, zero at s = 1, PID) once lost a chain root near Im p = 12 to
    Newton's method: the root residues were 2e-3 off with an estimate of 1e-10."""
    integ = kind == "integrating"
    zz = z * T1 if kind == "inverse" else np.inf
    T2 = T2 * T1 if kind != "integrating" else 0.0
    # gains that keep most draws stable: the ultimate gain of a lag with dead time L is
    # about T/L at L << T (Ziegler-Nichols), so scale by (T1 + L) / L
    Kp = gain * (T1 + L) / L / (1.0 + (T1 / zz if kind == "inverse" else 0.0))
    if integ:
        Kp = gain / (2 * L)
    loop, L0, Cr = _loop(1.0, L, zz, T1, T2, integ, Kp, Ti * (T1 + L),
                         Td * T1 if pid else 0.0)
    assume(loop.stability.stable)
    t = np.linspace(0, 10 * L, 41)
    _check(loop, L0, Cr, L, t)


def test_rightmost_root_of_the_inverse_response_loop_is_real_and_reported():
    """Q(s) = 0.75 s (s + 1)(s + 2) + 0.4 (1 + 1.5 s)(1 - s/2) exp(-s): its real root near
    -0.4 (mpmath) is the rightmost, ahead of the pair near -0.48 +- 0.66j; Newton's
    method once dropped every negative real root of an integer-order loop."""
    import mpmath as mp

    def Q(x):
        return (mp.mpf("0.75") * x * (x + 1) * (x + 2)
                + mp.mpf("0.4") * (1 + mp.mpf("1.5") * x) * (1 - x / 2) * mp.exp(-x))

    with mp.workdps(30):
        p_ref = float(mp.findroot(Q, -0.4))
    loop, _, _ = _loop(1.0, 1.0, 2.0, 1.0, 0.5, 0, 0.4, 1.5)
    poles = loop.stability.poles
    assert abs(poles[0] - p_ref) <= 1e-12 * abs(p_ref)
    assert poles[0].imag == 0


@settings(max_examples=5, deadline=None)
@given(st.floats(min_value=-2, max_value=2))
def test_time_scaling_of_the_inverse_response_loop(logk):
    """G(k s), C(k s): dead time and times scale by k, y_k(k t) = y(t), u_k(k t) = u(t)
    within the summed estimates (the series, the root box and the tail are in units of
    tau)."""
    k = 10.0**logk
    t = np.array([0.3, 1.7, 2.5, 4.2, 6.1, 9.9])
    loop, _, _ = _loop(1.0, 1.0, 2.0, 1.0, 0.5, 0, 0.4, 1.5)
    loop_k, _, _ = _loop(1.0, k, 2.0 / k, k, 0.5 * k, 0, 0.4, 1.5 * k)
    r, rk = loop.step(t), loop_k.step(k * t)
    for a, b, ea, eb in ((r.outputs["y"], rk.outputs["y"], r.error_y, rk.error_y),
                         (r.outputs["u"], rk.outputs["u"], r.error_u, rk.error_u)):
        assert np.all(np.abs(a - b) <= ea + eb)
