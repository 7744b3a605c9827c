"""Exact time responses of fractional-order systems.

:func:`step`, :func:`impulse` and :func:`response` return a
:class:`TimeResponse` (``.t``, ``.outputs``, ``.error_estimate``, ``.method``; unpacks
as ``t, y``; ``.y``/``.u`` are python-control's raw arrays, see
:mod:`fracapprox.responses._response_data`).

Routing
-------
* Integer-order systems (every exponent an integer, or a
  ``control.TransferFunction``) go to python-control's exact simulation
  (``control.step_response`` / ``control.impulse_response``: zero-order-hold
  discretisation by the matrix exponential, exact for these inputs; at
  non-uniform times the same formulas on python-control's realisation, all
  times at once), never through a numerical inverse Laplace transform.
* Fractional systems (``method="auto"`` or ``"contour"``): poles on the
  principal sheet from :func:`fracapprox.stability` (Matignon polynomial in
  ``w = s**q``, Newton-refined), residues ``N(p) / D'(p)`` analytically for
  simple poles (Laurent coefficients by circle quadrature for clusters and
  multiple poles), pole subtraction and the Weideman-Trefethen parabola
  (:mod:`fracapprox.responses._contours`), one contour per block of times [t0, 4 t0]
  (31 evaluations of ``F`` per block, 17 for a lone time),
  vectorised over ``t``.
* ``method="dehoog"`` (as in the paper's invlap.m) and ``method="talbot"``
  invert ``F`` directly; they fail silently on lightly damped loops (see
  :mod:`fracapprox.responses._contours`) and are offered only to reproduce other tools.

Times must be a 1-D array of finite, non-negative, strictly increasing
values (unsorted input is rejected, not sorted). At ``t = 0`` the value is the
initial value ``lim_{s -> inf} s F(s)`` computed exactly from the leading
terms (``inf`` when ``F`` decays slower than ``1/s``, e.g. the control effort
of an ideal PD with a canceller).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from .._shared.checks import check_times
from ..exact._delay import LoopTransfer
from ..exact._fractf import FracTF, frac
from ..exceptions import ImproperSystemError, UnstableSystemError
from . import _contours as contours
from . import _pole_subtraction as pole_subtraction
from ._common_den import invert_over_den
from ._dc import dc_gain
from ._integer_order import simulate
from ._poles import principal_poles
from ._response_data import TimeResponse

__all__ = ["TimeResponse", "step", "impulse", "response", "METHODS", "nodes_for", "shifted"]

#: Accepted values of ``method``.
METHODS = ("auto", "contour", "python-control", "dehoog", "talbot")


def _check_method(method: str) -> None:
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")


def _initial_value(F: FracTF) -> float:
    """``lim_{s -> inf} s F(s)`` for a strictly proper ``F`` (exact, from leading terms)."""
    rel = F.relative_degree
    if rel > 1:
        return 0.0
    ratio = F.num.leading_coefficient / F.den.leading_coefficient
    return float(ratio) if rel == 1 else float(np.copysign(np.inf, ratio))


def _check_proper(F: FracTF, what: str) -> None:
    if F.num.is_zero:
        return
    rel = F.relative_degree
    if rel <= 0:
        raise ImproperSystemError(
            f"{what}: the transform to invert has relative degree {rel} <= 0 (it does not "
            f"vanish as s -> inf), so the response contains impulses; add a filter (e.g. "
            f"a derivative filter tau in pid(..., tau=...)) to make it strictly proper"
        )


def _raise_unstable(poles: np.ndarray, what: str, allow: bool, strict: bool) -> None:
    if allow or poles.size == 0:
        return
    bad = poles[poles.real >= 0] if strict else poles[poles.real > 0]
    if bad.size:
        raise UnstableSystemError(
            f"{what} is unstable: poles {np.round(bad, 6).tolist()} have Re s >= 0; its time "
            f"response grows or does not settle. Check fracapprox.stability(...) first, or pass "
            f"allow_unstable=True to compute the growing response anyway",
            poles=bad,
        )


def invert_fractf(
    F: FracTF,
    t: np.ndarray,
    *,
    method: str = "contour",
    poles: np.ndarray | None = None,
    cut: bool | None = None,
    nodes: int = contours.PARABOLA_NODES,
) -> TimeResponse:
    """Inverse Laplace transform of a strictly proper ``FracTF`` ``F`` at times ``t``.

    Internal workhorse of :func:`step`, :func:`impulse`, :func:`response` and
    :mod:`fracapprox.responses._loop`: ``method`` is ``"contour"``, ``"dehoog"`` or
    ``"talbot"`` (no routing, no stability check). ``poles`` are the zeros of
    ``F.den`` (computed when not given); ``nodes`` the parabola's node count
    (``"contour"``; more for strong singularities at the origin, see
    :func:`nodes_for`).
    """
    y = np.empty(t.shape)
    err = np.zeros(t.shape)
    if F.num.is_zero:  # e.g. 0 * T: the response is 0 (no relative degree to take)
        return TimeResponse(t=t, y=np.zeros(t.shape), error_estimate=err, method=method)
    zero = t == 0
    if np.any(zero):
        y[zero] = _initial_value(F)
    pos = ~zero
    if not np.any(pos):
        return TimeResponse(t=t, y=y, error_estimate=err, method=method)
    tp = t[pos]
    if method == "contour":
        if poles is None:
            poles, has_cut = principal_poles(F.den)
            cut = has_cut if cut is None else cut
        if cut is None:
            cut = not F.is_integer_order
        # N and D evaluated once per node, the condition numbers from the same values
        inv = invert_over_den([F.num], F.den, tp, poles, cut, nodes)[0]
    elif method == "dehoog":
        inv = contours.dehoog(F, tp)
    elif method == "talbot":
        inv = contours.talbot(F, tp)
    else:  # pragma: no cover - guarded by callers
        raise ValueError(f"method: {method!r} is not a numerical inversion method")
    y[pos] = inv.y
    err[pos] = inv.error_estimate
    return TimeResponse(t=t, y=y, error_estimate=err, method=method)


def shifted(compute: Callable, t: np.ndarray, tau: float) -> TimeResponse:
    """The response ``x(t - tau)`` (0 before ``tau``) of a delayed system from that of its
    rational part, ``compute(times) -> TimeResponse`` (exact: the delay is a time shift).
    With no time past ``tau`` the rational part is still checked (``compute`` at ``t = 0``).
    """
    live = t >= tau
    y = np.zeros(t.shape)
    err = np.zeros(t.shape)
    r = compute(t[live] - tau if np.any(live) else np.zeros(1))
    if np.any(live):
        y[live], err[live] = r.outputs, r.error_estimate
    return TimeResponse(t=t, y=y, error_estimate=err, method=r.method)


def _clear_negative(T: FracTF) -> FracTF:
    """``T`` with negative exponents cleared by ``s**k`` (``s**-1 / (s + 1)`` has a pole at 0)."""
    if T.num.is_zero:
        return T
    k = max(0, -T.num.lowest, -T.den.lowest)
    return FracTF(T.num.shift(k), T.den.shift(k), delay=T.delay) if k > 0 else T


#: Parabola nodes for a transform that has a pole of order ``k`` at the origin:
#: ``max(PARABOLA_NODES, 12 + 4 ceil(k))``. The parabola's discretisation constant grows
#: with that order: measured against mpmath (40 digits), 16 nodes leave 3e-12 relative on
#: ``1/(s^2 (s^0.5 + 1))`` and 3.5e-11 on ``1/s^3``, 1.3-3.6x *above* the model estimate
#: of :func:`fracapprox.responses._contours.invert_contour`; with this rule every case
#: ``s^-k``, k = 1..5 (and 2.5), is at 1e-15 and below its estimate. The step of a system
#: with a double pole at the origin, e.g. ``1/(s^2 (s + 1))``, had with 16 nodes an error
#: 700x its estimate (4.8e-9 against mpmath); with this rule the estimate is 6-20x above it at
#: every time scale (tests/test_origin_poles.py, against mpmath).
def nodes_for(F: FracTF) -> int:
    """Parabola nodes for inverting ``F`` (the rule above; :func:`step`, :func:`impulse`,
    :func:`response` and :func:`fracapprox.forced_response` use it).

    Parameters
    ----------
    F : FracTF
        The transform to invert.

    Returns
    -------
    int
        ``PARABOLA_NODES`` (16), or ``12 + 4 ceil(k)`` for a pole of order ``k > 1`` at the
        origin (``k = F.den.lowest - F.num.lowest``): 1/s^3 (step of 1/s^2) gets 28.
    """
    n0 = contours.PARABOLA_NODES
    if F.num.is_zero:  # the zero transform: nothing to invert
        return n0
    k = float(F.den.lowest - F.num.lowest)
    return max(n0, 12 + 4 * math.ceil(k)) if k > 0 else n0



def _route(F: FracTF, t: np.ndarray, method: str, kind: str, sys_for_control, what: str,
           pole_source: FracTF, strict: bool, allow_unstable: bool) -> TimeResponse:
    _check_method(method)
    _check_proper(F, what)
    integer = F.is_integer_order
    if method == "python-control" and not integer:
        raise ValueError(
            f"method='python-control' needs an integer-order {what}; this one has fractional "
            f"exponents (use method='auto')"
        )
    poles, has_cut = principal_poles(pole_source.den)
    _raise_unstable(poles, what, allow_unstable, strict)
    if integer and method in ("auto", "python-control"):
        sys = sys_for_control()
        y, err = simulate(sys, t, kind)
        return TimeResponse(t=t, y=y, error_estimate=err, method="python-control")
    m = "contour" if method == "auto" else method
    # the nonzero poles of F are those of pole_source (F = T/s, T or F itself)
    return invert_fractf(F, t, method=m, poles=poles if m == "contour" else None, cut=has_cut,
                         nodes=nodes_for(F))


def step(T, t, *, method: str = "auto", allow_unstable: bool = False) -> TimeResponse:
    """Exact unit step response of a (fractional) system.

    Parameters
    ----------
    T : FracTF or control.TransferFunction
        Stable, proper system (typically a closed loop). A dead time
        ``exp(-tau s)`` shifts the response of the rational part by ``tau`` (exactly);
        a loop closed around a dead time is :func:`fracapprox.closed_loop` (``.step``).
    t : array_like
        Times (1-D, finite, ``>= 0``, strictly increasing).
    method : {"auto", "contour", "python-control", "dehoog", "talbot"}
        ``"auto"``: python-control for integer-order ``T``, else ``"contour"``
        (pole subtraction + parabola, module docstring). ``"contour"`` forces
        the numerical method even for integer orders (used to test it).
    allow_unstable : bool
        Compute the (growing) response of an unstable ``T`` instead of raising.

    Returns
    -------
    TimeResponse
        With ``.final_value = T(0)``, exact.

    Raises
    ------
    UnstableSystemError
        ``T`` has a pole with ``Re s >= 0`` (including ``s = 0``).
    ImproperSystemError
        ``T`` is improper (its step response would contain impulses).
    """
    if isinstance(T, LoopTransfer):  # a transfer of a delayed loop (gang_of_four)
        from ._delay_loop import transfer_response

        r = transfer_response(T, check_times(t), 1, allow_unstable, T.name)
        r.final_value = dc_gain(FracTF(T.A.num * T.loop.L0.den,
                                       T.A.den * (T.loop.L0.den + T.loop.L0.num)))
        return r
    T = _clear_negative(frac(T))
    t = check_times(t)
    if T.delay:  # exp(-tau s) T0: the response of T0, tau later (exact)
        r = shifted(lambda tt: step(T.without_delay(), tt, method=method,
                                    allow_unstable=allow_unstable), t, T.delay)
        r.final_value = dc_gain(T.without_delay())
        return r
    F = FracTF(T.num, T.den.shift(1))
    r = _route(F, t, method, "step", T.to_control if T.is_integer_order else None,
               "T", T, True, allow_unstable)
    # exact final value: the lowest-order terms of T (step_info's y_f)
    return r._as("step", final_value=dc_gain(T))


def impulse(T, t, *, method: str = "auto", allow_unstable: bool = False) -> TimeResponse:
    """Exact impulse response of a strictly proper (fractional) system.

    Same parameters, routing and errors as :func:`step`; ``T`` itself must be
    strictly proper (a biproper ``T`` has an impulse in its impulse response:
    :class:`ImproperSystemError`). At ``t = 0`` the value is
    ``lim s T(s)`` (``inf`` when the relative degree is below 1).
    """
    if isinstance(T, LoopTransfer):
        from ._delay_loop import transfer_response

        return transfer_response(T, check_times(t), 0, allow_unstable, T.name)
    T = _clear_negative(frac(T))
    t = check_times(t)
    if T.delay:
        return shifted(lambda tt: impulse(T.without_delay(), tt, method=method,
                                          allow_unstable=allow_unstable), t, T.delay)
    return _route(T, t, method, "impulse", T.to_control if T.is_integer_order else None,
                  "T", T, True, allow_unstable)._as("impulse")


def response(
    F,
    t,
    *,
    method: str = "auto",
    poles=None,
    residues=None,
    initial_value: float | None = None,
    allow_unstable: bool = False,
) -> TimeResponse:
    """Inverse Laplace transform ``f(t)`` of ``F(s)`` (already multiplied by the input transform).

    Parameters
    ----------
    F : FracTF, control.TransferFunction or callable
        The transform. A ``FracTF`` must be strictly proper; its poles are found
        by :func:`fracapprox.stability` (poles at the origin and on the
        imaginary axis, from the input, are allowed; ``Re p > 0`` raises
        unless ``allow_unstable``). A callable must be vectorised, satisfy
        ``F(conj s) = conj F(s)``, be analytic off ``(-inf, 0]`` except at
        ``poles``, and decay as ``s -> inf``.
    t : array_like
        Times (1-D, finite, ``>= 0``, strictly increasing).
    method : {"auto", "contour", "python-control", "dehoog", "talbot"}
        As in :func:`step`.
    poles, residues : array_like, optional
        Callable ``F`` only: its poles off the origin (both members of
        conjugate pairs) and optionally their residues (otherwise computed by
        circle quadrature, see :func:`fracapprox.pole_subtraction.principal_parts`).
        **All** of them: a pole that is not passed is not detected, and one
        outside the contour is silently dropped with a small error estimate
        (``1/(s((s+0.1)**2+100))`` without its poles: 0.0100 instead of 0.0042
        at ``t = 5``). Pass a ``FracTF`` instead to have the poles found.
    initial_value : float, optional
        Callable ``F`` only: ``f(0+)``, required when ``t`` contains 0.
    allow_unstable : bool
        Allow poles with ``Re p > 0``.

    Returns
    -------
    TimeResponse
    """
    t = check_times(t)
    if isinstance(F, FracTF) or not callable(F):
        if poles is not None or residues is not None or initial_value is not None:
            raise ValueError(
                "poles/residues/initial_value are for a callable F only; a FracTF's are exact"
            )
        H = _clear_negative(frac(F))
        if H.delay:
            return shifted(lambda tt: response(H.without_delay(), tt, method=method,
                                               allow_unstable=allow_unstable), t, H.delay)
        return _route(H, t, method, "impulse", H.to_control if H.is_integer_order else None,
                      "F", H, False, allow_unstable)
    return _response_callable(F, t, method, poles, residues, initial_value, allow_unstable)


def _response_callable(F: Callable, t, method, poles, residues, initial_value,
                       allow_unstable) -> TimeResponse:
    _check_method(method)
    if method == "python-control":
        raise ValueError("method='python-control' needs a FracTF or control system, not a callable")
    m = "contour" if method == "auto" else method
    y = np.empty(t.shape)
    err = np.zeros(t.shape)
    zero = t == 0
    if np.any(zero):
        if initial_value is None:
            raise ValueError(
                "initial_value: t contains 0; pass initial_value=f(0+) for a callable F "
                "(or start t above 0)"
            )
        y[zero] = float(initial_value)
    pos = ~zero
    if np.any(pos):
        p = np.zeros(0, dtype=complex) if poles is None else np.atleast_1d(
            np.asarray(poles, dtype=complex))
        _raise_unstable(p, "F", allow_unstable, False)
        if m == "contour":
            parts = pole_subtraction.principal_parts(F, p, residues)
            inv = pole_subtraction.invert_subtracted(F, t[pos], parts)
        elif m == "dehoog":
            inv = contours.dehoog(F, t[pos])
        else:
            inv = contours.talbot(F, t[pos])
        y[pos] = inv.y
        err[pos] = inv.error_estimate
    return TimeResponse(t=t, y=y, error_estimate=err, method=m)
