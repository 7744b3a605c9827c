"""Numerical inverse Laplace transforms, vectorised over time points.

Three methods, all pure functions of a vectorised callable ``F(s)`` and an
array of times ``t > 0``:

:func:`invert_subtracted` (the default of :func:`fracapprox.step`)
    Pole subtraction plus the Weideman-Trefethen parabolic contour. The
    poles ``p_k`` of ``F`` off the origin (given by the caller, e.g. from
    :func:`fracapprox.stability`) are removed with their principal parts,

        R(s) = F(s) - sum_k sum_j a_{k,j} / (s - p_k)**j ,

    so that ``R`` is analytic except on the branch cut ``(-inf, 0]``; ``R`` is
    inverted on the parabola ``s(u) = mu (1 + i u)**2`` with the trapezoidal
    rule (one time: ``N = 16`` nodes, ``mu = pi N / (12 t)``, ``h = 3 / N``; error
    about ``exp(-2 pi N / 3)`` = 3e-15 relative to the size of the integrand).
    The times are grouped in blocks ``[t0, L t0]``, ``L <= BLOCK_RATIO`` = 4, that
    share one parabola (:func:`parabola_block`: ``N = 31`` nodes at ``L = 4``, the
    same rate), so ``F`` is evaluated once per block (Example 1 at 4000 points:
    about 190 evaluations instead of 68,000) and each block's inverse is one
    matrix product. The principal parts are added back in closed form,
    ``sum_j a_{k,j} t**(j-1) exp(p_k t) / (j-1)!``. For each ``t`` only the
    poles the parabola does not safely enclose are subtracted (those deep
    inside, next to the cut, are left to the contour: see
    :func:`invert_subtracted`). A singularity at ``s = 0`` (the step's
    ``1/s``, an integrator, a branch point) needs no subtraction: the contour
    encloses the origin. Residues: ``N(p)/D'(p)`` from the caller for simple
    poles, Laurent coefficients by the trapezoidal rule on a small circle for
    clusters and multiple poles (:func:`principal_parts`).

:func:`dehoog`
    The de Hoog-Knight-Stokes algorithm exactly as in ``invlap.m`` (the
    paper's tool): Fourier series on ``Re s = gamma`` accelerated by the
    quotient-difference algorithm and a continued fraction, ``M = 20``
    (``2M + 1 = 41`` evaluations), ``T = 2 max(t)`` per decade of ``t``,
    ``gamma = alpha - log(tol) / (2 T)``.

:func:`talbot`
    Fixed Talbot (Abate-Valko): ``s(theta) = r theta (cot theta + i)``,
    ``r = 2 M / (5 t)``, ``M`` evaluations per point.

Known failure of ``dehoog`` and ``talbot`` (measured, see
``benchmarks/bench_invlap.py``): on lightly damped loops such as the paper's
(poles near ``-0.12 +- 11.75j``) both silently lose the oscillating part of
the response as ``t`` grows, with no warning: relative errors 7.5e-3 at
``t = 5`` and 1e-4 at ``t = 40`` on Example 1 (v = 20), up to 8.6e-3 on
Example 2 (v = 5), 0.26 at ``t = 5`` on ``1/(s(s^2+0.35s+140))`` (de Hoog
also 0.45 at ``t = 1`` there, the small end of its decade block), because
their contours do not enclose poles with large ``|Im p| t``. Use them only to
reproduce other tools; the default method does not have this failure
(errors below 3e-14 on the same cases).

References
----------
J. A. C. Weideman and L. N. Trefethen, "Parabolic and hyperbolic contours for
computing the Bromwich integral", Math. Comp. 76 (2007) 1341-1356.
F. R. de Hoog, J. H. Knight and A. N. Stokes, "An improved method for
numerical inversion of Laplace transforms", SIAM J. Sci. Stat. Comput. 3
(1982) 357-366; K. J. Hollenbeck, "INVLAP.M: A matlab function for numerical
inversion of Laplace transforms by the de Hoog algorithm" (1998).
J. Abate and P. P. Valko, "Multi-precision Laplace transform inversion",
Int. J. Numer. Meth. Engng. 60 (2004) 979-993.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Inversion",
    "parabola_contour",
    "invert_contour",
    "dehoog",
    "talbot",
    "PARABOLA_NODES",
    "BLOCK_RATIO",
    "evaluate",
    "parabola_block",
    "time_blocks",
]

#: Nodes of the parabolic contour: error about exp(-2 pi N / 3) = 3e-15 at N = 16.
PARABOLA_NODES = 16
#: Largest t_max / t_min of a block of times sharing one parabola (Weideman-Trefethen 2007
#: Sec. 3 use Lambda = t1 / t0 of a few to ten; 4 costs ceil(16 sqrt(33) / 3) = 31 nodes).
BLOCK_RATIO = 4.0
#: Poles whose parabola preimage has Im u >= LEAVE_DEPTH are left to the contour
#: (:func:`fracapprox.responses._pole_subtraction.invert_subtracted`).
LEAVE_DEPTH = 0.95
#: Constant of the discretisation-error model K exp(-2 pi N / 3) (empirical, see invert_contour).
DISCRETISATION_CONSTANT = 200.0
_EPS = np.finfo(float).eps


@dataclass(frozen=True)
class Inversion:
    """Result of a numerical inversion.

    Attributes
    ----------
    y : ndarray
        ``f(t)`` at the requested times.
    error_estimate : ndarray
        Estimated absolute error per time point (``nan`` when the method has
        no estimate: ``dehoog``, ``talbot``).
    evaluations : int
        Evaluations of ``F`` per time point (contour nodes).
    """

    y: np.ndarray
    error_estimate: np.ndarray
    evaluations: int


def evaluate(F: Callable, s: np.ndarray) -> np.ndarray:
    """``F(s)`` as a complex array, checked: shaped like ``s`` and finite.

    Raises
    ------
    TypeError
        ``F`` is not vectorised (its result is not shaped like ``s``).
    ValueError
        ``F`` is not finite at a node (it overflows there, e.g. a high-degree
        ``F`` at the huge ``|s|`` the contours reach for tiny ``t``, or has a
        singularity on the contour): a silent ``nan`` response otherwise.
    """
    s = np.asarray(s)
    with np.errstate(all="ignore"):
        vals = np.asarray(F(s), dtype=complex)
    if vals.shape != s.shape:
        raise TypeError(
            f"F: expected a vectorised F(s) returning an array shaped like s; called with shape "
            f"{s.shape}, got shape {vals.shape} (use np.vectorize, or numpy operations on s)"
        )
    bad = ~np.isfinite(vals)
    if bad.any():
        sb = complex(s[bad].flat[0])
        raise ValueError(
            f"F: not finite (NaN or inf) at s = {sb:.4g} on the inversion contour "
            f"(|s| = {abs(sb):.3g}): F overflows there or is singular on the contour. The "
            f"contours reach |s| ~ 1/t: for times this small use t = 0 (the exact initial "
            f"value) or larger t; for a callable F check it is finite off (-inf, 0] except at "
            f"its poles"
        )
    return vals


def parabola_contour(t: np.ndarray, n: int = PARABOLA_NODES) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the Weideman-Trefethen parabola, one contour per time.

    ``s_k = mu (1 + i u_k)**2``, ``u_k = k h`` (``k = 0..n``), ``mu = pi n / (12 t)``,
    ``h = 3 / n``. For real ``f``, using the symmetry ``F(conj s) = conj F(s)``,

        f(t) ~= Im( sum_k w_k exp(s_k t) F(s_k) ),   w_k = c_k (h / pi) s'(u_k),

    with ``c_0 = 1/2``, ``c_k = 1`` and ``s'(u) = 2 i mu (1 + i u)``.

    Parameters
    ----------
    t : ndarray
        Times, ``t > 0`` (1-D, shape ``(m,)``).
    n : int
        Number of nodes on the half contour (``n + 1`` evaluations per time).

    Returns
    -------
    s, w : ndarray
        Shape ``(m, n + 1)``.
    """
    t = np.asarray(t, dtype=float)[:, None]
    h = 3.0 / n
    u = h * np.arange(n + 1)[None, :]
    mu = math.pi * n / (12.0 * t)
    s = mu * (1 + 1j * u) ** 2
    w = (h / math.pi) * 2j * mu * (1 + 1j * u) * np.ones_like(t)
    w[:, 0] *= 0.5
    return s, w


