"""AccuracyWarning of approximate: a grossly inaccurate fit and an unstable target are loud,
a good fit is quiet. The threshold is ACCURACY_WARN_DB = 6.02 dB (the model more than twice or
less than half the target); the cases are far from it on both sides, and the fits' errors
are checked against mpmath values of the targets, not against the fit's own report."""

from __future__ import annotations

import warnings

import mpmath as mp
import numpy as np
import pytest

import fracapprox as fa
from fracapprox import AccuracyWarning, s
from fracapprox.approx._fit_checks import ACCURACY_WARN_DB

W = np.geomspace(1e-2, 1e2, 41)


def _db_error(A, target, w=W) -> float:
    """max |20 log10 |A(jw) / H(jw)|| with H from mpmath (principal branch, 30 digits)."""
    with mp.workdps(30):
        h = np.array([complex(target(mp.mpc(0, x))) for x in w])
    return float(np.max(np.abs(20 * np.log10(np.abs(A(1j * w) / h)))))


def _fit(H, **kw):
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        A = fa.approximate(H, **kw)
    return A, [r for r in rec if issubclass(r.category, AccuracyWarning)]


def test_too_small_fit_of_s_to_the_1_5_warns_in_db():
    # docs/input-validation.md's example: order 5 on the default band
    A, rec = _fit(s ** 1.5, order=5)
    w = np.geomspace(*A.band, 61)
    assert _db_error(A, lambda x: x ** mp.mpf(1.5), w) > 2 * ACCURACY_WARN_DB
    assert len(rec) == 1
    msg = str(rec[0].message)
    assert "dB" in msg and "order" in msg and "band" in msg


def test_unstable_target_warns_that_a_stable_fit_cannot_represent_it():
    A, rec = _fit(1 / (s ** 0.5 - 1), order=5)
    assert A.is_stable
    assert _db_error(A, lambda x: 1 / (mp.sqrt(x) - 1)) > 20  # measured 47..49 dB
    assert len(rec) == 1
    msg = str(rec[0].message)
    assert "unstable pole" in msg and "cannot represent" in msg and "dB" in msg
    assert "e.g. 1+0j" in msg  # the pole at s = 1


@pytest.mark.parametrize("H, target", [
    (1 / (s ** 0.5 + 1), lambda x: 1 / (mp.sqrt(x) + 1)),
    (s ** 0.5, lambda x: mp.sqrt(x)),
], ids=["stable_fractional", "half_derivative"])
def test_accurate_fit_is_quiet(H, target):
    A, rec = _fit(H, order=7)
    w = np.geomspace(*A.band, 61)
    assert _db_error(A, target, w) < ACCURACY_WARN_DB / 10
    assert rec == []
