"""Certified step-error bounds and loop-weighted fits on a plant with a dead time.

Plant ``G = (1 - s/2) exp(-s) / ((s + 1)(0.5 s + 1))`` (inverse response and dead time),
canceller ``C1 = 1 / (1 + (s/2)^(1/2))`` (partial cancellation, v = 2), PI controller
``C2 = 0.3 (1 + 1/(1.5 s))``. References: the exact loop's step by mpmath's de Hoog
inversion at 30 digits (its error estimated by the distance to mpmath's Talbot
inversion), independent of fracapprox; the approximated (rational) delayed loop's step by
``fa.closed_loop(...).step`` with its own error estimate, checked against de Hoog at a few
times.
"""

from __future__ import annotations

import warnings

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fracapprox as fa
from fracapprox.exceptions import AccuracyWarning
from fracapprox.loopfit._loop_weight import BOUND_RTOL
from fracapprox.loopfit._step_split import _SLACK

s = fa.s
TAU = 1.0
G0 = (1 - s / 2) / ((s + 1) * (0.5 * s + 1))
G = fa.delay(TAU) * G0
C1 = fa.partial_cancel(G0, 2)[0]
C2 = 0.3 * (1 + 1 / (1.5 * s))
#: sample times: the transient (between the kinks at t = k tau) and the slow tail
T_REF = np.concatenate([np.arange(1.25, 12.0, 0.5), [14.5, 18.5, 25.5, 35.5]])


def _mp_loop(c1, tau=TAU, output="y"):
    """``Y = L / (s (1 + L))`` or ``U = C2 C1 / (s (1 + L))`` in mpmath, from the
    coefficients above (no fracapprox)."""

    def Y(x):
        g0 = (1 - x / 2) / ((x + 1) * (mp.mpf("0.5") * x + 1))
        c2 = mp.mpf("0.3") * (1 + 1 / (mp.mpf("1.5") * x))
        L = c2 * c1(x) * g0 * mp.exp(-tau * x)
        return (L if output == "y" else c2 * c1(x)) / (1 + L) / x

    return Y


def _mp_c1(x):
    return 1 / (1 + mp.sqrt(x / 2))


def _mp_rational(a):
    z, p, k = a.zpk()

    def c1a(x):
        v = mp.mpf(float(k))
        for zz in z:
            v *= x - mp.mpc(complex(zz))
        for pp in p:
            v /= x - mp.mpc(complex(pp))
        return v

    return c1a


def _invert(Y, t, methods=("dehoog", "talbot")):
    """Values (de Hoog) and error estimates (distance to Talbot) of ``L^-1[Y]`` at ``t``."""
    with mp.workdps(30):
        v = np.array([[float(mp.re(mp.invertlaplace(Y, float(tt), method=m)))
                       for tt in t] for m in methods])
    return v[0], (np.abs(v[0] - v[1]) if len(methods) > 1 else np.zeros(t.size))


@pytest.fixture(scope="module")
def exact_y():
    y, e = _invert(_mp_loop(_mp_c1), T_REF)
    assert np.max(e) < 1e-4  # the two inversions agree (8e-6 at 0.25 s past the kink)
    return y, e


#: u: from just after the window start (u_t_min is 0.013 s here) through the transient
T_U = np.concatenate([[0.02, 0.05, 0.1, 0.2, 0.4, 0.7], np.arange(1.25, 12.0, 0.5)])


@pytest.fixture(scope="module")
def exact_u():
    u, e = _invert(_mp_loop(_mp_c1, output="u"), T_U)
    assert np.max(e) < 1e-4
    return u, e


