"""Adaptive Gauss-Kronrod quadrature in ``ln w`` of non-negative frequency integrands, with tails.

The step-error bounds of :mod:`fracapprox.loopfit._loop_weight` are integrals
``int_0^inf f(w) d(ln w)`` of non-negative functions that decay like a power of
``w`` at both ends. :func:`log_integral` computes them as

    int_{w_lo}^{w_hi} f d(ln w)  (adaptive Gauss-Kronrod 7-15 in x = ln w)
    + tail below w_lo + tail above w_hi  (from the local power law at each end)

and returns every piece, so that a caller can add the quadrature error and
the tails to the value and obtain an upper bound.

Quadrature error: on each panel the 15-point Kronrod and the embedded 7-point
Gauss rule are compared; ``|K15 - G7|`` is the classical (QUADPACK-style,
without its heuristic power scaling) estimate of the error of the *Gauss*
result, and is an over-estimate of the error of the Kronrod result that is
used, by orders of magnitude for smooth integrands. Panels are bisected
until the summed estimate is below ``rtol`` times the value, for every
component. ``|.|`` of an analytic function has kinks where the function
crosses zero; the bisection localises them like any other non-smooth point.

Tails: with the local exponent ``b = d ln f / d ln w`` measured over the
first (last) half-decade and checked against the next half-decade, a power
law ``f ~ f(w_lo) (w/w_lo)^b`` (``b > 0``) integrates to ``f(w_lo)/b`` below
``w_lo``; likewise ``f(w_hi)/|b|`` above ``w_hi`` (``b < 0``). The tail is
multiplied by ``TAIL_SAFETY`` (2) and its exponent is the smaller of the two
measured; when the two disagree by more than a factor 2 (not yet in the
asymptotic regime), or the exponent has the wrong sign (no decay), the tail
is reported as not ``settled`` and the caller must widen the range.

References
----------
R. Piessens, E. de Doncker-Kapenga, C. W. Ueberhuber, D. K. Kahaner,
*QUADPACK: A Subroutine Package for Automatic Integration*, Springer, 1983
(Gauss-Kronrod 7-15 nodes and weights, adaptive bisection).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

__all__ = ["LogIntegral", "log_integral", "TAIL_SAFETY", "TAIL_OTHERS"]

#: Factor applied to the power-law tails (their exponent is only measured).
TAIL_SAFETY = 2.0
#: Tails of unmeasured components: this many times the measured ones (module callers pass
#: integrands ``2 |Re F| <= 2 |F|`` and ``2 |Im F| min(2, .) <= 4 |F|``).
TAIL_OTHERS = 4.0
#: Half-decade steps used to measure the end exponents.
_TAIL_STEP = 10.0**0.5

# Gauss-Kronrod 7-15 on [-1, 1] (QUADPACK qk15)
_XGK = np.array([0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                 0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                 0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                 0.207784955007898467600689403773245, 0.0])
_WGK = np.array([0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                 0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                 0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                 0.204432940075298892414161999234649, 0.209482141084727828012999174891714])
_WG = np.array([0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                0.381830050505118944950369775488975, 0.417959183673469387755102040816327])
_NODES = np.concatenate([-_XGK[:-1], _XGK[::-1]])          # 15 nodes, ascending
_WK = np.concatenate([_WGK[:-1], _WGK[::-1]])
_WG15 = np.zeros(15)
_WG15[[1, 3, 5, 7, 9, 11, 13]] = np.concatenate([_WG[:-1], _WG[::-1]])


@dataclass(frozen=True)
class LogIntegral:
    """``int f d(ln w)`` for each component of a vector integrand, with its error pieces.

    Attributes
    ----------
    value : ndarray
        Kronrod value over ``[w_lo, w_hi]``, one per component.
    quad_error : ndarray
        Summed ``|K15 - G7|`` estimates (an over-estimate of the value's error).
    tail_low, tail_high : ndarray
        Power-law tails below ``w_lo`` / above ``w_hi`` (already times ``TAIL_SAFETY``).
    settled : bool
        Both end exponents were measured consistently (the tails are trustworthy).
    omega, integrand : ndarray
        Sorted quadrature nodes and the integrand there (components x nodes), for plots.
    panels : int
    """

    value: np.ndarray
    quad_error: np.ndarray
    tail_low: np.ndarray
    tail_high: np.ndarray
    settled: bool
    omega: np.ndarray = field(repr=False)
    integrand: np.ndarray = field(repr=False)
    panels: int = 0

    @property
    def upper(self) -> np.ndarray:
        """``value + quad_error + tails``: the upper bound of each component's integral."""
        return self.value + self.quad_error + self.tail_low + self.tail_high


def _panels(f, a: np.ndarray, b: np.ndarray):
    """K15 values, |K15 - G7| and node values of ``f`` on the panels ``[a_i, b_i]`` (ln w)."""
    h = 0.5 * (b - a)
    x = (0.5 * (a + b))[:, None] + h[:, None] * _NODES[None, :]
    v = np.asarray(f(np.exp(x.ravel())), dtype=float)
    v = v.reshape(v.shape[0], a.size, 15)
    k = np.einsum("cpn,n->cp", v, _WK) * h
    g = np.einsum("cpn,n->cp", v, _WG15) * h
    return k, np.abs(k - g), x, v


def _exponent(f0: np.ndarray, f1: np.ndarray, ratio: float) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.log(f1 / f0) / np.log(ratio)


def _tail(f, w_end: float, direction: float, comps):
    """Power-law tail beyond ``w_end`` (direction -1: below, +1: above); (tail, settled)."""
    w = w_end * _TAIL_STEP ** (-direction * np.arange(3.0))  # w_end, then inwards
    v = np.asarray(f(w), dtype=float)
    if comps is not None:
        v = v[list(comps)]
    b1 = _exponent(v[:, 0], v[:, 1], _TAIL_STEP ** (-direction))
    b2 = _exponent(v[:, 1], v[:, 2], _TAIL_STEP ** (-direction))
    decay = -direction * np.minimum(-direction * b1, -direction * b2)  # the slower decay
    zero = v[:, 0] == 0
    with np.errstate(divide="ignore", invalid="ignore"):
        tail = np.where(zero, 0.0, TAIL_SAFETY * v[:, 0] / np.abs(decay))
        ok = zero | ((-direction * decay > 0) & (b1 / b2 > 0.5) & (b1 / b2 < 2.0)
                     & np.isfinite(tail))
    return np.where(np.isfinite(tail), tail, np.inf), bool(np.all(ok))


def _whole_count(m: float) -> int:
    """``ceil(m)``, with ``m`` within ``1e-9 m`` of a whole number taken as that number.

    Counts from a computed real: ``20 * (ln(1e6 wc) - ln(1e-6 wc)) / ln 10`` is 240 up to
    rounding, and a bare ``ceil`` made it 240 or 241 panels by the scale of ``wc`` (12% of
    random ``k`` for ``L(s/k)``), which moved the bounds by up to 1e-4 relative. The
    rounding of ``m`` is about ``2 eps max|ln w| / ln 10`` per unit of ``m / decades``
    (3e-12 for 20 panels per decade even at ``w = 1e308``), far below the slack.
    """
    return int(np.ceil(m - 1e-9 * abs(m)))


def log_integral(f: Callable[[np.ndarray], np.ndarray], w_lo: float, w_hi: float, *,
                 rtol: float = 1e-3, atol: float = 0.0, panels_per_decade: int = 20,
                 max_panels: int = 20000, tail_components=None) -> LogIntegral:
    """``int_0^inf f(w) d(ln w)`` of a non-negative vector integrand, with its error pieces.

    Parameters
    ----------
    f : callable
        ``f(w)`` for a 1-D array ``w`` returns an array ``(components, len(w))`` of
        non-negative values.
    w_lo, w_hi : float
        Range of the adaptive quadrature (rad/s); outside it the tails are used.
    rtol, atol : float
        Stop when every component's summed ``|K15 - G7|`` is ``<= max(atol, rtol *
        value)``.
    panels_per_decade : int
        Initial panels (20: nodes every ~0.008 in ``ln w``, finer than the half-width
        ``zeta`` of a resonance with damping ratio 0.015).
    max_panels : int
        Refinement stops there (the returned ``quad_error`` then says how good it is).
    tail_components : sequence of int, optional
        Components whose tails are measured (default all); the others get the largest
        of those tails (use for components bounded by a measured one, e.g. ``|Re F| <=
        |F|``); the tails of the others are then ``TAIL_OTHERS`` times the largest
        measured tail (enough for integrands at most 4 times a measured one).

    Returns
    -------
    LogIntegral
    """
    xa, xb = np.log(w_lo), np.log(w_hi)
    n0 = max(4, _whole_count(panels_per_decade * (xb - xa) / np.log(10.0)))
    edges = np.linspace(xa, xb, n0 + 1)
    a, b = edges[:-1], edges[1:]
    k, e, x, v = _panels(f, a, b)
    done_k = np.zeros(k.shape[0])
    done_e = np.zeros(k.shape[0])
    keep_x, keep_v = [], []
    finished = 0
    while True:
        total = done_k + k.sum(axis=1)
        err = done_e + e.sum(axis=1)
        goal = np.maximum(atol, rtol * total)
        if np.all(err <= goal) or finished + a.size >= max_panels:
            break
        # bisect the panels that carry the error: relative share above 1 / (2 * panels)
        share = np.max(e / np.maximum(goal, 1e-300)[:, None], axis=0)
        split = share > 0.5 * np.max(err / np.maximum(goal, 1e-300)) / a.size
        if not np.any(split):  # pragma: no cover - guarded by the stop test above
            break
        finished += int(np.count_nonzero(~split))
        done_k += k[:, ~split].sum(axis=1)
        done_e += e[:, ~split].sum(axis=1)
        keep_x.append(x[~split].ravel())
        keep_v.append(v[:, ~split].reshape(v.shape[0], -1))
        m = 0.5 * (a[split] + b[split])
        a, b = np.concatenate([a[split], m]), np.concatenate([m, b[split]])
        k, e, x, v = _panels(f, a, b)
    keep_x.append(x.ravel())
    keep_v.append(v.reshape(v.shape[0], -1))
    xs = np.concatenate(keep_x)
    vs = np.concatenate(keep_v, axis=1)
    order = np.argsort(xs)
    lo, ok_lo = _tail(f, w_lo, -1.0, tail_components)
    hi, ok_hi = _tail(f, w_hi, +1.0, tail_components)
    if tail_components is not None:  # the other components are bounded by the measured ones
        comps = list(tail_components)
        lo_all = np.full(k.shape[0], TAIL_OTHERS * np.max(lo))
        hi_all = np.full(k.shape[0], TAIL_OTHERS * np.max(hi))
        lo_all[comps], hi_all[comps] = lo, hi
        lo, hi = lo_all, hi_all
    return LogIntegral(value=done_k + k.sum(axis=1), quad_error=done_e + e.sum(axis=1),
                       tail_low=lo, tail_high=hi, settled=ok_lo and ok_hi,
                       omega=np.exp(xs[order]), integrand=vs[:, order],
                       panels=int(finished + a.size))
