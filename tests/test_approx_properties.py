"""Property tests of approximate(): random fractional targets, every fit stable, honest error.

Targets ``H = (c0 + c1 s^a1) / (1 + c2 s^a2)`` with random exponents in (-1, 1)
and positive coefficients (each term ``c (jw)^a`` has ``|arg| < 90 deg``, so
numerator and denominator never vanish on the axis), on random bands of 2-8
decades. Reference: the exact target evaluated here from its definition,
``c exp(a (log w + j pi/2))``, and the fit evaluated from its public
pole/residue attributes.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fracapprox import FracTF, approximate

pytestmark = pytest.mark.numeric  # numerically sensitive: rerun under a second BLAS kernel

exps = st.integers(-19, 19).filter(lambda k: k != 0).map(lambda k: Fraction(k, 20))
coefs = st.floats(-1.0, 1.0).map(lambda u: 10.0**u)


@st.composite
def targets(draw):
    a1, a2 = draw(exps), draw(exps)
    c0, c1, c2 = draw(coefs), draw(coefs), draw(coefs)
    lo = draw(st.floats(-3.0, 1.0))
    decades = draw(st.floats(2.0, 8.0))
    return (c0, c1, a1, c2, a2), (10.0**lo, 10.0 ** (lo + decades))


def exact(params, w):
    c0, c1, a1, c2, a2 = params
    lw = np.log(w) + 1j * np.pi / 2
    return (c0 + c1 * np.exp(float(a1) * lw)) / (1 + c2 * np.exp(float(a2) * lw))


@settings(max_examples=25, deadline=None)
@given(targets(), st.sampled_from(["lsq", "minimax", "optimal"]), st.integers(3, 10),
       st.booleans())
def test_fit_stable_and_error_honest(target, method, order, minimum_phase):
    params, band = target
    c0, c1, a1, c2, a2 = params
    H = FracTF({0: c0, a1: c1}, {0: 1.0, a2: c2})
    A = approximate(H, method=method, order=order, band=band, minimum_phase=minimum_phase)
    assert A.is_stable and A.order == order
    assert np.all(A.poles.real < 0)
    if minimum_phase:
        assert A.is_minimum_phase
    w = np.geomspace(band[0], band[1], 1201)
    np.testing.assert_allclose(A.error.omega, w, rtol=1e-13)
    fit = A.direct + np.sum(A.residues[:, None] / (1j * w[None, :] - A.poles[:, None]), axis=0)
    q = fit / exact(params, w)
    e_db = np.abs(20 * np.log10(np.abs(q)))
    e_deg = np.abs(np.degrees(np.angle(q)))
    e_rel = np.abs(q - 1)
    np.testing.assert_allclose([A.error.max_db, A.error.max_deg, A.error.max_rel],
                               [e_db.max(), e_deg.max(), e_rel.max()], rtol=1e-7, atol=1e-12)
    # the reported frequency is where the maximum occurs (ties: any of them)
    at = np.argmin(np.abs(w - A.error.w_rel))
    assert e_rel[at] >= e_rel.max() * (1 - 1e-7) - 1e-13
