"""Default start of the window over which the control effort ``u`` is judged.

With an ideal PD and the canceller, ``U(s) ~ s**(1/v)`` at infinity, so the exact
``u(t) ~ t**(-1/v)`` is unbounded at ``0+``; ``u`` errors, bounds and peaks are
therefore taken over ``t >= u_t_min``. The default is a time of the loop itself,
never an absolute number of seconds:

    u_t_min = U_T_MIN_CROSSOVER / wc,

``wc`` the loop's frequency (:func:`loop_frequency`): the highest gain-crossover
frequency of the open loop ``L = C2 C1 G`` (:func:`highest_crossover`). On Example 1
(``v = 20``, ``C2 = 0.1 + 0.5 s``, ``wc = 0.21735 rad/s``) it is 0.00998 s, just below
the fixed 0.01 s of release 0.1.0 (so the sample at 0.01 s of the usual grids stays in
the window). Where ``|L|`` never crosses 1, ``wc`` is the closed loop's bandwidth, the
first frequency above the peak of ``|T| = |L / (1 + L)|`` where ``|T|`` has fallen to half
that peak (the top of the scan range if it never does). Before, the bounds and the fits
took the frequency of the largest ``|T S|`` instead, which for ``|L| < 1`` sits at the
bottom of the scan range (a u window from 48 s for ``G = (1 - s/8)/((s + 1)(s + 1.5))``,
``C2 = 0.4 + 0.04 s``, v = 2), while :func:`fracapprox.compare` took ``5e-4 t_end``
(0.02 s): one default with two values. The rule is scale-free: the loop ``L(s/k)``
(times ``t/k``) gets ``u_t_min / k``. This module is the one place of the rule:
:mod:`fracapprox.loopfit._loop_weight` (bounds), :mod:`fracapprox.loopfit._loop_fit`,
:func:`fracapprox.compare`, :func:`fracapprox.choose_order` and
:func:`fracapprox.step_error_bound` use it.
"""

from __future__ import annotations

import numpy as np

from ..exact._fractf import frac
from ..responses._bandwidth import bandwidth

__all__ = ["U_T_MIN_CROSSOVER", "U_T_MIN_FRACTION", "highest_crossover", "u_window_start",
           "default_u_t_min", "loop_frequency", "closed_loop_bandwidth"]

#: Start of the u window in units of the loop's time scale ``1 / wc`` (see module docstring).
U_T_MIN_CROSSOVER = 2.17e-3
#: Kept for compatibility: the u window no longer depends on the time grid (the loop's
#: bandwidth stands in for ``wc`` when ``|L|`` never crosses 1).
U_T_MIN_FRACTION = 5e-4


def highest_crossover(L) -> float | None:
    """Highest gain-crossover frequency ``|L(j wc)| = 1`` of ``L`` (``None`` if none).

    Parameters
    ----------
    L : FracTF or control.TransferFunction
        Open loop.

    Returns
    -------
    float or None
        From :func:`fracapprox.margins` (scan on the system's own scales, brentq to
        4 eps), so ``L(s/k)`` gives ``k wc``.
    """
    from ..exact._loop_margins import margins

    crossings = margins(L, modulus_margin=False).crossings  # sm not needed (the costly part)
    gains = [c.omega for c in crossings if c.kind == "gain" and c.omega > 0]
    return max(gains) if gains else None


def closed_loop_bandwidth(L) -> float:
    """Bandwidth of the closed loop ``T = L / (1 + L)`` of the open loop ``L`` (rad/s).

    :func:`fracapprox.responses._bandwidth.bandwidth` (one definition for every layer):
    the first frequency above the peak of ``|T|`` (the DC value counts) where ``|T|`` is
    half the peak, on the loop's own scan range. Scale-free: ``L(s/k)`` gives ``k``
    times it.
    """
    return bandwidth(frac(L), feedback=True)


def loop_frequency(L) -> float:
    """The loop's frequency scale: its highest gain crossover, else its bandwidth.

    Parameters
    ----------
    L : FracTF or control.TransferFunction
        Open loop.

    Returns
    -------
    float
        :func:`highest_crossover` of ``L``, or :func:`closed_loop_bandwidth` when ``|L|``
        never crosses 1 (rad/s).
    """
    wc = highest_crossover(L)
    return float(wc) if wc is not None else closed_loop_bandwidth(L)


def u_window_start(wc: float | None, t_end: float | None = None) -> float:
    """``U_T_MIN_CROSSOVER / wc``, capped at ``t_end``; ``U_T_MIN_FRACTION * t_end`` if ``wc``
    is ``None``.

    Parameters
    ----------
    wc : float or None
        Highest gain crossover of the loop (rad/s), ``None`` when ``|L|`` never crosses 1.
    t_end : float, optional
        Last time of the grid (s); needed when ``wc`` is ``None``.

    Returns
    -------
    float
        Start of the u window (s).

    Raises
    ------
    ValueError
        ``wc`` is ``None`` and no ``t_end`` is given, or ``wc`` is not a positive
        finite frequency.
    """
    if wc is None:
        if t_end is None:
            raise ValueError("t_end: the loop has no gain crossover, so the u window needs the "
                             "time grid's end (or give u_t_min explicitly)")
        return U_T_MIN_FRACTION * float(t_end)
    wc = float(wc)
    if not (np.isfinite(wc) and wc > 0):
        raise ValueError(f"wc must be a positive finite frequency (rad/s), got {wc!r}")
    start = U_T_MIN_CROSSOVER / wc
    return start if t_end is None else min(start, float(t_end))


def default_u_t_min(G, C2, C1, t=None) -> float:
    """Default start of the u window of the loop ``C2 C1 G`` (module docstring).

    Parameters
    ----------
    G, C2, C1 : FracTF or control.TransferFunction
        Plant, controller and canceller.
    t : array_like, optional
        Time grid (s); its last value caps the window.

    Returns
    -------
    float
        ``U_T_MIN_CROSSOVER / wc`` (at most ``t[-1]``), ``wc`` from :func:`loop_frequency`
        (the bandwidth of the closed loop when ``|L|`` never crosses 1).
    """
    wc = loop_frequency(frac(C2) * frac(C1) * frac(G))
    t_end = None if t is None else float(np.asarray(t, dtype=float).reshape(-1)[-1])
    return u_window_start(wc, t_end)
