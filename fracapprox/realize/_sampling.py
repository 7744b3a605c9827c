"""Discretisation of integer-order approximants (python-control ``sample_system``).

``discretize(sys, dt, method="tustin", prewarp=None)`` maps a continuous
``StateSpace`` (or an ``Approximation``, realised in balanced form first) to
discrete time with sampling period ``dt``:

* ``"tustin"`` / ``"bilinear"``: ``s = (2/dt) (z - 1)/(z + 1)``, optionally with
  frequency prewarping at ``prewarp`` rad/s (exact match of the response there);
* ``"zoh"``, ``"foh"``: exact for piecewise constant / linear inputs
  (matrix exponential, scipy ``cont2discrete``);
* ``"euler"``, ``"backward_diff"``: forward / backward differences.

The approximant is only meaningful up to its band edge ``wh``; a sampling
period whose Nyquist frequency ``pi / dt`` lies below ``wh`` (or below the
fastest pole) folds that part of the response: :class:`SamplingWarning`.
"""

from __future__ import annotations

import warnings

import control
import numpy as np

from ..exact._fractf import FracTF
from ._controller import approximant_ss, to_ss

__all__ = ["METHODS", "SamplingWarning", "discretize", "nyquist_frequency"]

#: Discretisation methods accepted (python-control / scipy names).
METHODS = ("tustin", "bilinear", "zoh", "foh", "euler", "backward_diff")


class SamplingWarning(UserWarning):
    """The sampling period is too large for the frequency band of the model."""


def nyquist_frequency(dt: float) -> float:
    """``pi / dt`` in rad/s."""
    return float(np.pi / dt)


def discretize(sys, dt: float, method: str = "tustin",
               prewarp: float | None = None) -> control.StateSpace:
    """Discrete-time version of a continuous approximant.

    Parameters
    ----------
    sys : control.StateSpace, control.TransferFunction, FracTF or Approximation
        Continuous-time SISO model (an ``Approximation`` is realised with
        ``.ss("balanced")`` first; a transfer function must be proper and of
        integer order, and is realised as a cascade of first/second-order
        sections, :func:`fracapprox.to_ss`).
    dt : float
        Sampling period in seconds, ``> 0``.
    method : {"tustin", "bilinear", "zoh", "foh", "euler", "backward_diff"}
        Discretisation method (python-control ``sample_system``).
    prewarp : float, optional
        Prewarping frequency in rad/s for ``"tustin"`` / ``"bilinear"``; must be
        below the Nyquist frequency ``pi / dt``.

    Returns
    -------
    control.StateSpace
        With ``.dt == dt``.

    Raises
    ------
    ValueError
        ``dt <= 0`` or not finite, unknown ``method``, ``prewarp`` with another
        method or at or above the Nyquist frequency, a discrete-time input.

    Warns
    -----
    SamplingWarning
        If the Nyquist frequency ``pi / dt`` is below the upper band edge ``wh``
        of an ``Approximation`` or, for a plain model, below the modulus of its
        fastest pole.
    """
    try:
        if isinstance(dt, (bool, str)):
            raise TypeError
        dt_f = float(dt)
    except (TypeError, ValueError):
        raise TypeError(f"dt must be a positive number of seconds, got {dt!r}") from None
    if not np.isfinite(dt_f) or dt_f <= 0:
        raise ValueError(f"dt must be a finite sampling period > 0 (seconds), got {dt!r}")
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    band = getattr(sys, "band", None)
    if isinstance(sys, (FracTF, control.TransferFunction)):
        css = to_ss(sys)  # integer-order, proper; otherwise a clear error (tau hint, approximate)
    else:
        try:
            css = approximant_ss(sys, name="sys")
        except TypeError:
            raise TypeError(
                f"sys: expected an Approximation, a control.StateSpace/TransferFunction or an "
                f"integer-order FracTF, got {type(sys).__name__}"
            ) from None
    if css.dt not in (0, None):
        raise ValueError(f"sys is already discrete (dt = {css.dt}); give a continuous model")
    wn = nyquist_frequency(dt_f)
    if prewarp is not None:
        if method not in ("tustin", "bilinear"):
            raise ValueError(f"prewarp applies to 'tustin'/'bilinear' only, not {method!r}")
        try:
            pw = float(prewarp)
        except (TypeError, ValueError):
            raise TypeError(f"prewarp must be a frequency in rad/s, got {prewarp!r}") from None
        if not (np.isfinite(pw) and 0 < pw < wn):
            raise ValueError(
                f"prewarp must be in (0, Nyquist frequency {wn:.4g} rad/s), got {prewarp!r}"
            )
    poles = np.linalg.eigvals(css.A) if css.nstates else np.zeros(0)
    if band is not None:
        w_need, what = float(band[1]), f"the upper band edge wh = {float(band[1]):.4g} rad/s"
    elif poles.size:
        w_need = float(np.max(np.abs(poles)))
        what = f"the fastest pole |p| = {w_need:.4g} rad/s"
    else:
        w_need, what = 0.0, ""
    if w_need > wn:
        warnings.warn(
            f"dt = {dt_f:.4g} s: the Nyquist frequency pi/dt = {wn:.4g} rad/s is below {what}; "
            f"the discrete model cannot reproduce the response there (use dt < "
            f"{np.pi / w_need:.3g} s)",
            SamplingWarning,
            stacklevel=2,
        )
    kw = {}
    if prewarp is not None:
        kw["prewarp_frequency"] = float(prewarp)
    m = "bilinear" if method == "tustin" else method
    return control.sample_system(css, dt_f, method=m, **kw)
