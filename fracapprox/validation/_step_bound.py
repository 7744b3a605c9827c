"""Certified bound on the closed-loop step error of an approximated canceller.

:func:`step_error_bound` checks the assumptions of the frequency-domain bound of
:mod:`fracapprox.loopfit._loop_weight` and evaluates it:

1. the exact loop ``G, C2 * C1`` is stable (Matignon / argument principle,
   :func:`fracapprox.stability`), else :class:`~fracapprox.UnstableSystemError`;
2. the approximant is stable and the approximated loop is stable (its poles from
   the python-control realisation of :func:`fracapprox.compare`'s loop; with a dead time,
   the delayed loop's own verdict, :func:`fracapprox.closed_loop`); if not,
   no bound exists: ``y = u = inf`` with an :class:`~fracapprox.UnstableFitWarning`;
3. the bound itself: ``sup_{t >= 0} |y_a(t) - y(t)|`` from ``dT(jw) = T S_a eps``
   (adaptive Gauss-Kronrod in ``ln w`` with its error, power-law tails, the split into
   an exact rational part plus an L1-bounded remainder), the DC error ``dT(0)``, and
   a bound on ``sup_{t >= u_t_min} |u_a(t) - u(t)|`` where it is finite.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..exact._fractf import frac
from ..exceptions import UnstableFitWarning, UnstableSystemError
from ..loopfit import LogIntegral, LoopData, LoopErrorBound, loop_error_bound, u_window_start
from ._comparison import approximated_loop

__all__ = ["step_error_bound", "certify"]


def _unstable_bound(u_t_min: float, why: str) -> LoopErrorBound:
    warnings.warn(f"step_error_bound: {why}; no bound exists (y = u = inf)",
                  UnstableFitWarning, stacklevel=3)
    empty = LogIntegral(np.full(3, np.inf), np.zeros(3), np.zeros(3), np.zeros(3), False,
                        np.zeros(0), np.zeros((3, 0)))
    return LoopErrorBound(y=float("inf"), y_parts={}, dc=float("nan"), u=float("inf"),
                          u_t_min=u_t_min, u_impulse=float("nan"), small_gain=float("inf"),
                          integral=empty, settled=False)


def _approximated_loop_stable(G, C2, approx, form: str) -> bool:
    """Stability of the loop ``G, C2 * approx``: python-control's poles of the realised loop,
    or, with a dead time (which a StateSpace cannot hold), the delayed loop's own verdict
    (:func:`fracapprox.closed_loop`, argument principle on ``1 + L0 exp(-tau s)``)."""
    G, C2 = frac(G), frac(C2)
    if G.delay or C2.delay:
        from ..responses._loop import closed_loop

        return bool(closed_loop(G, C2 * frac(approx.tf())).stability.stable)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnstableFitWarning)
        return bool(approximated_loop(G, C2, approx, form=form).is_stable)


def certify(G, C2, C1, approx, *, u_t_min: float | None = None, form: str = "balanced",
            bound: LoopErrorBound | None = None, loop: LoopData | None = None,
            horizon: float | None = None) -> LoopErrorBound:
    """:func:`step_error_bound` reusing an already computed ``bound`` (e.g. ``a.error.bound``)."""
    from ..responses._loop import closed_loop

    cl = closed_loop(G, frac(C2) * frac(C1))
    if not cl.stability.stable:
        raise UnstableSystemError(
            "step_error_bound: the exact loop G, C2 * C1 is unstable, so its step response "
            "(and any error bound) does not exist; change C2 or v")
    if not callable(approx):
        raise TypeError(f"approx must be an Approximation (callable of s), got "
                        f"{type(approx).__name__}")
    if u_t_min is None:  # the loop's own window (fracapprox.loopfit._u_window), as compare's
        loop = loop or LoopData(G, C2, C1)
        u_t_min = u_window_start(loop.wc)
    if hasattr(approx, "is_stable") and not approx.is_stable:
        return _unstable_bound(float(u_t_min), "the approximant has right-half-plane poles")
    if not _approximated_loop_stable(G, C2, approx, form):
        return _unstable_bound(float(u_t_min), "the approximated closed loop is unstable")
    if bound is not None:
        return bound
    return loop_error_bound(loop or LoopData(G, C2, C1), approx, u_t_min=float(u_t_min),
                            horizon=horizon)


def step_error_bound(G, C2, C1, approx, *, u_t_min: float | None = None,
                     form: str = "balanced", horizon: float | None = None) -> LoopErrorBound:
    """Certified upper bound on ``sup_t |y_a(t) - y(t)|`` for a unit step reference.

    Parameters
    ----------
    G, C2 : FracTF or control.TransferFunction
        Plant and controller of the loop ``r -> C2 -> C1 -> G -> y``; either may have a
        dead time ``exp(-tau s)``, kept exact (the bound's integrands take the delayed
        ``T``, ``S_a``; above the band their delay-free envelope, ``.notes`` says from
        where; ``u`` is bounded without the rational split, and not at all, ``.u = inf``,
        with a delay in ``C2``).
    C1 : FracTF
        The exact canceller.
    approx : Approximation
        Its integer-order approximant.
    u_t_min : float, optional
        ``u`` is bounded over ``t >= u_t_min`` (s). Default the loop's own
        ``U_T_MIN_CROSSOVER / wc`` (``wc`` the highest gain crossover of ``C2 C1 G``;
        :mod:`fracapprox.loopfit._u_window`), the default of :func:`fracapprox.compare`:
        0.00998 s on Example 1, and ``u_t_min / k`` for the loop ``L(s/k)``.
    form : str
        Realisation used for the stability check of the approximated loop.
    horizon : float, optional
        Bound the error over ``0 <= t <= horizon`` (s) only (e.g. a simulation window);
        default all ``t >= 0``.

    Returns
    -------
    LoopErrorBound
        ``float(bound)`` (or ``.y``) is the bound on ``sup_{t >= 0} |dy|``; ``.dc`` the
        DC error; ``.u`` the bound on ``sup_{t >= u_t_min} |du|`` (``inf`` where the
        construction does not give one); ``.integrand`` ``(omega, |dT|/pi)`` for plots;
        ``.y_parts`` the pieces (L1 variants, split bound, rational part, remainder).

    Raises
    ------
    UnstableSystemError
        The exact loop is unstable.

    Warns
    -----
    UnstableFitWarning
        The approximant or the approximated loop is unstable (bound ``inf``).

    Notes
    -----
    Method (see :mod:`fracapprox.loopfit._loop_weight` and :mod:`fracapprox.loopfit._step_split`):
    ``dy`` is the inverse Fourier transform of ``dT(jw)/(jw)`` with ``dT = T S_a eps``;
    ``dT = R + D`` with ``R`` a stable rational fit whose step response's supremum is
    certified by sampling with a second-derivative bound, and
    ``|step(D)| <= (1/pi) int |D| d(ln w)`` (Gauss-Kronrod 7-15 in ``ln w``, its
    ``|K15 - G7|`` estimate added, power-law tails times 2). The bound is for all
    ``t >= 0`` (or ``t <= horizon``), so it may exceed the maximum error over a shorter
    simulation window.
    """
    from ..exact._delay import no_delay

    # the canceller is what the rational approximant replaces: it has no dead time
    no_delay(frac(C1), "C1", "step_error_bound (C1 is approximated by a rational model)")
    if horizon is not None:
        horizon = float(horizon)
        if not (np.isfinite(horizon) and horizon > 0):
            raise ValueError(f"horizon must be a positive time in seconds, got {horizon!r}")
    if u_t_min is not None:
        try:
            u_t_min = float(u_t_min)
        except (TypeError, ValueError):
            raise TypeError(f"u_t_min must be a time in seconds, got {u_t_min!r}") from None
        if not (np.isfinite(u_t_min) and u_t_min > 0):
            raise ValueError(
                f"u_t_min must be a positive time in seconds (u is bounded over t >= u_t_min; "
                f"the exact u of a loop with a fractional canceller can be unbounded at 0+), "
                f"got {u_t_min!r}; leave it out for the loop's own window")
    return certify(G, C2, C1, approx, u_t_min=u_t_min, form=form, horizon=horizon)
