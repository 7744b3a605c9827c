"""Exact evaluation of design candidates: :func:`evaluate_design`, :func:`paper_design`.

Each candidate ``(v, params)`` is built exactly, tested for stability first
(an unstable candidate is rejected, not simulated) and, if stable, simulated
exactly; results are cached by ``(v, params)`` (see :mod:`fracapprox.tuning._search`
for the method).
"""

from __future__ import annotations

import copy
import math
import warnings
from collections.abc import Mapping, Sequence

import numpy as np
from scipy.optimize import minimize

from ..exact import plants
from ..exact._cancellation import MAX_CANCELLER_TERMS, partial_cancel
from ..exact._exponent import exponent
from ..exceptions import AccuracyWarning, ImproperSystemError
from ..responses._loop import closed_loop
from ._candidates import (
    _FLOORS,
    _TIME_FLOORS,
    COARSE_EARLY,
    COARSE_UNIFORM,
    CONTROLLERS,
    GAIN_RANGE,
    LOWER_BOUNDS,
    ORDER_BOUNDS,
    SIMPLEX_LOG_STEP,
    SIMPLEX_ORDER_STEP,
    Candidate,
    Design,
    InfeasibleDesignWarning,
    _check_constraints,
    _check_horizon,
    _check_plant,
    _check_v_arg,
    _controller,
    _paper_start,
    _real,
)
from ._objectives import objective_value, refine_extrema, step_metrics, time_grid

__all__ = ["evaluate_design", "paper_design"]


