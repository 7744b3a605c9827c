"""Argument checks every layer uses: orders, bands, exponents, frequency grids, real samples
and time grids.

Everything a public function receives from a user goes through one of these (or a check of
its own layer's kind of argument), so that bad input fails early with a message that names
the argument and the fix, never with a traceback from deep inside numpy, scipy or cvxpy.
"""

from __future__ import annotations

import numbers
from fractions import Fraction

import numpy as np

__all__ = ["check_order", "check_band", "check_alpha", "check_frequencies", "check_real",
           "check_times", "check_delay"]


def check_order(order, name: str = "order", minimum: int = 1) -> int:
    """An integer ``>= minimum`` (bools and non-integral floats rejected)."""
    if isinstance(order, (bool, np.bool_)) or not isinstance(order, numbers.Real):
        raise TypeError(f"{name} must be an integer >= {minimum}, got {order!r}")
    if not float(order).is_integer():
        raise ValueError(f"{name} must be an integer >= {minimum}, got {order!r}")
    n = int(order)
    if n < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {order!r}")
    return n


def check_band(band, name: str = "band") -> tuple[float, float]:
    """``(wb, wh)`` with ``0 < wb < wh < inf`` (rad/s)."""
    try:
        wb, wh = (float(x) for x in band)
    except (TypeError, ValueError):
        raise TypeError(
            f"{name} must be a pair (wb, wh) of frequencies in rad/s, got {band!r}"
        ) from None
    if not (np.isfinite(wb) and np.isfinite(wh)) or wb <= 0 or wh <= 0:
        raise ValueError(f"{name}: frequencies must be finite and positive, got {band!r}")
    if wb >= wh:
        raise ValueError(f"{name}: need wb < wh (low edge first), got {band!r}")
    if not np.isfinite(wh / wb) or wh / wb > 1e100:
        raise ValueError(f"{name}: wh/wb = {wh / wb:.3g} spans more than 100 decades; "
                         f"choose a narrower band")
    return wb, wh


def check_alpha(alpha, name: str = "alpha") -> float:
    """A finite real exponent."""
    if isinstance(alpha, (bool, np.bool_)) or not isinstance(alpha, (numbers.Real, Fraction)):
        raise TypeError(f"{name} must be a finite real number, got {alpha!r}")
    a = float(alpha)
    if not np.isfinite(a):
        raise ValueError(f"{name} must be finite, got {alpha!r}")
    return a


def check_frequencies(omega) -> np.ndarray:
    """``omega`` as a flat float array of finite, positive frequencies (rad/s), or a clear error."""
    try:
        w = np.asarray(omega, dtype=float).ravel()
    except (TypeError, ValueError):
        raise TypeError("omega: expected a 1-D array of frequencies in rad/s") from None
    if w.size == 0 or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise ValueError("omega: frequencies must be finite and positive (rad/s)")
    return w


def check_real(x, name: str) -> None:
    """Refuse complex samples (numpy would drop the imaginary part with a ComplexWarning).

    Raises
    ------
    TypeError
        If ``x`` is, or contains, complex numbers (even with zero imaginary part).
    """
    if isinstance(x, (complex, np.complexfloating)) or (
            isinstance(x, (list, tuple, np.ndarray)) and np.iscomplexobj(np.asarray(x))):
        raise TypeError(f"{name}: expected real samples, got complex values; pass the real "
                        f"part explicitly (numpy.real({name})) if the imaginary part is zero")


def check_times(t) -> np.ndarray:
    """Validate a time vector: 1-D, finite, ``>= 0``, strictly increasing, real."""
    if t is None or isinstance(t, (str, bytes)):
        raise TypeError(f"t: expected a 1-D array of times in s (e.g. np.linspace(0, 10, 201)), "
                        f"got {t!r}")
    check_real(t, "t")
    try:
        arr = np.atleast_1d(np.asarray(t, dtype=float))
    except (TypeError, ValueError):
        raise TypeError(f"t: expected a 1-D array of times, got {type(t).__name__}") from None
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"t: expected a non-empty 1-D array of times, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("t: times must be finite (found NaN or inf)")
    if np.any(arr < 0):
        raise ValueError(f"t: times must be >= 0, got min(t) = {arr.min()}")
    if arr.size > 1 and np.any(np.diff(arr) <= 0):
        raise ValueError("t: times must be strictly increasing (sort them first: np.sort(t))")
    return arr


def check_delay(tau, name: str = "delay") -> float:
    """A dead time in seconds: a finite real ``>= 0`` (bools, NaN, inf and negatives refused).

    A negative delay ``exp(+s |tau|)`` is a prediction (not causal) and is refused with
    the reason; ``0`` is no delay.
    """
    if isinstance(tau, (bool, np.bool_)) or not isinstance(tau, (numbers.Real, Fraction)):
        raise TypeError(f"{name} must be a dead time in seconds (a real number >= 0), "
                        f"got {tau!r}")
    x = float(tau)
    if not np.isfinite(x):
        raise ValueError(f"{name} must be finite, got {tau!r}")
    if x < 0:
        raise ValueError(
            f"{name} = {x!r} < 0: exp(+{-x!r} s) is a prediction, not a dead time (not causal); "
            f"give the dead time as a positive number of seconds, e.g. delay={-x!r}")
    return x
