"""Exact stability of fractional-order systems (Matignon's theorem).

A system ``T = N/D`` is (BIBO) stable when its characteristic
pseudo-polynomial ``D(s)`` has no zero with ``Re s >= 0`` on the principal
Riemann sheet ``|arg s| < pi``.

Method ``"matignon"`` (commensurate exponents, the default)
    Exponents are exact fractions. With ``N = lcm`` of their denominators and
    ``q = 1/N``, ``w = s**q`` maps the principal sheet one-to-one onto the
    sector ``|arg w| < q pi`` and ``D(s) = P(w)``, an ordinary polynomial of
    degree ``deg(D)/q``. Matignon (1996): the system is stable iff every root
    of ``P`` satisfies ``|arg w| > q pi / 2``. Roots come from a scaled
    companion matrix (:func:`fracapprox.exact._roots.polynomial_roots`); those with
    ``|arg w| < q pi`` are mapped to ``s = w**(1/q)`` and refined by Newton's
    method on the original ``D(s)`` to near machine precision. The stability
    margin is ``min |arg w| / (q pi / 2)`` over all roots (> 1 means stable).

Method ``"argument-principle"`` (used when ``deg(D)/q > max_degree``)
    The zeros of ``D`` on the principal sheet lie in an annulus
    ``r0 < |s| < R`` computed from the coefficients. Their number is the winding
    number of ``D`` along the boundary of the slit annulus (outer circle, both
    lips of the cut, inner circle), sampled adaptively; they are located by
    Newton's method from the local minima of ``|D|`` on a log-polar grid, refined
    until the count is matched. The margin is then
    ``min |arg s| / (pi / 2)`` over the principal-sheet poles.

References
----------
D. Matignon, "Stability results for fractional differential equations with
applications to control processing", Computational Engineering in Systems
Applications, IMACS/IEEE-SMC, 1996, pp. 963-968.
"""

from __future__ import annotations

import math
import numbers
from contextlib import contextmanager
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ._cancellation import polynomial_roots
from ._fracpoly import FracPoly
from ._fractf import FracTF, frac
from ._roots import (
    _newton_refine_roots,
    aberth_from,
    newton_refine,
    principal_zeros_argument_principle,
)

__all__ = ["Stability", "stability", "is_stable", "poles"]

#: Largest degree in w = s**q for which the Matignon polynomial is used; above it the
#: argument principle is used (companion matrices of degree > 400 lose accuracy and time).
MAX_DEGREE = 400
#: A pole with ``|Re p| <= AXIS_TOL |p|`` lies on the imaginary axis to rounding (a
#: marginally stable system, reported unstable): refined simple poles are accurate to
#: ~1e-15 relative (a double pole on the axis splits by up to ~eps**0.5, but
#: symmetrically, so one of the pair stays on or right of the axis: (s^2 + 1)^2 gives
#: Re p = +2.6e-12); only damping ratios below 1e-10 are affected (conservatively).
AXIS_TOL = 1e-10
#: Largest degree in ``s`` (largest exponent of the characteristic pseudo-polynomial) the
#: test accepts: the argument principle's winding number is right up to about 450 (checked
#: against numpy's roots for ``s^n + s + 1``, n = 100 .. 450) and lost every zero near 500
#: (``s^500 + s + 1`` was reported stable, with no pole).
MAX_S_DEGREE = 400


