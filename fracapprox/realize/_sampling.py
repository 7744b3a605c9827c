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

Every discretisation has its own error, even well below Nyquist: Tustin maps
``s = j w_a`` to ``z = e^{j w dt}`` with ``w_a = (2/dt) tan(w dt / 2)`` (frequency
warping, relative ``(w dt)^2 / 12`` for small ``w dt``) and starts the step at
``H(2/dt)`` instead of ``H(inf)`` (Oppenheim and Schafer, *Discrete-Time Signal
Processing*, 3rd ed., 2010, sec. 7.2.2). The result carries it measured, as the
attribute ``discretization_error`` (:class:`DiscretizationError`: step and frequency
response against the continuous model, window and band stated), and a
:class:`SamplingWarning` says when it exceeds the fit's own error.
"""

from __future__ import annotations

import warnings

import control
import numpy as np

from ..exact._fractf import FracTF
from ._controller import approximant_ss, to_ss
from ._discrete_error import (
    FREQ_POINTS,
    DiscretizationError,
    error_band,
    rel_error,
    ss_freq,
    ss_step,
    step_error,
    step_window,
)

__all__ = ["METHODS", "SamplingWarning", "DiscretizationError", "discretize",
           "discretization_error", "nyquist_frequency"]
#: Order of each method's error in dt (the dt to suggest when it is too large).
ERROR_ORDER = {"tustin": 2, "bilinear": 2, "zoh": 1, "foh": 2, "euler": 1, "backward_diff": 1}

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
        With ``.dt == dt`` and the attribute ``discretization_error``
        (:class:`DiscretizationError`): the step response (max abs and relative
        difference over ``[0, t_end]``) and the frequency response (max relative
        difference over the fit's band, cut at ``pi / dt``) against the continuous
        model, and the fit's own error ``fit_error`` (``Approximation.error.max_rel``)
        when ``sys`` is an ``Approximation``. Like every attribute of a python-control
        system it does not survive arithmetic on the system (``sys_d * 2``).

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
        fastest pole; and if the discretisation's own error (``max_rel``, the larger
        of the relative step and frequency errors) exceeds the fit's error
        ``Approximation.error.max_rel`` (the message suggests a ``dt``).

    References
    ----------
    A. V. Oppenheim and R. W. Schafer, *Discrete-Time Signal Processing*, 3rd ed.,
    Pearson, 2010, sec. 7.2.2 (the bilinear transformation and its frequency warping).
    G. F. Franklin, J. D. Powell and M. L. Workman, *Digital Control of Dynamic
    Systems*, 3rd ed., Addison-Wesley, 1998, ch. 6 (discrete equivalents).

    Examples
    --------
    >>> import fracapprox as fa
    >>> C1 = fa.partial_cancel(fa.plants.example1(), 20)[0]
    >>> a = fa.approximate(C1, order=7)
    >>> import warnings
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore", fa.SamplingWarning)
    ...     sys_d = fa.discretize(a, 1e-3)
    >>> e = sys_d.discretization_error
    >>> print(f"step {e.step_max_abs:.1e} over [0, {e.t_end:g}] s, "
    ...       f"frequency {e.freq_max_rel:.1e}, fit {e.fit_error:.1e}")
    step 1.1e-03 over [0, 19.999] s, frequency 4.5e-02, fit 4.9e-03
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
    sys_d = control.sample_system(css, dt_f, method=m, **kw)
    err = getattr(sys, "error", None)
    fit = float(err.max_rel) if err is not None and np.isfinite(err.max_rel) else None
    e = discretization_error(css, sys_d, method, band=band, fit_error=fit)
    sys_d.discretization_error = e
    if fit is not None and e.max_rel > fit:
        k = ERROR_ORDER[method]
        dt_ok = dt_f * (fit / e.max_rel) ** (1 / k)
        warnings.warn(
            f"dt = {dt_f:.4g} s: the {method} discretisation differs from the continuous "
            f"model by up to {e.freq_max_rel:.2g} (relative, frequency response over "
            f"[{e.band[0]:.3g}, {e.band[1]:.3g}] rad/s, at {e.w_rel:.3g} rad/s) and "
            f"{e.step_max_abs:.2g} in the step response over [0, {e.t_end:g}] s, more than "
            f"the fit's own error {fit:.2g}; use dt <= {dt_ok:.2g} s (or a lower band edge "
            f"wh) for a discretisation within it",
            SamplingWarning,
            stacklevel=2,
        )
    return sys_d


def discretization_error(css, sys_d, method: str, band=None,
                         fit_error: float | None = None) -> DiscretizationError:
    """:class:`DiscretizationError` of ``sys_d`` against the continuous ``css``.

    The continuous step response at the sample times is that of the zero-order-hold
    equivalent (exact for a step input), run with the discrete one over the same
    window; the frequency responses are compared on the band of
    :func:`~fracapprox.realize._discrete_error.error_band`.
    """
    import scipy.signal

    dt = float(sys_d.dt)
    Ad, Bd, Cd, Dd = (np.asarray(x, dtype=float) for x in (sys_d.A, sys_d.B, sys_d.C,
                                                            sys_d.D))
    Az, Bz, Cz, Dz, _ = scipy.signal.cont2discrete(
        (np.asarray(css.A, dtype=float), np.asarray(css.B, dtype=float),
         np.asarray(css.C, dtype=float), np.asarray(css.D, dtype=float)), dt, method="zoh")
    n = step_window(np.linalg.eigvals(Az) if Az.size else np.zeros(0), dt)
    step_abs, step_rel = step_error(ss_step(Ad, Bd, Cd, Dd, n), ss_step(Az, Bz, Cz, Dz, n))
    poles = np.linalg.eigvals(np.asarray(css.A, dtype=float)) if css.nstates else np.zeros(0)
    wb, wh = error_band(band, poles, dt)
    w = np.geomspace(wb, wh, FREQ_POINTS)
    hd = ss_freq(Ad, Bd, Cd, Dd, np.exp(1j * w * dt))
    hc = ss_freq(css.A, css.B, css.C, css.D, 1j * w)
    q, w_q = rel_error(hd, hc, w)
    return DiscretizationError(method, dt, step_max_abs=step_abs, step_rel=step_rel,
                               t_end=(n - 1) * dt, freq_max_rel=q, w_rel=w_q, band=(wb, wh),
                               fit_error=fit_error)