def time_blocks(t: np.ndarray, ratio: float) -> list[tuple[int, int]]:
    """Index ranges ``[i0, i1)`` of ascending ``t`` with ``t[i1 - 1] <= ratio * t[i0]``."""
    out = []
    i0, m = 0, t.size
    while i0 < m:
        i1 = int(np.searchsorted(t, ratio * t[i0], side="right"))
        i1 = max(i1, i0 + 1)
        out.append((i0, i1))
        i0 = i1
    return out


def parabola_block(t0: float, t1: float, n: int = PARABOLA_NODES):
    """One Weideman-Trefethen parabola for all times in ``[t0, t1]``: nodes, weights, rate.

    With ``L = t1 / t0`` and ``c = 2 pi / sqrt(1 + 8 L)``, the node count is
    ``N = ceil(2 pi n / (3 c))`` (the rate ``exp(-c N)`` of the single-time
    contour with ``n`` nodes, ``exp(-2 pi n / 3)``), ``h = sqrt(1 + 8 L) / N`` and
    ``mu = pi N / (4 L t0 sqrt(1 + 8 L))``: the parameters that balance the
    three error terms of the trapezoidal rule on ``s(u) = mu (1 + i u)**2`` over
    the interval (discretisation towards the cut, ``exp(-2 pi / h)``; towards
    the right half-plane at ``t1``, ``exp(-2 pi a / h + mu t1 (1 + a)**2)`` at the
    optimal strip width ``a = 3``; truncation at ``t0``,
    ``exp(mu t0 (1 - (N h)**2))``), following the derivation of Weideman and
    Trefethen (2007, Sec. 3) for a time interval. ``L = 1`` gives the
    single-time parameters ``mu = pi n / (12 t)``, ``h = 3 / n``.

    Returns
    -------
    s, w : ndarray
        Shape ``(N + 1,)``; ``f(t) ~= Im(sum_k w_k exp(s_k t) F(s_k))``.
    rate : float
        ``exp(-c N)``, the relative discretisation error model.
    """
    lam = max(float(t1) / float(t0), 1.0)
    root = math.sqrt(1.0 + 8.0 * lam)
    c = 2.0 * math.pi / root
    N = max(n, int(math.ceil(2.0 * math.pi * n / (3.0 * c) - 1e-9)))
    h = root / N
    mu = math.pi * N / (4.0 * lam * float(t0) * root)
    u = h * np.arange(N + 1)
    s = mu * (1 + 1j * u) ** 2
    w = (h / math.pi) * 2j * mu * (1 + 1j * u)
    w[0] *= 0.5
    return s, w, math.exp(-c * N)


