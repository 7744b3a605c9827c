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

from ..approx._improper_factors import (
    approximant_ss,
    num_den,
    plant_ss,
    split_c2,
    times_polynomial,
)
from ..exact._delay import no_delay
from ..exact._fractf import FracTF, frac
from ..exceptions import ImproperSystemError

__all__ = [
    "TAU_FACTOR",
    "DerivativeFilterWarning",
    "ControllerRealization",
    "to_ss",
    "realize_controller",
    "split_c2",
]

TAU_FACTOR = 10.0


class DerivativeFilterWarning(UserWarning):
    """A derivative filter was added to make a controller proper (the loop changed slightly)."""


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
    num, den = num_den(sys)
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
        Realisation form of ``C1a`` (see :func:`fracapprox.ss_from_pole_residue`).
    c2_order : int, optional
        Order of the approximation of a fractional ``C2``.

    Returns
    -------
    ControllerRealization
        ``.sys``, ``.exact``, ``.tau``, ``.remainder``, ``.note``.

    Warns
    -----
    DerivativeFilterWarning
        Only when a filter had to be added and its ``tau`` had to be guessed
        (``approx`` without a fit band, e.g. a bare ``StateSpace``): pass
        ``tau``. The documented default, ``tau = 1 / (10 wh)`` a decade above
        the fit band of an ``Approximation`` (the paper's ideal PD with a
        biproper fit: the usual case), does not warn; it is recorded in
        ``.exact`` (False), ``.tau`` and ``.note`` (the controller differs from
        ``C2 C1a`` by ``r(s) tau s (...)/(tau s + 1)^m``, small below ``1/tau``).
    """
    c1 = approximant_ss(approx, form=form)
    H2 = frac(C2)
    no_delay(H2, "C2", "realize_controller")
    c2_approx = None
    if not H2.is_integer_order:
        from ..approx import approximate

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
        if getattr(approx, "band", None) is None:  # a guess from the poles: the user must check
            warnings.warn(
                f"C2*C1a is improper (remainder {rem.tolist()} in descending powers of s); "
                f"approx has no fit band, so the derivative filter tau = {tau:.3g} s was guessed "
                f"from its fastest pole; pass tau=... (e.g. 1/(10 wh) for a fit up to wh)",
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
