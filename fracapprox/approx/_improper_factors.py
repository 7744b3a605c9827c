"""Improper integer-order factors in state space (derivative folding).

With ``H(s) = D + C (sI - A)^-1 B``,

    s H(s) = D s + C B + C A (sI - A)^-1 B,

and more generally ``q(s) H(s)`` for a polynomial ``q`` is a proper part
``(A, B, sum_k q_k C A^k, ...)`` plus a polynomial remainder (the Markov
parameters ``C A^j B`` and ``D``). If ``H`` is strictly proper enough, the
remainder vanishes and the fold is exact (:func:`times_polynomial`). Also here:
the plant's state-space realisation (:func:`plant_ss`, factored into real
sections) and the approximant's (:func:`approximant_ss`). The controller built
from them is in :mod:`fracapprox.realize._controller`; the approximated loop in
:mod:`fracapprox.loopfit._loop_sim`.
"""

from __future__ import annotations

import control
import numpy as np

from ..exact._fractf import frac
from ..exceptions import ImproperSystemError, NotIntegerOrderError
from ._statespace import ss_from_pole_residue

__all__ = ["times_polynomial", "plant_ss", "approximant_ss", "check_finite_ss", "split_c2"]


def _desc(p) -> np.ndarray:
    """Descending coefficients of an integer-order, non-negative-exponent FracPoly."""
    return p.descending()


def num_den(sys) -> tuple[np.ndarray, np.ndarray]:
    H = frac(sys)
    if H.delay:
        from ..exact._delay import no_delay

        no_delay(H, "sys", "a state-space realisation (python-control has no dead time)")
    if not H.is_integer_order:
        raise NotIntegerOrderError(
            "this system has fractional exponents; approximate it first with "
            "fracapprox.approximate(...)"
        )
    low = min(H.num.lowest if not H.num.is_zero else 0, H.den.lowest)
    shift = -low if low < 0 else 0
    return _desc(H.num.shift(shift)), _desc(H.den.shift(shift))


def times_polynomial(sys: control.StateSpace, q) -> tuple[control.StateSpace, np.ndarray]:
    """``q(s) H(s)`` as a proper state-space part plus a polynomial remainder.

    Parameters
    ----------
    sys : control.StateSpace
        SISO ``H(s) = D + C (sI - A)^-1 B``.
    q : array_like
        Polynomial coefficients in descending powers.

    Returns
    -------
    proper : control.StateSpace
        ``(A, B, sum_k q_k C A^k, q_0 D + sum_{k>=1} q_k C A^(k-1) B)``.
    remainder : numpy.ndarray
        Descending coefficients of the polynomial part (degree >= 1 terms only;
        ``[0.]`` when the fold is exact), so that
        ``q H = proper + remainder(s)``.
    """
    q = np.trim_zeros(np.atleast_1d(np.asarray(q, dtype=float)), "f")
    if q.size == 0:
        q = np.array([0.0])
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    deg = q.size - 1
    qa = q[::-1]  # ascending: qa[k] multiplies s^k
    n = A.shape[0]
    CAk = [C]
    for _ in range(deg):
        CAk.append(CAk[-1] @ A if n else CAk[-1])
    Cn = sum(qa[k] * CAk[k] for k in range(deg + 1)) if n else C
    Dn = qa[0] * D
    markov = [(CAk[j] @ B) if n else np.zeros((1, 1)) for j in range(deg + 1)]
    for k in range(1, deg + 1):
        Dn = Dn + qa[k] * markov[k - 1]
    rem = np.zeros(deg + 1)  # ascending, rem[m] multiplies s^m, m >= 1
    for m in range(1, deg + 1):
        val = qa[m] * D[0, 0]
        for k in range(m + 1, deg + 1):
            val += qa[k] * markov[k - 1 - m][0, 0]
        rem[m] = val
    rem_desc = np.trim_zeros(rem[::-1], "f")
    if rem_desc.size == 0:
        rem_desc = np.array([0.0])
    return control.ss(A, B, Cn, Dn), rem_desc


def _sections(roots: np.ndarray) -> list[np.ndarray]:
    """Real monic factors (degree 1 or 2) of prod (s - r) for a conjugate-closed root set."""
    roots = np.asarray(roots, dtype=complex)
    real = np.sort(roots[np.abs(roots.imag) <= 1e-12 * np.maximum(1, np.abs(roots))].real)
    upper = roots[roots.imag > 1e-12 * np.maximum(1, np.abs(roots))]
    out = [np.array([1.0, -2 * r.real, abs(r) ** 2]) for r in upper]
    out += [np.array([1.0, -r]) for r in real]
    return out