def _approx_y(a, t=T_REF, output="y"):
    """The approximated delayed loop's step (delay-exact) and its error estimate."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AccuracyWarning)
        r = fa.closed_loop(G, C2 * fa.frac(a.tf())).step(t)
    return (np.asarray(r.outputs[output]),
            np.asarray(r.error_y if output == "y" else r.error_u))


def _true_u_error(a, exact_u, t_min):
    u, eu = exact_u
    ua, ea = _approx_y(a, T_U, "u")
    idx = [2, 8]
    um, _ = _invert(_mp_loop(_mp_rational(a), output="u"), T_U[idx], methods=("dehoog",))
    np.testing.assert_allclose(ua[idx], um, rtol=0, atol=1e-7)
    keep = T_U >= t_min
    return float(np.max((np.abs(ua - u) - eu - ea)[keep]))


def _true_error(a, exact_y):
    y, ey = exact_y
    ya, ea = _approx_y(a)
    # the simulated delayed loop agrees with an independent inversion at three times
    idx = [1, 8, 20]
    ym, em = _invert(_mp_loop(_mp_rational(a)), T_REF[idx], methods=("dehoog",))
    np.testing.assert_allclose(ya[idx], ym, rtol=0, atol=1e-7)
    # the largest sampled error, less what the references may be off by: a lower
    # bound on sup_t |y_a - y|
    return float(np.max(np.abs(ya - y) - ey - ea))


def test_the_exact_delayed_loop_is_stable():
    st_ = fa.closed_loop(G, C2 * C1).stability
    assert st_.stable and st_.kind == "retarded"


@pytest.mark.parametrize("order", range(3, 9))
def test_the_bound_is_never_below_the_true_error(order, exact_y):
    a = fa.approximate(C1, order=order, band=(1e-3, 1e3))
    b = fa.step_error_bound(G, C2, C1, a)
    err = _true_error(a, exact_y)
    assert err > 0  # the comparison is not vacuous
    assert b.y >= err, (order, b.y, err)
    assert any("envelope" in n for n in b.notes)


@pytest.mark.parametrize("order", [3, 5, 8])
def test_the_u_bound_is_never_below_the_true_u_error(order, exact_u):
    a = fa.approximate(C1, order=order, band=(1e-3, 1e3))
    b = fa.step_error_bound(G, C2, C1, a)
    err = _true_u_error(a, exact_u, b.u_t_min)
    assert err > 0 and np.isfinite(b.u)
    assert b.u >= err, (order, b.u, err)  # measured 2.1-3.5x


def test_a_zero_delay_gives_the_delay_free_answers():
    a = fa.approximate(C1, order=5, band=(1e-3, 1e3))
    G_0 = fa.delay(0.0) * G0
    b0, b = fa.step_error_bound(G0, C2, C1, a), fa.step_error_bound(G_0, C2, C1, a)
    assert b.y == b0.y and b.u == b0.u and b.notes == ()
    f0 = fa.fit_in_loop(C1, G0, C2, 3, outputs=("y",), polish=False)
    f = fa.fit_in_loop(C1, G_0, C2, 3, outputs=("y",), polish=False)
    np.testing.assert_array_equal(f.approximation.poles, f0.approximation.poles)
    assert f.bound_y == f0.bound_y


def _scaled(k: float):
    """The loop with ``s -> k s`` (times ``k t``, dead time ``k tau``) and the same model."""
    G0k = (1 - k * s / 2) / ((k * s + 1) * (0.5 * k * s + 1))
    C2k = 0.3 * (1 + 1 / (1.5 * k * s))
    return fa.delay(k * TAU) * G0k, C2k, fa.partial_cancel(G0k, 2)[0]


_A5 = fa.approximate(C1, order=5, band=(1e-3, 1e3))


@settings(max_examples=3, deadline=None)
@given(lk=st.floats(min_value=-2.0, max_value=2.0))
def test_time_scaling_leaves_the_bound_and_scales_the_frequencies(lk):
    k = 10.0**lk
    Gk, C2k, C1k = _scaled(k)
    # C1a(k s): poles and residues / k
    ak = fa.Approximation.from_pole_residue(_A5.poles / k, _A5.residues / k, _A5.direct,
                                            band=(1e-3 / k, 1e3 / k), method="optimal")
    b1 = fa.step_error_bound(G, C2, C1, _A5)
    bk = fa.step_error_bound(Gk, C2k, C1k, ak)
    # as tests/test_scale_defaults.py: equal up to the sampling slack and the remainders
    P1, Pk = b1.y_parts, bk.y_parts
    tol = _SLACK * (abs(b1.dc) + P1["abs"]) + 2 * (P1["remainder"] + Pk["remainder"])
    assert abs(bk.y - b1.y) <= tol, (bk.y, b1.y, tol)
    assert Pk["abs"] == pytest.approx(P1["abs"], rel=2 * BOUND_RTOL)
    assert Pk["envelope_w"] * k == pytest.approx(P1["envelope_w"], rel=1e-9)
    # u: no fit in it (grids, window and differences follow s -> k s); rounding only
    assert bk.u == pytest.approx(b1.u, rel=1e-6) and bk.u_t_min == pytest.approx(
        k * b1.u_t_min, rel=1e-9)
    assert bk.integral.omega[0] * k == pytest.approx(b1.integral.omega[0], rel=1e-9)


def test_fit_in_loop_on_the_delayed_plant(exact_y):
    order = 5
    fit = fa.fit_in_loop(C1, G, C2, order, outputs=("y",))
    a = fit.approximation
    assert a.order == order and a.is_stable and a.is_minimum_phase
    assert fit.bound_y < 1e-3  # measured 4.7e-4 (the band fit's bound: 9.2e-3)
    assert "dead time" in fit.polish["skipped"] and not fit.polish["kept"]
    err_fit = _true_error(a, exact_y)
    assert fit.bound_y >= err_fit
    band = fa.approximate(C1, order=order, band=(1e-3, 1e3))
    err_band = _true_error(band, exact_y)
    # the loop weight pays: a smaller true step error than the band fit's at this order
    assert err_fit < err_band, (err_fit, err_band)


def test_fit_in_loop_for_y_and_u_on_the_delayed_plant(exact_y, exact_u):
    fit = fa.fit_in_loop(C1, G, C2, 4)
    a = fit.approximation
    assert a.is_stable and a.is_minimum_phase
    assert np.isfinite(fit.bound_u) and fit.bound_u < 0.05  # measured 0.012
    assert fit.bound_y >= _true_error(a, exact_y)
    assert fit.bound_u >= _true_u_error(a, exact_u, fit.u_t_min)


def test_delayed_fits_refuse_what_they_cannot_certify():
    with pytest.raises(ValueError, match="outputs"):  # u with a delay in C2: no bound
        fa.fit_in_loop(C1, G0, fa.delay(TAU) * C2, 4)
    with pytest.raises(ValueError, match="polish=True"):
        fa.fit_in_loop(C1, G, C2, 4, outputs=("y",), polish=True)
    with pytest.raises(ValueError, match="C1"):
        fa.fit_in_loop(fa.delay(0.5) * C1, G0, C2, 4, outputs=("y",))
    with pytest.raises(ValueError, match="C1"):
        fa.step_error_bound(G0, C2, fa.delay(0.5) * C1, _A5)


def test_the_deprecated_loop_path_takes_a_delayed_plant():
    with pytest.warns(DeprecationWarning):
        a = fa.approximate(C1, order=3, loop=(G, C2), outputs=("y",))
    assert a.method == "loop" and a.is_stable and np.isfinite(a.error.bound_y)
