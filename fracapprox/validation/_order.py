"""Automatic order (and band) of the canceller approximant, judged on the closed loop.

:func:`choose_order` fits ``C1`` with increasing order and keeps the first
whose approximated closed-loop step response is within ``tol`` of the exact
fractional one (max abs error over the given times, :func:`fracapprox.compare`).
A fit is judged by the loop, not by its band error (the lesson of
a lightly damped loop, a small phase error near a resonance moves the closed-loop poles;
see Skogestad and Postlethwaite, Multivariable Feedback Control, 2nd ed., Wiley, 2005,
ch. 7 on uncertainty and robustness).

Automatic band (``band=None``), from the loop ``L = C2 C1 G`` and the time grid:

    wb = min(wc / 30, 2 pi / (10 t_end)),    wh = max(300 wc, 10 / u_t_min)

with ``wc`` the highest gain-crossover frequency ``|L(j wc)| = 1`` of the
exact loop. The low edge covers the slowest dynamics seen over the window,
the high edge the fast part of ``u`` compared from ``u_t_min`` on (default
:func:`fracapprox.validation._comparison.default_u_t_min`, ``2.17e-3 / wc``: 0.00998 s ->
1002 rad/s on Example 1). Every term scales with the loop (``s -> s/k`` with
times ``t/k`` gives the band times ``k``). On the paper's examples (see "Automatic band" in
``docs/realisation.md``): Example 1 (v = 20, t in [0, 40] s) gives
``(7.2e-3, 1e3)``, Example 2 (v = 5, t in [0, 6] s) ``(6.4e-2, 1e3)`` (release 0.1.0, with
``u_t_min`` fixed at 0.01 s; the derived default moves ``wh`` to 1002 rad/s on Example 1).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from .._shared.progress import Reporter
from ..exact._fractf import frac
from ..exceptions import AccuracyWarning, UnstableFitWarning
from ..loopfit import highest_crossover
from ._comparison import Comparison, compare, default_u_t_min

__all__ = ["OrderChoice", "choose_order", "loop_band"]

#: How an order is judged by :func:`choose_order`.
OBJECTIVES = ("bound", "simulation")
#: Default orders tried, in increasing order.
DEFAULT_ORDERS = tuple(range(4, 31))
#: Band rule factors (see the module docstring).
WC_LOW, WC_HIGH, T_LOW, U_HIGH = 30.0, 300.0, 10.0, 10.0


def loop_band(G, C2, C1, t, u_t_min: float | None = None) -> tuple[float, float]:
    """Automatic fit band of ``C1`` from the loop and the time grid (module docstring)."""
    t = np.asarray(t, dtype=float)
    t_end = float(t[-1])
    if not t_end > 0:
        raise ValueError("t: the last time must be > 0")
    if u_t_min is None:
        u_t_min = default_u_t_min(G, C2, C1, t)
    wc = highest_crossover(frac(C2) * frac(C1) * frac(G))
    if wc is None:
        from ..approx._grid import default_band

        return default_band(frac(C1))
    wb = min(wc / WC_LOW, 2 * np.pi / (T_LOW * t_end))
    wh = max(WC_HIGH * wc, U_HIGH / u_t_min) if u_t_min > 0 else WC_HIGH * wc
    return float(wb), float(wh)


@dataclass(frozen=True)
class OrderChoice:
    """Result of :func:`choose_order`.

    Attributes
    ----------
    order : int
        The smallest order tried that met ``tol`` (or the best one, if none did).
    approximation : Approximation
        The chosen fit (``.ss()`` closes the loop in python-control).
    comparison : Comparison
        Its closed-loop comparison.
    table : list of dict
        One row per order tried: ``order``, ``bound_y`` and ``bound_u`` (certified,
        ``objective="bound"``), ``err_y``, ``err_u`` (simulated), ``max_db``,
        ``max_deg``, ``stable``, ``fit_time_s``, and ``note`` on a row that was not
        simulated (``err_y`` and ``err_u`` nan or inf), saying why: the fit failed
        (its error message), the fit is unstable, or its certified bound is above
        ``tol`` (only an order whose bounds meet ``tol`` is simulated).
    band : (wb, wh)
        The band used (automatic or given).
    met : bool
        Whether ``tol`` was met.
    tol : float
    """

    order: int
    approximation: object
    comparison: Comparison
    table: list = field(repr=False)
    band: tuple
    met: bool
    tol: float


def choose_order(G, C2, C1, t, tol: float, method: str = "optimal", band=None, *,
                 orders=DEFAULT_ORDERS, u_t_min: float | None = None, form: str = "balanced",
                 progress=None, objective: str = "bound", outputs=("y", "u"),
                 **fit_options) -> OrderChoice:
    """Smallest approximant order whose closed loop is within ``tol`` of the exact loop.

    ``objective="bound"`` (default): loop-weighted fits (:func:`fracapprox.fit_in_loop`
    with ``outputs``) and the certified bounds on ``sup_t |dy|`` over
    ``0 <= t <= t[-1]`` and, with ``"u"`` in ``outputs`` (the default, as in
    :func:`fracapprox.fit_in_loop`), on ``sup |du|`` over ``u_t_min <= t <= t[-1]``
    (:func:`fracapprox.step_error_bound` with ``horizon=t[-1]``) per order (each fit stops
    its rounds once its bound meets ``tol``: ``target``); the first order whose bounds
    all meet ``tol`` is confirmed by one simulation (:func:`fracapprox.compare`). These
    fits are not polished in time by default (``polish=False``: the search stays 2-4x
    faster than ``"simulation"``); pass ``polish=True`` for polished fits, each judged
    by its own recomputed certified bound (fewer states, 5-60 s more per order).
    ``objective="simulation"``: the 0.1 behaviour -- band fits of ``method`` over
    ``band`` and one simulation per order. With a dead time (in ``G`` or ``C2``) both work
    with the delay exact: ``"simulation"`` judges each order by :func:`fracapprox.compare`
    (the series in ``exp(-s tau)`` on both sides, never a Pade model), ``"bound"`` by the
    delayed loop's certified bounds (the fits' time polish is skipped).

    Parameters
    ----------
    G, C2, C1 : FracTF or control.TransferFunction
        Plant, integer-order PD/PID and exact canceller.
    t : array_like
        Equally spaced times for the comparison (e.g. ``linspace(0, 40, 4001)``).
    tol : float
        Bound on ``max |y_approx - y_exact|`` over ``t`` and, for every output in
        ``outputs``, on that output's error (``u``: over ``t >= u_t_min``).
    method : str
        Fit method of :func:`fracapprox.approximate` (default ``"optimal"``).
    band : (wb, wh), optional
        Fit band; default :func:`loop_band` (automatic, from the loop).
    orders : iterable of int
        Orders to try (default 4 .. 30); tried in increasing order whatever
        order they are given in.
    u_t_min : float, optional
        Start of the window for ``u`` errors; default from the loop
        (:func:`fracapprox.validation._comparison.default_u_t_min`).
    form : str
        Realisation form used in the loop.
    progress : bool or callable, optional
        Progress over the orders (:mod:`fracapprox._shared.progress`):
        ``True`` a bar on a terminal, plain lines in a log; a callable is
        called with each table row as it is computed (plus ``desc``, ``done``,
        ``total`` and ``stage``). The total is one step for the exact loop and one
        per order; the order that meets ``tol`` takes the bar to its total, its
        ``stage`` naming the orders not needed.
    objective : {"bound", "simulation"}
        How an order is judged (above).
    outputs : tuple of {"y", "u"}
        ``objective="bound"``: outputs the loop-weighted fit minimises and ``tol``
        applies to (default ``("y", "u")``, as in :func:`fracapprox.fit_in_loop`; pass
        ``("y",)`` to hold only the output, with fewer states and a control signal that
        may be far off: Example 1 at ``tol=1e-3`` then needs 4 states, with
        ``max |du|`` 0.22 against a peak ``u`` of 0.46). ``objective="simulation"``
        judges ``y`` only.
    **fit_options
        Passed to :func:`fracapprox.approximate` (e.g. ``weight``, ``widen``).

    Returns
    -------
    OrderChoice

    Warns
    -----
    AccuracyWarning
        If no order meets ``tol``; the best one found is returned with
        ``met=False``.

    Raises
    ------
    ValueError
        Bad ``tol``, ``orders``, ``objective`` or options; ``objective="bound"`` with a
        delayed ``C1``.
    """
    from .._shared.checks import check_times
    from ..approx import approximate
    from ..responses._loop import closed_loop

    if not (isinstance(tol, (int, float, np.integer, np.floating)) and not isinstance(tol, bool)
            and np.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be a positive number (max abs error of y), got {tol!r}")
    try:
        given = list(orders)
    except TypeError:
        raise TypeError(f"orders must be a sequence of integers >= 1, got {orders!r}") from None
    def _is_order(n) -> bool:
        try:
            return not isinstance(n, bool) and float(n).is_integer() and n >= 1
        except (TypeError, ValueError):
            return False

    if not given or not all(_is_order(n) for n in given):
        raise ValueError(f"orders must be a non-empty sequence of integers >= 1, got {given!r}")
    orders = sorted({int(n) for n in given})  # tried smallest first: the result is the smallest
    t = check_times(t)
    if u_t_min is None:
        u_t_min = default_u_t_min(G, C2, C1, t)
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES} ('simulation': band fits "
                         f"judged by simulation, the 0.1 behaviour), got {objective!r}")
    if objective == "bound":
        if frac(C1).delay:
            raise ValueError(
                f"C1: the canceller has the dead time exp(-{frac(C1).delay!r} s); the "
                f"loop-weighted fits replace C1 by a rational model, so give it without the "
                f"delay and put the delay in G or C2")
        if method != "optimal":
            raise ValueError(f"objective='bound' uses loop-weighted fits (method='optimal'); "
                             f"got method={method!r}: pass objective='simulation'")
        return _choose_by_bound(G, C2, C1, t, float(tol), band, orders, u_t_min, form,
                                progress, outputs, fit_options)
    if band is None:
        band = loop_band(G, C2, C1, t, u_t_min)
    rep = Reporter(progress, len(orders) + 1, "choose_order")
    exact = closed_loop(G, frac(C2) * frac(C1)).step(t)
    rep.update(1, stage="exact loop")
    table: list = []
    best = None
    for n in orders:
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            a = approximate(C1, method=method, order=n, band=band, **fit_options)
        fit_time = time.perf_counter() - t0
        if not a.is_stable:
            row = {"order": n, "err_y": float("inf"), "err_u": float("inf"),
                   "max_db": float("nan"), "max_deg": float("nan"), "stable": False,
                   "fit_time_s": fit_time, "note": "not simulated: the fit is unstable"}
            table.append(row)
            _report(rep, row, orders, False, tol)
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UnstableFitWarning)  # recorded as stable=False
            c = compare(G, C2, C1, a, t, form=form, u_t_min=u_t_min, exact=exact)
        err = a.error
        row = {"order": a.order, "err_y": c.max_abs_error["y"], "err_u": c.max_abs_error["u"],
               "max_db": float(err.max_db) if err is not None else float("nan"),
               "max_deg": float(err.max_deg) if err is not None else float("nan"),
               "stable": c.stable["approx"], "fit_time_s": fit_time}
        table.append(row)
        _report(rep, row, orders, row["err_y"] <= tol, tol)
        if best is None or row["err_y"] < best[2]["err_y"]:
            best = (a, c, row)
        if row["err_y"] <= tol:
            rep.close()
            return OrderChoice(a.order, a, c, table, tuple(band), True, float(tol))
    rep.close()
    if best is None:
        raise ValueError("choose_order: no stable approximation among the orders tried")
    warnings.warn(
        f"choose_order: no order in {orders[0]}..{orders[-1]} met tol = {tol:g}; returning "
        f"the best (order {best[2]['order']}, max |dy| = {best[2]['err_y']:.3g}); widen the "
        f"orders or change the band",
        AccuracyWarning,
        stacklevel=2,
    )
    return OrderChoice(best[0].order, best[0], best[1], table, tuple(band), False, float(tol))


#: fit_in_loop's options that choose_order(objective="bound") passes on (it sets the others).
_BOUND_FIT_OPTIONS = ("target", "polish", "norm", "widen", "vf_iterations",
                      "lawson_iterations", "polish_iterations")


def _report(rep, row: dict, orders, met: bool, tol: float) -> None:
    """One order's progress step; the order that meets ``tol`` ends the bar at its total."""
    rest = [n for n in orders if n > row["order"]]
    if met and rest:
        rep.finish(f"order {row['order']} meets tol {tol:g}: orders {rest[0]}..{rest[-1]} "
                   f"not needed", **row)
    else:
        rep.update(1, **{"stage": f"order {row['order']}", **row})


