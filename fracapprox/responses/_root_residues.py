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

import cmath
import math

import numpy as np

from ..exact._delay import DelayLoop
from ..exact._delay_root_box import boxed_roots
from ..exact._fractf import FracTF
from ._contours import _EPS, evaluate
from ._pole_subtraction import PrincipalParts
from ._series_laurent import evaluation_noise
from ._shared_contours import invert_shared

__all__ = ["root_residue_response", "ROOT_BRANCHES"]

#: Chain branches whose roots are subtracted (on each side of the real axis).
ROOT_BRANCHES = 40


def _tail(loop: DelayLoop, A: FracTF, a: float, t: np.ndarray, kmin: int,
          pmax: float, j: int = 1) -> np.ndarray:
    """``2 sum |r_k exp(p_k t)|`` over the asymptotic roots with ``|Im p| > pmax``."""
    L0, tau = loop.L0, loop.tau
    c = L0.num.leading_coefficient / L0.den.leading_coefficient
    r = float(L0.relative_degree)
    dL = L0.num.derivative() * L0.den - L0.num * L0.den.derivative()
    out = np.zeros(t.shape)
    k = kmin
    last = None
    for step in range(20000):
        terms = []
        for branch in (2 * k + 1, 2 * k):
            p = complex(0.0, (branch + 0.5) * math.pi / tau)
            for _ in range(60):
                p = (-cmath.log(-(p**r) / c) + 2j * math.pi * branch) / tau
            if p.imag > pmax:
                terms.append(p)
        for p in terms:
            l0 = complex(L0(p))
            ld = complex(dL(p)) / complex(L0.den(p)) ** 2
            res = abs(complex(A(p)) * cmath.exp(-a * p) / (p**j * (ld / l0 - tau)))
            contrib = 2 * res * np.exp(p.real * t)
            out += contrib
            last = contrib
        k += 1
        if last is not None and np.all(last <= 1e-4 * np.maximum(out, 1e-300)) and step > 20:
            # the remaining sum, like k**-(1 + r t / tau): bounded by k times the last term
            out += 2 * k * last / np.maximum(r * t / tau - 1.0, 1e-3)
            break
    return 2 * out  # twice the asymptotic sum


def root_residue_response(loop: DelayLoop, A: FracTF, a: float, t: np.ndarray, j: int = 1
                          ) -> tuple[np.ndarray, np.ndarray]:
    """Inverse transform of ``A exp(-a s) / (s**j (1 + L0 exp(-tau s)))`` at ``t > 0``.

    Returns the values and the error estimate (module docstring). Retarded loops only.
    """
    L0, tau = loop.L0, loop.tau
    N0, D0 = L0.num, L0.den
    box = boxed_roots(loop, ROOT_BRANCHES)
    roots = box.roots
    roots = roots[roots != 0]
    dN, dD = N0.derivative(), D0.derivative()
    with np.errstate(all="ignore"):
        l0 = N0(roots) / D0(roots)
        dl = (dN(roots) * D0(roots) - N0(roots) * dD(roots)) / D0(roots) ** 2
        res = -A(roots) * np.exp(-a * roots) / (roots**j * (dl / l0 - tau))
    ok = np.isfinite(res)
    roots, res = roots[ok], res[ok]
    pmax = float(np.max(np.abs(roots.imag))) if roots.size else 0.0
    parts = PrincipalParts(centers=roots, coefs=tuple(np.array([r]) for r in res),
                           error=np.full(roots.size, 64 * _EPS),
                           pole_error=64 * _EPS * np.abs(roots),
                           residue_error=64 * _EPS * np.abs(res),
                           coef_noise=tuple(np.zeros(0) for _ in res))
    An, Ad = A.num, A.den

    def values(s):
        with np.errstate(all="ignore"):
            left = s.real < 0
            a_v = An(s) / Ad(s)
            l_v = N0(s) / D0(s)
            e_r = np.exp(-tau * np.where(left, 0, s))
            right_val = a_v * np.exp(-a * np.where(left, 0, s)) / (s**j * (1 + l_v * e_r))
            e_l = np.exp(np.where(left, s, 0) * tau)
            left_val = a_v * np.exp((tau - a) * np.where(left, s, 0)) / (s**j * (e_l + l_v))
            f = np.where(left, left_val, right_val)
            r = np.abs(s)
            cond = (An.abs_evaluate(r) / np.abs(An(s)) + Ad.abs_evaluate(r) / np.abs(Ad(s))
                    + 2 * (N0.abs_evaluate(r) / np.abs(N0(s)) + D0.abs_evaluate(r)
                           / np.abs(D0(s))) * (1 + np.abs(l_v) * np.where(left, 1.0, np.abs(e_r)))
                    / np.maximum(np.abs(1 + l_v * np.where(left, 0, e_r)), 1e-300) + 8)
            cond = np.where(np.isfinite(cond), cond, 1e16)
            # the round-off of subtracting the roots' residue terms (as a condition number)
            cond = cond + 0.5 * evaluation_noise(parts, s) / np.maximum(np.abs(f), 1e-300)
        return evaluate(lambda _s: f, s)[None, :], cond[None, :]

    order = float(A.den.lowest - A.num.lowest) + j + float(min(N0.lowest - D0.lowest, 0))
    n = max(16, 12 + 4 * math.ceil(order)) if order > 0 else 16
    inv = invert_shared(values, t, [parts], n, leave_depth=math.inf)[0]
    tail = _tail(loop, A, a, t, ROOT_BRANCHES, pmax, j)
    err = inv.error_estimate + tail
    if not box.complete:
        # a root missed in the box would be missing from the answer: no bound
        err = np.full(t.shape, np.inf)
    return inv.y, err
