"""Result classes of the exact time responses: python-control ``TimeResponseData``.

:class:`TimeResponse` (one output), :class:`ClosedLoopResponse` (output ``y`` and
control effort ``u`` of a loop, as python-control's step response of the system
``r -> (y, u)``) and :class:`~fracapprox.LoopResponse`
(:mod:`fracapprox.responses._loop_inputs`) are subclasses of
``control.TimeResponseData`` that store their data **exactly as python-control
does**, so that python-control's own functions (``control.time_response_plot``,
``control.combine_time_responses``, ``.to_pandas()``, ``.plot()``) work on them:

* ``.y`` and ``.u`` are python-control's raw arrays: a step or impulse response
  has one trace (``.ntraces == 1``, ``.y`` of shape ``(noutputs, 1, n)``, ``.u``
  the step ``(ninputs, 1, n)``, ``trace_labels == ["From <input>"]``) as from
  ``control.step_response``; a forced response has ``.ntraces == 0``, ``.y`` of
  shape ``(noutputs, n)`` and ``.u`` the input ``(ninputs, n)`` as from
  ``control.forced_response``; the inverse transform of :func:`fracapprox.response`
  (a signal, not the response of a system to an input) has no input
  (``.u is None``, ``.ninputs == 0``).
* the signals themselves are read through python-control's squeezed, named
  ``.outputs`` and ``.inputs``: ``r.outputs`` (1-D) of a :class:`TimeResponse`,
  ``cl.outputs["y"]`` and ``cl.outputs["u"]`` (1-D each) of a
  :class:`ClosedLoopResponse`, ``lr.outputs["e"]`` of a ``LoopResponse``. This is
  what fracapprox's own code reads. ``u`` of a closed loop is an **output** (the
  control effort); python-control's ``.u``/``.inputs`` is the step ``r``.
* unpacking and indexing give the 1-D signals: ``t, y = r``, ``t, y, u = cl``,
  ``t, y, u, e = lr`` (``r[1]``, ``cl[2]``, ...).

Decision: release 0.1 exposed ``.y`` (and ``.u`` of a closed loop) as
1-D arrays, which python-control's plotting and combining functions read as raw
arrays of another shape (a 2-output loop failed to plot; ``combine_time_responses``
put the control effort into the input slot). python-control's layout is kept
everywhere instead of a fracapprox variant of it. What python-control has no
field for is kept beside it: ``.error_estimate``, ``.method``, ``.final_value``.
"""

from __future__ import annotations

import numpy as np
from control import TimeResponseData

__all__ = ["TimeResponse", "ClosedLoopResponse", "KINDS", "SignalItems"]

#: Kinds of :class:`TimeResponse`: python-control's ``trace_types`` (``None``: an inverse
#: transform, no input).
KINDS = ("step", "impulse", "forced", None)


def _finite(a: np.ndarray) -> np.ndarray:
    return np.where(np.isfinite(a), a, np.nan)


