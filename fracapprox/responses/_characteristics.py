"""Step-response characteristics (undershoot, overshoot, rise and settling time, peak).

:func:`step_info` returns python-control's keys in python-control's units, and only
those (``RiseTime``, ``SettlingTime``, ``SettlingMin``, ``SettlingMax``,
``Overshoot`` and ``Undershoot`` in **percent**, ``Peak``, ``PeakTime``,
``SteadyStateValue``), computed by ``control.step_info`` on the same samples. Given a
system, the samples are the exact step response on a grid fine enough for 0.1 %
accuracy (:mod:`fracapprox.responses._step_grid`). Release 0.1 also returned
lower-case duplicates in other units (``undershoot`` as a fraction where
``Undershoot`` is in percent); they are gone: one set of keys. The
fractions with crossing times interpolated between samples that the design metrics
use (:mod:`fracapprox.tuning`) are :func:`step_fractions`, not part of
:func:`step_info`.

:func:`peak_effort` takes the same inputs as :func:`step_info` (a system, a
:class:`~fracapprox.ClosedLoop`, a response, a pair or the times and values).
"""

from __future__ import annotations

import control
import numpy as np

from ._interpolated import fraction_keys

__all__ = ["step_info", "step_fractions", "peak_effort", "peak_window_start",
           "PEAK_T_MIN_FRACTION"]

#: Default start of the window for the peak control effort, as a fraction of the last time of
#: the grid: with an ideal PD and a canceller, u(t) ~ t**(-1/v) is unbounded at t = 0+, so its
#: peak is taken over t >= PEAK_T_MIN_FRACTION * t[-1]. 1/6000 gives 0.01 s (the fixed window
#: of release 0.1.0) on Example 1's 60 s design horizon, and scales with the time grid.
PEAK_T_MIN_FRACTION = 1.0 / 6000.0


def peak_window_start(t) -> float:
    """Default start ``PEAK_T_MIN_FRACTION * t[-1]`` of the peak-effort window (s).

    Parameters
    ----------
    t : array_like
        Times (s) of the response, increasing; a scalar is taken as the last time.

    Returns
    -------
    float
        ``t[-1] / 6000``: 0.01 s on ``[0, 60]``; ``t_min / k`` for the times ``t / k`` of
        the loop ``L(s/k)``.
    """
    t_end = float(np.asarray(t, dtype=float).reshape(-1)[-1])
    return PEAK_T_MIN_FRACTION * max(t_end, 0.0)


def _channel(resp: control.TimeResponseData, name: str) -> np.ndarray:
    """The 1-D signal ``name`` of a response: its output ``name`` when it has several
    outputs with that label (a closed loop's ``"y"`` or ``"u"``), else its only output."""
    if resp.noutputs > 1 and name in (resp.output_labels or []):
        out = np.asarray(resp.outputs[name])
    else:
        out = np.asarray(resp.outputs)
    if out.ndim != 1:
        out = out.reshape(-1) if out.size == resp.t.size else out
    if out.ndim != 1:
        raise ValueError(
            f"resp: a SISO step response (or one with an output {name!r}) is needed, got "
            f"outputs of shape {np.shape(resp.outputs)}; pass one channel as "
            f"(resp.time, resp.outputs[i, j])"
        )
    return out


