"""Residues of a ``FracTF`` at its simple poles, with error estimates.

The pole positions come from :func:`fracapprox.stability` (Newton-refined) and the residues
from ``N(p) / D'(p)``; both carry errors that the residue terms ``r e^(p t)`` of the pole
subtraction amplify like ``t |r|`` (issue 11: a q = 1/8 system with two close, lightly
damped pairs had an error 300x its estimate before these were counted). Used by
:func:`fracapprox.responses._timeresp.invert_fractf`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["residues_with_errors", "abs_poly"]


def residues_with_errors(F, p: np.ndarray):
    """Residues ``r = N(p) / D'(p)`` of ``F = N/D`` at simple poles, with error estimates.

    Pole error (first order, Wilkinson's root condition plus the remaining Newton step):
    ``dp = (|D(p)| + 4 eps sum_k |c_k| |p|**a_k) / |D'(p)|``; the coefficients of ``D``
    are taken as exact, the evaluation of ``D`` near ``p`` as accurate to its round-off
    ``eps sum_k |c_k| |p|**a_k``. Residue error:
    ``dr = |r'(p)| dp + 4 eps (cond N(p) + cond D'(p)) |r|`` with
    ``r' = N'/D' - N D''/D'**2`` and ``cond P(p) = sum_k |c_k| |p|**a_k / |P(p)|``.
    Non-finite values (a multiple pole listed once, ``D'(p) = 0``) are left to the
    caller (:func:`~fracapprox.responses._pole_subtraction.principal_parts` falls back
    to quadrature).
    """
    if p.size == 0:
        z = np.zeros(0)
        return z.astype(complex), z, z
    N, D = F.num, F.den
    dD, dN = D.derivative(), N.derivative()
    ddD = dD.derivative()
    r_abs = np.abs(p)
    eps = np.finfo(float).eps
    with np.errstate(all="ignore"):
        n, d1 = N(p), dD(p)
        res = n / d1
        dp = (np.abs(D(p)) + 4 * eps * abs_poly(D, r_abs)) / np.abs(d1)
        rprime = dN(p) / d1 - n * ddD(p) / d1**2
        cond = abs_poly(N, r_abs) / np.abs(n) + abs_poly(dD, r_abs) / np.abs(d1)
        dr = np.abs(rprime) * dp + 4 * eps * cond * np.abs(res)
    dp = np.where(np.isfinite(dp), dp, 0.0)
    dr = np.where(np.isfinite(dr), dr, 0.0)
    return np.atleast_1d(res), dp, dr


def abs_poly(p, r: np.ndarray) -> np.ndarray:
    """``sum_k |c_k| r**a_k`` for ``r = |s|`` (the scale of the evaluation's round-off)."""
    return p.abs_evaluate(r)
