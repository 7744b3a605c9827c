"""Step-response metrics and objectives used by :func:`fracapprox.design`.

Every metric is computed from the **exact** unit step response of the
unity-feedback loop ``r -> C2 C1 -> G -> y`` (:func:`fracapprox.closed_loop`,
pole subtraction + Weideman-Trefethen parabola, ~1e-13 absolute error) on the
grid :func:`time_grid` over ``[0, horizon]``, against the reference ``r = 1``
(error ``e = 1 - y``):

``itae``
    ``int_0^H t |e(t)| dt``, composite trapezoid rule on the uniform part of
    the grid (``N_UNIFORM`` intervals), with the zeros of ``e`` (linear between
    samples) and, for a plant with a dead time ``tau``, the times ``k tau`` as extra
    nodes (``|e|`` and ``y'`` have kinks there); its quadrature error is bounded by
    ``|I_h - I_2h|`` (``I_2h``: the same nodes with every other uniform sample; three times
    Richardson's asymptotic estimate, a bound while ``|E_2h| >= 2 |E_h|``) and returned
    as ``itae_error``.
``iae``
    ``int_0^H |e(t)| dt``, same rule, ``iae_error``.
``undershoot``, ``overshoot``, ``settling_time``
    :func:`fracapprox.responses._characteristics.step_fractions` with ``final_value = 1``
    (fractions of the reference, ``Undershoot / 100`` and ``Overshoot / 100`` of
    :func:`fracapprox.step_info`; the settling time interpolated between samples, 2 %
    band). A response still outside the band at ``H`` has
    ``settling_time = inf`` (not ``nan``, so that comparisons order it last).
``peak_u``
    :func:`fracapprox.peak_effort`: ``max |u(t)|`` over ``t >= t_u``,
    ``t_u = PEAK_T_MIN_FRACTION H = H / 6000`` (0.01 s on Example 1's 60 s
    horizon, 1.67e-3 s on Example 2's 10 s). With an ideal PD and the canceller
    ``u(t) ~ t**(-1/v)`` is unbounded at ``0+``, so the peak over ``t >= 0`` is
    infinite; over ``t >= t_u`` it is finite and compares designs fairly (the
    definition of :mod:`fracapprox.responses._characteristics`, reused unchanged).
    ``peak_u_time`` records where the peak is: at ``t_u`` itself (the window edge,
    e.g. both of Example 1's designs) the bound compares ``|u(t_u)|``, not the
    effort later in the response.
    When ``u`` contains a Dirac impulse (``C2 C1`` has a ``kd s`` term not
    softened by the canceller: an ideal PD/PID with every ``v_i = 1``), ``peak_u``
    is ``inf``, so such a loop cannot pass a peak-effort bound by hiding its
    impulse before ``t_u``.

Every time of the grid is a fixed fraction of the horizon ``H`` (the design's own time
scale, given by the user or the paper's 60 s / 10 s), so the loop ``L(s/k)`` on the horizon
``H / k`` is evaluated at the times ``t / k`` and has the same metrics (times divided by
``k``). The grid adds ``N_EARLY`` log-spaced points on ``[H/6000, H/60]`` (``[0.01, 1]`` s
on Example 1) to the uniform grid so that the early peak of ``u`` is resolved. An
integer-order loop (``v = 1`` everywhere) is simulated by python-control, which
is exact and fast on a uniform grid but needs one simulation per point on a
non-uniform one; it gets instead a uniform grid refined ``m`` times (step
``<= INTEGER_DT_FRACTION H``, a quarter of ``t_u``) whose every ``m``-th point forms the
quadrature grid.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from ..responses._characteristics import (
    PEAK_T_MIN_FRACTION,
    peak_effort,
    peak_window_start,
    step_fractions,
)

__all__ = ["METRIC_KEYS", "OBJECTIVES", "N_UNIFORM", "N_EARLY", "N_REFINE", "time_grid",
           "step_metrics", "refine_extrema", "objective_value"]

#: The metric keys of :attr:`fracapprox.Design.metrics`.
METRIC_KEYS = ("itae", "iae", "undershoot", "overshoot", "settling_time", "peak_u")
#: Objectives :func:`fracapprox.design` can minimise.
OBJECTIVES = ("itae", "iae", "settling_time")
#: Uniform intervals on [0, H]: 1200 keeps the ITAE quadrature error below ~1e-4 relative on
#: the paper's loops (measured by the Richardson estimate) at ~50 ms per exact step.
N_UNIFORM = 1200
#: Extra log-spaced samples on [H/6000, H/60] for the early peak of u.
N_EARLY = 120
#: End of the early log-spaced samples as a fraction of the horizon (1 s on Example 1's 60 s).
EARLY_END_FRACTION = 1.0 / 60.0
#: Points of the local grid on which :func:`refine_extrema` re-evaluates each extremum.
N_REFINE = 33
#: Largest step of the uniform grid of an integer-order loop, as a fraction of the horizon: a
#: quarter of the peak-effort window start (0.0025 s on Example 1's 60 s horizon).
INTEGER_DT_FRACTION = PEAK_T_MIN_FRACTION / 4


def time_grid(horizon: float, n_uniform: int = N_UNIFORM, n_early: int = N_EARLY, *,
              integer_order: bool = False, breaks=()) -> tuple[np.ndarray, np.ndarray]:
    """Evaluation grid on ``[0, horizon]``.

    Parameters
    ----------
    horizon : float
        End of the window (s); every time of the grid is a fixed fraction of it.
    n_uniform, n_early : int
        Uniform intervals and early log-spaced samples.
    integer_order : bool
        Grid for an integer-order loop (uniform, see the module docstring).
    breaks : sequence of float
        Times where the response is not smooth (a dead time ``tau``: ``k tau``), added
        to the grid (those in ``(0, horizon)``) as quadrature breakpoints of
        :func:`step_metrics`.

    Returns
    -------
    t : ndarray
        Sorted union of ``linspace(0, horizon, n_uniform + 1)`` and
        ``geomspace(horizon/6000, horizon/60, n_early)``; for
        ``integer_order``: ``linspace(0, horizon, m n_uniform + 1)`` with
        ``m = ceil(1 / (n_uniform INTEGER_DT_FRACTION))`` (20 for ``N_UNIFORM``).
    uniform : ndarray of bool
        Mask of the samples of ``linspace(0, horizon, n_uniform + 1)`` (used for
        the ITAE/IAE quadrature).
    """
    if not (isinstance(horizon, (int, float, np.floating)) and math.isfinite(horizon)
            and horizon * INTEGER_DT_FRACTION / max(n_uniform, 1) >= sys.float_info.min):
        raise ValueError(
            f"horizon must be a finite time > 0 s (the window of the step metrics; its grid "
            f"steps, fractions of it, must be normal floats), got {horizon!r}"
        )
    if n_uniform < 4 or n_uniform % 2:
        raise ValueError(f"n_uniform must be an even integer >= 4, got {n_uniform!r}")
    if integer_order:
        m = max(1, math.ceil(1.0 / (n_uniform * INTEGER_DT_FRACTION)))
        t = np.linspace(0.0, float(horizon), m * n_uniform + 1)
        uniform = np.zeros(t.shape, dtype=bool)
        uniform[::m] = True
        return t, uniform
    tu = np.linspace(0.0, float(horizon), n_uniform + 1)
    te = np.geomspace(PEAK_T_MIN_FRACTION * horizon, EARLY_END_FRACTION * horizon, n_early)
    br = np.asarray(breaks, dtype=float)
    t = np.union1d(np.union1d(tu, te), br[(br > 0) & (br < horizon)])
    uniform = np.isin(t, tu)
    return t, uniform


def _abs_trapz(t: np.ndarray, e: np.ndarray, w: np.ndarray) -> float:
    """``int w |e| dt`` by the trapezoid rule with the (linear) zeros of ``e`` inserted as
    nodes: ``|e|`` has a kink at each zero, where the plain rule's error is first order in
    the offset of the zero from the nodes and Richardson's estimate fell below the error
    (6.9e-4 at one crossing of a PI loop, ``h = 0.1``, for an estimate of 3.7e-4 in all)."""
    a, b = e[:-1], e[1:]
    h = np.diff(t)
    wa, wb = w[:-1], w[1:]
    out = h * (wa * np.abs(a) + wb * np.abs(b)) / 2
    c = a * b < 0
    th = a[c] / (a[c] - b[c])  # the zero at t_i + th h
    out[c] = h[c] * (th * wa[c] * np.abs(a[c]) + (1 - th) * wb[c] * np.abs(b[c])) / 2
    return float(out.sum())


def _quadrature(t: np.ndarray, e: np.ndarray, w: np.ndarray, fine: np.ndarray,
                coarse: np.ndarray) -> tuple[float, float]:
    """``int w |e|`` on the ``fine`` nodes and its error bound ``|I_h - I_2h|`` against the
    ``coarse`` ones (every other uniform sample, the same breakpoints).

    With errors ``E_h``, ``E_2h`` of one sign and ``|E_2h| >= 2 |E_h|`` (the trapezoid
    rule's ``E_2h ~ 4 E_h`` on smooth pieces), ``|E_h| <= |I_h - I_2h| = |E_2h - E_h|``.
    Richardson's estimate ``|I_h - I_2h| / 3`` is the asymptotic value of ``|E_h|``, not a
    bound: it was 0.994 times the error of a PI loop's IAE (against a DDE integration)."""
    i1 = _abs_trapz(t[fine], e[fine], w[fine])
    i2 = _abs_trapz(t[coarse], e[coarse], w[coarse])
    return i1, abs(i1 - i2)


def step_metrics(t: np.ndarray, y: np.ndarray, u: np.ndarray, uniform: np.ndarray,
                 impulse_u: float = 0.0, *, t_min: float | None = None,
                 breaks=()) -> dict[str, float]:
    """The metrics of the module docstring from an exact step response.

    Parameters
    ----------
    t, y, u : ndarray
        Times (from :func:`time_grid`), output and control effort.
    uniform : ndarray of bool
        Mask of the uniform samples of ``t``.
    impulse_u : float
        Weight of a Dirac impulse in ``u`` at ``t = 0``
        (:attr:`fracapprox.ClosedLoopResponse.impulse_u`, e.g. an ideal PD with
        ``v = 1``): ``peak_u`` is then ``inf`` (the effort is unbounded), not
        the peak of the regular part after the window start.
    t_min : float, optional
        Start of the ``peak_u`` window (s); default ``t[-1] / 6000``
        (:func:`fracapprox.responses._characteristics.peak_window_start`), i.e.
        ``horizon / 6000`` on a :func:`time_grid`.
    breaks : sequence of float
        Times of ``t`` where the response is not smooth (``k tau`` with a dead time, from
        :func:`time_grid`): nodes of both quadrature rules (ITAE, IAE and their
        error bounds), so that each rule integrates only smooth pieces.

    Returns
    -------
    dict
        ``METRIC_KEYS`` plus ``itae_error`` and ``iae_error`` (quadrature
        error estimates) and ``peak_u_time`` (time of ``peak_u``, s).
    """
    tu = t[uniform]
    if np.ptp(np.diff(tu)) > 1e-9 * (tu[-1] - tu[0]):
        raise ValueError("uniform: the masked samples must be equally spaced (from time_grid)")
    # nodes: the uniform samples (every other one for Richardson's coarse rule) and the
    # breakpoints (k tau), so that both rules integrate only smooth pieces (a kink of y'
    # at the dead time inside an interval is, like a zero of e, first order in its offset)
    at_break = np.isin(t, np.asarray(breaks, dtype=float)) & ~uniform
    half = np.zeros(t.shape, dtype=bool)
    half[np.nonzero(uniform)[0][::2]] = True
    fine, coarse = uniform | at_break, half | at_break
    e = 1.0 - y
    itae, itae_err = _quadrature(t, e, t, fine, coarse)
    iae, iae_err = _quadrature(t, e, np.ones(t.shape), fine, coarse)
    info = step_fractions(t, y, final_value=1.0)  # fractions, interpolated times
    settle = info["settling_time"]
    peak, t_peak = peak_effort(t, u, t_min=t_min)
    if impulse_u != 0:
        peak, t_peak = math.inf, 0.0
    return {
        "itae": itae,
        "iae": iae,
        "undershoot": float(info["undershoot"]),
        "overshoot": float(info["overshoot"]),
        "settling_time": math.inf if not math.isfinite(settle) else float(settle),
        "peak_u": float(peak),
        "peak_u_time": float(t_peak),
        "itae_error": itae_err,
        "iae_error": iae_err,
    }


def refine_extrema(step, t: np.ndarray, y: np.ndarray, u: np.ndarray, metrics: dict,
                   n: int = N_REFINE, *, t_min: float | None = None) -> dict:
    """Refine ``undershoot``, ``overshoot`` and ``peak_u`` between grid samples.

    A sampled extremum underestimates the true one by ``~ |f''| h**2 / 8``
    (Example 2's found PD: undershoot 1.0000 % on the grid, 1.0009 % between
    samples, across a 1 % bound). Each extremum is re-located on ``n`` equally
    spaced points of the two grid intervals around its sample (error reduced
    ~``((n - 1) / 2)**2`` times), all in **one** call ``step(times)`` of the
    exact response; a value only ever increases.

    Parameters
    ----------
    step : callable
        ``step(times) -> response`` unpacking as ``t, y, u`` (e.g.
        :meth:`fracapprox.ClosedLoop.step`).
    t, y, u : ndarray
        The grid and the response on it.
    metrics : dict
        From :func:`step_metrics`; updated in place (``peak_u_time`` too) and
        returned, with ``extrema_refined = True``.
    n : int
        Points per local grid.
    t_min : float, optional
        Start of the ``peak_u`` window (s), as in :func:`step_metrics` (default
        ``t[-1] / 6000``); the local grid of ``peak_u`` does not reach below it.
    """
    wins = []
    if metrics["undershoot"] > 0:
        wins.append(("undershoot", int(np.argmin(y))))
    if metrics["overshoot"] > 0:
        wins.append(("overshoot", int(np.argmax(y))))
    if math.isfinite(metrics["peak_u"]):
        wins.append(("peak_u", int(np.argmin(np.abs(t - metrics["peak_u_time"])))))
    if not wins:
        metrics["extrema_refined"] = True
        return metrics
    local = {}
    t_u = peak_window_start(t) if t_min is None else float(t_min)
    for name, i in wins:
        a, b = t[max(i - 1, 0)], t[min(i + 1, t.size - 1)]
        if name == "peak_u":
            a = max(a, t_u)
        local[name] = np.linspace(a, b, n)
    tt = np.unique(np.concatenate(list(local.values())))
    _, ry, ru = step(tt)  # the 1-D output and control effort
    for name, tl in local.items():
        sel = np.isin(tt, tl)
        if name == "undershoot":
            metrics[name] = max(metrics[name], float(-np.min(ry[sel])))
        elif name == "overshoot":
            metrics[name] = max(metrics[name], float(np.max(ry[sel]) - 1.0))
        else:
            k = int(np.argmax(np.abs(ru[sel])))
            if abs(ru[sel][k]) > metrics["peak_u"]:
                metrics["peak_u"] = float(abs(ru[sel][k]))
                metrics["peak_u_time"] = float(tt[sel][k])
    metrics["extrema_refined"] = True
    return metrics


def objective_value(metrics: dict[str, float], objective: str, horizon: float) -> float:
    """Scalar to minimise: the metric itself; for ``settling_time`` an unsettled response
    scores ``horizon + iae`` (still ordered by how far it is from settling)."""
    if objective == "settling_time" and not math.isfinite(metrics["settling_time"]):
        return float(horizon + metrics["iae"])
    return float(metrics[objective])