def plant_ss(G) -> control.StateSpace:
    """Integer-order proper plant as a cascade of first/second-order state-space sections.

    The numerator and denominator roots (``fracapprox.exact._cancellation.polynomial_roots``:
    scaled companion matrix, then Newton refinement) are grouped into real
    quadratic / linear factors, each section is realised on its own and the
    sections are connected in series. This avoids the companion form of the
    full polynomials, whose coefficients span 1e-4 .. 1e15 for the paper's
    Example 2.

    Raises
    ------
    ImproperSystemError
        If ``G`` is improper (give a proper plant).
    """
    from ..exact._cancellation import polynomial_roots

    num, den = num_den(G)
    num = np.trim_zeros(num, "f")
    den = np.trim_zeros(den, "f")
    if num.size > den.size:
        raise ImproperSystemError("G: the plant must be proper (deg num <= deg den)")
    if num.size == 0 or not np.any(num):
        return control.ss([], [], [], [[0.0]])
    k = num[0] / den[0]
    zs = _sections(polynomial_roots(num)) if num.size > 1 else []
    ps = _sections(polynomial_roots(den)) if den.size > 1 else []
    zq = [z for z in zs if len(z) == 3]
    zl = [z for z in zs if len(z) == 2]
    pq = [q for q in ps if len(q) == 3]
    pl = [q for q in ps if len(q) == 2]
    one = np.array([1.0])
    pairs = []  # (numerator, denominator) of each proper section
    # a complex zero pair needs a quadratic denominator: a complex pole pair, else two real poles
    for z in zq:
        if pq:
            pairs.append((z, pq.pop(0)))
        elif len(pl) >= 2:
            pairs.append((z, np.polymul(pl.pop(0), pl.pop(0))))
        else:  # cannot happen when deg num <= deg den
            raise ImproperSystemError("G: could not pair numerator factors (improper plant)")
    quad = [[q, [zl.pop(0)] if zl else []] for q in pq]  # one real zero per quadratic first
    lin = [(zl.pop(0) if zl else one, q) for q in pl]  # then one per real pole
    for sec in quad:  # the rest: a second real zero per quadratic
        if zl:
            sec[1].append(zl.pop(0))
    if zl:
        raise ImproperSystemError("G: could not pair numerator factors (improper plant)")
    for q, z in quad:
        pairs.append((np.polymul(z[0], z[1]) if len(z) == 2 else (z[0] if z else one), q))
    pairs += lin
    sys = control.ss([], [], [], [[k]])
    for dz, dp in pairs:
        sys = control.series(sys, control.tf2ss(control.tf(dz, dp)))
    # multiple roots are found only to ~eps^(1/m): then the companion form of the (exact)
    # coefficients can be the better realisation; keep whichever reproduces G better
    roots = np.concatenate([polynomial_roots(den) if den.size > 1 else [],
                            polynomial_roots(num) if num.size > 1 else []])
    scale = float(np.max(np.abs(roots))) if roots.size else 1.0
    s = 1j * np.geomspace(1e-3, 1e3, 25) * max(scale, 1e-300)
    ref = np.polyval(num, s) / np.polyval(den, s)

    def err(m):
        h = np.asarray(m(s)).ravel()
        return float(np.max(np.abs(h - ref) / np.maximum(np.abs(ref), 1e-300)))

    e_cascade = err(sys)
    if e_cascade > 1e-10:
        companion = control.tf2ss(control.tf(num, den))
        if err(companion) < e_cascade:
            return companion
    return sys


def check_finite_ss(sys: control.StateSpace, name: str = "sys") -> None:
    """Raise ``ValueError`` naming ``name`` if any of ``A, B, C, D`` is NaN or infinite."""
    for m in ("A", "B", "C", "D"):
        if not np.all(np.isfinite(np.asarray(getattr(sys, m), dtype=float))):
            raise ValueError(f"{name}: the state-space matrix {m} contains NaN or inf; "
                             f"give a model with finite coefficients")


def approximant_ss(approx, form: str = "balanced", *, name: str = "approx") -> control.StateSpace:
    """State space of an ``Approximation`` (pole-residue) or of a python-control model.

    A python-control model must be SISO and continuous-time (``dt = 0``); ``name``
    is the argument named in the error message.
    """
    if isinstance(approx, (control.StateSpace, control.TransferFunction)):
        if approx.ninputs != 1 or approx.noutputs != 1:
            raise ValueError(
                f"{name}: expected a SISO model (one input, one output), got "
                f"{approx.ninputs} inputs and {approx.noutputs} outputs"
            )
        if approx.dt not in (0, None):
            raise ValueError(
                f"{name}: expected a continuous-time model, got a discrete one (dt = "
                f"{approx.dt}); give the continuous approximant and discretise the result "
                f"(fracapprox.discretize)"
            )
        sys = approx if isinstance(approx, control.StateSpace) else control.tf2ss(approx)
        check_finite_ss(sys, name)
        return sys
    if all(hasattr(approx, a) for a in ("poles", "residues", "direct")):
        return ss_from_pole_residue(approx.poles, approx.residues, approx.direct, form=form)
    raise TypeError(
        f"{name}: expected a fracapprox Approximation or a control.StateSpace, "
        f"got {type(approx).__name__}"
    )


def split_c2(C2) -> tuple[np.ndarray, control.StateSpace]:
    """``C2 = N2 / D2`` (integer order) as (N2 coefficients, state space of ``1 / D2``)."""
    num, den = num_den(C2)
    den = np.trim_zeros(den, "f")
    return np.trim_zeros(num, "f"), control.tf2ss(control.tf([1.0], den))
