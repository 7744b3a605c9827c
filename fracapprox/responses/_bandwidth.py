"""The bandwidth of a closed loop: one definition for every layer.

``bandwidth(H)`` is the first frequency above the peak of ``|H(jw)|`` (the DC value
``|H(0)|`` counts as a candidate peak) where ``|H|`` has fallen to half that peak: for a
well-damped loop the usual half-gain (-6 dB) bandwidth, for a resonant one the frequency
past the resonance where the response has really rolled off. Scanned at
:data:`POINTS_PER_DECADE` points per decade over the scan range of
:func:`fracapprox.margins` (the system's own corner frequencies and asymptotic crossings,
widened two decades each side); an interior maximum is located between its grid
neighbours by Brent's bounded search (:data:`PEAK_XATOL` in ``log w``); the half-peak
crossing is then bisected in ``log w`` (:data:`BISECTIONS` steps); the top of the range if
``|H|`` never falls that far. Scale-free: ``H(s/k)`` gives ``k`` times
the bandwidth of ``H``.

Used for the length of an exact step's window (:func:`fracapprox.responses._step_grid`,
when the loop's poles give no decay rate) and for the loop's frequency where ``|L|``
never crosses 1 (:func:`fracapprox.loopfit.loop_frequency`).

References
----------
R. P. Brent, Algorithms for Minimization without Derivatives, Prentice-Hall, 1973, ch. 5.
K. J. Astrom, R. M. Murray, Feedback Systems, 2nd ed., Princeton University Press, 2021
(the bandwidth of a closed loop).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.optimize import minimize_scalar

from ..exact._fractf import FracTF
from ..exact._loop_margins import frequency_range

__all__ = ["bandwidth", "half_peak_frequency", "POINTS_PER_DECADE", "BISECTIONS"]

#: Scan density (points per decade) and bisection steps in ``log w``.
POINTS_PER_DECADE, BISECTIONS = 20, 60
#: Tolerance in ``log w`` of the peak's location (Brent's bounded search between the grid
#: neighbours of the sampled maximum): the peak's value is then exact to about
#: ``PEAK_XATOL^2`` relative, far below the scan's own spacing (0.115 in ``log w``).
PEAK_XATOL = 1e-7


def half_peak_frequency(magnitude: Callable[[np.ndarray], np.ndarray], dc: float,
                        scan: tuple[float, float]) -> float:
    """First frequency above the peak of ``magnitude`` where it is half the peak.

    Parameters
    ----------
    magnitude : callable
        ``|H(j w)|`` on an array of frequencies (rad/s); non-finite values count as 0.
    dc : float
        ``|H(0)|`` (a candidate for the peak); NaN if unknown.
    scan : (lo, hi)
        Scan range in rad/s.

    Returns
    -------
    float
        The frequency in rad/s, or ``hi`` if ``|H|`` never falls to half its peak.
    """
    lo, hi = scan
    w = np.geomspace(lo, hi, max(2, int(np.ceil(POINTS_PER_DECADE * np.log10(hi / lo))) + 1))
    m = np.asarray(magnitude(w), dtype=float)
    m = np.where(np.isfinite(m), m, 0.0)
    k = int(np.argmax(m))
    peak = float(m[k])
    if 0 < k < w.size - 1:  # an interior maximum: locate it between its grid neighbours
        res = minimize_scalar(
            lambda x: -float(np.asarray(magnitude(np.array([np.exp(x)])), dtype=float)[0]),
            bounds=(np.log(w[k - 1]), np.log(w[k + 1])), method="bounded",
            options={"xatol": PEAK_XATOL})
        if np.isfinite(res.fun) and -res.fun > peak:
            peak = float(-res.fun)
    if np.isfinite(dc) and dc >= peak:  # the peak is the DC value: scan from the bottom
        k, half = 0, 0.5 * dc
    else:
        half = 0.5 * peak
    below = np.nonzero(m[k:] <= half)[0]
    if below.size == 0 or half == 0:
        return float(hi)
    j = k + int(below[0])
    if j == 0:
        return float(w[0])
    a, b = np.log(w[j - 1]), np.log(w[j])
    for _ in range(BISECTIONS):
        c = 0.5 * (a + b)
        if np.asarray(magnitude(np.array([np.exp(c)])), dtype=float)[0] <= half:
            b = c
        else:
            a = c
    return float(np.exp(b))


def bandwidth(H: FracTF, *, feedback: bool = False) -> float:
    """Bandwidth of ``H`` (rad/s): :func:`half_peak_frequency` on the system's own scan range.

    Parameters
    ----------
    H : FracTF
        The closed loop ``T``, or the open loop ``L`` with ``feedback=True`` (then
        ``|T| = |L / (1 + L)|`` is evaluated pointwise, without forming ``T``).
    feedback : bool
        Whether ``H`` is the open loop.

    Returns
    -------
    float

    Examples
    --------
    >>> import fracapprox as fa
    >>> from fracapprox.responses._bandwidth import bandwidth
    >>> round(bandwidth(fa.frac(1 / (fa.s + 1))), 4)   # |1/(jw + 1)| = 1/2 at w = sqrt(3)
    1.7321
    """
    lo, hi = frequency_range(H)

    def mag(w):
        with np.errstate(all="ignore"):
            v = np.asarray(H(1j * np.asarray(w, dtype=float)), dtype=complex)
            return np.abs(v / (1.0 + v)) if feedback else np.abs(v)

    with np.errstate(all="ignore"):
        h0 = complex(np.asarray(H(np.array([0j])), dtype=complex).reshape(-1)[0])
    if feedback:  # an integrator in L gives |T(0)| = 1
        dc = 1.0 if not np.isfinite(h0) else abs(h0 / (1.0 + h0))
    else:
        dc = abs(h0) if np.isfinite(h0) else float("nan")
    return half_peak_frequency(mag, dc, (lo / 100.0, hi * 100.0))