@dataclass(frozen=True)
class Stability:
    """Result of :func:`stability`.

    Attributes
    ----------
    stable : bool
        True when every pole on the principal sheet has ``Re s < 0``, by more than
        rounding: ``Re p < -AXIS_TOL |p|`` (poles on the imaginary axis, e.g. of
        ``1/(s^2 + 1)``, are marginal and reported unstable). The verdict is about
        the poles only: an improper ``T`` (``not T.is_proper``, e.g. an ideal
        differentiator) is not BIBO stable even when this is True.
    poles : numpy.ndarray
        Zeros of the characteristic pseudo-polynomial on the principal sheet
        (``|arg s| < pi``), refined by Newton's method; sorted by decreasing
        real part. A zero at ``s = 0`` (a factor ``s**m`` of the denominator) is
        listed as ``0``.
    q : Fraction
        The commensurate order ``1/N`` used (``w = s**q``).
    margin : float
        Matignon margin ``min |arg w| / (q pi / 2)`` over all roots ``w``
        (argument principle: over the principal poles, ``inf`` if none); stable
        iff ``> 1``; 0 for a pole at the origin.
    method : str
        ``"matignon"`` or ``"argument-principle"``.
    degree : int
        Degree of the polynomial in ``w`` (``0`` for the argument principle).
    residual : float
        Largest ``|D(p)| / sum_k |c_k| |p|^(a_k)`` over the refined poles.
    """

    stable: bool
    poles: np.ndarray
    q: Fraction
    margin: float
    method: str
    degree: int
    residual: float

    def __bool__(self) -> bool:
        return self.stable

    @property
    def unstable_poles(self) -> np.ndarray:
        """Poles with ``Re s >= 0`` (to rounding: ``Re p >= -AXIS_TOL |p|``)."""
        return self.poles[self.poles.real >= -AXIS_TOL * np.abs(self.poles)]


def _relative_residual(D: FracPoly, p: np.ndarray) -> np.ndarray:
    if p.size == 0:
        return np.zeros(0)
    absp = np.abs(p)
    scale = np.zeros(p.shape)
    with np.errstate(over="ignore", invalid="ignore"):
        for c, e in D.terms():
            scale = scale + abs(c) * absp ** float(e)
        return np.abs(D(p)) / np.where(scale == 0, 1.0, scale)


def _split_origin(D: FracPoly, N: FracPoly) -> tuple[FracPoly, bool]:
    """``D = s**m D0`` with ``D0(0) != 0``; returns ``(D0, pole at s = 0)``.

    Negative exponents of ``N`` and ``D`` are first cleared by a common factor
    ``s**k``, ``k = max(0, -lowest(N), -lowest(D))``: ``T = s**(-1/2)`` (numerator
    exponent -1/2, denominator 1) is ``1 / s**(1/2)`` and has a pole at the origin.
    """
    m = D.lowest
    k = max(Fraction(0), -m, -N.lowest if not N.is_zero else Fraction(0))
    return D.shift(-m), m + k > 0


def stability(T, *, max_degree: int = MAX_DEGREE, method: str = "auto") -> Stability:
    """Exact stability test and principal-sheet poles of a fractional system.

    Parameters
    ----------
    T : FracTF, control.TransferFunction or ClosedLoop
        The system (typically a closed loop from :func:`fracapprox.feedback`);
        its denominator, as built, is the characteristic pseudo-polynomial. A
        ``FracTF`` with a dead time has the poles of its rational part. A
        :class:`fracapprox.ClosedLoop` (``fa.closed_loop(G, C)``, the way to close a
        loop with a dead time) returns its ``.stability``: for a delayed loop a
        :class:`~fracapprox.exact._delay_roots.DelayStability` (argument principle on
        the principal sheet and the rightmost roots of ``D0 + N0 exp(-tau s)``, see
        :mod:`fracapprox.exact._delay_roots`).
    max_degree : int
        Largest degree in ``w = s**q`` handled by the Matignon polynomial
        (default ``MAX_DEGREE`` = 400); larger ones use the argument principle.
    method : {"auto", "matignon", "argument-principle"}
        Force a method (``"matignon"`` ignores ``max_degree``).

    Returns
    -------
    Stability
        ``.stable``, ``.poles``, ``.q``, ``.margin``, ``.method``, ``.degree``,
        ``.residual``.
    """
    if method not in ("auto", "matignon", "argument-principle"):
        raise ValueError(
            f"method must be 'auto', 'matignon' or 'argument-principle', got {method!r}"
        )
    if isinstance(max_degree, bool) or not isinstance(max_degree, numbers.Integral) \
            or max_degree < 1:
        raise ValueError(f"max_degree must be a positive integer, got {max_degree!r}")
    if not isinstance(T, FracTF) and hasattr(T, "delay_loop") and hasattr(T, "stability"):
        return T.stability  # a ClosedLoop: its own (delayed or delay-free) test
    from ._delay import LoopTransfer

    if isinstance(T, LoopTransfer):  # one transfer of a delayed loop: the loop's roots
        from ._delay_roots import delay_stability

        return delay_stability(T.loop, stability(FracTF(1.0, T.loop.L0.den)).poles)
    H = frac(T).without_delay()  # a dead time adds no pole: exp(-tau s) is entire
    D0, origin = _split_origin(H.den, H.num)
    if float(D0.degree) > MAX_S_DEGREE:
        raise ValueError(
            f"stability: the characteristic pseudo-polynomial has degree {D0.degree} in s; "
            f"the exact test is validated up to degree {MAX_S_DEGREE} (MAX_S_DEGREE: the "
            f"argument principle loses zeros beyond about 450); reduce the model's order"
        )
    N = math.lcm(*(e.denominator for e in D0.exponents))
    q = Fraction(1, N)
    degree = int(D0.degree * N)
    max_degree = int(max_degree)
    use_ap = method == "argument-principle" or (method == "auto" and degree > max_degree)
    if degree == 0:
        poles, margin, used, deg_used = np.zeros(0, dtype=complex), math.inf, "matignon", 0
    elif not use_ap:
        poles, margin = _matignon(D0, N, degree)
        used, deg_used = "matignon", degree
    else:
        poles = principal_zeros_argument_principle(D0)
        margin = float(np.min(np.abs(np.angle(poles))) / (math.pi / 2)) if poles.size else math.inf
        used, deg_used = "argument-principle", 0
    resid = float(np.max(_relative_residual(D0, poles))) if poles.size else 0.0
    if origin:
        poles = np.concatenate([poles, [0.0 + 0.0j]])
        margin = 0.0
    order = np.lexsort((-poles.imag, -poles.real))
    poles = poles[order]
    stable = (not origin) and bool(np.all(poles.real < -AXIS_TOL * np.abs(poles)))
    return Stability(
        stable=stable, poles=poles, q=q, margin=margin, method=used, degree=deg_used,
        residual=resid,
    )


