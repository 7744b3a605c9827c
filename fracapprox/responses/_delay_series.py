"""Exact responses of a delayed loop by the series in ``exp(-s tau)`` (finite at every ``t``).

With ``L = L0 exp(-tau s)`` and a transfer ``X = A exp(-a s) / (1 + L)`` (``A`` rational:
``L0`` for ``y``, ``C0`` for ``u``, ``1`` for ``S``, ``G0`` for ``PS``),

    X(s) / s**j = sum_{k >= 0} (-1)**k A(s) L0(s)**k exp(-(a + k tau) s) / s**j ,

so ``x(t) = sum_{a + k tau <= t} (-1)**k f_k(t - a - k tau)``, ``f_k`` the inverse
transform of ``F_k = A L0**k / s**j``. At any ``t`` only the terms with
``a + k tau <= t`` act: the sum is exact, not truncated (Bellman and Cooke 1963,
the method of steps). Every ``F_k`` has only the open-loop singularities, so the
delay-free machinery inverts it:

* the principal parts at the open-loop poles (order ``k`` times theirs) by power-series
  arithmetic (:func:`~fracapprox.responses._series_laurent.series_parts`) are **all**
  subtracted on every block (``leave_depth = inf``: a pole of order 30 must never be left
  to the contour);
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

Error estimate: the sum of the terms' own estimates (contour; round-off with the
evaluation's condition number ``cond A + k cond L0`` and of subtracting the principal
parts, :func:`~fracapprox.responses._series_laurent.evaluation_noise`; residue terms), plus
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

__all__ = ["SeriesResponse", "series_response", "series_responses", "MAX_TERMS"]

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


def _on_cut(p: np.ndarray) -> np.ndarray:
    """Which of the poles ``p`` lie on the branch cut ``(-inf, 0)`` of fractional powers."""
    return (p.real < 0) & (np.abs(p.imag) <= 1e-6 * np.abs(p))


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
    return series_responses([(A, a, poles_A)], loop, t, j, poles_L0, cut)[0]


def series_responses(channels, loop: DelayLoop, t: np.ndarray, j: int, poles_L0: np.ndarray,
                     cut: bool) -> list[SeriesResponse]:
    """:func:`series_response` of several ``(A, a, poles_A)`` at the same times ``t``.

    Terms of different outputs with the same shift ``a + k tau`` (``y``'s term ``k`` and
    ``u``'s term ``k + 1`` when the delay sits in the plant) are inverted together on
    shared contours (one ``invert_shared`` call: the exponentials of every time with every
    node computed once), each with its own principal parts and error terms.
    """
    L0, tau = loop.L0, loop.tau
    N0, D0 = L0.num, L0.den
    pl = np.asarray(poles_L0, dtype=complex)
    pl = pl[pl != 0]
    if cut:  # poles on the branch cut (-inf, 0): no Laurent expansion there; the
        pl = pl[~_on_cut(pl)]  # contour encloses them (as in the delay-free pole subtraction)
    tmax = float(t[-1]) if t.size else -math.inf
    states = []
    for A, a, poles_A in channels:
        pa = np.asarray(poles_A, dtype=complex)
        pa = pa[pa != 0]
        if cut:
            pa = pa[~_on_cut(pa)]
        centres, mult = pole_centres([pa, pl])
        states.append(_Channel(A, a, centres, mult, np.zeros(t.shape), np.zeros(t.shape),
                               np.zeros(t.shape), [], A.num, A.den.shift(j),
                               A.num.is_zero or t.size == 0))
    while True:
        for st in states:
            if not st.done and (st.a + st.k * tau > tmax or (L0.num.is_zero and st.k > 0)):
                st.done = True
        pending = [st for st in states if not st.done]
        if not pending:
            break
        shift = min(st.a + st.k * tau for st in pending)
        group = [st for st in pending
                 if abs(st.a + st.k * tau - shift) <= 8 * _EPS * max(shift, tau)]
        live = t >= shift
        tk = t[live] - shift
        jobs = []
        for st in group:
            k = st.k
            if k >= MAX_TERMS:
                raise ValueError(
                    f"t: the series in exp(-s tau) needs more than {MAX_TERMS} terms at t = "
                    f"{tmax:.6g} (tau = {tau:.6g}); its cancellation has lost double precision "
                    f"long before")
            rel = st.den.degree - st.num.degree
            if rel < 0:
                raise ImproperSystemError(
                    f"the term {k} of the series, A L0^{k}/s^{j}, is improper (relative degree "
                    f"{rel}): the response would contain derivatives of impulses; filter the "
                    f"derivative action")
            d = _leading_ratio(st.num, st.den) if rel == 0 else 0.0
            sign = -1.0 if k % 2 else 1.0
            if d:
                st.impulses.append((shift, sign * d))
            jobs.append(_setup(st.A, L0, k, j, d, st.num, st.den, st.centres, st.mult))
        terms = _invert_terms(jobs, tk)
        for st, (fk, ek) in zip(group, terms):
            sign = -1.0 if st.k % 2 else 1.0
            st.y[live] += sign * fk
            st.err[live] += ek
            st.mag[live] += np.abs(fk)
            st.num, st.den = st.num * N0, st.den * D0
            st.k += 1
    out = []
    for st in states:
        err = st.err + (st.k + 1) * _EPS * st.mag
        out.append(SeriesResponse(st.y, err, st.mag, tuple(st.impulses), st.k))
    return out


@dataclass
class _Channel:
    """The running state of one output of :func:`series_responses` (mutable, private)."""

    A: FracTF
    a: float
    centres: np.ndarray
    mult: np.ndarray
    y: np.ndarray
    err: np.ndarray
    mag: np.ndarray
    impulses: list
    num: FracPoly
    den: FracPoly
    done: bool
    k: int = 0


@dataclass(frozen=True)
class _TermJob:
    """One term's principal parts, values at the nodes, node count and initial value."""

    parts: object
    values: object
    n: int
    initial: float


def _setup(A, L0, k, j, d, num, den, centres, mult) -> _TermJob:
    """The pieces of ``f_k`` (minus its impulse ``d delta``) for :func:`_invert_terms`."""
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
            # far left on the contour (|F| ~ 1e-259 against parts ~ 1e49 at t ~ 14 s) the
            # ratio overflows; there the node's weight exp(t Re s) underflows to 0, and an
            # infinite condition number would make 0 * inf = nan of the whole estimate
            c = np.where(np.isfinite(c), np.minimum(c, 1e300), 1e300)
        return evaluate(lambda _s: f, s), c

    order = float(den.lowest - num.lowest)  # pole order at the origin
    n = max(16, 12 + 4 * math.ceil(order)) if order > 0 else 16
    return _TermJob(parts, values, n, _initial(num, den, d))


def _invert_terms(jobs, tk):
    """``(f_k, error)`` at ``tk >= 0`` of each job, inverted on shared contours."""
    zero = tk == 0
    pos = ~zero
    out = [(np.zeros(tk.shape), np.zeros(tk.shape)) for _ in jobs]
    for (fk, _), job in zip(out, jobs):
        fk[zero] = job.initial
    if not np.any(pos):
        return out

    def values(s):
        got = [job.values(s) for job in jobs]
        return np.array([f for f, _ in got]), np.array([c for _, c in got])

    n = max(job.n for job in jobs)
    invs = invert_shared(values, tk[pos], [job.parts for job in jobs], n,
                         leave_depth=math.inf)
    for (fk, ek), inv in zip(out, invs):
        fk[pos], ek[pos] = inv.y, inv.error_estimate
    return out
