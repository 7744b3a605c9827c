"""Result classes of the exact time responses: python-control ``TimeResponseData``.

:class:`TimeResponse` (one output) and :class:`ClosedLoopResponse` (output
``y`` and control effort ``u`` of a loop) are subclasses of
``control.TimeResponseData``: they index (``r[0]`` is the time, ``r[1]`` the
output), unpack (``t, y = r``; ``t, y, u = loop_response``), convert with
``.to_pandas()`` and draw with ``.plot()`` exactly like the results of
``control.step_response``, and keep what python-control has no field for:
``.error_estimate`` (the estimated absolute error per point) and ``.method``.

One difference from python-control's raw attributes: ``.y`` (and ``.u`` of a
:class:`ClosedLoopResponse`) are 1-D arrays indexed by time (as
``.outputs`` of a SISO python-control response), because that is what the
rest of fracapprox reads; python-control's own machinery (``.outputs``,
``.plot()``, ``.to_pandas()``) sees the 2-D arrays it expects.
"""

from __future__ import annotations

import numpy as np
from control import TimeResponseData

__all__ = ["TimeResponse", "ClosedLoopResponse"]


class _SisoOutput:
    """python-control stores outputs as a 2-D array in ``self.y``; keep it in ``_y2`` and
    expose the 1-D signal that fracapprox code (and SISO users) read as ``.y``."""

    _ready = False  # while python-control's __init__ runs, ``y`` is its raw 2-D array

    @property
    def y(self) -> np.ndarray:
        return self._rows[0] if self._ready else self._y2

    @y.setter
    def y(self, value) -> None:
        self._y2 = np.asarray(value, dtype=float)


class TimeResponse(_SisoOutput, TimeResponseData):
    """A time response with its error estimate (a ``control.TimeResponseData``).

    Parameters
    ----------
    t : ndarray
        Times.
    y : ndarray
        Response values (1-D, one per time).
    error_estimate : ndarray
        Estimated absolute error per point (``nan`` where the method has no
        estimate: ``dehoog``, ``talbot``).
    method : str
        ``"python-control"``, ``"contour"`` (pole subtraction + parabola),
        ``"dehoog"`` or ``"talbot"``.
    title : str, optional
        Title of ``.plot()``.
    final_value : float, optional
        The exact final value (a step response's ``T(0)``; NaN where not known), what
        :func:`fracapprox.step_info` takes as the steady state.

    Notes
    -----
    Unpacks as ``t, y = response`` and indexes as ``response[0]`` (times),
    ``response[1]`` (values), like python-control's results; ``.plot()``
    draws through ``control.time_response_plot``. ``.y`` is 1-D (see the
    module docstring).
    """

    def __init__(self, t, y, error_estimate, method: str, *, title: str | None = None,
                 final_value: float = float("nan")):
        y = np.asarray(y, dtype=float)
        super().__init__(np.asarray(t, dtype=float), y, issiso=True,
                         output_labels=["y"], title=title or "Exact time response")
        self._rows = tuple(self._y2)  # fixed 1-D views: r.y is r.y
        self._ready = True
        self.error_estimate = np.asarray(error_estimate, dtype=float)
        self.method = str(method)
        self.final_value = float(final_value)

    @property
    def outputs(self):
        return self._control().outputs

    def _control(self) -> TimeResponseData:
        return TimeResponseData(
            self.t, self._y2, output_labels=self.output_labels, issiso=True,
            title=self.title, sysname=self.sysname, squeeze=self.squeeze,
            transpose=self.transpose,
        )

    def plot(self, *args, **kwargs):
        """Plot through ``control.time_response_plot``; returns its ``ControlPlot``."""
        return self._control().plot(*args, **kwargs)

    def to_pandas(self):
        """``pandas.DataFrame`` with columns ``time`` and ``y`` (python-control's)."""
        return self._control().to_pandas()

    def __iter__(self):
        return iter((self.t, self.y))

    def __getitem__(self, index):
        items = (self.t, self.y)
        if isinstance(index, slice):
            return items[index]
        if index in (0, 1):
            return items[index]
        raise IndexError(f"index: a time response has items 0 (t) and 1 (y); got {index!r}")

    def __len__(self) -> int:
        return 2

    @property
    def max_error(self) -> float:
        """Largest estimated absolute error (``nan`` if there is no estimate)."""
        return float(np.max(self.error_estimate)) if self.error_estimate.size else 0.0

    def __repr__(self) -> str:
        return (f"TimeResponse(n={self.t.size}, t=[{self.t[0]:g}, {self.t[-1]:g}], "
                f"method={self.method!r}, max_error={self.max_error:.3g})")