def invert_contour(F: Callable, t: np.ndarray, n: int = PARABOLA_NODES) -> Inversion:
    """Invert ``F`` (analytic off ``(-inf, 0]``) on the parabola, with an error estimate.

    The error estimate per point is a model estimate (no extra evaluations):
    ``S (K exp(-2 pi n / 3) + 8 eps) + |last term|``, with
    ``S = sum_k |w_k exp(s_k t) F(s_k)|`` the size of the integrand. The first
    part is the parabola's convergence rate for functions analytic off the
    negative real axis (Weideman-Trefethen 2007) with the empirical constant
    ``K = DISCRETISATION_CONSTANT`` = 200 (conservative: the measured
    constant reaches about 60 at small t for the paper's Example 2, whose
    ``s**(1/v - 1)`` branch point is strong, and is below 1 for rational
    loops, so the estimate can exceed the error by up to ~1e3), plus
    round-off; the second is the truncation of the contour at ``|u| = 3``.
    It is validated against high-precision references in
    ``benchmarks/bench_invlap.py`` (it bounds the measured error there); it is
    not a proof, and it does not see a pole that was not subtracted (finding
    them is the caller's job).
    """
    t = np.asarray(t, dtype=float)
    s, w = parabola_contour(t, n)
    terms = w * np.exp(s * t[:, None]) * evaluate(F, s)
    y = np.imag(terms.sum(axis=1))
    scale = np.abs(terms).sum(axis=1)
    err = scale * (DISCRETISATION_CONSTANT * math.exp(-2 * math.pi * n / 3) + 8 * _EPS)
    err = err + np.abs(terms[:, -1])
    return Inversion(y=y, error_estimate=err, evaluations=n + 1)


def talbot(F: Callable, t: np.ndarray, m: int = 24) -> Inversion:
    """Fixed Talbot method (Abate-Valko 2004).

    ``f(t) ~= (r/M) [ F(r) e^(r t)/2 + sum_{k=1}^{M-1} Re( e^(t s_k) F(s_k) (1 + i sigma_k) ) ]``
    with ``theta_k = k pi / M``, ``s_k = r theta_k (cot theta_k + i)``,
    ``sigma_k = theta_k + (theta_k cot theta_k - 1) cot theta_k``,
    ``r = 2 M / (5 t)``; ``M`` evaluations per point (default 24).

    Fails silently on lightly damped poles (``|Im p| t`` large): the contour
    does not enclose them. No error estimate (``nan``).
    """
    t = np.asarray(t, dtype=float)[:, None]
    r = 2.0 * m / (5.0 * t)
    theta = (math.pi * np.arange(1, m) / m)[None, :]
    cot = 1.0 / np.tan(theta)
    sk = r * theta * (cot + 1j)
    sigma = theta + (theta * cot - 1) * cot
    body = np.real(np.exp(t * sk) * evaluate(F, sk) * (1 + 1j * sigma)).sum(axis=1)
    f0 = 0.5 * np.real(evaluate(F, r[:, 0] + 0j)) * np.exp(r[:, 0] * t[:, 0])
    y = (r[:, 0] / m) * (f0 + body)
    return Inversion(y=y, error_estimate=np.full(y.shape, np.nan), evaluations=m)


