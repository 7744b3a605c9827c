"""Zeros of pseudo-polynomials on the principal Riemann sheet.

Two tools used by :mod:`fracapprox.stability`:

* :func:`newton_refine`: vectorised, safeguarded Newton iteration on
  ``D(s) = sum c_k s**a_k`` (principal branch); a step is accepted only when
  it decreases ``|D|`` and does not cross the branch cut.
* :func:`principal_zeros_argument_principle`: all zeros of ``D`` with
  ``|arg s| < pi``, for any (non-commensurate or high-degree) exponents.
  With ``s = exp(zeta)`` the principal sheet becomes the strip
  ``|Im zeta| < pi`` and ``F(zeta) = D(exp(zeta)) = sum c_k exp(a_k zeta)`` is
  entire, so no branch cut remains. Zeros lie in the annulus ``r0 < |s| < R``
  where ``R`` solves ``sum_{k<n} |c_k/c_n| R^(a_k - a_n) = 1`` and ``r0`` solves
  ``sum_{k>0} |c_k/c_0| r0^(a_k) = 1`` (dominant-term bounds), i.e. in the
  rectangle ``log r0 < Re zeta < log R``, ``|Im zeta| < pi``. The count is the
  winding number of ``F`` along the rectangle (adaptive sampling until every
  phase step is below ``MAX_PHASE_STEP``); zeros are found by Newton in ``zeta``
  from the local minima of ``|F|`` on a grid that is refined until the count is
  matched.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy.optimize import brentq
from scipy.special import logsumexp

from ..exceptions import AccuracyWarning
from ._fracpoly import FracPoly

__all__ = ["newton_refine", "principal_zeros_argument_principle", "polynomial_roots"]

#: Largest phase increment (rad) between consecutive samples when counting zeros.
MAX_PHASE_STEP = 0.3
#: Grid sizes tried (points per side of the log-polar grid) when locating zeros.
GRID_SIZES = (160, 320, 640, 1280)
#: Half-width added to the strip |Im zeta| <= pi so that zeros on the cut are found.
EDGE = 1e-3
#: Largest |log |s|| searched (exp(-700) ~ 1e-304: smaller or larger moduli are not doubles).
LOG_LIMIT = 700.0


def newton_refine(D: FracPoly, s0: np.ndarray, iters: int = 40) -> np.ndarray:
    """Refine approximate zeros ``s0`` of ``D`` by safeguarded Newton steps.

    Parameters
    ----------
    D : FracPoly
        Pseudo-polynomial (principal branch).
    s0 : ndarray
        Starting points on the principal sheet.
    iters : int
        Maximum number of iterations (each point stops when its step no longer
        decreases ``|D|``).

    Returns
    -------
    ndarray
        Refined zeros (same shape as ``s0``).
    """
    s = np.asarray(s0, dtype=complex).copy()
    if s.size == 0:
        return s
    dD = D.derivative()
    f = D(s)
    active = np.ones(s.shape, dtype=bool)
    for _ in range(iters):
        if not active.any():
            break
        fp = dD(s)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(fp != 0, f / np.where(fp == 0, 1, fp), 0)
        cand = s - step
        crosses = (s.real < 0) & (cand.real < 0) & (np.sign(s.imag) * np.sign(cand.imag) < 0)
        fc = D(cand)
        ok = active & (np.abs(fc) < np.abs(f)) & ~crosses & np.isfinite(fc)
        s = np.where(ok, cand, s)
        f = np.where(ok, fc, f)
        small = np.abs(step) <= 4 * np.finfo(float).eps * np.maximum(np.abs(s), 1e-300)
        active = ok & ~small
    return s


def _exp_poly(D: FracPoly):
    a = np.array([float(e) for e in D.exponents])
    c = np.asarray(D.coefficients, dtype=float)

    # Newton iterates that wander far out overflow exp: inf/nan there, never a warning
    def F(z):
        z = np.asarray(z, dtype=complex)
        with np.errstate(over="ignore", invalid="ignore"):
            return np.exp(np.multiply.outer(z, a)) @ c

    def dF(z):
        z = np.asarray(z, dtype=complex)
        with np.errstate(over="ignore", invalid="ignore"):
            return np.exp(np.multiply.outer(z, a)) @ (c * a)

    return F, dF


def _annulus(D: FracPoly) -> tuple[float, float]:
    a = np.array([float(e) for e in D.exponents])
    logc = np.log(np.abs(np.asarray(D.coefficients, dtype=float)))
    n = len(a) - 1

    # the dominant-term equations in log form (logsumexp: no overflow for any log|s|)
    def outer(logR):  # log sum_{k<n} |c_k/c_n| R^(a_k - a_n); decreasing
        return logsumexp((a[:n] - a[n]) * logR + logc[:n] - logc[n])

    def inner(logr):  # log sum_{k>0} |c_k/c_0| r^(a_k); increasing
        return logsumexp(a[1:] * logr + logc[1:] - logc[0])

    # widen the bracket until it holds (it was fixed at [-50, 50], which silently left out
    # zeros with |s| < 2e-22, e.g. the RHP pole 1e-42 of 1/(s + s^(1/7) - 1e-6)); beyond
    # LOG_LIMIT |s| is not representable anyway
    lo, hi = -50.0, 50.0
    while lo > -LOG_LIMIT and not (inner(lo) < 0 and outer(lo) > 0):
        lo = max(2 * lo, -LOG_LIMIT)
    while hi < LOG_LIMIT and not (outer(hi) < 0 and inner(hi) > 0):
        hi = min(2 * hi, LOG_LIMIT)
    logR = brentq(outer, lo, hi) if outer(lo) > 0 > outer(hi) else hi
    logr = brentq(inner, lo, hi) if inner(lo) < 0 < inner(hi) else lo
    return logr - 0.01, logR + 0.01


def _winding(F, corners: list[complex]) -> int:
    """Winding number of F around 0 along the closed polygon ``corners``."""
    total = 0.0
    for z0, z1 in zip(corners, corners[1:] + corners[:1]):
        t = np.linspace(0.0, 1.0, 257)
        for _ in range(30):
            vals = F(z0 + (z1 - z0) * t)
            dphi = np.angle(vals[1:] / vals[:-1])
            bad = np.abs(dphi) > MAX_PHASE_STEP
            if not bad.any():
                break
            mids = 0.5 * (t[:-1] + t[1:])[bad]
            t = np.sort(np.concatenate([t, mids]))
        total += float(np.sum(dphi))
    return int(round(total / (2 * math.pi)))


def principal_zeros_argument_principle(D: FracPoly) -> np.ndarray:
    """All zeros of ``D`` (with ``D(0) != 0``) on the principal sheet ``|arg s| <= pi``.

    Zeros on the negative real axis (the edge of the sheet; ordinary real poles
    of an integer-order system) are included: the strip is widened by
    ``EDGE`` on both sides and duplicates in ``s`` are merged.

    Returns
    -------
    ndarray
        The zeros in ``s``. Warns with :class:`AccuracyWarning` when fewer zeros
        than the winding number were located.
    """
    if len(D) < 2:
        return np.zeros(0, dtype=complex)
    # balance first: s = rho t, rho = |c_0 / c_n|**(1 / a_n) (the geometric mean of the zero
    # moduli), coefficients rescaled in logs and normalised, so that F = D(exp(zeta)) neither
    # over- nor underflows for extreme coefficients (1e-200 + s + 1e200 s^2)
    D, log_rho = _balanced(D)
    F, dF = _exp_poly(D)
    x0, x1 = _annulus(D)
    y = math.pi + EDGE
    count = _winding(F, [complex(x0, -y), complex(x1, -y), complex(x1, y), complex(x0, y)])
    if count <= 0:
        return np.zeros(0, dtype=complex)
    scale_exps = np.array([float(e) for e in D.exponents])
    abs_c = np.abs(np.asarray(D.coefficients, dtype=float))

    def is_zero(z):
        with np.errstate(over="ignore", invalid="ignore"):
            scale = np.exp(np.multiply.outer(z.real, scale_exps)) @ abs_c
        inside = (np.abs(z.imag) < y) & (z.real > x0) & (z.real < x1)
        return np.isfinite(z) & inside & (np.abs(F(z)) <= 1e-9 * scale)

    found = np.zeros(0, dtype=complex)
    for n in GRID_SIZES:
        xs = np.linspace(x0, x1, n)
        ys = np.linspace(-y, y, n)
        Z = xs[None, :] + 1j * ys[:, None]
        A = np.pad(np.abs(F(Z.ravel())).reshape(Z.shape), 1, constant_values=np.inf)
        core = A[1:-1, 1:-1]
        is_min = np.ones(core.shape, dtype=bool)
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                if di or dj:
                    is_min &= core <= A[1 + di:A.shape[0] - 1 + di, 1 + dj:A.shape[1] - 1 + dj]
        seeds = Z[is_min]
        z = _newton_zeta(F, dF, seeds, np.zeros(0, dtype=complex))
        found = _unique(np.concatenate([found, z[is_zero(z)]]))
        # Clusters (near-double zeros) attract one Newton run only: deflate the ones found.
        for _ in range(count):
            if found.size >= count:
                break
            starts = np.concatenate([found * (1 + 1e-4) + 1e-4j, found * (1 - 1e-4) - 1e-4j, seeds])
            z = _newton_zeta(F, dF, starts, found)
            new = _unique(z[is_zero(z)])
            new = np.array([v for v in new if np.min(np.abs(found - v)) > 1e-9 * max(1, abs(v))])
            if new.size == 0:
                break
            found = np.concatenate([found, new[:1]])
        if found.size >= count:
            break
    if found.size < count:
        warnings.warn(
            f"argument principle counts {count} principal-sheet zeros but only {found.size} "
            f"were located; the pole list may be incomplete",
            AccuracyWarning,
            stacklevel=3,
        )
    principal = found[np.abs(found.imag) <= math.pi * (1 + 1e-12)]
    # duplicates (one zero on the cut seen from both lips) merged relatively: a close pair
    # -1.5e-4 +- 1.7e-12j (relative gap 2e-8) was merged by an absolute tolerance
    return _unique(np.exp(principal), tol=1e-9, relative=True) * math.exp(log_rho)


def _balanced(D: FracPoly) -> tuple[FracPoly, float]:
    """``D(rho t)`` with ``rho = |c_0 / c_n|**(1 / (a_n - a_0))``, scaled to max |coef| 1."""
    a = np.array([float(e) for e in D.exponents])
    c = np.asarray(D.coefficients, dtype=float)
    logc = np.log(np.abs(c))
    log_rho = (logc[0] - logc[-1]) / (a[-1] - a[0])
    logs = logc + a * log_rho
    coefs = np.sign(c) * np.exp(logs - np.max(logs))
    return FracPoly._from_dict(dict(zip(D.exponents, coefs.tolist()))), float(log_rho)


def _newton_zeta(F, dF, z, known: np.ndarray, iters: int = 60) -> np.ndarray:
    """Newton in zeta on F, deflated by the already known zeros."""
    z = np.asarray(z, dtype=complex).copy()
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for _ in range(iters):
            ratio = dF(z) / F(z)
            if known.size:
                ratio = ratio - np.sum(1.0 / (z[:, None] - known[None, :]), axis=1)
            step = np.where(np.isfinite(ratio) & (ratio != 0), 1.0 / ratio, 0)
            z = z - step
    return z


def _unique(z: np.ndarray, tol: float = 1e-7, relative: bool = False) -> np.ndarray:
    out: list[complex] = []
    for v in z:
        if all(abs(v - u) > tol * (abs(u) if relative else max(1.0, abs(u))) for u in out):
            out.append(complex(v))
    return np.array(out, dtype=complex)


def _newton_refine_roots(coefs: np.ndarray, roots: np.ndarray, iters: int = 8) -> np.ndarray:
    """Newton refinement of polynomial roots on the original coefficients."""
    d = np.polyder(coefs)
    out = roots.astype(complex).copy()
    for _ in range(iters):
        f = np.polyval(coefs, out)
        fp = np.polyval(d, out)
        step = np.where(fp != 0, f / np.where(fp == 0, 1, fp), 0)
        cand = out - step
        better = np.abs(np.polyval(coefs, cand)) <= np.abs(f)
        out = np.where(better, cand, out)
        # converged (every step at round-off) or stuck: the further iterations changed
        # nothing but the last ulps (each costs three Horner passes of the full degree)
        if not better.any() or np.all(np.abs(step) <= 4 * np.finfo(float).eps * np.abs(out)):
            break
    return out


def polynomial_roots(coefs: np.ndarray, refine=None) -> np.ndarray:
    """Roots of a polynomial (descending coefficients), scaled then refined by Newton's method.

    The variable is scaled by ``rho = |c_0 / c_n|^(1/n)`` (the geometric mean of
    the root moduli) before ``numpy.roots`` so that coefficients spanning many
    decades (Example 2: 1e-4 .. 1e15) give a balanced companion matrix; each
    root is then refined by Newton's method on the unscaled polynomial.
    ``refine``: optional ``mask = refine(roots)`` selecting the roots to refine
    (the others are returned as the companion matrix gives them; the Matignon
    test refines only those near its sector: 6 of Example 1's 124).
    """
    c = np.trim_zeros(np.asarray(coefs, dtype=float), "f")
    nzero = len(c) - len(np.trim_zeros(c, "b"))
    c = np.trim_zeros(c, "b")
    n = len(c) - 1
    if n < 1:
        return np.zeros(nzero, dtype=complex)
    # in logs, so that extreme coefficients (1e-200 s^2 + s + 1e200) neither under- nor
    # overflow: log|c_k rho^(n-k)| normalised by its maximum before exponentiating
    log_rho = (math.log(abs(c[-1])) - math.log(abs(c[0]))) / n
    with np.errstate(divide="ignore"):
        logs = np.log(np.abs(c)) + log_rho * np.arange(n, -1, -1)
    scaled = np.sign(c) * np.exp(logs - np.max(logs))
    r = np.roots(scaled) * math.exp(log_rho)
    if refine is None:
        r = _newton_refine_roots(c, r)
    else:
        r = r.astype(complex)
        sel = np.asarray(refine(r), dtype=bool)
        r[sel] = _newton_refine_roots(c, r[sel])
    return np.concatenate([r, np.zeros(nzero, dtype=complex)])


def aberth_from(coefs: np.ndarray, start: np.ndarray, iters: int = 16) -> np.ndarray | None:
    """All roots of a polynomial (descending coefficients, ``c_0, c_n != 0``) by the
    Aberth-Ehrlich iteration from ``start`` (the roots of a nearby polynomial of the same
    degree, e.g. the previous candidate of a design), or ``None`` when not certain.

    ``z_i <- z_i - r_i / (1 - r_i sum_(j != i) 1 / (z_i - z_j))``, ``r_i = p(z_i) / p'(z_i)``,
    in the variable scaled as in :func:`polynomial_roots`. Accepted only when the last
    correction is below ``1e-13 |z_i|`` for every root, every residual ``|p(z_i)|`` is within
    ``1e3 eps sum_k |c_k| |z_i|**k`` (the round-off of evaluating ``p``) and the ``n``
    approximations are pairwise distinct (relative gap ``> 1e-9``): then they are the ``n``
    roots. Otherwise ``None`` (the caller uses the companion matrix). Reference: O. Aberth,
    Math. Comp. 27 (1973) 339-344; D. A. Bini, Numer. Algorithms 13 (1996) 179-200.
    """
    c = np.asarray(coefs, dtype=float)
    n = c.size - 1
    z = np.asarray(start, dtype=complex)
    if n < 2 or z.size != n or c[0] == 0 or c[-1] == 0 or not np.all(np.isfinite(z)):
        return None
    log_rho = (math.log(abs(c[-1])) - math.log(abs(c[0]))) / n
    rho = math.exp(log_rho)
    with np.errstate(divide="ignore"):
        logs = np.log(np.abs(c)) + log_rho * np.arange(n, -1, -1)
    sc = np.sign(c) * np.exp(logs - np.max(logs))
    dsc = np.polyder(sc)
    z = z / rho
    off = ~np.eye(n, dtype=bool)
    with np.errstate(all="ignore"):
        for _ in range(iters):
            r = np.polyval(sc, z) / np.polyval(dsc, z)
            d = z[:, None] - z[None, :]
            inv = np.where(off, 1.0 / np.where(off, d, 1.0), 0.0)
            corr = r / (1.0 - r * inv.sum(axis=1))
            z = z - corr
            if not np.all(np.isfinite(z)):
                return None
            if np.all(np.abs(corr) <= 1e-13 * np.abs(z)):
                break
        else:
            return None
        scale = np.polyval(np.abs(sc), np.abs(z))
        if not np.all(np.abs(np.polyval(sc, z)) <= 1e3 * np.finfo(float).eps * scale):
            return None
        gap = np.abs(z[:, None] - z[None, :])[off].reshape(n, n - 1).min(axis=1)
        if not np.all(gap > 1e-9 * np.abs(z)):
            return None
    return z * rho
