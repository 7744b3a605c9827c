"""Fit warnings with their figure, size limits checked before work, and small input gaps.

References: the zeros of a fit are checked as roots of its numerator polynomial
(numpy.roots of ``.tf()``, independent of the Rosenbrock pencil the library uses);
errors against the exact FracTF evaluated here; ``P = C1 G`` checked pointwise.
"""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest

import fracapprox as fa
from fracapprox.approx._api import MAX_FIT_ORDER, MAX_OUSTALOUP_N
from fracapprox.approx._fit_checks import ACCURACY_WARN_DB
from fracapprox.exact._cancellation import MAX_CANCELLER_TERMS, MAX_V


def _numerator_zeros(a) -> np.ndarray:
    tf = a.tf()
    return np.roots(np.asarray(tf.num[0][0], dtype=float))


# ----------------------------------------------------------------------------- warnings
def test_minimum_phase_target_gets_a_minimum_phase_fit():
    # issue 11: the default order-5 fit of this target had a zero at +2118
    H = fa.FracTF([1.0], {"1.5": 0.211, 0: 1.0})
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # neither NonMinimumPhaseFitWarning nor AccuracyWarning
        a = fa.approximate(H, order=5)
    assert np.all(_numerator_zeros(a).real < 0)
    replaced = a.info["minimum_phase_refit"]["replaced_zeros"]
    assert len(replaced) == 1 and 1e3 < replaced[0].real < 1e4
    w = np.geomspace(*a.band, 300)
    assert np.max(np.abs(a(1j * w) / H(1j * w) - 1)) < 0.05   # still a usable fit


def test_non_minimum_phase_fit_warns_with_the_zero():
    # s^1.5 is not strictly proper: no re-fit, the warning names the right-half-plane zero.
    # The fit is built, not fitted: A = (s - 5)(s + 2) / ((s + 1)(s + 10)) has its zeros at
    # +5 and -2 by construction (the default order-5 fit of s^1.5 used before had a zero at
    # +0.00069 or +0.58 depending on the BLAS kernel, and none once vector fitting moved to QR)
    from fracapprox.approx._fit_checks import check_fit

    H = fa.FracTF({"1.5": 1.0}, [1.0])
    a = fa.Approximation.from_pole_residue([-1.0, -10.0], [-2 / 3, -40 / 3], 1.0,
                                           band=(1e-3, 1e3), method="optimal")
    np.testing.assert_allclose(np.sort(_numerator_zeros(a).real), [-2.0, 5.0], rtol=1e-12)
    with pytest.warns(fa.NonMinimumPhaseFitWarning) as rec:
        check_fit(a, H, H(1j * np.array([1.0])), np.array([1.0]), refit=None)
    msg = str(rec[0].message)
    assert "1 right-half-plane zero(s)" in msg
    z = complex(re.search(r"e\.g\. ([^ ]+) \(band", msg).group(1))
    assert abs(z - 5.0) < 1e-3 * 5.0      # printed to 4 significant digits


def test_user_hf_bound_is_respected_and_warned():
    # with an explicit hf_bound the fit is not re-made; the right-half-plane zero is reported
    H = fa.FracTF([1.0], {"1.5": 0.211, 0: 1.0})
    with pytest.warns(fa.NonMinimumPhaseFitWarning, match=r"e\.g\. 2\d\d\d"):
        a = fa.approximate(H, order=5, hf_bound=1.0)
    assert np.any(_numerator_zeros(a).real > 0)


@pytest.fixture(scope="module")
def hopeless_by_construction():
    """s^1.5 at order 1 on the default band (1e-3, 1e3), with the warnings it raised.

    No first-order model comes near: a real ``A = (a s + b)/(s + c)`` has
    ``|A|^2 = (a^2 w^2 + b^2)/(w^2 + c^2)``, whose log-slope ``d log|A| / d log w`` lies
    strictly between -1 and 1, while ``s^1.5``'s is 1.5. So ``log10 |A/H|`` falls by more
    than 0.5 per decade, by more than 3 over the band's 6 decades, and ``|20 log10 |A/H||``
    exceeds 30 dB at one end or the other whatever the fit: 5x ACCURACY_WARN_DB. (The fit of
    issue 11, order 5, is hopeless only by the optimiser's luck: 12.7, 43 or 87 dB off
    depending on the code and the BLAS kernel, its relative error 0.97 .. 1.00002 around
    the old rule's threshold of 1.)
    """
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        a = fa.approximate(fa.FracTF({"1.5": 1.0}, [1.0]), order=1)
    return a, {r.category: str(r.message) for r in rec}


