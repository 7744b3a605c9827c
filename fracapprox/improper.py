"""Improper integer-order factors in state space: the ideal PD times an approximant.

The paper's controller is ``C(s) = C2(s) C1(s)`` with the ideal PD
``C2 = kp + kd s`` ("the low-pass filter of derivative term is neglected",
paper eq. 10) and a biproper approximant ``C1a`` of the canceller. The
product has relative degree -1 and no state-space realisation. Two exact
facts make it usable anyway (no filter, no change of the loop):

* **Derivative folding.** With ``H(s) = D + C (sI - A)^-1 B``,

      s H(s) = D s + C B + C A (sI - A)^-1 B,

  and more generally ``q(s) H(s)`` for a polynomial ``q`` is a proper part
  ``(A, B, sum_k q_k C A^k, ...)`` plus a polynomial remainder (the Markov
  parameters ``C A^j B`` and ``D``). If ``H`` is strictly proper enough, the
  remainder vanishes and the fold is exact (:func:`times_polynomial`).
* **In a loop** with a strictly proper plant, ``C2 C1a G`` is proper: the
  loop closes exactly in python-control. The control signal
  ``U = C2 C1a / (1 + L)`` is improper by one degree: its step response is a
  Dirac impulse at ``t = 0`` (weight reported) plus the step response of the
  proper part, exact for ``t > 0``.

When a proper controller realisation is required on its own
(:func:`realize_controller`) and the remainder is not zero, only that
remainder ``r(s)`` (of degree ``m``) is filtered, as ``r(s) / (tau s + 1)^m``,
with ``tau`` given or by default ``1 / (TAU_FACTOR * wh)`` from the fit band
(the filter pole a decade above the band); the result states it and warns.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import control
import numpy as np

from .exceptions import ImproperSystemError, NotIntegerOrderError
from .fractf import FracTF, frac
from .realize import ss_from_pole_residue

__all__ = [
    "TAU_FACTOR",
    "DerivativeFilterWarning",
    "ControllerRealization",
    "times_polynomial",
    "to_ss",
    "plant_ss",
    "approximant_ss",
    "check_finite_ss",
    "realize_controller",
]

#: Default derivative filter time constant is ``1 / (TAU_FACTOR * wh)``: the filter pole sits a
#: decade above the upper edge of the fit band, where the approximant is not trusted anyway.
TAU_FACTOR = 10.0


class DerivativeFilterWarning(UserWarning):
    """A derivative filter was added to make a controller proper (the loop changed slightly)."""


def _desc(p) -> np.ndarray:
    """Descending coefficients of an integer-order, non-negative-exponent FracPoly."""
    return p.descending()


def _num_den(sys) -> tuple[np.ndarray, np.ndarray]:
    H = frac(sys)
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

    The numerator and denominator roots (``fracapprox.canceller.polynomial_roots``:
    scaled companion matrix, then Newton polishing) are grouped into real
    quadratic / linear factors, each section is realised on its own and the
    sections are connected in series. This avoids the companion form of the
    full polynomials, whose coefficients span 1e-4 .. 1e15 for the paper's
    Example 2.

    Raises
    ------
    ImproperSystemError
        If ``G`` is improper (give a proper plant).
    """
    from .canceller import polynomial_roots

    num, den = _num_den(G)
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


def _filter_remainder(rem: np.ndarray, tau: float) -> control.StateSpace:
    m = rem.size - 1
    den = np.poly1d([tau, 1.0]) ** m
    return control.tf2ss(control.tf(rem, den.coeffs))


def to_ss(sys, tau: float | None = None) -> control.StateSpace:
    """Integer-order model (FracTF or python-control) as a ``StateSpace``.

    Proper models are realised as a cascade (:func:`plant_ss`). An improper
    model has no state space: without ``tau`` this raises; with ``tau`` the
    improper part ``r(s)`` (degree ``m``) is replaced by ``r(s) / (tau s + 1)^m``.

    Raises
    ------
    ImproperSystemError
        Improper model and ``tau`` is None.
    """
    if isinstance(sys, control.StateSpace):
        return sys
    num, den = _num_den(sys)
    num, den = np.trim_zeros(num, "f"), np.trim_zeros(den, "f")
    if num.size <= den.size:
        return plant_ss(FracTF(num, den))
    if tau is None:
        raise ImproperSystemError(
            f"sys is improper (deg num {num.size - 1} > deg den {den.size - 1}) and has no "
            f"state-space realisation; give a derivative filter time constant tau=... or use "
            f"fracapprox.realize_controller(C2, approx) which folds the derivative exactly"
        )
    tau = _check_tau(tau)
    q, r = np.polydiv(num, den)
    proper = plant_ss(FracTF(r if np.any(r) else [0.0], den))
    prop, rem = times_polynomial(control.ss([], [], [], [[1.0]]), q)
    return control.parallel(control.parallel(proper, prop), _filter_remainder(rem, tau))


def _check_tau(tau) -> float:
    try:
        t = float(tau)
    except (TypeError, ValueError):
        raise TypeError(f"tau must be a positive number (seconds), got {tau!r}") from None
    if not np.isfinite(t) or t <= 0:
        raise ValueError(f"tau must be a finite positive time constant in seconds, got {tau!r}")
    return t