class ClosedLoopResponse(_SisoOutput, TimeResponseData):
    """Step response of a closed loop: output and control effort (a ``control.TimeResponseData``).

    As python-control's response of the system ``r -> (y, u)`` to a unit step
    ``r``: two outputs labelled ``"y"`` and ``"u"``, one input ``"r"``.

    Parameters
    ----------
    t, y, u : ndarray
        Times, output ``y`` (from ``T``) and control effort ``u`` (from ``U``;
        its regular part when ``impulse_u != 0``).
    impulse_u : float
        Weight ``k`` of a Dirac impulse ``k delta(t)`` in ``u`` (0 if none).
    error_y, error_u : ndarray
        Estimated absolute errors per point.
    method : str
        As in :class:`fracapprox.TimeResponse`.

    Attributes
    ----------
    error_estimate : ndarray
        ``(2, n)``: the rows ``error_y`` and ``error_u`` (same order as the outputs).
    final_value : float
        The exact final value of ``y``, ``T(0)`` (NaN where not known): what
        :func:`fracapprox.step_info` takes as the steady state.

    Notes
    -----
    Unpacks as ``t, y, u`` and indexes as ``r[0]``, ``r[1]``, ``r[2]``;
    ``.y`` and ``.u`` are 1-D. ``.plot()`` draws ``y`` and ``u`` through
    ``control.time_response_plot`` (``u(0) = inf`` of an ideal PD with the
    canceller is left out of the plot).
    """

    def __init__(self, t, y, u, impulse_u, error_y, error_u, method: str, *,
                 title: str | None = None, final_value: float = float("nan")):
        t = np.asarray(t, dtype=float)
        out = np.vstack([np.asarray(y, dtype=float), np.asarray(u, dtype=float)])
        self._r = np.ones(t.shape)
        super().__init__(t, out, output_labels=["y", "u"], issiso=False,
                         title=title or "Closed-loop step")
        self._rows = tuple(self._y2)  # fixed 1-D views: r.y is r.y
        self._ready = True
        self.impulse_u = float(impulse_u)
        self.error_y = np.asarray(error_y, dtype=float)
        self.error_u = np.asarray(error_u, dtype=float)
        self.method = str(method)
        self.final_value = float(final_value)

    @property
    def u(self) -> np.ndarray:
        """Control effort (1-D); python-control's input slot holds the step ``r``."""
        return self._rows[1]

    @u.setter
    def u(self, value) -> None:  # python-control's __init__ assigns its inputs here
        pass

    @property
    def outputs(self):
        return self._control().outputs

    @property
    def inputs(self):
        return self._control().inputs

    @property
    def error_estimate(self) -> np.ndarray:
        return np.vstack([self.error_y, self.error_u])

    def _control(self, finite: bool = False) -> TimeResponseData:
        out = self._y2
        if finite:
            out = np.where(np.isfinite(out), out, np.nan)
        return TimeResponseData(
            self.t, out, inputs=self._r, output_labels=["y", "u"], input_labels=["r"],
            title=self.title, sysname=self.sysname, squeeze=self.squeeze,
            transpose=self.transpose, plot_inputs=False,
        )

    def plot(self, *args, **kwargs):
        """Plot ``y`` and ``u`` through ``control.time_response_plot``."""
        return self._control(finite=True).plot(*args, **kwargs)

    def to_pandas(self):
        """``pandas.DataFrame`` with columns ``time``, ``r``, ``y`` and ``u``."""
        return self._control().to_pandas()

    def __iter__(self):
        return iter((self.t, self.y, self.u))

    def __getitem__(self, index):
        items = (self.t, self.y, self.u)
        if isinstance(index, slice):
            return items[index]
        if index in (0, 1, 2):
            return items[index]
        raise IndexError(f"index: a closed-loop response has items 0 (t), 1 (y), 2 (u); "
                         f"got {index!r}")

    def __len__(self) -> int:
        return 3

    def __repr__(self) -> str:
        return (f"ClosedLoopResponse(n={self.t.size}, t=[{self.t[0]:g}, {self.t[-1]:g}], "
                f"method={self.method!r}, impulse_u={self.impulse_u:g})")