def dehoog(F: Callable, t: np.ndarray, *, alpha: float = 0.0, tol: float = 1e-9,
           m: int = 20) -> Inversion:
    """de Hoog-Knight-Stokes inversion as implemented in ``invlap.m`` (Hollenbeck 1998).

    For each decade ``[10**k, 10**(k+1))`` of ``t``: ``T = 2 max(t)``,
    ``gamma = alpha - log(tol) / (2 T)``, ``a_n = F(gamma + i n pi / T)``
    (``n = 0..2M``, ``a_0`` halved); the quotient-difference algorithm gives
    the continued-fraction coefficients ``d_n``; the recurrences
    ``A_n = A_{n-1} + d_{n-1} z A_{n-2}``, ``B_n`` likewise, with
    ``z = exp(i pi t / T)`` and the accelerated remainder
    ``R_2M = -h (1 - sqrt(1 + d_2M z / h**2))``,
    ``h = (1 + (d_{2M-1} - d_2M) z) / 2``, give
    ``f(t) = exp(gamma t) Re(A_2M+1 / B_2M+1) / T``.

    Faithful to invlap.m (defaults ``alpha = 0``, ``tol = 1e-9``, ``M = 20``:
    41 evaluations per block), except that ``z / h**2`` is elementwise (in
    invlap.m ``z/h2M.^2`` with row vectors is a least-squares matrix division
    when a block has several times). Fails silently on lightly damped loops
    (module docstring). No error estimate (``nan``).
    """
    t = np.asarray(t, dtype=float)
    y = np.empty(t.shape)
    logt = np.log10(t)
    for k in range(int(math.floor(logt.min())), int(math.ceil(logt.max())) + 1):
        sel = (logt >= k) & (logt < k + 1)
        if not np.any(sel):
            continue
        tb = t[sel]
        T = 2.0 * tb.max()
        gamma = alpha - math.log(tol) / (2 * T)
        run = np.arange(2 * m + 1)
        a = evaluate(F, gamma + 1j * math.pi * run / T).copy()
        a[0] /= 2
        e = np.zeros((2 * m + 1, m + 1), dtype=complex)
        q = np.zeros((2 * m, m + 1), dtype=complex)
        q[:, 1] = a[1:] / a[:-1]
        for r in range(1, m + 1):  # MATLAB r = 2..M+1
            n_e = 2 * (m - r) + 1
            e[:n_e, r] = q[1:n_e + 1, r] - q[:n_e, r] + e[1:n_e + 1, r - 1]
            if r < m:
                rq = r + 1
                n_q = 2 * (m - rq) + 2
                q[:n_q, rq] = q[1:n_q + 1, rq - 1] * e[1:n_q + 1, rq - 1] / e[:n_q, rq - 1]
        d = np.zeros(2 * m + 1, dtype=complex)
        d[0] = a[0]
        d[1:2 * m:2] = -q[0, 1:m + 1]
        d[2:2 * m + 1:2] = -e[0, 1:m + 1]
        z = np.exp(1j * math.pi * tb / T)
        A = np.zeros((2 * m + 2, tb.size), dtype=complex)
        B = np.zeros((2 * m + 2, tb.size), dtype=complex)
        A[1] = d[0]
        B[0] = B[1] = 1.0
        for n in range(2, 2 * m + 2):
            A[n] = A[n - 1] + d[n - 1] * z * A[n - 2]
            B[n] = B[n - 1] + d[n - 1] * z * B[n - 2]
        h2m = 0.5 * (1 + (d[2 * m - 1] - d[2 * m]) * z)
        r2mz = -h2m * (1 - np.sqrt(1 + d[2 * m] * z / h2m**2))
        A[2 * m + 1] = A[2 * m] + r2mz * A[2 * m - 1]
        B[2 * m + 1] = B[2 * m] + r2mz * B[2 * m - 1]
        y[sel] = np.exp(gamma * tb) * np.real(A[2 * m + 1] / B[2 * m + 1]) / T
    if not np.all(np.isfinite(y)):
        raise ValueError(
            f"F: the de Hoog quotient-difference table broke down (a zero or non-finite "
            f"coefficient) at t = {t[~np.isfinite(y)][0]:.4g}; use the default method"
        )
    return Inversion(y=y, error_estimate=np.full(y.shape, np.nan), evaluations=2 * m + 1)