def _unsimulated(row: dict, outputs, tol: float) -> str:
    """Why a row of ``objective="bound"`` was not simulated: its certified bounds."""
    over = [(o, row[f"bound_{o}"]) for o in outputs
            if not (np.isfinite(row[f"bound_{o}"]) and row[f"bound_{o}"] <= tol)]
    if any(not np.isfinite(b) for _, b in over):
        return "not simulated: no finite certified bound (the approximated loop is unstable)"
    return "not simulated: " + ", ".join(
        f"certified bound on |d{o}| {b:.2e} > tol {tol:g}" for o, b in over)


def _worst(row: dict, outputs, kind: str) -> float:
    """The largest of a table row's ``bound_*`` or ``err_*`` over ``outputs`` (nan -> inf)."""
    vals = [row[f"{kind}_{o}"] for o in outputs]
    return max(float(v) if np.isfinite(v) else float("inf") for v in vals)


def _choose_by_bound(G, C2, C1, t, tol, band, orders, u_t_min, form, progress, outputs,
                     fit_options) -> OrderChoice:
    """``objective="bound"`` of :func:`choose_order`: fits and bounds, one simulation."""
    from ..loopfit import LoopData, fit_in_loop, fit_in_loop_options
    from ._step_bound import certify

    # the options of approximate(..., loop=...) (or fit_in_loop's own names) that
    # choose_order does not set itself
    opts = fit_in_loop_options(fit_options)
    bad = [k for k in opts if k not in _BOUND_FIT_OPTIONS]
    if bad:
        raise ValueError(f"{', '.join(bad)}: not options of the loop-weighted fits of "
                         f"objective='bound' (fracapprox.fit_in_loop); drop them or pass "
                         f"objective='simulation'")

    rep = Reporter(progress, len(orders) + 1, "choose_order")
    loop = LoopData(G, C2, C1)
    # a polished fit is judged by its certified bound, which sits above the simulated error
    # the polish minimises: no early stop at tol (it would stop before the bound meets it)
    target = None if opts.get("polish") is True else tol
    rep.update(1, stage="exact loop")
    table: list = []
    best = None
    for n in orders:
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)
                a = fit_in_loop(C1, G, C2, n, band=band, outputs=outputs,
                                u_t_min=u_t_min, horizon=float(t[-1]),
                                **{"target": target, "polish": False, **opts}).approximation
        except ValueError as exc:  # no stable minimum-phase fit at this order
            row = {"order": n, "bound_y": float("inf"), "bound_u": float("inf"),
                   "err_y": float("nan"), "err_u": float("nan"), "max_db": float("nan"),
                   "max_deg": float("nan"), "stable": False,
                   "fit_time_s": time.perf_counter() - t0,
                   "note": f"not simulated: the fit failed ({exc})"}
            table.append(row)
            _report(rep, row, orders, False, tol)
            continue
        fit_time = time.perf_counter() - t0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UnstableFitWarning)  # recorded as bound = inf
            b = certify(G, C2, C1, a, u_t_min=u_t_min, form=form, bound=a.error.bound,
                        loop=loop)
        row = {"order": a.order, "bound_y": b.y, "bound_u": b.u, "err_y": float("nan"),
               "err_u": float("nan"), "max_db": float(a.error.max_db),
               "max_deg": float(a.error.max_deg), "stable": bool(np.isfinite(b.y)),
               "fit_time_s": fit_time}
        table.append(row)
        worst = _worst(row, outputs, "bound")
        if best is None or worst < best[1]:
            best = (a, worst, row)
        if worst <= tol:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UnstableFitWarning)
                c = compare(G, C2, C1, a, t, form=form, u_t_min=u_t_min)
            row["err_y"], row["err_u"] = c.max_abs_error["y"], c.max_abs_error["u"]
            met = _worst(row, outputs, "err") <= tol
            _report(rep, row, orders, met, tol)
            if met:
                rep.close()
                return OrderChoice(a.order, a, c, table, tuple(a.band), True, float(tol))
            continue  # pragma: no cover - the bound is certified; kept as a safeguard
        row["note"] = _unsimulated(row, outputs, tol)
        _report(rep, row, orders, False, tol)
    rep.close()
    if best is None:
        raise ValueError("choose_order: no stable minimum-phase loop-weighted fit among the "
                         "orders tried; widen the orders or pass objective='simulation'")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnstableFitWarning)
        c = compare(G, C2, C1, best[0], t, form=form, u_t_min=u_t_min)
    best[2]["err_y"], best[2]["err_u"] = c.max_abs_error["y"], c.max_abs_error["u"]
    best[2].pop("note", None)  # simulated now
    warnings.warn(
        f"choose_order: no order in {orders[0]}..{orders[-1]} has certified bounds "
        f"({', '.join(outputs)}) <= tol = {tol:g}; returning the best (order "
        f"{best[0].order}, largest bound {best[1]:.3g}, simulated max |dy| = "
        f"{c.max_abs_error['y']:.3g}, max |du| = {c.max_abs_error['u']:.3g}); widen the "
        f"orders",
        AccuracyWarning, stacklevel=3)
    return OrderChoice(best[0].order, best[0], c, table, tuple(best[0].band), False, float(tol))
