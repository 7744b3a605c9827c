"""Tests of Oustaloup's filter and the refined (Xue-Chen) filter.

References: the closed-form definitions (Oustaloup et al. 2000; Xue, Zhao,
Chen 2006) re-implemented here with plain numpy products, the exact
``(jw)^alpha = w^alpha exp(j alpha pi/2)``, and the measured figures of
``shared/notes/rational-fitting.md`` (1201 log points of the band).
"""

from __future__ import annotations

import warnings

import control
import numpy as np
import pytest

from fracapprox import oustaloup, refined_oustaloup
from fracapprox.exceptions import UnstableFitWarning

pytestmark = pytest.mark.numeric  # numerically sensitive: rerun under a second BLAS kernel

BAND = (1e-3, 1e3)
W_ERR = np.geomspace(1e-3, 1e3, 1201)


def power(w, a):
    return w**a * np.exp(1j * np.pi / 2 * a)


def closed_form(alpha, wb, wh, N, s):
    """Oustaloup's filter written out from the 2000 paper's formula."""
    out = np.full(s.shape, wh**alpha, dtype=complex)
    for k in range(-N, N + 1):
        wz = wb * (wh / wb) ** ((k + N + 0.5 * (1 - alpha)) / (2 * N + 1))
        wp = wb * (wh / wb) ** ((k + N + 0.5 * (1 + alpha)) / (2 * N + 1))
        out *= (s + wz) / (s + wp)
    return out


def errors(values, w, a):
    q = values / power(w, a)
    return np.max(np.abs(20 * np.log10(np.abs(q)))), np.max(np.abs(np.degrees(np.angle(q))))


@pytest.mark.parametrize("alpha", [0.5, 0.05, -0.3, 0.9])
def test_matches_closed_form(alpha):
    A = oustaloup(alpha, BAND, order=5)
    k = np.arange(-5, 6)
    wz = 1e-3 * 1e6 ** ((k + 5 + 0.5 * (1 - alpha)) / 11)
    wp = 1e-3 * 1e6 ** ((k + 5 + 0.5 * (1 + alpha)) / 11)
    z, p, gain = A.zpk()
    np.testing.assert_allclose(np.sort(-z.real), np.sort(wz), rtol=1e-13)
    np.testing.assert_allclose(np.sort(-p.real), np.sort(wp), rtol=1e-13)
    np.testing.assert_allclose(gain, 1e3**alpha, rtol=1e-13)
    s = 1j * np.geomspace(1e-5, 1e5, 50)
    np.testing.assert_allclose(A(s), closed_form(alpha, 1e-3, 1e3, 5, s), rtol=1e-12)
    assert A.order == 11 and A.is_stable and A.is_minimum_phase


@pytest.mark.parametrize("alpha", [0.5, -0.7])
def test_gain_exact_at_geometric_centre(alpha):
    wb, wh = 2e-2, 5e3
    A = oustaloup(alpha, (wb, wh), order=3)
    wc = np.sqrt(wb * wh)
    val = A(np.array([1j * wc]))[0]
    np.testing.assert_allclose(abs(val), wc**alpha, rtol=1e-12)
    # the phase is only approximate there (ripple of the finite product)
    assert abs(np.degrees(np.angle(val)) - 90 * alpha) < 1.0


@pytest.mark.parametrize(
    ("alpha", "design", "db", "deg"),
    [  # figures of shared/notes/rational-fitting.md, judged on [1e-3, 1e3]
        (0.5, (1e-3, 1e3), 1.39, 22.5),
        (0.05, (1e-3, 1e3), 0.134, 2.25),
        (0.5, (1e-4, 1e4), 0.052, 2.4),
        (0.05, (1e-4, 1e4), 0.0079, 0.22),
    ],
)
def test_reproduces_notes(alpha, design, db, deg):
    A = oustaloup(alpha, design, order=5)
    e_db, e_deg = errors(A(1j * W_ERR), W_ERR, alpha)
    np.testing.assert_allclose([e_db, e_deg], [db, deg], rtol=0.03)
    if design == BAND:  # the recorded error is the error on the design band
        np.testing.assert_allclose([A.error.max_db, A.error.max_deg], [e_db, e_deg], rtol=1e-9)


def test_integer_part_split_off():
    w = np.geomspace(1e-2, 1e2, 30)
    A = oustaloup(1.5, BAND, order=4)
    ref = closed_form(0.5, *BAND, 4, 1j * w)  # the paper's formula, not the code under test
    np.testing.assert_allclose(A(1j * w), 1j * w * ref, rtol=1e-12)
    assert A.is_stable and A.order == 9
    with pytest.warns(UnstableFitWarning):
        C = oustaloup(-1.5, BAND, order=4)  # exact integrator: pole at the origin
    assert not C.is_stable
    np.testing.assert_allclose(C(1j * w), closed_form(-0.5, *BAND, 4, 1j * w) / (1j * w),
                               rtol=1e-12)
    D = oustaloup(2.25, BAND, order=4)  # trunc: s^2 times the filter of s^0.25
    np.testing.assert_allclose(D(1j * w), (1j * w) ** 2 * closed_form(0.25, *BAND, 4, 1j * w),
                               rtol=1e-12)