class _Evaluator:
    def __init__(self, G, zeros, kind, objective, constraints, horizon, max_degree, weight):
        self.G, self.zeros, self.kind = G, tuple(zeros), kind
        self.objective, self.constraints = objective, constraints
        self.horizon, self.max_degree, self.weight = horizon, max_degree, weight
        # a dead time makes the step non-smooth at k tau: quadrature breakpoints
        self.breaks = _delay_breaks(G.delay, horizon)
        self.grids = {flag: time_grid(horizon, integer_order=flag, breaks=self.breaks)
                      for flag in (False, True)}
        self.level = "fine"
        self.cache: dict = {}
        self.cancellers: dict = {}
        self.history: list[Candidate] = []

    def coarse(self) -> _Evaluator:
        """A copy on the screening grid (``COARSE_UNIFORM``), with its own cache and history
        and the same cancellers (``C1`` is built once per ``v`` for both grids)."""
        ev = copy.copy(self)
        ev.level = "coarse"
        ev.grids = {flag: time_grid(self.horizon, COARSE_UNIFORM, COARSE_EARLY,
                                    integer_order=flag, breaks=self.breaks)
                    for flag in (False, True)}
        ev.cache, ev.history = {}, []
        return ev

    def _y_only(self, cl) -> bool:
        """Screening needs no ``u`` when no constraint reads it (``peak_u``)."""
        return (self.level == "coarse" and self.constraints.get("peak_u") is None
                and not cl.is_integer_order)

    def canceller(self, v):
        if v not in self.cancellers:
            self.cancellers[v] = partial_cancel(self.G, v, zeros=self.zeros)[0]
        return self.cancellers[v]

    def penalised(self, m: dict) -> tuple[float, bool]:
        obj = objective_value(m, self.objective, self.horizon)
        viol = 0.0
        for k, b in self.constraints.items():
            if b is None:
                continue
            scale = max(abs(b), _FLOORS[k] * (self.horizon if k in _TIME_FLOORS else 1.0))
            if k in LOWER_BOUNDS:
                viol += max(0.0, b - m[k]) / scale
            else:
                x = m[k] if math.isfinite(m[k]) else 10 * max(self.horizon, b)
                viol += max(0.0, x - b) / scale
        w = self.weight if self.weight is not None else 0.0
        return obj + w * viol, viol == 0.0

    def evaluate(self, v: tuple[int, ...], params: Mapping) -> Candidate:
        C2, p = _controller(self.kind, params, v)
        key = _cache_key(v, p)
        if key in self.cache:
            return self.cache[key]
        if math.prod(v) > MAX_CANCELLER_TERMS:  # partial_cancel refuses it: skip, do not fail
            cand = Candidate(v, p, "skipped", math.inf, False, None, self.level)
            self.cache[key] = cand
            self.history.append(cand)
            return cand
        C1 = self.canceller(v)
        try:
            cl = closed_loop(self.G, C2 * C1)
        except ImproperSystemError:  # a dead time and an improper C G0: advanced type
            cand = Candidate(v, p, "improper", math.inf, False, None, self.level)
            self.cache[key] = cand
            self.history.append(cand)
            return cand
        dl = cl.delay_loop
        # the characteristic pseudo-polynomial without its delay: D0 + N0 (T's denominator
        # when there is none); its degree in w = s**(1/n) is the cost of every exact step
        D = cl.T.den if dl is None else dl.L0.den + dl.L0.num
        D0 = D.shift(-D.lowest)
        n = math.lcm(*(e.denominator for e in D0.exponents))
        r = False
        if D0.degree * n > self.max_degree:
            cand = Candidate(v, p, "skipped", math.inf, False, None, self.level)
        elif dl is not None and dl.kind == "neutral" and abs(dl.c) >= 1:
            cand = Candidate(v, p, "neutral", math.inf, False, None, self.level)
        elif not cl.stability.stable:
            cand = Candidate(v, p, "unstable", math.inf, False, None, self.level)
        else:
            t, uniform = self.grids[cl.is_integer_order]
            step = _StepY(cl) if self._y_only(cl) else cl.step
            try:
                r = step(t)
            except ImproperSystemError:  # U(s)/s improper: u has derivatives of impulses
                r = None
        if r is None:
            cand = Candidate(v, p, "improper", math.inf, False, None, self.level)
        elif r is not False:
            _, ry, ru = r  # the 1-D output and control effort
            m = step_metrics(r.t, ry, ru, uniform, r.impulse_u, breaks=self.breaks)
            if not cl.is_integer_order:  # (integer order: a uniform grid of step <= 2.5 ms)
                if isinstance(step, _StepY):
                    m["peak_u"] = math.nan  # not computed (not constrained); not refined
                refine_extrema(step, r.t, ry, ru, m)
            if dl is None:
                m["stability_margin"] = float(cl.stability.margin)
            else:  # the decay rate of the slowest characteristic root (no Matignon margin)
                poles = np.asarray(cl.stability.poles)
                m["spectral_abscissa"] = float(np.max(poles.real)) if poles.size else -math.inf
            m["response_error"] = float(max(np.max(r.error_y), np.max(r.error_u[t > 0])))
            if any(self.constraints.get(k) is not None for k in LOWER_BOUNDS):
                from ..exact._loop_margins import margins

                mg = margins(C2 * C1 * self.G, modulus_margin=False)  # exact, with the delay
                m["phase_margin"], m["delay_margin"] = float(mg.pm_deg), float(mg.dm)
            value, feas = self.penalised(m)
            cand = Candidate(v, p, "ok", value, feas, m, self.level)
        self.cache[key] = cand
        self.history.append(cand)
        return cand

    # -- continuous search for one v ---------------------------------------------------------
    def optimise(self, v: tuple[int, ...], starts: Sequence[Mapping], maxfev: int,
                 simplex_scale: float = 1.0) -> Candidate:
        names = CONTROLLERS[self.kind]
        cands = [self.evaluate(v, s) for s in starts]
        best0 = min(cands, key=lambda c: c.value)
        x0_params = starts[cands.index(best0)]
        if not math.isfinite(best0.value) or maxfev <= 0:
            return best0
        x0, bounds, scale = [], [], []
        for k in names:
            val = float(x0_params[k])
            if k in ("lam", "mu"):
                x0.append(val)
                bounds.append(ORDER_BOUNDS)
                scale.append(None)
            else:
                x0.append(math.log(val))
                bounds.append((math.log(val / GAIN_RANGE), math.log(val * GAIN_RANGE)))
                scale.append("log")

        def to_params(x):
            return {k: (math.exp(xi) if sc == "log" else xi) for k, xi, sc in zip(names, x, scale)}

        def f(x):
            return self.evaluate(v, to_params(x)).value

        x0 = np.asarray(x0)
        simplex = [x0]
        for i, sc in enumerate(scale):
            xi = x0.copy()
            if sc == "log":
                xi[i] = max(xi[i] - simplex_scale * SIMPLEX_LOG_STEP, bounds[i][0])
            else:
                step = simplex_scale * SIMPLEX_ORDER_STEP
                xi[i] = xi[i] + (step if xi[i] < 1.5 else -step)
            simplex.append(xi)
        minimize(f, x0, method="Nelder-Mead", bounds=bounds,
                 options={"maxfev": maxfev, "xatol": 1e-3, "fatol": 1e-6, "adaptive": True,
                          "initial_simplex": np.array(simplex)})
        return self.best(v)

    def best(self, v=None) -> Candidate:
        pool = [c for c in self.history if v is None or c.v == v]
        if not pool:
            raise ValueError("no candidate evaluated")  # pragma: no cover
        return min(pool, key=_rank)


