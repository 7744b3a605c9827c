"""Exact responses of a delayed loop by the series in ``exp(-s tau)`` (finite at every ``t``).

With ``L = L0 exp(-tau s)`` and a transfer ``X = A exp(-a s) / (1 + L)`` (``A`` rational:
``L0`` for ``y``, ``C0`` for ``u``, ``1`` for ``S``, ``G0`` for ``PS``),

    X(s) / s**j = sum_{k >= 0} (-1)**k A(s) L0(s)**k exp(-(a + k tau) s) / s**j ,

so ``x(t) = sum_{a + k tau <= t} (-1)**k f_k(t - a - k tau)``, ``f_k`` the inverse
transform of ``F_k = A L0**k / s**j``. At any ``t`` only the terms with
``a + k tau <= t`` act: the sum is exact, not truncated (Bellman and Cooke 1963,
the method of steps). Every ``F_k`` has only the open-loop singularities, so the
delay-free machinery inverts it:

* the principal parts at the open-loop poles (order ``k`` times theirs) by circle
  quadrature (:func:`~fracapprox.responses._pole_subtraction.principal_parts`, with
  ``4 J + 64`` nodes for ``J`` coefficients) are **all** subtracted on every block
  (``leave_depth = inf``: a pole of order 30 must never be left to the contour);
* the contour is scaled to the term: ``F_k`` has a pole of order ``m_k`` at the origin,
  which moves the saddle point to about ``m_k / t``; the parabola gets
  ``max(16, 12 + 4 ceil(m_k))`` nodes (:func:`fracapprox.responses._timeresp.nodes_for`,
  ``mu ~ m_k / t``);
* ``F_k(s)`` is evaluated as ``A(s) L0(s)**k s**-j`` from the values (the expanded
  ``N0**k`` would cancel catastrophically near a pole of order ``k``); the expansions give
  only the exact leading terms (initial value, direct term).

A term of relative degree 0 (a neutral loop, ``c = L0(inf) != 0``) jumps by
``(-1)**k d_k`` at ``a + k tau`` (the step of ``y`` jumps by ``(-1)**(k+1) c**k``); for
``j = 0`` (or ``u`` with an ideal PD) it is a Dirac impulse, returned in ``impulses``.

Error estimate: the sum of the terms' own estimates (contour, round-off with the
evaluation's condition number ``cond A + k cond L0``, residue terms), plus
``(K + 1) eps sum_k |f_k(t)|`` for the cancellation between the terms; the sum of
``|f_k|`` grows like ``exp(sigma t)`` (``sigma`` the growth rate of the majorant
``|L0|``-problem), which bounds the usable time range in double precision: measured
against closed forms in ``benchmarks/bench_delay.py`` (``docs/dead-time.md``).

References
----------
R. Bellman and K. L. Cooke, *Differential-Difference Equations*, Academic Press, 1963.
J. A. C. Weideman and L. N. Trefethen, "Parabolic and hyperbolic contours for computing
the Bromwich integral", Math. Comp. 76 (2007) 1341-1356.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..exact._delay import DelayLoop
from ..exact._fracpoly import FracPoly
from ..exact._fractf import FracTF
from ..exceptions import ImproperSystemError
from ._contours import _EPS, evaluate
from ._series_laurent import evaluation_noise, pole_centres, series_parts
from ._shared_contours import invert_shared

__all__ = ["SeriesResponse", "series_response", "MAX_TERMS"]

#: Most terms of the series (dead times in ``t``) one call evaluates: beyond ~60 the
#: cancellation between the terms has eaten double precision on every loop measured.
MAX_TERMS = 400


@dataclass(frozen=True)
class SeriesResponse:
    """``x(t)`` of :func:`series_response`.

    Attributes
    ----------
    y, error_estimate : ndarray
        Values and estimated absolute errors (bounds, module docstring).
    magnitude : ndarray
        ``sum_k |f_k(t)|``: the size of the cancelling terms.
    impulses : tuple of (float, float)
        ``(time, weight)`` of the Dirac impulses of ``x`` (``j = 0`` or an improper ``A``).
    terms : int
        Terms of the series used at the largest time.
    """

    y: np.ndarray
    error_estimate: np.ndarray
    magnitude: np.ndarray
    impulses: tuple
    terms: int


def _leading_ratio(num: FracPoly, den: FracPoly) -> float:
    return float(num.leading_coefficient / den.leading_coefficient)


def _initial(num: FracPoly, den: FracPoly, d: float) -> float:
    """``lim s (num/den - d)`` as ``s -> inf`` (exact from the leading terms)."""
    if d:
        rest = (num - den * d).as_dict()
        rest.pop(den.degree, None)  # cancelled exactly
        num = FracPoly(rest)
    if num.is_zero:
        return 0.0
    rel = den.degree - num.degree
    if rel > 1:
        return 0.0
    ratio = _leading_ratio(num, den)
    return ratio if rel == 1 else float(np.copysign(np.inf, ratio))


def _cond(P: FracPoly, s: np.ndarray, v: np.ndarray) -> np.ndarray:
    return P.abs_evaluate(np.abs(s)) / np.abs(v)


def series_response(A: FracTF, a: float, loop: DelayLoop, t: np.ndarray, j: int,
                    poles_A: np.ndarray, poles_L0: np.ndarray, cut: bool) -> SeriesResponse:
    """Inverse transform of ``A exp(-a s) / ((1 + L0 exp(-tau s)) s**j)`` at times ``t >= 0``.

    Parameters
    ----------
    A : FracTF
        Rational numerator transfer (no delay).
    a : float
        Its delay (``>= 0``).
    loop : DelayLoop
        ``L0`` and ``tau``.
    t : ndarray
        Times, ascending, ``>= 0``.
    j : int
        Power of ``1/s`` of the input (1: step, 0: impulse, 2: ramp).
    poles_A, poles_L0 : ndarray
        Zeros of ``A.den`` and of ``L0.den`` on the principal sheet (repeated by
        multiplicity; the origin is skipped).
    cut : bool
        Whether any factor has a branch cut (fractional exponents).

    Returns
    -------
    SeriesResponse
    """
    L0, tau = loop.L0, loop.tau
    y = np.zeros(t.shape)
    err = np.zeros(t.shape)
    mag = np.zeros(t.shape)
    impulses = []
    if A.num.is_zero or t.size == 0:
        return SeriesResponse(y, err, mag, (), 0)
    N0, D0 = L0.num, L0.den
    num, den = A.num, A.den.shift(j)  # expansions: leading and lowest terms only
    pa = np.asarray(poles_A, dtype=complex)
    pl = np.asarray(poles_L0, dtype=complex)
    pa, pl = pa[pa != 0], pl[pl != 0]
    centres, mult = pole_centres([pa, pl])
    tmax = float(t[-1])
    k = 0
    while a + k * tau <= tmax:
        if k >= MAX_TERMS:
            raise ValueError(
                f"t: the series in exp(-s tau) needs more than {MAX_TERMS} terms at t = {tmax:.6g}"
                f" (tau = {tau:.6g}); its cancellation has lost double precision long before")
        sign = -1.0 if k % 2 else 1.0
        shift = a + k * tau
        live = t >= shift
        tk = t[live] - shift
        if L0.num.is_zero and k > 0:
            break
        rel = den.degree - num.degree
        if rel < 0:
            raise ImproperSystemError(
                f"the term {k} of the series, A L0^{k}/s^{j}, is improper (relative degree "
                f"{rel}): the response would contain derivatives of impulses; filter the "
                f"derivative action")
        d = _leading_ratio(num, den) if rel == 0 else 0.0
        if d:
            impulses.append((shift, sign * d))
        fk, ek = _term(A, L0, k, j, d, num, den, tk, centres, mult)
        y[live] += sign * fk
        err[live] += ek
        mag[live] += np.abs(fk)
        num, den = num * N0, den * D0
        k += 1
    err += (k + 1) * _EPS * mag
    return SeriesResponse(y, err, mag, tuple(impulses), k)


def _term(A, L0, k, j, d, num, den, tk, centres, mult):
    """``f_k`` (minus its impulse ``d delta``) at ``tk >= 0`` and its error estimate."""
    fk = np.zeros(tk.shape)
    ek = np.zeros(tk.shape)
    zero = tk == 0
    if np.any(zero):
        fk[zero] = _initial(num, den, d)
    pos = ~zero
    if not np.any(pos):
        return fk, ek
    N0, D0 = L0.num, L0.den
    An, Ad = A.num, A.den

    parts = series_parts(An, Ad, N0, D0, k, j, centres, mult[0], mult[1])

    def values(s):
        with np.errstate(all="ignore"):
            an, ad, n0, d0 = An(s), Ad(s), N0(s), D0(s)
            f = an / ad * (n0 / d0) ** k / s**j
            c = (_cond(An, s, an) + _cond(Ad, s, ad)
                 + k * (_cond(N0, s, n0) + _cond(D0, s, d0)) + j + k)
            if d:
                c = c * np.abs(f) / np.maximum(np.abs(f - d), 1e-300)
                f = f - d
            # the round-off of subtracting the principal parts (often far larger than F on
            # the contour), as a condition number of F: the inversion adds 2 eps cond |F|
            c = c + 0.5 * evaluation_noise(parts, s) / np.maximum(np.abs(f), 1e-300)
        return evaluate(lambda _s: f, s)[None, :], c[None, :]

    order = float(den.lowest - num.lowest)  # pole order at the origin
    n = max(16, 12 + 4 * math.ceil(order)) if order > 0 else 16
    inv = invert_shared(values, tk[pos], [parts], n, leave_depth=math.inf)[0]
    fk[pos], ek[pos] = inv.y, inv.error_estimate
    return fk, ek
