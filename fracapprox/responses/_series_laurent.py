"""Exact principal parts of ``A L0**k / s**j`` at the open-loop poles, by power series.

The terms of the dead-time series (:mod:`fracapprox.responses._delay_series`) have the
open-loop poles with ``k`` times their order. Circle quadrature of their Laurent
coefficients loses about ``2**k`` to round-off (the values on the circle are dominated
by the other singularities' ``k``-fold powers, or by the pole's own top order), which
measured 1e-7 at ``k = 28`` on ``exp(-s)/(s+1)`` under PI. Here every factor is
expanded instead: at a pole ``p`` and with ``s = p + rho w``,

* a pseudo-polynomial ``sum c s**a`` has the Taylor coefficients
  ``sum c p**a binom(a, i) (rho / p)**i`` (principal branch; the binomial series
  converges for ``rho < |p|``), its first ``m`` set to zero at a zero of
  multiplicity ``m`` (a denominator's, from its clustered roots; a numerator's when
  they vanish to round-off: an exactly cancelled factor, as ``(s + 1)`` of a PI
  against the plant's pole);
* the quotient, the ``k``-th power and the products are truncated power series in
  ``w``, the coefficients of ``w**-1 .. w**-M`` the principal part (``M`` the pole order
  of the term).

A first-order rounding-error bound (the coefficient errors of ``A / s**j`` and ``L0``
from the majorants of their Taylor sums, propagated through ``L0**k`` as
``k |L0|**(k-1) |dL0|`` on the absolute values, plus ``(4 M + 4 k) eps`` for the
products) is carried as the ``coef_noise`` of
:class:`~fracapprox.responses._pole_subtraction.PrincipalParts`.

References
----------
D. E. Knuth, *The Art of Computer Programming*, Vol. 2, 3rd ed., Sec. 4.7
(operations on power series).
"""

from __future__ import annotations

import numpy as np

from ..exact._fracpoly import FracPoly
from ._contours import _EPS
from ._pole_subtraction import CLUSTER_TOL, PrincipalParts

__all__ = ["series_parts", "pole_centres", "evaluation_noise"]


