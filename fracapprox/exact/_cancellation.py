"""The paper's fractional-order pole-zero canceller (Merrikh-Bayat and Bayat).

For a plant with a real right-half-plane zero ``z``,
``G(s) = (1 - s/z) G~(s)`` (paper eq. 1), and for any integer ``v >= 1``

    1 - s/z = [1 - (s/z)^(1/v)] * Q_{z,v}(s),   Q_{z,v}(s) = sum_{k=1..v} (s/z)^((k-1)/v)

(eq. 2-3). The pre-compensator ``C1 = 1 / prod_i Q_{z_i,v_i}`` (eq. 4, and the
product form of Section II for several zeros, dissimilar ``v_i`` allowed)
turns ``G`` into ``P = C1 G = prod_i [1 - (s/z_i)^(1/v_i)] G~(s)`` (eq. 5).

Reference: F. Merrikh-Bayat and F. Bayat, "Method for undershoot-less control of non-minimum
phase plants based on partial cancellation of the non-minimum phase zero: application to
flexible-link robots".
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from fractions import Fraction

import numpy as np

from ..exceptions import UnsupportedZeroError
from ._fracpoly import FracPoly
from ._fractf import FracTF, frac
from ._roots import polynomial_roots  # noqa: F401  (re-exported: used here and by callers)

__all__ = ["nmp_zeros", "rhp_poles", "canceller", "partial_cancel", "q_factor", "q_product"]

#: A root whose imaginary part is below this fraction of its modulus is real.
REAL_TOL = 1e-9
#: A cluster of m roots within ``|z| * MULTIPLE_TOL**(1/m)`` of its (real) mean is one
#: m-fold real zero: an m-fold root is perturbed by ~``(cond * eps)**(1/m)`` in floating
#: point (1e-8 relative for a double root), far more than ``REAL_TOL``; 1e-12 ~ 4500 eps.
MULTIPLE_TOL = 1e-12
#: Largest cancellation degree ``v`` (per zero). ``Q_{z,v}`` has ``v`` terms and every exact
#: computation on a loop with it works in ``s^(1/v)`` (Matignon degree ``v`` times the
#: plant's): v = 1000 builds in 0.3 s, v = 1e6 took 16 s and v = 1e20 never returned.
MAX_V = 1000
#: Largest ``prod(v_i)`` over several ``Q`` factors (v = 1000 twice took 113 s; 1e4: ~1 s).
MAX_CANCELLER_TERMS = 10_000
#: Relative residual above which a given zero is not accepted as a zero of G.
DEFLATION_TOL = 1e-8


def check_v(v, name: str = "v") -> int:
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real):
        raise TypeError(f"{name} must be an integer >= 1 (the cancellation degree), got {v!r}")
    if isinstance(v, numbers.Integral):
        iv = int(v)
    elif float(v).is_integer():
        iv = int(v)
    else:
        raise ValueError(f"{name} must be an integer >= 1 (the cancellation degree), got {v!r}")
    if iv < 1:
        raise ValueError(
            f"{name} must be an integer >= 1 (v = 1 means no cancellation), got {v!r}"
        )
    if iv > MAX_V:
        raise ValueError(f"{name} must be at most MAX_V = {MAX_V} (the cancellation degree; "
                         f"fracapprox.exact._cancellation.MAX_V), got {v!r}")
    return iv


def _check_zero(z, name: str = "z") -> float:
    if isinstance(z, numbers.Complex) and not isinstance(z, numbers.Real):
        zc = complex(z)
        if zc.imag != 0:
            raise UnsupportedZeroError(
                f"{name} = {zc}: only real right-half-plane zeros can be partially cancelled; "
                f"complex zeros are not supported"
            )
        z = zc.real
    if isinstance(z, (bool, np.bool_)) or not isinstance(z, numbers.Real):
        raise TypeError(f"{name} must be a positive real number, got {type(z).__name__} {z!r}")
    zf = float(z)
    if not np.isfinite(zf) or zf <= 0:
        raise ValueError(
            f"{name} must be a finite positive real number (a right-half-plane zero), got {z!r}"
        )
    return zf


def _broadcast(z, v) -> tuple[list[float], list[int]]:
    zs = list(np.atleast_1d(np.asarray(z, dtype=object)).tolist()) if not np.isscalar(z) else [z]
    if len(zs) == 0:
        raise ValueError("z: at least one zero is needed")
    zs = [_check_zero(x, "z") for x in zs]
    if isinstance(v, Sequence) or isinstance(v, np.ndarray):
        vs = [check_v(x) for x in list(v)]
        if len(vs) != len(zs):
            raise ValueError(
                f"v: give one degree per zero ({len(zs)} zeros) or a single integer, "
                f"got {len(vs)} degrees"
            )
    else:
        vs = [check_v(v)] * len(zs)
    if math.prod(vs) > MAX_CANCELLER_TERMS:
        raise ValueError(f"v: the degrees {vs} give prod(v) = {math.prod(vs)} products of terms, "
                         f"more than MAX_CANCELLER_TERMS = {MAX_CANCELLER_TERMS}; use lower "
                         f"degrees")
    return zs, vs


def q_factor(z: float, v: int) -> FracPoly:
    """``Q_{z,v}(s) = sum_{k=1..v} (s/z)^((k-1)/v)`` (paper eq. 3) as a pseudo-polynomial."""
    z = _check_zero(z)
    v = check_v(v)
    return FracPoly({Fraction(k, v): z ** (-k / v) for k in range(v)})


def canceller(z, v) -> FracTF:
    """Fractional-order pole-zero canceller ``C1(s) = 1 / prod_i Q_{z_i, v_i}(s)``.

    Parameters
    ----------
    z : float or sequence of float
        Real right-half-plane zeros ``z_i > 0`` of the plant.
    v : int or sequence of int
        Cancellation degree(s) ``v_i >= 1``; one integer for all zeros, or one
        per zero (dissimilar degrees). ``v = 1`` gives ``C1 = 1``.

    Returns
    -------
    FracTF
        ``1 / prod_i sum_{k=1..v_i} (s/z_i)^((k-1)/v_i)`` (paper eq. 4, 8, 13).

    Raises
    ------
    ValueError
        ``z <= 0`` or not finite, ``v < 1`` or not an integer, or a length mismatch.
    UnsupportedZeroError
        A complex ``z``.
    """
    return FracTF(1.0, q_product(z, v))


def q_product(z, v) -> FracPoly:
    """``prod_i Q_{z_i, v_i}(s)``, ``z`` and ``v`` checked and broadcast as in :func:`canceller`."""
    out = FracPoly.constant(1.0)
    for zi, vi in zip(*_broadcast(z, v)):
        out = out * q_factor(zi, vi)
    return out


def integer_coefficients(p: FracPoly, name: str) -> np.ndarray:
    if p.is_zero:
        raise ValueError(f"{name}: the plant is identically zero (G = 0), so it has no zeros")
    return p.descending(name)


def nmp_zeros(G, *, complex_zeros: str = "raise") -> np.ndarray:
    """Real positive (non-minimum-phase) zeros of an integer-order plant.

    Parameters
    ----------
    G : FracTF or control.TransferFunction
        Integer-order plant.
    complex_zeros : {"raise", "ignore"}
        What to do with complex right-half-plane zeros, which partial
        cancellation does not support: raise :class:`UnsupportedZeroError`
        (default) or leave them out of the result.

    Returns
    -------
    numpy.ndarray
        The real zeros with ``z > 0``, in descending order (the paper's order
        for Example 2: 400.0282, 45.0015, 19.9982). A dead time ``exp(-tau s)``
        of ``G`` has no zeros: the result is that of ``G.without_delay()`` (a Pade
        model of the delay would add the right-half-plane zeros of its numerator).

    Notes
    -----
    Roots come from :func:`polynomial_roots` (scaled companion matrix, then
    Newton refinement on the original coefficients). A root counts as real when
    ``|Im z| <= 1e-9 |z|`` (``REAL_TOL``). A cluster of ``m`` roots that is the
    floating-point image of an ``m``-fold real zero (spread below
    ``|z| * MULTIPLE_TOL**(1/m)`` around a real mean) is returned as ``m`` copies of
    its mean, e.g. ``(1 - s)**2`` gives ``[1, 1]``.
    """
    return _real_rhp_roots(frac(G).num, "G.num", "zeros", complex_zeros)


def rhp_poles(G, *, complex_poles: str = "raise") -> np.ndarray:
    """Real unstable (right-half-plane) poles of an integer-order plant, descending.

    The counterpart of :func:`nmp_zeros` for the denominator (same root finder,
    tolerances and merging of multiple roots). Poles on the imaginary axis
    (integrators) are not in the open right half-plane and are not listed.
    ``complex_poles``: ``"raise"`` (:class:`UnsupportedZeroError`, partial
    cancellation supports real poles only) or ``"ignore"``.
    """
    return _real_rhp_roots(frac(G).den, "G.den", "poles", complex_poles)


def _real_rhp_roots(p: FracPoly, name: str, kind: str, complex_roots: str) -> np.ndarray:
    option = f"complex_{kind}"
    if complex_roots not in ("raise", "ignore"):
        raise ValueError(f"{option} must be 'raise' or 'ignore', got {complex_roots!r}")
    coefs = integer_coefficients(p, name)
    roots = _merge_multiple_real(polynomial_roots(coefs), coefs)
    rhp = roots[roots.real > REAL_TOL * np.abs(roots)]
    is_real = np.abs(rhp.imag) <= REAL_TOL * np.abs(rhp)
    cplx = rhp[~is_real]
    if cplx.size and complex_roots == "raise":
        raise UnsupportedZeroError(
            f"G has complex right-half-plane {kind} {np.round(cplx, 6).tolist()}; partial "
            f"cancellation supports real {kind} only (pass {option}='ignore' to skip them)"
        )
    return np.sort(rhp[is_real].real)[::-1]


def _merge_multiple_real(roots: np.ndarray, coefs: np.ndarray) -> np.ndarray:
    """Replace each cluster that is a perturbed m-fold real root by m copies of one value.

    The value is the cluster's mean refined by Newton's method on the (m-1)-th
    derivative of the polynomial, of which it is a simple root.
    """
    out = roots.astype(complex).copy()
    done = np.zeros(out.size, dtype=bool)
    for i in np.argsort(-np.abs(out)):
        if done[i] or out[i] == 0:
            continue
        r = out[i]
        members = np.nonzero(~done & (np.abs(out - r) <= 1e-2 * abs(r)))[0]
        m = members.size
        if m < 2:
            continue
        mean = out[members].mean()
        spread = np.max(np.abs(out[members] - mean))
        if abs(mean.imag) <= REAL_TOL * abs(mean) and spread <= abs(mean) * MULTIPLE_TOL ** (1 / m):
            out[members] = _refine_multiple(coefs, mean.real, m)
            done[members] = True
    return out


def _refine_multiple(coefs: np.ndarray, x: float, m: int, iters: int = 8) -> float:
    d = np.polyder(coefs, m - 1)
    dd = np.polyder(d)
    for _ in range(iters):
        f, fp = np.polyval(d, x), np.polyval(dd, x)
        if fp == 0:
            break
        cand = x - f / fp
        if not abs(np.polyval(d, cand)) < abs(f):
            break
        x = cand
    return float(x)


def _deflate(coefs: np.ndarray, z: float, *, what: str = "zeros", of: str = "a zero",
             finder: str = "nmp_zeros") -> np.ndarray:
    """Coefficients of N~ with N(s) = (1 - s/z) N~(s); checks that z is a root of N."""
    q, r = np.polydiv(coefs, np.array([1.0, -z]))
    scale = np.sum(np.abs(coefs) * abs(z) ** np.arange(len(coefs) - 1, -1, -1))
    resid = abs(r[-1]) / scale if r.size else 0.0
    if resid > DEFLATION_TOL:
        raise ValueError(
            f"{what}: {z} is not {of} of G (relative residual {resid:.2e}); use "
            f"fracapprox.{finder}(G) to find them"
        )
    # Composite deflation (Peters & Wilkinson 1971): synthetic division from the top
    # for the high powers and from the constant term for the low ones, meeting at the
    # dominant term |a_j z^j|. The rounding remainder then lands where it is relatively
    # smallest, so N~ keeps N's exact constant and leading coefficients and
    # (1 - s/z) N~ matches N to rounding at low and high |s| alike (plain polydiv left
    # a 3e-14 relative error at low frequency on Example 2).
    a = np.asarray(coefs, dtype=float)[::-1]
    n = a.size - 1
    j = int(np.argmax(np.abs(a) * abs(z) ** np.arange(n + 1)))
    q = np.zeros(n)
    q[n - 1] = a[n]
    for k in range(n - 1, j, -1):
        q[k - 1] = a[k] + z * q[k]
    if j >= 1:
        q[0] = -a[0] / z
        for k in range(1, j):
            q[k] = (q[k - 1] - a[k]) / z
    return (-z * q)[::-1]


def partial_cancel(G, v, zeros=None, *, v_poles=None, poles=None,
                   complex_zeros: str = "raise") -> tuple[FracTF, FracTF]:
    """Partial cancellation of the real right-half-plane zeros (and poles) of ``G``.

    Parameters
    ----------
    G : FracTF or control.TransferFunction
        Integer-order plant.
    v : int or sequence of int
        Cancellation degree(s), one for all zeros or one per zero (in the
        order of ``zeros``; by default the descending order of
        :func:`nmp_zeros`).
    zeros : sequence of float, optional
        The zeros to cancel; default all real positive zeros of ``G``.
    v_poles : int or sequence of int, optional
        Cancellation degree(s) of real unstable poles (one for all, or one per
        pole; 1 means none). Default: no pole cancellation.
    poles : sequence of float, optional
        The unstable poles to cancel (with ``v_poles``); default all real
        positive poles of ``G`` (:func:`fracapprox.rhp_poles`).
    complex_zeros : {"raise", "ignore"}
        Complex right-half-plane zeros of ``G`` (which partial cancellation does not
        support, see :func:`nmp_zeros`): raise :class:`~fracapprox.UnsupportedZeroError`
        (default) or leave them in ``G~`` and cancel the real ones.

    Returns
    -------
    C1 : FracTF
        ``prod_j Q_{p_j, w_j}(s) / prod_i Q_{z_i, v_i}(s)`` (paper eq. 4; the pole
        factors ``Q_{p, w}`` of :func:`fracapprox.pole_canceller`).
    P : FracTF
        ``C1 G`` in its simplified exact form
        ``prod_i [1 - (s/z_i)^(1/v_i)] G~(s) / prod_j [1 - (s/p_j)^(1/w_j)]``
        (paper eq. 5), with ``G~`` from exact polynomial deflation of the
        numerator (and denominator); a dead time of ``G`` is kept exactly
        (``P.delay == G.delay``). ``P(s) == C1(s) G(s)`` to rounding at
        every ``s``. With ``v = 1`` (and default ``zeros``) the zero factors
        are ``1 - s/z`` themselves: only the poles are cancelled.
    """
    H = frac(G)
    if poles is not None and v_poles is None:
        raise ValueError("poles: give their cancellation degrees too (v_poles=...)")
    zs = nmp_zeros(H, complex_zeros=complex_zeros) if zeros is None else zeros
    if v_poles is not None and len(zs) == 0:
        C1, den = _pole_part(H, v_poles, poles)
        return C1, FracTF(H.num, den, delay=H.delay)
    if zeros is None and len(zs) == 0:
        raise ValueError(
            "G: the plant has no real right-half-plane zeros, so there is nothing to cancel "
            "partially (use G itself, or pass zeros=... explicitly)"
        )
    zs, vs = _broadcast(zs, v)
    C1 = canceller(zs, vs)
    coefs = integer_coefficients(H.num, "G.num")
    for zi in zs:
        coefs = _deflate(coefs, zi)
    num = FracPoly.from_coefficients(coefs, "G~.num")
    for zi, vi in zip(zs, vs):
        num = num * FracPoly({0: 1.0, Fraction(1, vi): -(zi ** (-1.0 / vi))})
    if v_poles is None:
        return C1, FracTF(num, H.den, delay=H.delay)
    Q, den = _pole_part(H, v_poles, poles)
    return C1 * Q, FracTF(num, den, delay=H.delay)


def _pole_part(H: FracTF, v_poles, poles) -> tuple[FracTF, FracPoly]:
    """``Q = prod Q_{p_j,w_j}`` and ``D~ prod [1 - (s/p_j)^(1/w_j)]``; ``D = D~ prod (1 - s/p)``."""
    ps = rhp_poles(H) if poles is None else poles
    if len(np.atleast_1d(ps)) == 0:
        raise ValueError("G: the plant has no real right-half-plane poles, so there is nothing "
                         "to cancel partially (omit v_poles, or pass poles=... explicitly)")
    ps, ws = _broadcast(ps, v_poles)
    coefs = integer_coefficients(H.den, "G.den")
    Q = FracPoly.constant(1.0)
    for pj, wj in zip(ps, ws):
        coefs = _deflate(coefs, pj, what="poles", of="a pole", finder="rhp_poles")
        Q = Q * q_factor(pj, wj)
    den = FracPoly.from_coefficients(coefs, "G~.den")
    for pj, wj in zip(ps, ws):
        den = den * FracPoly({0: 1.0, Fraction(1, wj): -(pj ** (-1.0 / wj))})
    return FracTF(Q, 1.0), den
