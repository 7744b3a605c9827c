"""Long times of a retarded delayed loop: residues of the characteristic roots plus the contour.

For ``X(s) = A(s) exp(-a s) / (s (1 + L0(s) exp(-tau s)))`` (``a <= tau``), the roots
``p`` of ``1 + L0 exp(-tau s)`` found by Newton's method
(:func:`fracapprox.exact._delay_roots.quasi_roots`, ``|Im p|`` up to the ``K``-th chain
branch) are subtracted with their residues

    r_p = -A(p) exp(-a p) / (p (L0'(p) / L0(p) - tau)) ,

and the rest is inverted on the parabolas of
:func:`fracapprox.responses._shared_contours.invert_shared` (all roots subtracted on every
block). ``X`` is evaluated as ``A exp(-a s) / (s (1 + L0 exp(-tau s)))`` for
``Re s >= 0`` and as ``A exp((tau - a) s) / (s (exp(tau s) + L0))`` left of the axis,
where ``exp(-tau s)`` would overflow (Bellman and Cooke 1963, the exponential-series
representation).

The roots beyond the ``K``-th branch lie right of every parabola and are not subtracted:
their residue terms are the error. The estimate adds
``2 sum_{k > K} |r_k exp(p_k t)|`` over the asymptotic roots
``p_k = (-log(-p_k**r / c) + 2 pi i k) / tau`` (``c s**-r`` the high-frequency ``L0``),
twice the asymptotic sum; it falls like ``|Im p|**(-r t / tau)``: fast for
``t > 3 tau``, useless below ``2 tau`` (where the series is used).

References
----------
R. Bellman and K. L. Cooke, *Differential-Difference Equations*, Academic Press, 1963.
"""

from __future__ import annotations

import math

import numpy as np

from ..exact._delay import DelayLoop
from ..exact._delay_root_box import RootBox, boxed_roots
from ..exact._fractf import FracTF
from ._contours import _EPS, evaluate
from ._pole_subtraction import PrincipalParts
from ._shared_contours import invert_shared

__all__ = ["root_residue_response", "ROOT_BRANCHES"]

#: Chain branches whose roots are subtracted (on each side of the real axis).
ROOT_BRANCHES = 40


#: Branches of asymptotic roots per vectorised step of :func:`_tail`.
_TAIL_CHUNK = 128
#: Most branches :func:`_tail` sums (then its remainder term bounds the rest).
_TAIL_MAX = 20000


def _asymptotic_roots(loop: DelayLoop, branches: np.ndarray) -> np.ndarray:
    """``p = (-log(-p**r / c) + 2 pi i b) / tau`` iterated (60 times) for every branch ``b``."""
    L0, tau = loop.L0, loop.tau
    c = L0.num.leading_coefficient / L0.den.leading_coefficient
    r = float(L0.relative_degree)
    b = branches.astype(float)
    p = 1j * (b + 0.5) * math.pi / tau
    with np.errstate(all="ignore"):
        for _ in range(60):
            p = (-np.log(-(p**r) / c) + 2j * math.pi * b) / tau
    return p


def _tail(loop: DelayLoop, A: FracTF, a: float, t: np.ndarray, kmin: int,
          pmax: float, j: int = 1) -> np.ndarray:
    """``2 sum |r_k exp(p_k t)|`` over the asymptotic roots with ``|Im p| > pmax``, doubled.

    The branches ``2 k + 1, 2 k`` (``k >= kmin``) are summed in vectorised chunks; at each
    time the sum stops at the first ``k`` past ``kmin + 20`` whose last term is below
    ``1e-4`` of the sum there, and the remaining sum, like ``k**-(1 + r t / tau)``, is
    bounded by ``k`` times the last term over ``r t / tau - 1``. A time where that never
    happens within ``_TAIL_MAX`` branches gets ``inf`` (no bound).
    """
    L0, tau = loop.L0, loop.tau
    r = float(L0.relative_degree)
    dL = L0.num.derivative() * L0.den - L0.num * L0.den.derivative()
    t = np.asarray(t, dtype=float)
    out = np.full(t.shape, np.inf)
    acc = np.zeros(t.shape)  # the sum so far
    lst = np.zeros(t.shape)  # its last term
    active = np.ones(t.shape, dtype=bool)
    seen = False  # a term was appended (before: "last is not None")
    k0 = kmin
    while np.any(active) and k0 < kmin + _TAIL_MAX:
        ks = np.arange(k0, k0 + _TAIL_CHUNK)
        br = np.stack([2 * ks + 1, 2 * ks], axis=1).ravel()  # the order of the plain loop
        p = _asymptotic_roots(loop, br)
        ok = p.imag > pmax
        with np.errstate(all="ignore"):
            res = np.abs(A(p) * np.exp(-a * p)
                         / (p**j * (dL(p) / L0.den(p) ** 2 / L0(p) - tau)))
        ok &= np.isfinite(res)
        ia = np.nonzero(active)[0]
        ta = t[ia]
        contrib = np.zeros((p.size, ta.size))
        contrib[ok] = 2 * res[ok, None] * np.exp(np.multiply.outer(p.real[ok], ta))
        cum = acc[ia][None, :] + np.cumsum(contrib, axis=0)
        # the last term appended up to each row (a row without a root keeps the one before)
        idx = np.maximum.accumulate(np.where(ok, np.arange(p.size), -1))
        lastc = np.where((idx >= 0)[:, None], contrib[np.maximum(idx, 0)], lst[ia][None, :])
        appended = (idx >= 0) | seen
        rows = np.arange(1, p.size, 2)  # after both branches of each k
        steps = ks - kmin
        crit = ((lastc[rows] <= 1e-4 * np.maximum(cum[rows], 1e-300))
                & (steps > 20)[:, None] & appended[rows][:, None])
        hit = np.any(crit, axis=0)
        first = np.argmax(crit, axis=0)
        fin = np.nonzero(hit)[0]
        if fin.size:
            row = rows[first[fin]]
            kk = ks[first[fin]] + 1  # k after its increment, as in the plain loop
            out[ia[fin]] = cum[row, fin] + 2 * kk * lastc[row, fin] / np.maximum(
                r * ta[fin] / tau - 1.0, 1e-3)
            active[ia[fin]] = False
        acc[ia], lst[ia] = cum[-1], lastc[-1]
        seen = bool(appended[-1])
        k0 += _TAIL_CHUNK
    return 2 * out  # twice the asymptotic sum