def _as_ty(resp, y=None, name: str = "y") -> tuple[np.ndarray, np.ndarray]:
    if y is None and isinstance(resp, control.TimeResponseData):
        t, y = resp.time, _channel(resp, name)
    elif y is None and hasattr(resp, "t") and hasattr(resp, name):
        t, y = resp.t, getattr(resp, name)
    elif y is None:
        try:
            t, y = resp
        except (TypeError, ValueError):
            raise TypeError(
                "resp: expected a system, a time response or a pair (t, y) of 1-D arrays"
            ) from None
    else:
        t = resp
    try:
        t = np.asarray(t, dtype=float)
        y = np.asarray(y, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(
            "resp: t and y must be real numeric 1-D arrays (take y.real of a complex response)"
        ) from None
    if t.ndim != 1 or y.shape != t.shape or t.size < 2:
        raise ValueError(
            f"resp: t and y must be 1-D arrays of the same length >= 2, got shapes "
            f"{t.shape} and {y.shape}"
        )
    if np.any(np.diff(t) <= 0) or not np.all(np.isfinite(t)):
        raise ValueError("resp: t must be finite and strictly increasing")
    return t, y


def _reject_nan(t: np.ndarray, y: np.ndarray, name: str) -> None:
    bad = np.isnan(y)
    if bad.any():
        raise ValueError(
            f"{name}: the response is NaN at {int(bad.sum())} sample(s) (first at t = "
            f"{t[bad][0]:g}); it is not a valid response (recompute it, or drop those samples)"
        )


def step_info(resp, y=None, *, final_value: float | None = None,
              settling: float = 0.02, t_end: float | None = None) -> dict[str, float]:
    """Characteristics of a step response, with python-control's keys and units.

    Parameters
    ----------
    resp : system, response, (t, y) pair, or t
        A system (``FracTF``, SISO continuous-time ``control.TransferFunction``
        or ``StateSpace``, a :class:`~fracapprox.ClosedLoop`, whose ``T`` is
        used): its exact unit step response is computed on a grid fine enough
        for 0.1 % accuracy and the final value is the DC gain ``T(0)``
        (:func:`fracapprox.responses._step_grid.fine_step`). A response
        (:class:`~fracapprox.TimeResponse`, :class:`~fracapprox.ClosedLoopResponse`
        (its output ``y``), a :class:`~fracapprox.LoopResponse` (its ``y``), a SISO
        ``control.TimeResponseData``), a pair ``(t, y)``, or the times with ``y``
        given as second argument.
    y : array_like, optional
        Values when ``resp`` is the time vector.
    final_value : float, optional
        Steady-state value ``y_f``. Default: the DC gain for a system; for a step
        response of fracapprox (``fa.step``, ``closed_loop(...).step``) its exact
        ``final_value = T(0)``; for other responses the last sample (as
        ``control.step_info(y, T)``: pass ``T(0)`` when the window is too short to
        settle). On Example 1's loop at t = 40 s the last sample gave an overshoot of
        5.76 % and a settling time of 25.7 s for the exact 6.90 % and 30.4 s.
    settling : float
        Settling band as a fraction of ``|y_f|`` (default 0.02, the 2% band;
        python-control's ``SettlingTimeThreshold``).
    t_end : float, optional
        Systems only: end of the window (default: from the poles, doubled
        until the response has settled).

    Returns
    -------
    dict
        python-control's keys and units only, equal to ``control.step_info(y,
        timepts=t, final_output=y_f, SettlingTimeThreshold=settling)`` on the same
        samples: ``RiseTime`` (10 % to 90 %, on the samples), ``SettlingTime``,
        ``SettlingMin``, ``SettlingMax``, ``Overshoot`` and ``Undershoot`` (in
        **percent** of ``y_f``), ``Peak``, ``PeakTime``, ``SteadyStateValue``. Where
        python-control raises (``y`` never reaches 90 % of ``y_f``) the same keys with
        ``RiseTime``, ``SettlingMin`` and ``SettlingMax`` NaN.

        Infinite samples (e.g. ``u(0+) = inf``, an exact initial value) are
        ignored; a NaN sample (a failed computation) raises ``ValueError``.

    Examples
    --------
    >>> import numpy as np, control as ct, fracapprox as fa
    >>> G, C = ct.tf([1], [1, 1]), fa.pid(2.0, ki=1.0)
    >>> info = fa.step_info(fa.closed_loop(G, C))
    >>> sorted(info)  # doctest: +NORMALIZE_WHITESPACE
    ['Overshoot', 'Peak', 'PeakTime', 'RiseTime', 'SettlingMax', 'SettlingMin',
     'SettlingTime', 'SteadyStateValue', 'Undershoot']
    >>> r = fa.closed_loop(G, C).step(np.linspace(0, 10, 1001))
    >>> fa.step_info(r)["Undershoot"]  # percent, as control.step_info
    0.0
    """
    if not 0 < settling < 1:
        raise ValueError(f"settling must be a fraction in (0, 1), e.g. 0.02; got {settling!r}")
    from ._step_grid import as_system, fine_step

    system = as_system(resp) if y is None else None
    if system is not None:
        r, gain = fine_step(system, settling=settling, t_end=t_end)
        t, yy = r
        final_value = gain if final_value is None else final_value
    else:
        if t_end is not None:
            raise ValueError("t_end is for a system; a response already has its times")
        t, yy = _as_ty(resp, y)
    _reject_nan(t, yy, "resp")
    ok = np.isfinite(yy)
    t, yy = t[ok], yy[ok]
    if t.size < 2:
        raise ValueError("resp: fewer than two finite samples")
    if final_value is None and system is None and y is None:
        exact = getattr(resp, "final_value", None)  # a fracapprox step response knows T(0)
        if exact is not None and np.isfinite(exact) and exact != 0:
            final_value = float(exact)
    yf = float(yy[-1]) if final_value is None else float(final_value)
    if not np.isfinite(yf) or yf == 0:
        raise ValueError(f"final_value must be finite and non-zero, got {yf!r}")
    try:
        info = control.step_info(yy, timepts=t, final_output=yf, SettlingTimeThreshold=settling)
    except IndexError:  # python-control needs both the 10 % and 90 % levels to be reached
        info = _control_keys_unrisen(t, yy, yf, settling)
    return info


def step_fractions(t, y, *, final_value: float = 1.0, settling: float = 0.02) -> dict:
    """Undershoot, overshoot (fractions) and interpolated crossing times of a step response.

    The metrics of :mod:`fracapprox.tuning` (``Design.metrics``), not a second set of
    :func:`step_info` keys: ``undershoot`` ``max(0, -min(y sign(y_f))) / |y_f|``,
    ``overshoot`` ``max(0, max(y sign(y_f)) - |y_f|) / |y_f|`` (``Undershoot / 100``
    and ``Overshoot / 100`` of :func:`step_info`); ``rise_time`` (10 % to 90 %) and
    ``settling_time`` (NaN if the last sample is outside the band) interpolated
    linearly between samples, where python-control takes sample times; ``peak``,
    ``peak_time``.

    Parameters
    ----------
    t, y : array_like
        Times and values (1-D); infinite samples are ignored, NaN raises.
    final_value : float
        ``y_f``.
    settling : float
        Settling band as a fraction of ``|y_f|``.

    Returns
    -------
    dict

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 10, 1001)
    >>> round(step_fractions(t, 1 - np.exp(-t))["settling_time"], 2)  # log(50) = 3.912
    3.91
    """
    t, yy = _as_ty(t, y)
    _reject_nan(t, yy, "y")
    ok = np.isfinite(yy)
    return fraction_keys(t[ok], yy[ok], float(final_value), settling)


def _control_keys_unrisen(t: np.ndarray, y: np.ndarray, yf: float, settling: float) -> dict:
    """python-control's keys and formulas when ``y`` never reaches 90 % of ``yf``.

    ``control.step_info`` raises ``IndexError`` then; here the rise time and the
    settling extrema (taken after the 90 % crossing) are ``nan``, the other keys
    follow python-control's definitions on the same samples.
    """
    sgn = np.sign(yf)
    outside = np.nonzero(np.abs(y / yf - 1) >= settling)[0]
    settled = 0 if outside.size == 0 else outside[-1] + 1
    dy_os = abs((sgn * y).max()) - abs(yf)
    k_us = int((sgn * y).argmin())
    k_pk = int(np.abs(y).argmax())
    return {
        "RiseTime": float("nan"),
        "SettlingTime": float(t[settled]) if settled < t.size else float("nan"),
        "SettlingMin": float("nan"),
        "SettlingMax": float("nan"),
        "Overshoot": float(abs(100.0 * dy_os / yf)) if dy_os > 0 else 0.0,
        "Undershoot": float(-100.0 * y[k_us] / yf) if sgn * y[k_us] < 0 else 0.0,
        "Peak": float(abs(y[k_pk])),
        "PeakTime": float(t[k_pk]),
        "SteadyStateValue": float(yf),
    }


def peak_effort(resp, u=None, *, t_min: float | None = None,
                t_end: float | None = None) -> tuple[float, float]:
    """Peak control effort ``max |u(t)|`` over ``t >= t_min`` and the time it occurs.

    Parameters
    ----------
    resp : system, response, (t, u) pair, or t
        The same inputs as :func:`step_info`. A :class:`~fracapprox.ClosedLoop`: the
        exact step response of its ``U`` on the grid :func:`step_info` uses for its
        ``T``. Another system (``FracTF``, SISO ``control.TransferFunction`` or
        ``StateSpace``) is taken as the transfer ``r -> u``: its exact step response
        on the grid :func:`step_info` would use for it. A response: the control
        effort of a :class:`~fracapprox.ClosedLoopResponse` or
        :class:`~fracapprox.LoopResponse` (its output ``u``), the only output of a
        SISO ``control.TimeResponseData``, or ``.u`` of an object with ``.t`` and
        ``.u``. A pair ``(t, u)``, or the times with ``u`` as second argument.
    u : array_like, optional
        Values when ``resp`` is the time vector.
    t_min : float, optional
        Start of the window (s). With an ideal PD and the canceller
        ``U(s) ~ s**(1/v)`` at infinity, so ``u(t) ~ t**(-1/v)`` is unbounded at
        ``0+`` and ``max |u|`` over ``t >= 0`` is infinite; over ``t >= t_min`` it
        is finite and compares loops fairly. Default :func:`peak_window_start`:
        ``t[-1] / 6000`` of the response's own time grid (0.01 s on ``[0, 60]``,
        Example 1's design horizon), the same rule for every response, with or
        without a loop: a scale-free time (``t / k`` for the loop ``L(s/k)``), and
        the rule :func:`fracapprox.design` uses on ``[0, horizon]``.

    t_end : float, optional
        Systems only: end of the window (as in :func:`step_info`).

    Returns
    -------
    (peak, time) : tuple of float

    Raises
    ------
    TypeError
        ``resp`` is none of the above.

    Examples
    --------
    >>> import numpy as np, control as ct, fracapprox as fa
    >>> loop = fa.closed_loop(ct.tf([1], [1, 1]), fa.pid(2.0, ki=1.0))
    >>> peak, when = fa.peak_effort(loop)  # as fa.step_info(loop) accepts the loop
    >>> r = loop.step(np.linspace(0, 10, 1001))
    >>> fa.peak_effort(r) == fa.peak_effort(r.t, r.outputs["u"])
    True

    Notes
    -----
    The window is not taken from the loop's gain crossover (the rule of the u window of
    :func:`fracapprox.compare`): a response does not carry its loop, and the crossover
    of a fractional loop costs a frequency scan (seconds on Example 2's loop) that a
    metric evaluated for every candidate of a design cannot pay.
    """
    from ._step_grid import as_system, fine_step

    system = as_system(resp) if u is None else None
    if system is not None:
        from ._loop import ClosedLoop

        r, _ = fine_step(system, t_end=t_end)
        t, uu = (r.t, resp.step(r.t)[2]) if isinstance(resp, ClosedLoop) else r
    else:
        if t_end is not None:
            raise ValueError("t_end is for a system; a response already has its times")
        t, uu = _as_ty(resp, u, name="u")
    _reject_nan(t, uu, "u")
    if t_min is None:
        t_min = peak_window_start(t)
    if not t_min >= 0:
        raise ValueError(f"t_min must be >= 0, got {t_min!r}")
    # a sample within a few ulps below t_min is on the edge (the grid t/k of the loop L(s/k)
    # meets the window start t_min/k only up to rounding)
    sel = (t >= t_min * (1.0 - 8.0 * np.finfo(float).eps)) & np.isfinite(uu)
    if not sel.any():
        raise ValueError(f"t_min: no finite samples at t >= {t_min}")
    k = int(np.argmax(np.abs(uu[sel])))
    return float(abs(uu[sel][k])), float(t[sel][k])
