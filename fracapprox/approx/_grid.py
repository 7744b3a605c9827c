"""Bands, frequency grids and input validation shared by the approximation methods.

Everything a fit receives from a user goes through one of these functions, so
that a bad order, band, grid or target fails early with a message that names
the argument and the fix (never a traceback from deep inside numpy or cvxpy).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .._shared.checks import check_alpha, check_band, check_frequencies, check_order

__all__ = [
    "check_order",
    "check_band",
    "check_alpha",
    "check_frequencies",
    "log_grid",
    "fit_grid",
    "evaluate_target",
    "default_band",
    "DEFAULT_POINTS_PER_DECADE",
    "ERROR_POINTS",
]

#: Fit-grid density: 150 log-spaced points per decade (at least 400 points in all) keeps
#: the maximum error between grid points within a few percent of the on-grid maximum for
#: fits of up to ~25 poles per 6 decades (checked against a 10x denser grid).
DEFAULT_POINTS_PER_DECADE = 150
#: Number of log-spaced points of the band on which ``Approximation.error`` is measured
#: (200 points a decade over a six-decade band, 1e-3 .. 1e3, plus the end point).
ERROR_POINTS = 1201
#: Decades added on each side of the outermost break frequency of a FracTF for the
#: default band (Oustaloup's lesson: error concentrates at the band edges).
DEFAULT_BAND_MARGIN_DECADES = 2.0


def log_grid(band: tuple[float, float], n: int) -> np.ndarray:
    """``n`` log-spaced frequencies from ``wb`` to ``wh`` inclusive."""
    return np.geomspace(band[0], band[1], n)


def fit_grid(band: tuple[float, float], omega=None, min_points: int = 1) -> np.ndarray:
    """The fitting grid: the user's ``omega`` (checked) or a default log grid.

    Parameters
    ----------
    band : (wb, wh)
        Validated band.
    omega : array_like, optional
        User grid: finite, positive, at least ``min_points`` distinct points,
        covering ``[wb, wh]`` (relative tolerance 1e-9). Points outside the band
        are allowed and are fitted too.
    min_points : int
        Least number of points (the number of unknowns of the fit).

    Returns
    -------
    numpy.ndarray
        Sorted distinct frequencies.
    """
    wb, wh = band
    if omega is None:
        decades = np.log10(wh / wb)
        n = max(400, int(np.ceil(DEFAULT_POINTS_PER_DECADE * decades)) + 1, 2 * min_points)
        return log_grid(band, n)
    w = np.unique(check_frequencies(omega))
    if w[0] > wb * (1 + 1e-9) or w[-1] < wh * (1 - 1e-9):
        raise ValueError(
            f"omega: the grid [{w[0]:.4g}, {w[-1]:.4g}] rad/s does not cover the band "
            f"[{wb:.4g}, {wh:.4g}]; extend the grid or narrow the band"
        )
    inside = np.count_nonzero((w >= wb * (1 - 1e-9)) & (w <= wh * (1 + 1e-9)))
    if inside < min_points:
        raise ValueError(
            f"omega: only {inside} grid points in the band, the fit has {min_points} "
            f"unknowns; give a denser grid"
        )
    return w


def evaluate_target(H: Callable, omega: np.ndarray, name: str = "H") -> np.ndarray:
    """``H(j omega)`` as a complex array, checked finite and non-zero.

    ``H`` is a :class:`~fracapprox.FracTF` or any callable taking an array of
    complex ``s`` and returning an array of the same shape.
    """
    if not callable(H):
        raise TypeError(f"{name} must be a FracTF or a callable H(s) of complex s")
    try:
        with np.errstate(all="ignore"):
            h = np.asarray(H(1j * omega), dtype=complex)
    except (TypeError, ValueError) as exc:
        raise TypeError(
            f"{name}: could not evaluate H(1j*omega) on an array ({exc}); H must accept "
            f"an array of complex s"
        ) from exc
    if h.shape != omega.shape:
        h = np.broadcast_to(h, omega.shape).astype(complex) if h.ndim == 0 else h
    if h.shape != omega.shape:
        raise ValueError(
            f"{name}: H(1j*omega) returned shape {h.shape} for {omega.shape} frequencies"
        )
    bad = ~np.isfinite(h) | (h == 0)
    if np.any(bad):
        w_bad = omega[bad][0]
        raise ValueError(
            f"{name} is not finite and non-zero on the band (e.g. H(j*{w_bad:.6g}) = "
            f"{h[bad][0]}); choose a band that avoids its poles and zeros"
        )
    return h


def _breaks(p) -> list[float]:
    """Corner frequencies of ``|p(jw)|``'s asymptote ``max_i |c_i| w^a_i`` (Newton polygon).

    The dominant term changes along the upper convex hull of the points
    ``(a_i, log|c_i|)``; consecutive hull vertices ``i, j`` meet at
    ``w = (|c_i| / |c_j|)^(1 / (a_j - a_i))``.
    """
    pts = sorted((float(a), float(np.log(abs(c)))) for c, a in p.terms() if c != 0)
    hull: list[tuple[float, float]] = []
    for q in pts:
        while len(hull) >= 2:
            (x1, y1), (x2, y2) = hull[-2], hull[-1]
            if (x2 - x1) * (q[1] - y1) - (y2 - y1) * (q[0] - x1) >= 0:
                hull.pop()  # hull[-1] is on or below the chord: not a vertex
            else:
                break
        hull.append(q)
    return [float(np.exp((y1 - y2) / (x2 - x1)))
            for (x1, y1), (x2, y2) in zip(hull[:-1], hull[1:])]


def default_band(H) -> tuple[float, float]:
    """Default approximation band of a FracTF.

    The break frequencies of ``H`` are the corners of the asymptotes
    ``max_i |c_i| w^{a_i}`` of its numerator and denominator (Newton polygon;
    for an integer-order factor they approximate its root moduli, for the
    paper's canceller ``1/Q_{z,v}`` they all equal ``z``). The band spans
    the outermost break frequencies widened by ``DEFAULT_BAND_MARGIN_DECADES``
    (2) decades on each side. A monomial ``c s^a`` has no break frequency; its
    only scale is its unit-gain frequency ``w1 = |c|**(-1/a)``, and the band is
    ``[w1 / 1e3, w1 * 1e3]`` (the peers' ``[1e-3, 1e3]`` for ``s^a``), so the band
    of ``H(s/k)`` is ``k`` times that of ``H(s)``; a constant gets ``[1e-3, 1e3]``.

    Raises
    ------
    TypeError
        ``H`` is not a FracTF (a bare callable has no structure to read: pass ``band``).
    """
    from ..exact._fractf import FracTF

    if not isinstance(H, FracTF):
        raise TypeError(
            "band: a default band can only be derived from a FracTF; for a callable H "
            "pass band=(wb, wh) explicitly"
        )
    br = [b for b in _breaks(H.num) + _breaks(H.den) if np.isfinite(b) and b > 0]
    if not br:
        mono = [(float(c), float(a)) for P in (H.num, H.den) for c, a in P.terms()]
        (cn, an), (cd, ad) = mono[0], mono[-1]
        a = an - ad
        w1 = abs(cn / cd) ** (-1.0 / a) if a != 0 else 1.0
        if not (np.isfinite(w1) and w1 > 0):
            w1 = 1.0
        return (w1 / 1e3, w1 * 1e3)
    f = 10.0**DEFAULT_BAND_MARGIN_DECADES
    return (min(br) / f, max(br) * f)
