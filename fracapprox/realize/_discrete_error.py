"""Errors of a discrete realisation against its model: the sampling, and the arithmetic.

:class:`DiscretizationError` (``fa.discretize(...).discretization_error``) measures a
discrete model against the continuous one it was sampled from;
:class:`PrecisionError` (``fa.export_c(...).precision_error``) measures the exported
second-order sections, in the header's precision, against the double discrete model.
Both measure the same two things, so that they compare with the fit's own error
(``Approximation.error.max_rel``, a relative frequency-response error over the band):

* the **step response** over the window ``[0, t_end]`` of ``n`` samples (``t_end`` five
  time constants of the slowest pole, at most :data:`STEP_SAMPLES` samples):
  ``max_k |y[k] - y_ref(k dt)|``, and that over ``max |y_ref|``. The continuous
  reference at the sample times is the zero-order-hold model's step response, exact for
  a step input (Franklin, Powell and Workman, *Digital Control of Dynamic Systems*,
  3rd ed., 1998, sec. 4.3.3);
* the **frequency response** on :data:`FREQ_POINTS` log-spaced points of the band
  ``[wb, wh]`` (the fit's band, cut at the Nyquist frequency ``pi / dt``; without a band,
  a decade around the poles): ``max |H(e^{j w dt}) / H_ref - 1|``, with ``H_ref =
  H_c(j w)`` for the discretisation and the double model for the precision.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["DiscretizationError", "PrecisionError", "STEP_SAMPLES", "FREQ_POINTS",
           "step_window", "error_band", "ss_step", "ss_freq", "step_error", "rel_error"]

#: Longest step window measured (samples): 20 s at dt = 1 ms.
STEP_SAMPLES = 20_000
#: Points of the frequency check.
FREQ_POINTS = 400


@dataclass(frozen=True, kw_only=True)
class _ResponseErrors:
    """The measurements both errors share (module docstring); the subclasses say against
    what, and add what identifies the discrete model."""

    step_max_abs: float
    step_rel: float
    t_end: float
    freq_max_rel: float
    w_rel: float
    band: tuple
    fit_error: float | None = None

    @property
    def max_rel(self) -> float:
        """The larger relative error, step or frequency response."""
        return max(self.step_rel, self.freq_max_rel)


@dataclass(frozen=True)
class DiscretizationError(_ResponseErrors):
    """Error of a discrete model against the continuous model it was sampled from.

    Attributes
    ----------
    method : str
        Discretisation method (``"tustin"``, ``"zoh"``, ...).
    dt : float
        Sampling period (s).
    step_max_abs : float
        ``max_k |y_d[k] - y_c(k dt)|`` of the unit-step responses, ``0 <= k dt <= t_end``
        (Tustin's largest is at ``t = 0``: ``H_c(2/dt)`` against ``H_c(inf)``).
    step_rel : float
        ``step_max_abs / max |y_c|``.
    t_end : float
        End of the step window (s).
    freq_max_rel : float
        ``max |H_d(e^{j w dt}) / H_c(j w) - 1|`` over ``band``.
    w_rel : float
        Frequency of ``freq_max_rel`` (rad/s).
    band : (wb, wh)
        Band of the frequency check (rad/s).
    fit_error : float or None
        The continuous model's own error (``Approximation.error.max_rel``), when known.
    """

    method: str
    dt: float


@dataclass(frozen=True)
class PrecisionError(_ResponseErrors):
    """Error of second-order sections run in ``precision`` against the double model.

    Attributes
    ----------
    precision : {"float", "double"}
    step_max_abs : float
        ``max_k |y_sos[k] - y[k]|``: the sections, coefficients and arithmetic in
        ``precision`` (numpy ``float32`` for ``"float"``, as the C code), against the
        double discrete state space, unit step, ``0 <= k dt <= t_end``.
    step_rel : float
        ``step_max_abs / max |y|``.
    t_end : float
        End of the step window (s; samples when ``dt`` is not known).
    freq_max_rel : float
        ``max |H_sos(e^{j w dt}) / H(e^{j w dt}) - 1|`` over ``band``, the coefficients
        rounded to ``precision``.
    w_rel : float
        Frequency of ``freq_max_rel``.
    band : (wb, wh)
        Band of the frequency check (rad/s; rad/sample when ``dt`` is not known).
    fit_error : float or None
        The error the model already carries (the fit's ``max_rel``), when known.
    """

    precision: str


def step_window(poles_z: np.ndarray, dt: float) -> int:
    """Samples of the step window: five time constants of the slowest pole, capped."""
    poles_z = np.asarray(poles_z, dtype=complex)
    with np.errstate(divide="ignore"):
        decay = -np.log(np.abs(poles_z[poles_z != 0])) / dt  # |Re s| of each pole
    slow = float(np.min(decay)) if decay.size else math.inf
    if not slow > 0:
        return STEP_SAMPLES
    return int(min(STEP_SAMPLES, max(100, math.ceil(5.0 / (slow * dt)) + 1)))


def error_band(band, poles_s: np.ndarray, dt: float) -> tuple[float, float]:
    """Band of the frequency check: ``band`` cut at ``pi / dt``, else a decade about the
    poles (at most half the Nyquist frequency)."""
    nyq = math.pi / dt
    if band is not None:
        wb, wh = float(band[0]), min(float(band[1]), nyq)
    else:
        mags = np.abs(np.asarray(poles_s, dtype=complex))
        mags = mags[(mags > 0) & np.isfinite(mags)]
        wb = float(np.min(mags)) / 10 if mags.size else nyq * 1e-4
        wh = min(float(np.max(mags)) * 10 if mags.size else nyq / 2, nyq / 2)
    wb = min(wb, wh / 10)
    return wb, wh


def ss_step(A, B, C, D, n: int) -> np.ndarray:
    """Unit-step response of the discrete state space ``(A, B, C, D)``, ``n`` samples:
    ``y[k] = D + sum_{j<k} C A^j B``, the ``A^j B`` by doubling (``log2 n`` products)."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(-1, 1)
    C = np.asarray(C, dtype=float).reshape(1, -1)
    d = float(np.asarray(D).ravel()[0])
    y = np.full(n, d)
    if A.shape[0] == 0 or n < 2:
        return y
    X, Ap = B, A  # columns A^j B, j < m; Ap = A^m
    while X.shape[1] < n - 1:
        X = np.hstack([X, Ap @ X])
        Ap = Ap @ Ap
    y[1:] += np.cumsum((C @ X[:, : n - 1]).ravel())
    return y


def ss_freq(A, B, C, D, x: np.ndarray) -> np.ndarray:
    """``C (x I - A)^-1 B + D`` at the complex points ``x``."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(-1, 1)
    C = np.asarray(C, dtype=float).reshape(1, -1)
    d = complex(np.asarray(D).ravel()[0])
    if A.shape[0] == 0:
        return np.full(x.shape, d)
    M = x[:, None, None] * np.eye(A.shape[0]) - A
    return (C @ np.linalg.solve(M, np.broadcast_to(B, (x.size, *B.shape))))[:, 0, 0] + d


def step_error(y, y_ref) -> tuple[float, float]:
    """``max |y - y_ref|`` and that over ``max |y_ref|``."""
    e = float(np.max(np.abs(np.asarray(y, dtype=float) - y_ref)))
    peak = float(np.max(np.abs(y_ref)))
    return e, (e / peak if peak > 0 else math.inf if e > 0 else 0.0)


def rel_error(h, h_ref, w) -> tuple[float, float]:
    """``max |h / h_ref - 1|`` and its frequency."""
    with np.errstate(all="ignore"):
        q = np.abs(np.asarray(h) / np.asarray(h_ref) - 1)
    q = np.where(np.isfinite(q), q, np.inf)
    i = int(np.argmax(q))
    return float(q[i]), float(w[i])