class TimeResponse(TimeResponseData):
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
    kind : {"step", "impulse", "forced", None}
        Stored as python-control stores that kind of response (module docstring):
        ``"step"``/``"impulse"`` one trace, ``"forced"`` no trace dimension and the
        input ``u``, ``None`` no input.
    u : ndarray, optional
        The input samples of a ``"forced"`` response.
    input_label, output_label : str
        Signal names (python-control's ``input_labels``/``output_labels``).

    Notes
    -----
    ``.y`` and ``.u`` are python-control's raw arrays (``(1, 1, n)`` for a step
    response); the 1-D signal is ``.outputs`` (python-control's squeezed output)
    and what unpacking gives: ``t, y = response``. ``.plot()`` draws through
    ``control.time_response_plot``.

    Examples
    --------
    >>> import numpy as np, control as ct, fracapprox as fa
    >>> r = fa.step(ct.tf([1], [1, 1]), np.linspace(0, 5, 6))
    >>> r.ntraces, r.y.shape, r.outputs.shape, r.trace_types
    (1, (1, 1, 6), (6,), ['step'])
    >>> t, y = r
    >>> round(float(y[-1]), 4)
    0.9933
    """

    def __init__(self, t, y, error_estimate, method: str, *, title: str | None = None,
                 final_value: float = float("nan"), kind: str | None = None, u=None,
                 input_label: str = "u", output_label: str = "y"):
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
        t = np.asarray(t, dtype=float)
        sig = np.asarray(y, dtype=float).reshape(-1)
        kw = dict(issiso=True, output_labels=[output_label],
                  title=title or _TITLES[kind])
        if kind in ("step", "impulse"):
            steps = np.ones if kind == "step" else np.zeros
            super().__init__(t, sig.reshape(1, 1, -1), inputs=steps((1, 1, t.size)),
                             input_labels=[input_label], trace_labels=[f"From {input_label}"],
                             trace_types=[kind], plot_inputs=False, **kw)
        elif kind == "forced":
            uu = np.broadcast_to(np.asarray(u, dtype=float), t.shape).reshape(1, -1)
            super().__init__(t, sig.reshape(1, -1), inputs=uu, input_labels=[input_label],
                             trace_types=["forced"], **kw)
        else:
            super().__init__(t, sig.reshape(1, -1), **kw)
        self._signal = self.y.reshape(-1)  # a view: t, y = r gives the same array each time
        self.kind = kind
        self.error_estimate = np.asarray(error_estimate, dtype=float)
        self.method = str(method)
        self.final_value = float(final_value)

    def _as(self, kind: str | None, *, u=None, final_value: float | None = None,
            input_label: str = "u") -> TimeResponse:
        """The same samples stored as a response of ``kind`` (python-control's layout)."""
        return TimeResponse(self.t, self._signal, self.error_estimate, self.method,
                            kind=kind, u=u, input_label=input_label,
                            final_value=self.final_value if final_value is None
                            else final_value)

    def plot(self, *args, **kwargs):
        """Plot through ``control.time_response_plot``; returns its ``ControlPlot``."""
        if np.all(np.isfinite(self.y)):
            return super().plot(*args, **kwargs)
        return TimeResponseData(
            self.t, _finite(self.y), inputs=self.u, output_labels=self.output_labels,
            input_labels=self.input_labels if self.u is not None else None, issiso=True,
            title=self.title, trace_labels=self.trace_labels, trace_types=self.trace_types,
            plot_inputs=self.plot_inputs).plot(*args, **kwargs)

    def __iter__(self):
        return iter((self.t, self._signal))

    def __getitem__(self, index):
        items = (self.t, self._signal)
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
                f"kind={self.kind!r}, method={self.method!r}, max_error={self.max_error:.3g})")


_TITLES = {"step": "Exact step response", "impulse": "Exact impulse response",
           "forced": "Exact forced response", None: "Exact time response"}


class SignalItems:
    """``t, y, u, ... = r`` and ``r[i]`` of a response whose 1-D signals are ``_signals``:
    the items ``(t, *_signals)``, named in ``ITEMS`` (for the error message) after ``WHAT``."""

    ITEMS: tuple = ()
    WHAT: str = "a response"

    def __iter__(self):
        return iter((self.t, *self._signals))

    def __getitem__(self, index):
        items = (self.t, *self._signals)
        if isinstance(index, slice):
            return items[index]
        if index in range(len(self.ITEMS)):
            return items[index]
        names = ", ".join(f"{i} ({n})" for i, n in enumerate(self.ITEMS))
        raise IndexError(f"index: {self.WHAT} has items {names}; got {index!r}")

    def __len__(self) -> int:
        return len(self.ITEMS)


class ClosedLoopResponse(SignalItems, TimeResponseData):
    """Step response of a closed loop: output and control effort (a ``control.TimeResponseData``).

    Stored as ``control.step_response(sys, squeeze=True)`` stores the step response of
    the system ``r -> (y, u)``: two outputs labelled ``"y"`` and ``"u"``, one input
    ``"r"`` (the unit step), one trace (``.ntraces == 1``, ``trace_labels ==
    ["From r"]``); ``.y`` is the raw ``(2, 1, n)`` array, ``.u`` the step
    ``(1, 1, n)``; ``.outputs`` is ``(2, n)``, the signals are ``.outputs["y"]`` and
    ``.outputs["u"]`` (1-D).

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
    Unpacks as ``t, y, u`` (1-D: output and control effort) and indexes as
    ``r[0]``, ``r[1]``, ``r[2]``. ``.plot()`` draws ``y`` and ``u`` through
    ``control.time_response_plot`` (``u(0) = inf`` of an ideal PD with the
    canceller is left out of the plot).

    Examples
    --------
    >>> import numpy as np, control as ct, fracapprox as fa
    >>> cl = fa.closed_loop(ct.tf([1], [1, 1]), fa.pid(2.0, ki=1.0)).step(
    ...     np.linspace(0, 10, 101))
    >>> cl.ntraces, cl.y.shape, cl.outputs["u"].shape, cl.input_labels
    (1, (2, 1, 101), (101,), ['r'])
    >>> t, y, u = cl
    >>> list(cl.to_pandas().columns)
    ['time', 'trace', 'r', 'y', 'u']
    """

    ITEMS = ("t", "y", "u")
    WHAT = "a closed-loop response"

    def __init__(self, t, y, u, impulse_u, error_y, error_u, method: str, *,
                 title: str | None = None, final_value: float = float("nan")):
        t = np.asarray(t, dtype=float)
        out = np.vstack([np.asarray(y, dtype=float).reshape(-1),
                         np.asarray(u, dtype=float).reshape(-1)])
        super().__init__(t, out.reshape(2, 1, -1), inputs=np.ones((1, 1, t.size)),
                         output_labels=["y", "u"], input_labels=["r"], issiso=False,
                         squeeze=True, title=title or "Closed-loop step",
                         trace_labels=["From r"], trace_types=["step"], plot_inputs=False)
        self._signals = (self.y[0, 0], self.y[1, 0])  # views: t, y, u = cl
        self.impulse_u = float(impulse_u)
        self.error_y = np.asarray(error_y, dtype=float)
        self.error_u = np.asarray(error_u, dtype=float)
        self.method = str(method)
        self.final_value = float(final_value)

    @property
    def error_estimate(self) -> np.ndarray:
        return np.vstack([self.error_y, self.error_u])

    def plot(self, *args, **kwargs):
        """Plot ``y`` and ``u`` through ``control.time_response_plot``."""
        if np.all(np.isfinite(self.y)):
            return super().plot(*args, **kwargs)
        return TimeResponseData(
            self.t, _finite(self.y), inputs=self.u, output_labels=self.output_labels,
            input_labels=self.input_labels, issiso=False, squeeze=True, title=self.title,
            trace_labels=self.trace_labels, trace_types=self.trace_types,
            plot_inputs=False).plot(*args, **kwargs)

    def __repr__(self) -> str:
        return (f"ClosedLoopResponse(n={self.t.size}, t=[{self.t[0]:g}, {self.t[-1]:g}], "
                f"method={self.method!r}, impulse_u={self.impulse_u:g})")