def _matignon(D0: FracPoly, N: int, degree: int) -> tuple[np.ndarray, float]:
    coefs = np.zeros(degree + 1)
    for c, e in D0.terms():
        coefs[degree - int(e * N)] = c
    q = 1.0 / N
    # Newton-refine only the roots near the sector |arg w| <= q pi (within twice its angle):
    # the others (about 1 - 2/N of them) are not poles and refining cannot move one by q pi
    near = lambda r: np.abs(np.angle(r)) <= 2 * q * math.pi  # noqa: E731
    w = None
    if _WARM is not None and (N, degree) in _WARM:
        w = aberth_from(coefs, _WARM[(N, degree)])
        if w is not None:
            sel = near(w)
            w[sel] = _newton_refine_roots(coefs, w[sel])
    if w is None:
        w = polynomial_roots(coefs, refine=near)
    if _WARM is not None:
        _WARM[(N, degree)] = w
    argw = np.abs(np.angle(w))
    margin = float(np.min(argw) / (q * math.pi / 2))
    # Roots on the sector's edge (|arg w| = q pi) are zeros on the negative real axis, limits
    # from either lip of the cut; for integer orders (q = 1) they are ordinary real poles.
    principal = w[argw <= q * math.pi * (1 + 1e-12)]
    s0 = np.exp(N * np.log(principal))
    poles = newton_refine(D0, s0)
    return poles, margin


#: Roots of the last Matignon polynomial per (N, degree) inside :func:`warm_roots`, else None.
_WARM: dict | None = None


@contextmanager
def warm_roots():
    """Inside it, each Matignon polynomial's roots start the Aberth iteration of the next of
    the same degree (:func:`fracapprox.exact._roots.aberth_from`: accepted only when all the
    roots are certified, else the companion matrix as outside). :func:`fracapprox.design`
    uses it: its candidates differ by small steps of the gains, the roots barely move, and
    the companion eigenvalues were a third of a candidate's cost."""
    global _WARM
    outer = _WARM
    _WARM = {} if outer is None else outer
    try:
        yield
    finally:
        _WARM = outer


def is_stable(T, **kwargs) -> bool:
    """``stability(T, **kwargs).stable``."""
    return stability(T, **kwargs).stable


def poles(T, **kwargs) -> np.ndarray:
    """Principal-sheet poles of ``T`` (``stability(T, **kwargs).poles``)."""
    return stability(T, **kwargs).poles

