"""Residues of a zero/pole/gain approximation (Oustaloup filters), against mpmath.

The pole-residue form is what a saved Oustaloup filter is evaluated from after ``load``.
Residues from a sum of complex logs lost ``|log| eps`` per factor: 1.6e-14 on
``oustaloup(0.5)``, and its pole-residue form differed from the zpk form by 6.7e-12
(1.5e-11 for ``refined_oustaloup(0.5)``); paired ratios give 2.6e-13 and 3.9e-13.
"""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest

import fracapprox as fa
from fracapprox.approx._result import Approximation


def _zpk_mp(z, p, k, x):
    out = mp.mpc(k)
    for zi in z:
        out *= mp.mpc(0, x) - mp.mpc(zi)
    for pi in p:
        out /= mp.mpc(0, x) - mp.mpc(pi)
    return complex(out)


@pytest.mark.parametrize("make", [lambda: fa.oustaloup(0.5), lambda: fa.refined_oustaloup(0.5)],
                         ids=["oustaloup", "refined_oustaloup"])
def test_pole_residue_form_of_oustaloup_filters(make):
    A = make()
    z, p, k = A.zpk()
    with mp.workdps(40):
        r_ref = []
        for i, pi in enumerate(p):
            v = mp.mpc(k)
            for zi in z:
                v *= mp.mpc(pi) - mp.mpc(zi)
            for j, pj in enumerate(p):
                if j != i:
                    v /= mp.mpc(pi) - mp.mpc(pj)
            r_ref.append(complex(v))
        w = np.geomspace(*A.band, 201)
        h_ref = np.array([_zpk_mp(z, p, k, x) for x in w])
    # match residues to poles (A.residues is aligned with A.poles)
    order = [int(np.argmin(np.abs(p - q))) for q in A.poles]
    np.testing.assert_allclose(A.residues, np.array(r_ref)[order], rtol=4 * p.size * 2.3e-16)
    B = Approximation.from_pole_residue(A.poles, A.residues, A.direct, band=A.band, method="x")
    assert np.max(np.abs(B(1j * w) / h_ref - 1)) < 1e-12  # was 6.7e-12 / 1.5e-11
