"""The exact step response of a system on a grid fine enough for its step characteristics.

Used by :func:`fracapprox.step_info` when it is given a system rather than
samples. python-control's ``step_info`` of a system uses the default grid of
``step_response``, which is coarse: for ``1/(s^2 + 0.6 s + 1)`` it reports a
rise time of 1.163 s, against 1.321 s on a 600,001-point grid. Here:

1. **Window.** From the poles (:func:`fracapprox.stability` for fractional
   systems): ``t_end = 8 / sigma`` with ``sigma`` the slowest decay rate
   ``min(-Re p)``; without poles on the principal sheet (the response then
   decays algebraically, through the branch cut) ``t_end = 20 / w_b`` with
   ``w_b`` the frequency where ``|T(jw)|`` falls to half the DC gain. The
   window is doubled (up to ``MAX_DOUBLINGS`` times) until the response,
   sampled at ``COARSE_POINTS`` points, stays in the settling band over the
   last 10 % of the window.
2. **Grid.** Uniform step ``dt = GRID_FRACTION * rise time`` (10 % to 90 %,
   interpolated on the coarse grid) over ``[0, 1.25 * settling time]`` (at
   least the coarse window's peak), at most ``MAX_POINTS`` points. Sample
   times of ``RiseTime``, ``SettlingTime`` and ``PeakTime`` are then within
   ``dt`` of the true crossing, i.e. within 0.05 % of the rise time; values
   are those of the exact response (error estimate in the response).
"""

from __future__ import annotations

import control
import numpy as np

from ..exact._fractf import FracTF, frac
from ._bandwidth import bandwidth
from ._dc import dc_gain
from ._interpolated import fraction_keys
from ._poles import principal_poles
from ._timeresp import _clear_negative, step

__all__ = ["as_system", "fine_step", "dc_gain", "settling_time", "GRID_FRACTION",
           "MAX_POINTS"]

#: Grid step as a fraction of the rise time (0.05 % quantisation of each crossing time).
GRID_FRACTION = 5e-4
#: Cap on the number of samples (memory: 8 bytes x a few arrays of this length).
MAX_POINTS = 400_001
#: Samples of the coarse pass that finds the window.
COARSE_POINTS = 2001
#: Doublings of the window before giving up ("does not settle").
MAX_DOUBLINGS = 12


def as_system(obj) -> FracTF | None:
    """``obj`` as a ``FracTF`` if it is a system (FracTF, control LTI, ClosedLoop), else None."""
    from ._loop import ClosedLoop

    if isinstance(obj, FracTF):
        return obj
    if isinstance(obj, ClosedLoop):
        return obj.T
    if isinstance(obj, control.LTI) and not isinstance(obj, control.TimeResponseData):
        if not isinstance(obj, (control.TransferFunction, control.StateSpace)):
            raise TypeError(
                f"resp: {type(obj).__name__} is not supported; pass a TransferFunction, a "
                f"StateSpace or a FracTF"
            )
        if obj.ninputs != 1 or obj.noutputs != 1:
            raise ValueError(f"resp: only SISO systems are supported, got "
                             f"{obj.noutputs}x{obj.ninputs}")
        if obj.dt not in (0, None):
            raise ValueError(f"resp: only continuous-time systems are supported, got "
                             f"dt={obj.dt}")
        return frac(obj)
    return None


def _settled_at_end(y: np.ndarray, gain: float, settling: float) -> bool:
    tail = y[int(0.9 * y.size):]
    return bool(np.all(np.abs(tail - gain) <= settling * abs(gain)))


def _window(T: FracTF, gain: float, settling: float):
    """Step 1 of the module docstring: ``(t_end, coarse response on [0, t_end])``."""
    poles, _ = principal_poles(T.den)
    poles = poles[poles != 0]
    t_end = 8.0 / float(np.min(-poles.real)) if poles.size and np.all(
        poles.real < 0) else 20.0 / bandwidth(T)
    for _ in range(MAX_DOUBLINGS):
        coarse = step(T, np.linspace(0.0, t_end, COARSE_POINTS))
        if _settled_at_end(coarse.outputs, gain, settling):
            return t_end, coarse
        t_end *= 2.0
    raise ValueError(
        f"resp: the step response has not settled within {t_end:g} s; pass t_end=... "
        f"or a response with final_value=..."
    )


def settling_time(T, settling: float = 0.02) -> float:
    """Settling time (s) of the exact step response of ``T``, from the coarse window.

    The last time the response sampled at ``COARSE_POINTS`` points on the window of the
    module docstring (step 1) is outside ``settling |T(0)|`` of ``T(0)``: within one
    coarse sample (``t_end / 2000``) of the true settling time.

    Raises
    ------
    ValueError
        The DC gain is zero or not finite, or the response has not settled within
        ``MAX_DOUBLINGS`` doublings of the window.
    """
    T = _clear_negative(frac(T))
    gain = dc_gain(T)
    if not np.isfinite(gain) or gain == 0:
        raise ValueError(f"the system's DC gain is {gain:g}: no settling time")
    _, coarse = _window(T, gain, settling)
    keys = fraction_keys(coarse.t, np.where(np.isfinite(coarse.outputs), coarse.outputs, 0.0), gain,
                         settling)
    return float(keys["settling_time"])


def fine_step(T, *, settling: float = 0.02, t_end: float | None = None):
    """Exact step response of ``T`` on a grid fine enough for its step characteristics.

    Parameters
    ----------
    T : FracTF or control.TransferFunction
        Stable system with a finite, non-zero DC gain.
    settling : float
        Settling band (fraction of the DC gain) used to choose the window.
    t_end : float, optional
        End of the window (default: module docstring, step 1).

    Returns
    -------
    (TimeResponse, float)
        The response on the fine grid and the DC gain ``T(0)``.
    """
    T = _clear_negative(frac(T))
    gain = dc_gain(T)
    if not np.isfinite(gain) or gain == 0:
        raise ValueError(
            f"resp: the system's DC gain is {gain:g}, so its step response has no finite, "
            f"non-zero final value; pass a response and final_value=... instead"
        )
    if t_end is None:
        t_end, coarse = _window(T, gain, settling)
    else:
        t_end = float(t_end)
        if not (np.isfinite(t_end) and t_end > 0):
            raise ValueError(f"t_end must be a positive time, got {t_end!r}")
        coarse = step(T, np.linspace(0.0, t_end, COARSE_POINTS))
    keys = fraction_keys(coarse.t, np.where(np.isfinite(coarse.outputs), coarse.outputs, 0.0), gain,
                          settling)
    rise = keys["rise_time"] if np.isfinite(keys["rise_time"]) and keys["rise_time"] > 0 \
        else t_end / COARSE_POINTS
    settle = keys["settling_time"] if np.isfinite(keys["settling_time"]) else t_end
    end = min(t_end, max(1.25 * settle, 1.1 * keys["peak_time"], 2 * rise))
    n = int(min(MAX_POINTS, max(COARSE_POINTS, np.ceil(end / (GRID_FRACTION * rise)) + 1)))
    return step(T, np.linspace(0.0, end, n)), gain