def test_accuracy_warning_on_a_hopeless_fit(hopeless_by_construction):
    a, caught = hopeless_by_construction
    assert a.order == 1 and np.all(a.poles.imag == 0)   # the premise of the slope argument
    assert a.band == pytest.approx((1e-3, 1e3), rel=1e-12)
    w = np.geomspace(*a.band, 2000)
    db = np.abs(20 * np.log10(np.abs(a(1j * w) / (1j * w) ** 1.5)))
    assert np.max(db) > 30 > ACCURACY_WARN_DB              # the fixture's bound, checked here
    msg = caught[fa.AccuracyWarning]
    assert re.search(r"dB / .* deg off the target", msg)
    reported = float(re.search(r"is ([0-9.e+]+) dB", msg).group(1))
    assert reported > 30
    # the message prints the fit's own max_db to 3 significant digits (rounding <= 5e-3)
    assert reported == pytest.approx(a.error.max_db, rel=5e-3)


def test_good_fit_is_silent():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fa.approximate(fa.canceller(8.2057, 20), order=8, band=(1e-2, 1e3))


# ------------------------------------------------------------------------------- limits
@pytest.mark.parametrize("order", [100000, 1000, MAX_FIT_ORDER + 1])
def test_fit_order_limit(order):
    # 1e5 died with a 298 GiB MemoryError, 1000 ran > 90 s
    with pytest.raises(ValueError, match=rf"order: at most {MAX_FIT_ORDER}.*got {order}"):
        fa.approximate(fa.canceller(8.2057, 20), order=order)


def test_oustaloup_order_limit():
    with pytest.raises(ValueError, match=rf"order: at most {MAX_OUSTALOUP_N}"):
        fa.approximate(fa.canceller(8.2057, 20), method="oustaloup", order=MAX_OUSTALOUP_N + 1)


@pytest.mark.parametrize("v", [1e20, 10**6, MAX_V + 1])
def test_cancellation_degree_limit(v):
    # 1e20 never returned, 1e6 took 16 s
    G = fa.FracTF([-1.0, 3.0], [1.0, 1.0])
    with pytest.raises(ValueError, match=rf"v must be at most MAX_V = {MAX_V}"):
        fa.partial_cancel(G, v)
    with pytest.raises(ValueError, match="MAX_V"):
        fa.canceller(3.0, v)


def test_cancellation_degree_at_the_limit_works():
    C1 = fa.canceller(3.0, MAX_V)
    s = np.array([0.5j, 2.0 + 1j])
    k = np.arange(MAX_V)
    ref = 1.0 / np.array([np.sum((x / 3.0) ** (k / MAX_V)) for x in s])
    np.testing.assert_allclose(C1(s), ref, rtol=1e-12)


def test_product_of_degrees_limit():
    # two zeros at v = 1000: 1e6 term products (113 s before)
    with pytest.raises(ValueError, match=rf"MAX_CANCELLER_TERMS = {MAX_CANCELLER_TERMS}"):
        fa.canceller([3.0, 4.0], 1000)


# --------------------------------------------------------------------------- small gaps
def test_zero_denominator_exponent_is_an_exponent_error():
    with pytest.raises(fa.ExponentError, match="zero denominator"):
        fa.exponent("1/0")
    with pytest.raises(fa.ExponentError, match="zero denominator"):
        fa.FracTF(1, {"1/0": 1})


def test_step_without_times():
    with pytest.raises(TypeError, match=r"t: expected a 1-D array of times"):
        fa.step(fa.FracTF([1.0], [1.0, 1.0]), None)
    with pytest.raises(TypeError, match=r"t: expected"):
        fa.step(fa.FracTF([1.0], [1.0, 1.0]), "0:10")


@pytest.mark.parametrize("z", ["8.2057", None, True])
def test_canceller_rejects_non_numbers(z):
    with pytest.raises(TypeError, match="z must be a positive real number"):
        fa.canceller(z, 20)


def test_partial_cancel_follows_its_own_advice():
    # G has the real zero 3 and the complex pair 0.5 +- 1.9365j (roots of s^2 - s + 4)
    num = np.polymul([-1.0, 3.0], [1.0, -1.0, 4.0])
    G = fa.FracTF(num.tolist(), [1.0, 4.0, 6.0, 4.0, 1.0])
    with pytest.raises(fa.UnsupportedZeroError, match="complex_zeros='ignore'"):
        fa.partial_cancel(G, 4)
    C1, P = fa.partial_cancel(G, 4, complex_zeros="ignore")
    s = np.array([0.1j, 1.0j, 3.0 + 2.0j, 40.0j])
    k = np.arange(4)
    c1_ref = 1.0 / np.array([np.sum((x / 3.0) ** (k / 4)) for x in s])
    np.testing.assert_allclose(C1(s), c1_ref, rtol=1e-12)
    np.testing.assert_allclose(P(s), c1_ref * np.polyval(num, s) / (s + 1) ** 4, rtol=1e-10)
    with pytest.raises(ValueError, match="complex_zeros"):
        fa.partial_cancel(G, 4, complex_zeros="skip")