@dataclass(frozen=True)
class ControllerRealization:
    """A proper state-space realisation of ``C2 * C1a`` (see :func:`realize_controller`).

    Attributes
    ----------
    sys : control.StateSpace
        The controller, input ``e = r - y``, output ``u``.
    exact : bool
        True when ``sys`` equals ``C2 * C1a`` exactly (derivative folded, no filter);
        False when a filter was added or a fractional ``C2`` was approximated.
    tau : float or None
        Derivative filter time constant used (None when exact).
    remainder : numpy.ndarray
        The improper remainder ``r(s)`` (descending) that was filtered (``[0.]`` if none).
    note : str
        One sentence stating what was done.
    c2_approximation : object or None
        The ``Approximation`` of a fractional ``C2`` (FOPID), if one was made.
    """

    sys: control.StateSpace
    exact: bool
    tau: float | None
    remainder: np.ndarray
    note: str
    c2_approximation: object = None


def _default_tau(approx, A: np.ndarray) -> float:
    band = getattr(approx, "band", None)
    if band is not None:
        return 1.0 / (TAU_FACTOR * float(band[1]))
    fastest = np.max(np.abs(np.linalg.eigvals(A))) if A.size else 1.0
    return 1.0 / (TAU_FACTOR * fastest)


def split_c2(C2) -> tuple[np.ndarray, control.StateSpace]:
    """``C2 = N2 / D2`` (integer order) as (N2 coefficients, state space of ``1 / D2``)."""
    num, den = _num_den(C2)
    den = np.trim_zeros(den, "f")
    return np.trim_zeros(num, "f"), control.tf2ss(control.tf([1.0], den))


def realize_controller(
    C2, approx, tau: float | None = None, *, form: str = "balanced", c2_order: int | None = None
) -> ControllerRealization:
    """Proper state-space realisation of ``C(s) = C2(s) C1a(s)``.

    Parameters
    ----------
    C2 : FracTF or control.TransferFunction
        The controller in series with the canceller: an integer-order PD/PID,
        possibly improper (ideal ``kp + kd s``), or a fractional FOPID
        (``fracapprox.fopid``), which is then approximated with
        ``fracapprox.approximate(C2, method=approx.method, order=c2_order or
        approx.order, band=approx.band)``.
    approx : Approximation or control.StateSpace
        The integer-order approximant ``C1a`` of the canceller.
    tau : float, optional
        Derivative filter time constant, used only if the product is improper
        after folding (``C1a`` biproper). Default ``1 / (10 wh)`` with ``wh``
        the upper edge of ``approx.band`` (or of the fastest pole).
    form : str
        Realisation form of ``C1a`` (see :func:`fracapprox.realize.ss_from_pole_residue`).
    c2_order : int, optional
        Order of the approximation of a fractional ``C2``.

    Returns
    -------
    ControllerRealization
        ``.sys``, ``.exact``, ``.tau``, ``.remainder``, ``.note``.

    Warns
    -----
    DerivativeFilterWarning
        When a filter had to be added (the controller then differs from
        ``C2 C1a`` by ``r(s) tau s (...)/(tau s + 1)^m``, small below ``1/tau``).
    """
    c1 = approximant_ss(approx, form=form)
    H2 = frac(C2)
    c2_approx = None
    if not H2.is_integer_order:
        from .approx import approximate  # issue 4's fitter

        band = getattr(approx, "band", None)
        if band is None:
            raise ValueError(
                "C2 is fractional and approx has no band: pass an Approximation of C1 (with "
                ".band) or approximate C2 yourself and pass its realisation"
            )
        if c2_order is not None and (isinstance(c2_order, bool) or not isinstance(
                c2_order, (int, np.integer)) or c2_order < 1):
            raise ValueError(f"c2_order must be an integer >= 1 (states of the fit of a "
                             f"fractional C2), got {c2_order!r}")
        method = getattr(approx, "method", "optimal")
        order = c2_order if c2_order is not None else getattr(approx, "order", None)
        c2_approx = approximate(H2, method=method, order=order, band=tuple(band))
        c2 = approximant_ss(c2_approx, form=form)
        sys = control.series(c1, c2)
        # not exact: sys is C2a * C1a, C2 itself is replaced by its fit (error in c2_approximation)
        return ControllerRealization(
            sys, False, None, np.array([0.0]),
            f"fractional C2 approximated ({c2_approx.method}, order {c2_approx.order}, band "
            f"{tuple(band)}) and connected in series with C1a; no filter; the controller "
            f"differs from C2*C1a by the fit error of C2 (.c2_approximation.error)",
            c2_approx,
        )
    n2, inv_d2 = split_c2(H2)
    base = control.series(c1, inv_d2)
    proper, rem = times_polynomial(base, n2)
    if not np.any(rem):
        return ControllerRealization(
            proper, True, None, rem,
            "derivative folded into the approximant's realisation: exact, no filter",
        )
    if tau is None:
        tau = _default_tau(approx, c1.A)
        warnings.warn(
            f"C2*C1a is improper (remainder {rem.tolist()} in descending powers of s, from the "
            f"approximant's direct term); filtered as r(s)/(tau s+1)^{rem.size - 1} with the "
            f"default tau = {tau:.3g} s (1/(10 wh)); pass tau=... to choose it",
            DerivativeFilterWarning,
            stacklevel=2,
        )
    else:
        tau = _check_tau(tau)
    sys = control.parallel(proper, _filter_remainder(rem, tau))
    return ControllerRealization(
        sys, False, tau, rem,
        f"derivative folded where proper; improper remainder {rem.tolist()} filtered by "
        f"1/(tau s + 1)^{rem.size - 1} with tau = {tau:.3g} s",
    )