def pole_centres(groups: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Distinct centres of the given root lists and each list's multiplicity at them.

    Roots within ``CLUSTER_TOL |p|`` of each other are one centre (their mean);
    returns ``centres`` (1-D) and ``mult`` of shape ``(len(groups), centres.size)``.
    """
    allp = np.concatenate([np.asarray(g, dtype=complex) for g in groups]) if groups else \
        np.zeros(0, dtype=complex)
    allp = allp[allp != 0]
    centres: list[complex] = []
    for p in allp:
        if not any(abs(p - c) <= CLUSTER_TOL * abs(c) for c in centres):
            near = allp[np.abs(allp - p) <= CLUSTER_TOL * abs(p)]
            centres.append(complex(np.mean(near)))
    c = np.array(centres, dtype=complex)
    mult = np.zeros((len(groups), c.size), dtype=int)
    for gi, g in enumerate(groups):
        g = np.asarray(g, dtype=complex)
        for ci, cc in enumerate(c):
            mult[gi, ci] = int(np.sum(np.abs(g - cc) <= CLUSTER_TOL * abs(cc)))
    return c, mult


def _taylor(P: FracPoly, p: complex, rho: float, n: int, zeros: int | None):
    """Taylor coefficients of ``P(p + rho w)`` (and their majorant) up to ``w**(n - 1)``.

    ``zeros``: the multiplicity of the zero at ``p`` (None: detect a round-off zero).
    Returns ``(coefs, majorant, m)`` with the leading ``m`` zeros removed.
    """
    n_all = n + (zeros or 0) + 8
    co = np.zeros(n_all, dtype=complex)
    mj = np.zeros(n_all)
    for c, a in P.terms():
        pa = complex(p) ** float(a) if a != 0 else 1.0 + 0j
        b = 1.0
        ratio = rho / complex(p)
        for i in range(n_all):
            v = c * pa * b
            co[i] += v
            mj[i] += abs(v)
            b = b * float(a - i) / (i + 1) * ratio
            if b == 0:
                break
    if zeros is None:
        m = 0
        while m < n_all - n and abs(co[m]) <= 64 * _EPS * mj[m]:
            m += 1
    else:
        m = zeros
    return co[m:m + n], mj[m:m + n], m


def _mul(a, b, n):
    return np.convolve(a, b)[:n]


def _inv(a, n):
    """Reciprocal of a power series with ``a[0] != 0``, truncated to ``n`` terms."""
    out = np.zeros(n, dtype=a.dtype)
    out[0] = 1 / a[0]
    for i in range(1, n):
        m = min(i, a.size - 1)
        out[i] = -np.dot(a[1:m + 1], out[i - 1::-1][:m]) / a[0]
    return out


def _pow(a, k, n):
    out = np.zeros(n, dtype=a.dtype)
    out[0] = 1
    base = a[:n].copy()
    while k:
        if k & 1:
            out = _mul(out, base, n)
        k >>= 1
        if k:
            base = _mul(base, base, n)
    return out


def series_parts(An: FracPoly, Ad: FracPoly, N0: FracPoly, D0: FracPoly, k: int, j: int,
                 centres: np.ndarray, m_ad: np.ndarray, m_d0: np.ndarray) -> PrincipalParts:
    """Principal parts of ``An / Ad (N0 / D0)**k / s**j`` at ``centres`` (none at 0).

    ``m_ad``, ``m_d0``: multiplicities of the centres as zeros of ``Ad`` and ``D0``.
    """
    cs, coefs, noise = [], [], []
    for ci, p in enumerate(centres):
        others = np.delete(centres, ci)
        dist = [abs(p)] + ([float(np.min(np.abs(others - p)))] if others.size else [])
        rho = 0.5 * min(dist)
        # the highest possible order: the denominators' zeros (numerator zeros lower it)
        top = int(m_ad[ci]) + k * int(m_d0[ci])
        if top == 0:
            continue
        n = top + 1
        an, an_m, z_an = _taylor(An, p, rho, n, None)
        ad, ad_m, z_ad = _taylor(Ad, p, rho, n, int(m_ad[ci]))
        n0, n0_m, z_n0 = _taylor(N0, p, rho, n, None) if k else (np.ones(1), np.ones(1), 0)
        d0, d0_m, z_d0 = _taylor(D0, p, rho, n, int(m_d0[ci])) if k else \
            (np.ones(1), np.ones(1), 0)
        order = z_ad - z_an + k * (z_d0 - z_n0)
        if order <= 0:
            continue
        # s**-j = (p + rho w)**-j
        sj = np.array([complex(p) ** -j * _binom(-j, i) * (rho / complex(p)) ** i
                       for i in range(order)])
        iad, id0 = _inv(ad, order), _inv(d0, order)
        h = _mul(_mul(an, iad, order), sj, order)  # A / s**j
        base = _mul(n0, id0, order)  # L0
        g = _pow(base, k, order)
        f = _mul(h, g, order)
        # first-order rounding bounds: absolute coefficient errors of A/s^j and of L0 from
        # the majorants of their Taylor sums (cancellation in c p**a sums) and the quotients,
        # then d(L0**k) = k L0**(k-1) dL0 on the absolute values
        ah, ab = np.abs(h), np.abs(base)
        dh = 8 * _EPS * (_mul(_mul(an_m, np.abs(iad), order), np.abs(sj), order)
                         + _mul(ah, _mul(ad_m, np.abs(iad), order), order))
        db = 8 * _EPS * (_mul(n0_m, np.abs(id0), order)
                         + _mul(ab, _mul(d0_m, np.abs(id0), order), order))
        ag = _pow(ab, k, order)
        dg = (k * _mul(_pow(ab, k - 1, order), db, order) if k else np.zeros(order)) \
            + (4 * order + 4 * k) * _EPS * ag
        fm = _mul(ah, dg, order) + _mul(dh, ag, order) + 4 * order * _EPS * _mul(ah, ag, order)
        # f[i] multiplies w**(i - order) = rho**(i - order) (s - p)**(i - order)
        jj = order - np.arange(order)  # the power of 1/(s - p)
        a = f * rho ** jj.astype(float)
        am = fm * rho ** jj.astype(float)
        idx = np.argsort(jj)  # coefs[j - 1] for (s - p)**-j, j = 1..order
        cs.append(p)
        coefs.append(a[idx])
        noise.append(am[idx])
    return PrincipalParts(centers=np.array(cs, dtype=complex), coefs=tuple(coefs),
                          error=np.zeros(len(cs)), pole_error=np.zeros(len(cs)),
                          residue_error=np.zeros(len(cs)), coef_noise=tuple(noise))


def _binom(a: int, i: int) -> float:
    out = 1.0
    for m in range(i):
        out = out * (a - m) / (m + 1)
    return out


def evaluation_noise(parts: PrincipalParts, s: np.ndarray) -> np.ndarray:
    """A bound on the rounding error of ``parts(s)`` (absolute, per node), in units of eps.

    ``PrincipalParts.part`` forms ``z = 1 / (s - p)`` (relative error up to
    ``eps (1 + |s| / |s - p|)``), its powers by repeated products and the sum
    ``sum_j a_j z**j``: the term ``j`` carries at most
    ``eps |a_j| |z|**j (j (1 + |s| / |s - p|) + 3)`` (first order). The terms of
    :mod:`fracapprox.responses._delay_series` need it: their principal parts at
    high-order open-loop poles are much larger on the contour than the function they are
    subtracted from (``(1 - s/2) / ((s + 1) (s/2 + 1))`` under PI: ``|P| / |F|`` about
    ``1e8`` at ``k = 6``), so the round-off of the subtraction, not of ``F``, limits the
    term; an estimate that counted only ``eps |F - P|`` was below the true error.
    """
    s = np.asarray(s, dtype=complex)
    out = np.zeros(s.shape)
    for c, a in zip(parts.centers, parts.coefs):
        d = np.abs(s - c)
        z = 1.0 / d
        rel = 1.0 + np.abs(s) * z
        zj = np.ones(s.shape)
        for jj, aj in enumerate(a, start=1):
            zj = zj * z
            out = out + abs(aj) * zj * (jj * rel + 3.0)
    return out