class _StepY:
    """``step(t)`` of a fractional loop with ``y`` only (``u = 0``, no impulse): the screening
    step when no constraint reads ``u`` -- half the inversions of :meth:`ClosedLoop.step`,
    same poles (those of the loop's stability test) and the same exact method."""

    def __init__(self, cl):
        self.cl = cl

    def __call__(self, t):
        from ..exact._fractf import FracTF
        from ..responses._loop import ClosedLoopResponse
        from ..responses._poles import principal_poles
        from ..responses._timeresp import invert_fractf, step

        zero = np.zeros(t.shape)
        if self.cl.delay_loop is not None:  # T = L0 exp(-tau s)/(1 + L0 exp(-tau s)), exact
            ry = step(self.cl.gang_of_four()[3], t)
            return ClosedLoopResponse(t, ry.outputs, zero, 0.0, ry.error_estimate, zero,
                                      ry.method)
        T = self.cl.T
        if T.den.is_integer_order:  # as ClosedLoop.step
            poles, cut = principal_poles(T.den)
        else:
            poles, cut = np.asarray(self.cl.stability.poles, dtype=complex), True
        ry = invert_fractf(FracTF(T.num, T.den.shift(1)), t, poles=poles, cut=cut)
        return ClosedLoopResponse(t, ry.outputs, zero, 0.0, ry.error_estimate, zero, "contour")


def _delay_breaks(tau: float, horizon: float) -> np.ndarray:
    """``k tau`` in ``(0, horizon)`` (the first ``MAX_BREAKS``), each with the float just
    below it: where a delayed loop's step is not smooth (``y'`` jumps at ``tau`` in a
    retarded loop of relative degree 1) or jumps (a neutral loop: by ``(-1)**(k+1) c**k``),
    so that the quadrature nodes hold both one-sided values. None without a delay."""
    if not tau:
        return np.zeros(0)
    k = np.arange(1, min(math.floor(horizon / tau), MAX_BREAKS) + 1)
    kt = k[k * tau < horizon] * tau
    return np.sort(np.concatenate([kt, np.nextafter(kt, 0.0)]))


#: Most dead times whose breakpoints enter a design grid (a quarter of its 1200 intervals;
#: the kinks of later round trips are smoother by one derivative each in a retarded loop).
MAX_BREAKS = 300


def _cache_key(v: tuple[int, ...], params: Mapping) -> tuple:
    """Cache key: ``v`` and the parameters to 12 significant digits (not decimals: gains of a
    plant with a large gain, e.g. 1e-12, all rounded to 0 decimals and hit one entry)."""
    return v, tuple(float(f"{float(x):.12g}") for x in params.values())


def _rank(c: Candidate):
    """Feasible first, then by penalised value."""
    return (not c.feasible, c.value)


def _screen(job):
    """Executor task: optimise one v tuple; returns (best, history)."""
    ev, v, starts, maxfev = job
    ev = copy.copy(ev)  # own history and cache (serial runs share the parent object)
    ev.history = []
    ev.cache = {}
    ev.optimise(v, starts, maxfev)
    return ev.history


# ---------------------------------------------------------------------------------------------
# public API