#: Times at which :func:`_tail_on_grid` evaluates the tail (when it may).
_TAIL_GRID = 129


def _tail_on_grid(loop: DelayLoop, A: FracTF, a: float, t: np.ndarray, kmin: int,
                  pmax: float, j: int = 1) -> np.ndarray:
    """:func:`_tail` at ``_TAIL_GRID`` times of ``[min t, max t]``, each ``t`` given the value
    at the grid time at or before it.

    A bound wherever the tail falls with ``t``: each term ``|r_k| exp(Re p_k t)`` does when
    ``Re p_k < 0`` (checked on the first asymptotic roots past ``pmax``: ``Re p`` falls along
    the chain), and so does the remainder term. Otherwise every time is evaluated.
    """
    t = np.asarray(t, dtype=float)
    if t.size <= 2 * _TAIL_GRID:
        return _tail(loop, A, a, t, kmin, pmax, j)
    br = np.arange(2 * kmin, 2 * kmin + 2 * _TAIL_CHUNK)
    p = _asymptotic_roots(loop, br)
    p = p[p.imag > pmax]
    if p.size == 0 or np.max(p.real) >= 0:
        return _tail(loop, A, a, t, kmin, pmax, j)
    grid = np.linspace(float(t.min()), float(t.max()), _TAIL_GRID)
    val = _tail(loop, A, a, grid, kmin, pmax, j)
    i = np.clip(np.searchsorted(grid, t, side="right") - 1, 0, grid.size - 1)
    return val[i]


