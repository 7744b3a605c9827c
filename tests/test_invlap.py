"""fracapprox.invlap against closed forms; the documented failures of de Hoog and Talbot."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import erfcx

from fracapprox.responses import _contours as contours
from fracapprox.responses import _pole_subtraction as pole_subtraction

T = np.linspace(0.05, 20, 400)
REF_HALF = 1 - erfcx(np.sqrt(T))  # L^-1[1/(s(s^0.5+1))]


def half(s):
    return 1 / (s * (np.sqrt(s) + 1))


# lightly damped rational 1/(s(s^2+0.35s+140)) (closed form)
WN = np.sqrt(140.0)
Z = 0.35 / (2 * WN)
WD = WN * np.sqrt(1 - Z * Z)
REF_LD = (1 - np.exp(-Z * WN * T) * (np.cos(WD * T) + Z / np.sqrt(1 - Z * Z) * np.sin(WD * T)))
REF_LD = REF_LD / 140.0
P_LD = np.roots([1.0, 0.35, 140.0])


def light(s):
    return 1 / (s * (s**2 + 0.35 * s + 140))


def test_parabola_on_branch_cut_only():
    r = contours.invert_contour(half, T)
    np.testing.assert_allclose(r.y, REF_HALF, atol=2e-14, rtol=0)
    assert r.evaluations == 17
    assert np.all(np.abs(r.y - REF_HALF) <= r.error_estimate)


@pytest.mark.parametrize("with_residues", [True, False])
def test_pole_subtraction_lightly_damped(with_residues):
    res = 1 / (P_LD * (2 * P_LD + 0.35)) if with_residues else None
    parts = pole_subtraction.principal_parts(light, P_LD, res, cut=False)
    r = pole_subtraction.invert_subtracted(light, T, parts)
    np.testing.assert_allclose(r.y, REF_LD, atol=1e-15, rtol=0)
    assert r.evaluations <= 20


def test_double_pole_laurent():
    parts = pole_subtraction.principal_parts(lambda s: 1 / (s * (s + 1) ** 2), [-1.0, -1.0],
                                             cut=False)
    np.testing.assert_allclose(parts.coefs[0], [-1.0, -1.0], atol=1e-13)
    r = pole_subtraction.invert_subtracted(lambda s: 1 / (s * (s + 1) ** 2), T, parts)
    np.testing.assert_allclose(r.y, 1 - np.exp(-T) * (1 + T), atol=1e-13, rtol=0)


def test_dehoog_and_talbot_fine_on_smooth_fail_on_lightly_damped():
    # smooth case: both work (invlap.m accuracy ~ tol = 1e-9)
    np.testing.assert_allclose(contours.dehoog(half, T).y, REF_HALF, atol=1e-7)
    np.testing.assert_allclose(contours.talbot(half, T).y, REF_HALF, atol=1e-10)
    # documented failure: lightly damped poles are silently lost at large t
    late = T > 5
    for fn in (contours.dehoog, contours.talbot):
        err = np.max(np.abs(fn(light, T).y[late] - REF_LD[late])) / np.max(np.abs(REF_LD))
        assert err > 1e-3


def test_dehoog_exact_on_exponential():
    # 1/(s+1) -> e^-t; invlap.m's per-decade block (T = 2 max t) costs accuracy at the
    # block's small t (4e-8 at t = 1 measured), as documented
    t = np.array([0.1, 0.5, 1.0, 3.0, 7.0])
    np.testing.assert_allclose(contours.dehoog(lambda s: 1 / (s + 1), t).y, np.exp(-t),
                               atol=1e-7, rtol=0)


def test_bad_poles_rejected():
    with pytest.raises(ValueError, match="poles"):
        pole_subtraction.principal_parts(half, [np.nan])
    with pytest.raises(ValueError, match="residues"):
        pole_subtraction.principal_parts(half, [-1 + 1j, -1 - 1j], [1.0])


def test_double_pole_listed_once_with_infinite_residue():
    # a caller passing N(p)/D'(p) = inf for a double pole: quadrature takes over
    F = lambda s: 1 / (s * (s + 1) ** 2)  # noqa: E731
    parts = pole_subtraction.principal_parts(F, [-1.0], [np.inf], cut=False)
    np.testing.assert_allclose(parts.coefs[0], [-1.0, -1.0], atol=1e-13)