def test_integer_alpha_is_exact_without_filter_states():
    # regression: alpha = 1 gave 7 states of cancelling pole/zero pairs (N = 3)
    w = np.geomspace(1e-2, 1e2, 30)
    A = oustaloup(1, BAND, order=3)
    assert A.order == 0 and A.error.max_rel < 1e-14
    np.testing.assert_allclose(A(1j * w), 1j * w, rtol=1e-14)
    B = oustaloup(0.0, BAND, order=3)
    assert B.order == 0 and B.ss().nstates == 0
    np.testing.assert_allclose(B(1j * w), 1.0, rtol=1e-15)
    with pytest.warns(UnstableFitWarning):
        C = oustaloup(-2, BAND, order=3)
    assert C.order == 2
    np.testing.assert_allclose(C(1j * w), (1j * w) ** -2.0, rtol=1e-14)


def test_repeated_integrators_have_a_state_space_form():
    # regression: oustaloup(-2.5).ss() raised "repeated poles have no simple pole/residue form"
    w = np.geomspace(1e-3, 1e3, 60)
    with pytest.warns(UnstableFitWarning):
        A = oustaloup(-2.5, BAND, order=3)
    with pytest.warns(UnstableFitWarning):
        S = A.ss()
    assert S.nstates == 9
    ref = (1j * w) ** -2.0 * closed_form(-0.5, *BAND, 3, 1j * w)
    np.testing.assert_allclose(np.asarray(S(1j * w)).ravel(), ref, rtol=1e-9)
    assert np.count_nonzero(np.abs(control.poles(S)) < 1e-12) == 2


def refined_closed_form(alpha, wb, wh, N, s, b=10.0, d=9.0):
    """Xue's new_fod: (d wh/b)^a (d s^2 + b wh s)/(d(1-a)s^2 + b wh s + d a) * Oustaloup."""
    K = (d * wh / b) ** alpha
    corr = (d * s**2 + b * wh * s) / (d * (1 - alpha) * s**2 + b * wh * s + d * alpha)
    return K / wh**alpha * corr * closed_form(alpha, wb, wh, N, s)


@pytest.mark.parametrize(("alpha", "db", "deg"), [(0.5, 0.46, 4.8), (0.05, 0.080, 0.80)])
def test_refined_matches_definition_and_notes(alpha, db, deg):
    A = refined_oustaloup(alpha, BAND, order=5)
    s = 1j * np.geomspace(1e-5, 1e5, 40)
    np.testing.assert_allclose(A(s), refined_closed_form(alpha, 1e-3, 1e3, 5, s), rtol=1e-11)
    assert A.order == 13 and A.is_stable
    assert not A.is_minimum_phase  # the correction factor has a zero at s = 0
    e_db, e_deg = errors(A(1j * W_ERR), W_ERR, alpha)
    np.testing.assert_allclose([e_db, e_deg], [db, deg], rtol=0.03)


def test_refined_negative_alpha_refused():
    # the published correction denominator has a right-half-plane root for alpha < 0
    roots = np.roots([9 * (1 + 0.5), 10 * 1e3, 9 * -0.5])
    assert np.max(roots.real) == pytest.approx(4.5e-4, rel=1e-2)
    with pytest.raises(ValueError, match="right-half-plane"):
        refined_oustaloup(-0.5, BAND, order=5)
    with pytest.raises(ValueError, match="0 < alpha < 1"):
        refined_oustaloup(1.2, BAND, order=5)


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"alpha": float("nan")}, ValueError, "alpha"),
        ({"alpha": float("inf")}, ValueError, "alpha"),
        ({"alpha": "0.5"}, TypeError, "alpha"),
        ({"order": 0}, ValueError, "order"),
        ({"order": 2.5}, ValueError, "order"),
        ({"band": (1e3, 1e-3)}, ValueError, "band"),
        ({"band": (0.0, 1e3)}, ValueError, "band"),
        ({"band": (-1.0, 1e3)}, ValueError, "band"),
        ({"band": (1.0, float("inf"))}, ValueError, "band"),
        ({"band": 5}, TypeError, "band"),
    ],
)
def test_bad_input(kwargs, exc, match):
    args = {"alpha": 0.5, "band": BAND, "order": 5} | kwargs
    with pytest.raises(exc, match=match):
        oustaloup(**args)
    if "alpha" not in kwargs:
        with pytest.raises(exc, match=match):
            refined_oustaloup(**args)


@pytest.mark.parametrize(("kw", "exc"), [({"b": "10"}, TypeError), ({"d": None}, TypeError),
                                         ({"b": 0.0}, ValueError), ({"d": -9.0}, ValueError),
                                         ({"b": float("nan")}, ValueError)])
def test_refined_bad_correction_parameters(kw, exc):
    # regression: a non-number b or d gave a bare numpy "ufunc 'isfinite'" TypeError
    name = next(iter(kw))
    with pytest.raises(exc, match=f"^{name} must be"):
        refined_oustaloup(0.5, BAND, order=3, **kw)


def test_conversions_agree():
    A = oustaloup(0.5, (1e-2, 1e2), order=3)
    w = np.geomspace(1e-3, 1e3, 60)
    ref = closed_form(0.5, 1e-2, 1e2, 3, 1j * w)
    tf = A.tf()
    np.testing.assert_allclose(np.asarray(tf(1j * w)).ravel(), ref, rtol=1e-9)
    ss = A.ss()
    np.testing.assert_allclose(np.asarray(ss(1j * w)).ravel(), ref, rtol=1e-9)
    assert isinstance(ss, control.StateSpace) and ss.nstates == 7
    # pole/residue form reproduces the factored form
    r, p, d = A.residues, A.poles, A.direct
    pr = d + np.sum(r[:, None] / (1j * w[None, :] - p[:, None]), axis=0)
    np.testing.assert_allclose(pr, ref, rtol=1e-11)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        A.ss(form="modal")
