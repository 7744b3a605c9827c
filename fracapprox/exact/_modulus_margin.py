"""Stability (modulus) margin ``sm = min_w |1 + L(jw)|`` of a loop, on its exact frequency response.

python-control's ``stability_margins`` returns it as ``sm`` with its
frequency ``wms``; ``1 / sm`` is the peak sensitivity ``Ms = max |S(jw)|``,
the robustness figure read first (``sm >= 0.5``, ``Ms <= 2``, is the usual
target).

Method: on the adaptively refined grid of :func:`fracapprox.margins` (phase
steps below 5 deg and ``|log |L||`` steps below 0.05, so ``|1 + L|`` is
smooth between samples), every local minimum of the sampled ``|1 + L(jw)|``
within ``CANDIDATE_FACTOR`` of the smallest is refined by
:func:`scipy.optimize.minimize_scalar` (bounded Brent on ``log w`` over its two
neighbouring intervals, ``xatol = XATOL``); the smallest refined value is
``sm``. A minimum at the ends of the scanned range is taken as sampled (``L`` is
its asymptotic monomial there).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar

__all__ = ["stability_margin", "CANDIDATE_FACTOR", "XATOL"]

#: Local minima of the sampled ``|1 + L|`` up to this factor above the smallest are refined.
CANDIDATE_FACTOR = 1.5
#: Tolerance on ``log w`` of the bounded Brent refinement (relative frequency ~1e-10).
XATOL = 1e-10


def stability_margin(H, w: np.ndarray, h: np.ndarray) -> tuple[float, float]:
    """``(sm, w_sm)``: minimum of ``|1 + H(jw)|`` and its frequency, from samples ``h = H(jw)``.

    Parameters
    ----------
    H : callable
        The loop, evaluated at ``1j * w`` during refinement.
    w, h : ndarray
        Increasing frequencies (rad/s) and ``H(1j * w)`` on them.
    """
    d = np.abs(1.0 + h)
    ok = np.isfinite(d)
    if not ok.any():
        return math.nan, math.nan
    d = np.where(ok, d, np.inf)
    k = int(np.argmin(d))
    best = (float(d[k]), float(w[k]))
    interior = np.nonzero((d[1:-1] <= d[:-2]) & (d[1:-1] <= d[2:])
                          & (d[1:-1] <= CANDIDATE_FACTOR * d[k]))[0] + 1

    def f(x: float) -> float:
        return float(abs(1.0 + complex(H(1j * math.exp(x)))))

    for i in interior:
        lo, hi = math.log(w[i - 1]), math.log(w[i + 1])
        r = minimize_scalar(f, bounds=(lo, hi), method="bounded",
                            options={"xatol": XATOL})
        if r.fun < best[0]:
            best = (float(r.fun), float(math.exp(r.x)))
    return best
