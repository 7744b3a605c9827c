"""Default time window of a design: a multiple of the starting loop's own settling time.

The metrics of :func:`fracapprox.design` live on ``[0, horizon]`` and every time of their
grid is a fraction of it (:mod:`fracapprox.tuning._objectives`). The paper fixes 60 s for
Example 1 and 10 s for Example 2: 2.0 and 2.8 times the 2 % settling times of its designs
(30.4 s and 3.62 s). For any other plant the window is derived from the starting loop:

1. ``sigma`` = the largest real part of the loop's characteristic roots (principal sheet;
   with a dead time the rightmost roots of ``D0 + N0 exp(-tau s)``,
   :func:`fracapprox.exact._delay_roots.delay_stability`); ``T_est = tau + ln(50)/|sigma|``
   is when the slowest mode, with unit weight and after the dead time ``tau`` (``y = 0``
   before it), enters the 2 % band.
2. The exact step ``y`` of the start is computed on the coarse screening grid of
   ``W = 4 T_est 2**k`` (``k = 0, 1, 2, 3``) until it settles (2 % band around its exact
   final value) within the first half of ``W`` (so that it has stayed in the band for a
   whole second half: a later exit would be an oscillation the window would otherwise cut).
3. ``horizon = HORIZON_PER_SETTLING x T_s``, ``T_s`` that settling time: 3, at least the
   paper's two ratios, so the paper's starts would get windows at least as long as the
   paper's, relative to their settling.

A loop with a dead time settles no earlier than ``tau``, so its window is at least
``3 tau``; every step scales with the loop (``G(k s)``, ``tau -> k tau`` gives ``k``
times the horizon).

Reference: F. Merrikh-Bayat and F. Bayat, partial cancellation of NMP zeros, Section III
(the horizons of Examples 1 and 2).
"""

from __future__ import annotations

import math

import numpy as np

from ..exact._fractf import FracTF
from ..exceptions import ImproperSystemError, UnstableSystemError
from ..responses._characteristics import step_fractions
from ..responses._dc import dc_gain
from ..responses._loop import closed_loop
from ..responses._timeresp import step
from ._objectives import time_grid

__all__ = ["HORIZON_PER_SETTLING", "SETTLING_BAND", "default_horizon"]

#: Horizon per settling time of the start (the paper: 60 s / 30.4 s = 2.0, 10 s / 3.62 s = 2.8).
HORIZON_PER_SETTLING = 3.0
#: The settling band of the metrics (2 %).
SETTLING_BAND = 0.02
#: Trial windows: ``WINDOW_FACTOR T_est`` doubled up to ``WINDOW_DOUBLINGS`` times.
WINDOW_FACTOR = 4.0
WINDOW_DOUBLINGS = 3
#: Intervals and early samples of the trial grid (those of the coarse screening grid).
_COARSE = (240, 40)


def default_horizon(G, C) -> float:
    """The design window for the loop of plant ``G`` and controller ``C`` (module docstring).

    Parameters
    ----------
    G, C : FracTF
        Plant (with or without a dead time) and the starting controller ``C2 C1``.

    Returns
    -------
    float
        ``HORIZON_PER_SETTLING`` times the start's 2 % settling time (s).

    Raises
    ------
    ValueError
        The start is unstable, of neutral type with ``|L0(inf)| >= 1``, improper, has no
        characteristic root to scale by, or does not settle within ``32 T_est``: give
        ``horizon=`` (naming it).

    Examples
    --------
    >>> import fracapprox as fa
    >>> s = fa.s
    >>> h = default_horizon(fa.delay(1.0) / (s + 1), fa.pid(0.5, 0.5))
    >>> h > 3.0   # at least three dead times
    True
    """
    fix = "give horizon= (the time window of the metrics, s) or a stabilising start"
    try:
        cl = closed_loop(G, C)
        dl = cl.delay_loop
        if dl is not None and dl.kind == "neutral" and abs(dl.c) >= 1:
            raise UnstableSystemError("neutral loop with |L0(inf)| >= 1")
        stable = cl.stability.stable
    except (ImproperSystemError, UnstableSystemError) as exc:
        raise ValueError(f"horizon: the starting loop has no settling time to scale the "
                         f"window by ({exc}); {fix}") from None
    if not stable:
        raise ValueError(f"horizon: the starting loop is unstable, so it has no settling time "
                         f"to scale the window by; {fix}")
    poles = np.asarray(cl.stability.poles, dtype=complex)
    sigma = float(np.max(poles.real)) if poles.size else math.nan
    if not (math.isfinite(sigma) and sigma < 0):
        raise ValueError(f"horizon: the starting loop has no characteristic root to scale the "
                         f"window by; {fix}")
    tau = cl.delay
    T = cl.T if dl is None else FracTF(dl.L0.num, dl.L0.den + dl.L0.num)
    yf = float(dc_gain(T))
    if not (math.isfinite(yf) and yf != 0):
        raise ValueError(f"horizon: the starting loop's step has the final value {yf!r}, so no "
                         f"settling band; {fix}")
    T_est = tau + math.log(1 / SETTLING_BAND) / -sigma
    X = cl.gang_of_four()[3]  # y only: T (a LoopTransfer with a dead time)
    for k in range(WINDOW_DOUBLINGS + 1):
        W = WINDOW_FACTOR * T_est * 2**k
        t, _ = time_grid(W, *_COARSE, integer_order=cl.is_integer_order)
        y = step(X, t).outputs
        ts = step_fractions(t, y, final_value=yf, settling=SETTLING_BAND)["settling_time"]
        if math.isfinite(ts) and ts <= W / 2:
            return HORIZON_PER_SETTLING * float(ts)
    raise ValueError(f"horizon: the starting loop has not settled (2 % band) within "
                     f"{W:.6g} s ({WINDOW_FACTOR * 2**WINDOW_DOUBLINGS:g} x tau + ln(50)/|sigma|); "
                     f"{fix}")
