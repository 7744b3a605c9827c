"""Oustaloup's recursive filter and its refined (Xue-Chen) variant for ``s^alpha``.

Both are closed-form zero/pole/gain models, stable and minimum-phase for
``0 < |alpha| < 1``; they are the peers' default and the baseline the convex
fits of :mod:`fracapprox.approx._api` are compared with.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from .._shared.checks import check_alpha, check_band, check_order
from ._grid import ERROR_POINTS, log_grid
from ._result import Approximation, approximation_error

__all__ = ["oustaloup", "refined_oustaloup", "oustaloup_zpk", "refined_oustaloup_zpk"]


def oustaloup_zpk(alpha: float, band: tuple[float, float], N: int):
    """Closed-form zeros, poles and gain of Oustaloup's filter, ``|alpha| < 1``.

    ``K prod_{k=-N..N} (s + w'_k) / (s + w_k)`` with ``mu = wh/wb``,
    ``w'_k = wb mu^((k + N + (1 - alpha)/2) / (2N + 1))``,
    ``w_k = wb mu^((k + N + (1 + alpha)/2) / (2N + 1))`` and ``K = wh^alpha``.
    """
    wb, wh = band
    k = np.arange(-N, N + 1)
    mu = wh / wb
    wz = wb * mu ** ((k + N + 0.5 * (1 - alpha)) / (2 * N + 1))
    wp = wb * mu ** ((k + N + 0.5 * (1 + alpha)) / (2 * N + 1))
    return -wz.astype(complex), -wp.astype(complex), wh**alpha


def _power_error(approx: Approximation, alpha: float) -> Approximation:
    """``approx`` with its error against ``s^alpha`` over its band."""
    w = log_grid(approx.band, ERROR_POINTS)
    exact = w**alpha * np.exp(1j * np.pi / 2 * alpha)
    return approx.replace(error=approximation_error(approx(1j * w), exact, w))


def _split(alpha: float) -> tuple[int, float]:
    n = math.trunc(alpha)
    return n, alpha - n


def oustaloup(alpha: float, band: tuple[float, float] = (1e-3, 1e3),
              order: int = 5) -> Approximation:
    """Oustaloup's recursive approximation of ``s^alpha``.

    Parameters
    ----------
    alpha : float
        Any finite real exponent. For ``|alpha| >= 1`` the integer part
        ``n = trunc(alpha)`` is split off exactly (``n`` zeros or ``-n`` poles at
        the origin) and the filter approximates ``s^(alpha - n)``; an integer
        ``alpha`` gives the exact ``s^alpha`` (no filter pairs).
    band : (wb, wh)
        Design band in rad/s (default ``(1e-3, 1e3)``, the peers' default).
    order : int
        ``N >= 1``: the filter has ``2N + 1`` pole/zero pairs (the literature's N;
        ``N = 5`` gives 11 pairs).

    Returns
    -------
    Approximation
        Zero/pole/gain model with its error against ``s^alpha`` on ``band``
        (1201 log-spaced points). Stable and minimum-phase for ``|alpha| < 1``;
        for ``alpha <= -1`` the exact integrators are poles at the origin, so
        ``is_stable`` is False (and an :class:`UnstableFitWarning` is issued).

    Notes
    -----
    ``s^alpha ~ K prod_{k=-N}^{N} (s + w'_k)/(s + w_k)``,
    ``w'_k = wb (wh/wb)^((k + N + (1 - alpha)/2)/(2N + 1))``,
    ``w_k = wb (wh/wb)^((k + N + (1 + alpha)/2)/(2N + 1))``, ``K = wh^alpha``.
    Zeros and poles are symmetric in ``log w`` about ``w_c = sqrt(wb wh)``, so the
    gain is exact there: ``|G(j w_c)| = w_c^alpha`` (the phase only approximately ``alpha 90``).
    The error is largest at the band edges (about half the phase is missing at
    ``wb`` and ``wh``): design one or two decades wider than needed.

    References
    ----------
    A. Oustaloup, F. Levron, B. Mathieu, F. M. Nanot, "Frequency-band complex
    noninteger differentiator: characterization and synthesis", IEEE Trans.
    Circuits Syst. I 47(1):25-39, 2000.
    """
    a = check_alpha(alpha)
    band = check_band(band)
    N = check_order(order)
    n, f = _split(a)
    if f == 0:  # integer alpha: exact s^n (the filter would be 2N+1 cancelling pairs)
        z, p, k = np.zeros(0, dtype=complex), np.zeros(0, dtype=complex), 1.0
    else:
        z, p, k = oustaloup_zpk(f, band, N)
    if n > 0:
        z = np.concatenate([z, np.zeros(n, dtype=complex)])
    elif n < 0:
        p = np.concatenate([p, np.zeros(-n, dtype=complex)])
    info = {"alpha": a, "N": N, "integer_part": n, "reference": "Oustaloup et al. 2000"}
    approx = Approximation.from_zpk(z, p, k, band=band, method="oustaloup", info=info)
    return _power_error(approx, a)


def refined_oustaloup_zpk(alpha: float, band: tuple[float, float], N: int,
                          b: float = 10.0, d: float = 9.0):
    """Closed-form zeros, poles and gain of the refined filter, ``0 < alpha < 1``."""
    wb, wh = band
    z, p, K = oustaloup_zpk(alpha, band, N)
    K = (d * wh / b) ** alpha
    # correction factor (d s^2 + b wh s) / (d (1 - alpha) s^2 + b wh s + d alpha)
    zc = np.array([0.0, -b * wh / d], dtype=complex)
    pc = np.roots([d * (1 - alpha), b * wh, d * alpha]).astype(complex)
    return np.concatenate([z, zc]), np.concatenate([p, pc]), K * d / (d * (1 - alpha))


def refined_oustaloup(alpha: float, band: tuple[float, float] = (1e-3, 1e3), order: int = 5,
                      b: float = 10.0, d: float = 9.0) -> Approximation:
    """Refined Oustaloup filter of Xue, Zhao and Chen for ``s^alpha``, ``0 < alpha < 1``.

    Parameters
    ----------
    alpha : float
        Exponent, ``0 < alpha < 1`` (see Raises for other values).
    band : (wb, wh)
        Design band in rad/s.
    order : int
        ``N >= 1`` (``2N + 3`` poles: ``2N + 1`` Oustaloup pairs and the 2nd-order
        correction).
    b, d : float
        Correction parameters (defaults 10 and 9, as in the reference).

    Returns
    -------
    Approximation
        Zero/pole/gain model with its error against ``s^alpha`` on ``band``.
        Stable; its correction factor has a zero at the origin, so it is not
        strictly minimum-phase (``is_minimum_phase`` is False).

    Raises
    ------
    ValueError
        ``alpha <= 0`` or ``alpha >= 1``. For ``alpha < 0`` the published filter
        (and its MATLAB implementation ``new_fod``) has a right-half-plane pole:
        its correction denominator ``d(1-alpha)s^2 + b wh s + d alpha`` has a
        negative constant term (at ``alpha = -0.5``, ``b = 10``, ``d = 9``,
        ``wh = 1e3``: a pole at ``+4.5e-4``). Its reciprocal ``1/G_{-alpha}`` would
        have a pole at the origin, so we refuse instead of returning an unstable
        filter; use :func:`oustaloup` or :func:`fracapprox.approximate`.

    Notes
    -----
    ``s^alpha ~ (d wh / b)^alpha (d s^2 + b wh s) / (d (1-alpha) s^2 + b wh s + d alpha)
    * prod_{k=-N}^{N} (s + w'_k)/(s + w_k)`` with Oustaloup's ``w'_k, w_k``.

    References
    ----------
    D. Xue, C. Zhao, Y. Q. Chen, "A modified approximation method of fractional
    order system", Proc. IEEE Int. Conf. Mechatronics and Automation, 2006,
    1043-1048; D. Xue, "Fractional-Order Control Systems", De Gruyter 2017, Sec. 4.
    """
    a = check_alpha(alpha)
    band = check_band(band)
    N = check_order(order)
    for name, val in (("b", b), ("d", d)):
        if isinstance(val, (bool, np.bool_)) or not isinstance(val, numbers.Real):
            raise TypeError(f"{name} must be a finite positive real number, got {val!r}")
        if not (np.isfinite(val) and val > 0):
            raise ValueError(f"{name} must be finite and positive, got {val!r}")
    if a < 0:
        raise ValueError(
            f"alpha = {a}: the refined Oustaloup filter has a right-half-plane pole for "
            f"negative alpha (correction denominator with constant term d*alpha < 0); use "
            f"oustaloup(alpha, ...) or approximate(s**alpha, method='optimal') instead")
    if not 0 < a < 1:
        raise ValueError(f"alpha must satisfy 0 < alpha < 1 for refined_oustaloup, got {a}")
    z, p, k = refined_oustaloup_zpk(a, band, N, b, d)
    info = {"alpha": a, "N": N, "b": b, "d": d, "reference": "Xue, Zhao, Chen 2006"}
    approx = Approximation.from_zpk(z, p, k, band=band, method="refined-oustaloup", info=info)
    return _power_error(approx, a)