def _finish(ev: _Evaluator, G, zeros, kind, objective, constraints, warn: bool = True,
            screened=()) -> Design:
    pool = [c for c in ev.history if c.status == "ok" and c.grid == "fine"]
    if not pool:
        raise ValueError(
            "design: every candidate was unstable, improper or above max_degree; give a "
            "stabilising start (start={...}) or a smaller v"
        )
    best = min(pool, key=_rank)
    if not best.feasible and warn:
        warnings.warn(
            f"design: no candidate met the constraints {constraints}; returning the least "
            f"infeasible one ({best.metrics})", InfeasibleDesignWarning, stacklevel=3)
    if warn and not math.isfinite(best.metrics["settling_time"]):
        warnings.warn(
            f"design: the best design has not settled (2 % band) within the horizon "
            f"{ev.horizon:g} s, so its ITAE/IAE describe a truncated response; give a longer "
            f"horizon=", AccuracyWarning, stacklevel=3)
    C2, params = _controller(kind, best.params, best.v)
    return Design(G=G, zeros=tuple(float(z) for z in zeros), v=best.v, controller=kind,
                  params=params, C2=C2, C1=ev.canceller(best.v), metrics=dict(best.metrics),
                  horizon=ev.horizon, objective=objective, constraints=dict(constraints),
                  feasible=best.feasible, history=tuple(screened) + tuple(ev.history))


def evaluate_design(G, v, C2params: Mapping, controller: str = "pd", *,
                    horizon: float | None = None, constraints=None) -> Design:
    """Exact metrics of one given design (no search), as a :class:`Design`.

    Parameters
    ----------
    G : FracTF or control.TransferFunction
    v : int or sequence of int
        Cancellation degrees.
    C2params : dict
        Controller parameters, exactly those of ``controller``, e.g.
        ``{"kp": 0.1, "kd": 0.5}`` for ``"pd"``; FOPID orders ``lam``, ``mu``
        are used exactly (``Fraction`` or a short decimal such as 0.5).
    controller, horizon, constraints
        As in :func:`design`.

    Raises
    ------
    fracapprox.UnstableSystemError
        The loop is unstable (exact test), or, with a dead time, of neutral type with
        ``|L0(inf)| >= 1`` (unstable for every delay).
    """
    from ..exceptions import UnstableSystemError

    H, zeros = _check_plant(G, controller)
    vt = _check_v_arg(v, len(zeros))
    paper = _paper_start(H)
    cons = _check_constraints(constraints)
    if not isinstance(C2params, Mapping) or set(C2params) != set(CONTROLLERS[controller]):
        raise ValueError(f"C2params: controller {controller!r} needs exactly the parameters "
                         f"{CONTROLLERS[controller]}, got {C2params!r}")
    p = {}
    for k, x in C2params.items():
        if k in ("lam", "mu"):
            try:
                p[k] = exponent(x)
            except (TypeError, ValueError) as exc:
                raise type(exc)(f"C2params[{k!r}]: {exc}") from exc
        else:
            p[k] = _real(x, f"C2params[{k!r}]")
    if horizon is not None:
        hz = _check_horizon(horizon)
    elif paper is not None:
        hz = paper[2]
    else:  # the loop's own scale (fracapprox.tuning._horizon), dead time included
        from ._horizon import default_horizon

        hz = default_horizon(H, _controller(controller, p, vt)[0]
                             * partial_cancel(H, vt, zeros=zeros)[0])
    ev = _Evaluator(H, zeros, controller, "itae", cons, hz, 10**9, 0.0)
    c = ev.evaluate(vt, p)
    if c.status == "improper":
        raise ImproperSystemError(
            f"C2params: with v={vt} the control effort of {controller} {p} contains derivatives "
            f"of impulses (U(s)/s improper); lower the derivative order mu or raise v")
    if c.status == "neutral":  # raises UnstableSystemError with the reason (|L0(inf)| >= 1)
        from ..exact._delay import delay_loop

        delay_loop(H, _controller(controller, p, vt)[0] * ev.canceller(vt))
    if c.status == "unstable":
        loop = closed_loop(H, _controller(controller, p, vt)[0] * ev.canceller(vt))
        raise UnstableSystemError(f"the loop with v={vt}, {controller} {p} is unstable",
                                  poles=loop.stability.unstable_poles)
    return _finish(ev, H, zeros, controller, "itae", cons, warn=False)


def paper_design(example: int) -> Design:
    """The paper's design of Example 1 (``v = 20``, ``0.1 + 0.5 s``) or 2 (``v = 5``,
    ``5 + 2 s``) with its exact metrics on the default horizon (60 s / 10 s)."""
    if example == 1:
        return evaluate_design(plants.example1(), 20, {"kp": 0.1, "kd": 0.5})
    if example == 2:
        return evaluate_design(plants.example2(), 5, {"kp": 5.0, "kd": 2.0})
    raise ValueError(f"example must be 1 or 2 (the paper's examples), got {example!r}")