def root_residue_response(loop: DelayLoop, A: FracTF, a: float, t: np.ndarray, j: int = 1,
                          box: RootBox | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Inverse transform of ``A exp(-a s) / (s**j (1 + L0 exp(-tau s)))`` at ``t > 0``.

    Returns the values and the error estimate (module docstring). Retarded loops only.
    One channel of :func:`root_residue_responses`.
    """
    return root_residue_responses(loop, [(A, a)], t, j, box)[0]


def root_residue_responses(loop: DelayLoop, channels, t: np.ndarray, j: int = 1,
                           box: RootBox | None = None) -> list[tuple[np.ndarray, np.ndarray]]:
    """:func:`root_residue_response` of several ``(A, a)`` at once (``y`` and ``u``).

    They share the roots (``box``: the loop's
    :func:`~fracapprox.exact._delay_root_box.boxed_roots`, found here when not given), the
    contour nodes and the exponentials of every time with every node and root. The
    residue terms are subtracted from the values at the nodes and added back in closed
    form, both as matrix products over all roots (the method of
    :func:`~fracapprox.responses._shared_contours.invert_shared` with every part
    subtracted on every block, with the same error terms).
    """
    L0, tau = loop.L0, loop.tau
    N0, D0 = L0.num, L0.den
    if box is None:
        box = boxed_roots(loop, ROOT_BRANCHES)
    roots = box.roots
    roots = roots[roots != 0]
    dN, dD = N0.derivative(), D0.derivative()
    with np.errstate(all="ignore"):
        l0 = N0(roots) / D0(roots)
        dl = (dN(roots) * D0(roots) - N0(roots) * dD(roots)) / D0(roots) ** 2
        res = np.array([-A(roots) * np.exp(-a * roots) / (roots**j * (dl / l0 - tau))
                        for A, a in channels]).reshape(len(channels), roots.size)
    # a residue that is not finite (0/0: a factor cancelled in L0 makes a zero of Q that is
    # no pole of X) drops that root from that channel only
    ok = np.any(np.isfinite(res), axis=0)
    roots, res = roots[ok], np.where(np.isfinite(res[:, ok]), res[:, ok], 0)
    pmax = float(np.max(np.abs(roots.imag))) if roots.size else 0.0
    none = PrincipalParts(centers=np.zeros(0, dtype=complex), coefs=(), error=np.zeros(0))

    def values(s):
        fs, cs = [], []
        with np.errstate(all="ignore"):
            left = s.real < 0
            sl, sr = np.where(left, s, 0), np.where(left, 0, s)
            r = np.abs(s)
            n0, d0 = N0(s), D0(s)
            l_v = n0 / d0
            e_r = np.exp(-tau * sr)
            e_l = np.exp(tau * sl)
            # the denominator's condition: |terms| / |sum| of the form used on each side
            den_c = np.where(left, (np.abs(e_l) + np.abs(l_v)) / np.abs(e_l + l_v),
                             (1 + np.abs(l_v) * np.abs(e_r)) / np.abs(1 + l_v * e_r))
            c_l = 2 * (N0.abs_evaluate(r) / np.abs(n0) + D0.abs_evaluate(r) / np.abs(d0)) * den_c
            z = 1.0 / (s[:, None] - roots[None, :])
            az = np.abs(z)
            part = z @ res.T  # (nodes, channels)
            noise = (az * (r[:, None] * az + 4.0)) @ np.abs(res).T
            for i, (A, a) in enumerate(channels):
                An, Ad = A.num, A.den
                an, ad = An(s), Ad(s)
                a_v = an / ad
                right_val = a_v * np.exp(-a * sr) / (s**j * (1 + l_v * e_r))
                left_val = a_v * np.exp((tau - a) * sl) / (s**j * (e_l + l_v))
                f = np.where(left, left_val, right_val)
                cond = (An.abs_evaluate(r) / np.abs(an) + Ad.abs_evaluate(r) / np.abs(ad)
                        + c_l + 8 + 2 * (tau + a) * r)
                cond = np.where(np.isfinite(cond), cond, 1e16)
                # the residue terms subtracted here; their round-off (evaluation_noise of
                # simple poles: |r| |z| (|s| |z| + 4)) joins F's as a condition number
                rem = f - part[:, i]
                cond = (cond * np.abs(f) + 0.5 * noise[:, i] + 4 * np.abs(part[:, i])) \
                    / np.maximum(np.abs(rem), 1e-300)
                fs.append(evaluate(lambda _s, v=rem: v, s))
                cs.append(cond)
        return np.array(fs), np.array(cs)

    def origin_order(A):
        return float(A.den.lowest - A.num.lowest) + j + float(min(N0.lowest - D0.lowest, 0))

    order = max(origin_order(A) for A, _ in channels)
    n = max(16, 12 + 4 * math.ceil(order)) if order > 0 else 16
    invs = invert_shared(values, t, [none] * len(channels), n, leave_depth=math.inf)
    # the residue terms in closed form, with the error terms of PrincipalParts.time_term
    # (coefficient 64 eps, position max(8 eps |p|, 64 eps |p|), residue 64 eps |r|)
    # Q has real coefficients: the roots come in conjugate pairs (their residues too), so
    # the upper half counted twice (real roots once); expm1(x) <= x expm1(X) / X for x <= X
    up = roots.imag >= 0
    pu, ru = roots[up], res[:, up]
    wgt = np.where(pu.imag > 0, 2.0, 1.0)
    dp = 64 * _EPS * np.abs(pu)
    x_max = float(np.max(dp, initial=0.0)) * float(np.max(t, initial=0.0))
    grow = math.expm1(x_max) / x_max if x_max > 0 else 1.0
    with np.errstate(all="ignore"):
        aE = np.exp(np.multiply.outer(t, pu.real))
        ph = np.multiply.outer(t, pu.imag)
        y_res = (aE * np.cos(ph)) @ (wgt * ru.real).T - (aE * np.sin(ph)) @ (wgt * ru.imag).T
        ar = wgt * np.abs(ru)
        e_res = aE @ (ar * 136 * _EPS).T + grow * t[:, None] * (aE @ (ar * dp).T)
    out = []
    for i, (A, a) in enumerate(channels):
        tail = _tail_on_grid(loop, A, a, t, ROOT_BRANCHES, pmax, j)
        err = invs[i].error_estimate + e_res[:, i] + tail
        if not box.complete:
            # a root missed in the box would be missing from the answer: no bound
            err = np.full(t.shape, np.inf)
        out.append((invs[i].y + y_res[:, i], err))
    return out
