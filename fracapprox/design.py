"""Automatic design: cancellation degrees ``v_i`` and controller ``C2`` for the paper's loop.

The loop is the paper's Fig. 1/2: ``r -> C2 -> C1 -> G -> y`` with unity
feedback, ``C1 = 1 / prod_i Q_{z_i, v_i}`` the partial canceller of the real
right-half-plane zeros ``z_i`` of ``G`` (one integer ``v_i >= 1`` per zero,
dissimilar degrees allowed, Section II of the paper) and ``C2`` a PD, PID or
FOPID controller. The paper picks ``v`` and ``C2`` "by a simple trial and
error"; :func:`design` searches them.

Method
------
* **Candidate evaluation (exact).** For given ``(v, params)`` the loop is
  built exactly (:func:`fracapprox.closed_loop`); its stability is decided
  first by the exact test (:func:`fracapprox.stability`, Matignon on
  ``w = s**(1/N)``): an unstable candidate is **rejected, not simulated**.
  A stable one gets its exact step response ``y`` and control effort ``u``
  on :func:`fracapprox.objectives.time_grid` (``[0, horizon]``) and the
  metrics of :mod:`fracapprox.objectives` (ITAE, IAE, undershoot,
  overshoot, 2 % settling time, peak ``|u|`` over ``t >= 0.01 s``, ``inf``
  with an impulse in ``u``); the extrema (undershoot, overshoot, peak ``u``)
  of fractional loops are refined between samples
  (:func:`fracapprox.objectives.refine_extrema`) so that a bound holds
  between grid points too.
  Candidates whose Matignon polynomial would exceed ``max_degree`` in ``w``
  (large ``lcm(v_i)``) are skipped (recorded in the history).
* **Constraints** (``constraints=``): ``undershoot`` (default 0.01),
  ``overshoot``, ``peak_u``, ``settling_time``, ``phase_margin`` (degrees,
  :func:`fracapprox.margins` of ``L = C2 C1 G``). They enter the search as
  an exact penalty ``value = objective + W sum_k viol_k`` with relative
  violations ``viol_k = max(0, m_k - b_k) / max(b_k, floor_k)`` and ``W =
  PENALTY_FACTOR x`` the objective of the starting design (``x horizon`` when
  the start is unstable); a response still outside the settling band counts as
  ``10 x horizon`` in a settling-time bound. The returned design
  is the best **feasible** candidate of the whole history (the penalty only
  steers the search).
* **Continuous parameters.** Nelder-Mead with bounds
  (:func:`scipy.optimize.minimize`, derivative-free, ``maxfev`` evaluations)
  on ``log`` of the gains (bounds: start / 1e3 .. start x 1e3) and on the FOPID
  orders ``lam, mu`` in ``[0.05, 2]``, from the best of a few seeds (the start
  with its gains scaled by 1, 1/3, 1/10 and its ``kd`` by 1/10, 1/100), initial
  simplex steps of a factor 3 in each gain and 0.2 in each order; the orders
  are rounded to multiples of ``1/N_o`` (``N_o`` the smallest multiple of ``lcm(v_i)`` that is
  ``>= FOPID_ORDER_STEPS``) so that the loop stays commensurate with a
  small Matignon degree.
* **Degrees.** ``v=None``: every uniform ``v`` in ``v_values`` is screened
  (one Nelder-Mead run each, seeded from the user's or the paper's design,
  independently per ``v`` so that the screening parallelises); then, with
  several zeros and
  ``dissimilar=True``, a coordinate search over the integer tuple
  (``v_i +- 1`` moves, ``1 <= v_i <= max(v_values)``) accepts any improving
  move; finally the best candidate is polished (``polish_maxfev``). The
  screening is parallel over ``v`` when an ``executor`` is given
  (:func:`fracapprox.sweep`).
* **Cache and vectorisation.** Every evaluation is cached by ``(v, params
  rounded to 12 significant digits)``; cancellers ``C1`` are cached by ``v``; each exact
  response is evaluated for all ~1300 times at once (vectorised contour sums).
  Cost: ~0.05-0.3 s per candidate on the paper's plants (one core).

Reference: F. Merrikh-Bayat and F. Bayat, partial cancellation of NMP zeros
(``shared/paper.md``): Example 1 (``v = 20``, ``C2 = 0.1 + 0.5 s``) and
Example 2 (``v = 5``, ``C2 = 5 + 2 s``) are the starting designs.
"""

from __future__ import annotations

import copy
import math
import numbers
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
from scipy.optimize import minimize

from . import plants
from ._exponent import exponent
from .canceller import _check_v, nmp_zeros, partial_cancel
from .closedloop import closed_loop
from .controllers import fopid, pid
from .exceptions import AccuracyWarning, ImproperSystemError
from .fractf import FracTF, frac
from .objectives import OBJECTIVES, objective_value, refine_extrema, step_metrics, time_grid
from .sweep import sweep

__all__ = ["Design", "Candidate", "InfeasibleDesignWarning", "design", "evaluate_design",
           "CONTROLLERS", "DEFAULT_CONSTRAINTS", "paper_design"]

#: Parameters of each controller family (``C2``), in optimisation order.
CONTROLLERS = {
    "pd": ("kp", "kd"),
    "pid": ("kp", "ki", "kd"),
    "fopid": ("kp", "ki", "lam", "kd", "mu"),
}
#: Default bounds: initial undershoot <= 1 % of the reference; others unbounded.
DEFAULT_CONSTRAINTS = {"undershoot": 0.01, "overshoot": None, "peak_u": None,
                       "settling_time": None, "phase_margin": None}
#: Penalty weight relative to the starting design's objective (10: a 10 % relative violation
#: costs as much as the whole starting objective, so feasible regions dominate quickly).
PENALTY_FACTOR = 10.0
#: Floors of the relative-violation scales (a bound of 0 still gives a finite scale).
_FLOORS = {"undershoot": 1e-3, "overshoot": 1e-3, "peak_u": 1e-9, "settling_time": 1e-9,
           "phase_margin": 1.0}
#: FOPID orders are rounded to multiples of 1/N_o, N_o >= this (see module docstring).
FOPID_ORDER_STEPS = 10
#: Gains may move this factor away from their start (log bounds).
GAIN_RANGE = 1e3
#: Initial Nelder-Mead simplex: each log-gain lowered by log 3 (a factor 3; scipy's default 5 %
#: of log-gain is far too small a move), each order moved by 0.2.
SIMPLEX_LOG_STEP = math.log(3.0)
SIMPLEX_ORDER_STEP = 0.2
#: Seeds tried before each Nelder-Mead run: the start with its gains scaled by these factors
#: (all gains, then the derivative gain alone), the best evaluated seed starts the run.
SEED_GAIN_FACTORS = (1.0, 1 / 3, 1 / 10)
SEED_KD_FACTORS = (1 / 10, 1 / 100)
#: Bounds of the FOPID orders lam, mu.
ORDER_BOUNDS = (0.05, 2.0)
#: Uniform degrees screened when ``v=None``.
DEFAULT_V_VALUES = (1, 2, 3, 4, 5, 6, 8, 10, 12, 15, 20, 25)
#: Largest Matignon degree in w = s**(1/N) accepted for a candidate loop.
MAX_DEGREE = 400


class InfeasibleDesignWarning(UserWarning):
    """No candidate met every constraint; the design returned is the least infeasible."""


@dataclass(frozen=True)
class Candidate:
    """One evaluated candidate of a search (an entry of :attr:`Design.history`).

    ``status`` is ``"ok"``, ``"unstable"`` (rejected by the exact stability test,
    not simulated), ``"skipped"`` (Matignon degree above ``max_degree``) or
    ``"improper"`` (``U(s)/s`` improper, e.g. a FOPID with ``mu > 2 - 1/v``: ``u``
    would contain derivatives of impulses; rejected).
    ``value`` is the penalised objective (``inf`` unless ``status == "ok"``).
    """

    v: tuple[int, ...]
    params: dict
    status: str
    value: float
    feasible: bool
    metrics: dict | None


@dataclass(frozen=True)
class Design:
    """A designed loop: cancellation degrees, controller and exact step metrics.

    Attributes
    ----------
    G : FracTF
        The plant.
    zeros : tuple of float
        Its cancelled right-half-plane zeros (descending; ``v[i]`` goes with
        ``zeros[i]``).
    v : tuple of int
        Cancellation degrees, one per zero.
    controller : str
        ``"pd"``, ``"pid"`` or ``"fopid"``.
    params : dict
        Controller parameters (``kp``, ``kd``; ``ki``; ``lam``, ``mu`` as
        ``Fraction``).
    C2 : FracTF
        The controller; ``C1`` the canceller; ``C = C2 * C1``.
    metrics : dict
        ``itae``, ``iae``, ``undershoot``, ``overshoot``, ``settling_time``,
        ``peak_u`` (definitions in :mod:`fracapprox.objectives`) on
        ``[0, horizon]``, plus ``itae_error``, ``iae_error`` (quadrature error
        estimates), ``peak_u_time`` (s), ``extrema_refined`` (fractional loops),
        ``response_error`` (largest error estimate of the exact ``y``, ``u``),
        ``phase_margin`` (deg, when constrained) and ``stability_margin``
        (Matignon).
    horizon : float
        End of the time window of the metrics (s).
    objective : str
    constraints : dict
    feasible : bool
        Every constraint is met.
    history : tuple of Candidate
        Every candidate tried, in order (cache hits are not repeated).
    """

    G: FracTF
    zeros: tuple[float, ...]
    v: tuple[int, ...]
    controller: str
    params: dict
    C2: FracTF
    C1: FracTF
    metrics: dict
    horizon: float
    objective: str
    constraints: dict
    feasible: bool
    history: tuple[Candidate, ...] = field(default=(), repr=False)

    @property
    def C(self) -> FracTF:
        """Whole controller ``C2 * C1`` (paper eq. 11)."""
        return self.C2 * self.C1

    def loop(self):
        """The exact closed loop (:func:`fracapprox.closed_loop` of ``G`` and ``C``)."""
        return closed_loop(self.G, self.C)

    def summary(self) -> str:
        """One line: degrees, parameters and metrics."""
        p = ", ".join(f"{k}={float(x):.4g}" for k, x in self.params.items())
        m = self.metrics
        return (f"v={self.v} {self.controller}({p}): ITAE={m['itae']:.4g} IAE={m['iae']:.4g} "
                f"undershoot={100 * m['undershoot']:.2f}% overshoot={100 * m['overshoot']:.1f}% "
                f"settling={m['settling_time']:.3g}s peak_u={m['peak_u']:.4g}")


# ---------------------------------------------------------------------------------------------
# controllers and validation

def _order_steps(v: tuple[int, ...]) -> int:
    n = math.lcm(*v)
    return n * math.ceil(FOPID_ORDER_STEPS / n)


def _round_order(x: float, n: int) -> Fraction:
    k = max(1, round(float(x) * n))
    return Fraction(k, n)


def _controller(kind: str, params: Mapping, v: tuple[int, ...]) -> tuple[FracTF, dict]:
    if kind == "pd":
        p = {"kp": float(params["kp"]), "kd": float(params["kd"])}
        return pid(p["kp"], kd=p["kd"]), p
    if kind == "pid":
        p = {k: float(params[k]) for k in ("kp", "ki", "kd")}
        return pid(p["kp"], p["ki"], p["kd"]), p
    n = _order_steps(v)

    def order(x):  # exact orders (Fraction) are kept; search values (float) go to the grid
        return x if isinstance(x, Fraction) else _round_order(x, n)

    p = {"kp": float(params["kp"]), "ki": float(params["ki"]), "lam": order(params["lam"]),
         "kd": float(params["kd"]), "mu": order(params["mu"])}
    return fopid(p["kp"], p["ki"], p["lam"], p["kd"], p["mu"]), p


def _check_constraints(constraints) -> dict:
    out = dict(DEFAULT_CONSTRAINTS)
    if constraints is None:
        return out
    if not isinstance(constraints, Mapping):
        raise TypeError(f"constraints must be a dict such as {{'undershoot': 0.01}}, got "
                        f"{type(constraints).__name__}")
    for k, b in constraints.items():
        if k not in DEFAULT_CONSTRAINTS:
            raise ValueError(f"constraints: unknown key {k!r}; valid keys are "
                             f"{sorted(DEFAULT_CONSTRAINTS)}")
        if b is not None:
            if isinstance(b, (bool, np.bool_)) or not isinstance(b, numbers.Real) \
                    or not math.isfinite(b) or (b < 0 and k != "phase_margin"):
                raise ValueError(f"constraints[{k!r}] must be a finite number >= 0 or None, "
                                 f"got {b!r}")
            b = float(b)
        out[k] = b
    return out


def _paper_start(G: FracTF) -> tuple[tuple[int, ...], dict, float] | None:
    """The paper's design (v, PD gains, horizon) when ``G`` is one of its plants."""
    for ref, v, kp, kd, horizon in ((plants.example1(), 20, 0.1, 0.5, 60.0),
                                    (plants.example2(), 5, 5.0, 2.0, 10.0)):
        if (G.num.exponents == ref.num.exponents and G.den.exponents == ref.den.exponents
                and np.allclose(G.num.coefficients, ref.num.coefficients, rtol=1e-12)
                and np.allclose(G.den.coefficients, ref.den.coefficients, rtol=1e-12)):
            return v, {"kp": kp, "kd": kd}, horizon
    return None


def _seeds(start: dict) -> list[dict]:
    """The start and scaled variants (``SEED_GAIN_FACTORS``, ``SEED_KD_FACTORS``)."""
    gains = [k for k in start if k not in ("lam", "mu")]
    out = [{k: (x * f if k in gains else x) for k, x in start.items()} for f in SEED_GAIN_FACTORS]
    out += [{**start, "kd": start["kd"] * f} for f in SEED_KD_FACTORS]
    return out


def _real(x, name: str) -> float:
    """``float(x)`` for a real number (not bool), else a TypeError naming the argument."""
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {x!r}")
    return float(x)


def _check_horizon(horizon) -> float:
    h = _real(horizon, "horizon")
    time_grid(h)  # raises the documented "horizon must be a finite time > ..." message
    return h


def _full_start(kind: str, base: Mapping) -> dict:
    if not isinstance(base, Mapping):
        raise TypeError(f"start must be a dict of controller parameters such as "
                        f"{{'kp': 1.0, 'kd': 0.1}}, got {type(base).__name__}")
    p = dict(base)
    if "kp" not in p or "kd" not in p:
        raise ValueError(f"start: needs at least 'kp' and 'kd' (got {sorted(p)})")
    if kind in ("pid", "fopid"):
        p.setdefault("ki", 0.01 * float(p["kp"]))
    if kind == "fopid":
        p.setdefault("lam", 1.0)
        p.setdefault("mu", 1.0)
    extra = set(p) - set(CONTROLLERS[kind])
    if extra:
        raise ValueError(f"start: parameters {sorted(extra)} do not belong to controller "
                         f"{kind!r} (its parameters are {CONTROLLERS[kind]})")
    for k in CONTROLLERS[kind]:
        x = _real(p[k], f"start[{k!r}]")
        if not (math.isfinite(x) and x > 0):
            raise ValueError(f"start[{k!r}] must be a finite number > 0, got {p[k]!r}")
        p[k] = x
    return p


# ---------------------------------------------------------------------------------------------
# the evaluator (picklable: it travels to executor workers)

class _Evaluator:
    def __init__(self, G, zeros, kind, objective, constraints, horizon, max_degree, weight):
        self.G, self.zeros, self.kind = G, tuple(zeros), kind
        self.objective, self.constraints = objective, constraints
        self.horizon, self.max_degree, self.weight = horizon, max_degree, weight
        self.grids = {flag: time_grid(horizon, integer_order=flag) for flag in (False, True)}
        self.cache: dict = {}
        self.cancellers: dict = {}
        self.history: list[Candidate] = []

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
            scale = max(abs(b), _FLOORS[k])
            if k == "phase_margin":
                viol += max(0.0, b - m["phase_margin"]) / scale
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
        C1 = self.canceller(v)
        cl = closed_loop(self.G, C2 * C1)
        D = cl.T.den
        D0 = D.shift(-D.lowest)
        n = math.lcm(*(e.denominator for e in D0.exponents))
        r = False
        if D0.degree * n > self.max_degree:
            cand = Candidate(v, p, "skipped", math.inf, False, None)
        elif not cl.stability.stable:
            cand = Candidate(v, p, "unstable", math.inf, False, None)
        else:
            t, uniform = self.grids[cl.is_integer_order]
            try:
                r = cl.step(t)
            except ImproperSystemError:  # U(s)/s improper: u has derivatives of impulses
                r = None
        if r is None:
            cand = Candidate(v, p, "improper", math.inf, False, None)
        elif r is not False:
            m = step_metrics(r.t, r.y, r.u, uniform, r.impulse_u)
            if not cl.is_integer_order:  # (integer order: a uniform grid of step <= 2.5 ms)
                refine_extrema(cl.step, r.t, r.y, r.u, m)
            m["stability_margin"] = float(cl.stability.margin)
            m["response_error"] = float(max(np.max(r.error_y), np.max(r.error_u[t > 0])))
            if self.constraints.get("phase_margin") is not None:
                from .margins import margins

                m["phase_margin"] = float(margins(C2 * C1 * self.G).pm_deg)
            value, feas = self.penalised(m)
            cand = Candidate(v, p, "ok", value, feas, m)
        self.cache[key] = cand
        self.history.append(cand)
        return cand

    # -- continuous search for one v ---------------------------------------------------------
    def optimise(self, v: tuple[int, ...], starts: Sequence[Mapping], maxfev: int) -> Candidate:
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
                xi[i] = max(xi[i] - SIMPLEX_LOG_STEP, bounds[i][0])
            else:
                xi[i] = xi[i] + (SIMPLEX_ORDER_STEP if xi[i] < 1.5 else -SIMPLEX_ORDER_STEP)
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

def _check_plant(G, controller: str) -> tuple[FracTF, tuple[float, ...]]:
    """The plant as a FracTF and its real RHP zeros, after checking it and ``controller``."""
    H = frac(G)
    if controller not in CONTROLLERS:
        raise ValueError(f"controller must be one of {tuple(CONTROLLERS)}, got {controller!r}")
    if not H.is_proper:
        raise ImproperSystemError(f"G: the plant must be proper (relative degree >= 0) for a "
                                  f"step response, got relative degree {H.relative_degree}")
    zeros = tuple(nmp_zeros(H))
    if not zeros:
        raise ValueError("G: the plant has no real right-half-plane zeros to cancel partially")
    return H, zeros


def _check_v_arg(v, m: int) -> tuple[int, ...] | None:
    if v is None:
        return None
    if isinstance(v, (Sequence, np.ndarray)) and not isinstance(v, str):
        vs = tuple(_check_v(x) for x in v)
        if len(vs) != m:
            raise ValueError(f"v: give one degree per right-half-plane zero ({m}) or one integer, "
                             f"got {len(vs)}")
        return vs
    return (_check_v(v),) * m


def _finish(ev: _Evaluator, G, zeros, kind, objective, constraints, warn: bool = True
            ) -> Design:
    pool = [c for c in ev.history if c.status == "ok"]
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
                  feasible=best.feasible, history=tuple(ev.history))


def design(G, controller: str = "pd", v=None, objective: str = "itae", constraints=None, *,
           horizon: float | None = None, start: Mapping | None = None,
           v_values: Sequence[int] = DEFAULT_V_VALUES, dissimilar: bool = True,
           maxfev: int = 40, polish_maxfev: int = 120, max_degree: int = MAX_DEGREE,
           executor=None, progress: bool = False) -> Design:
    """Search the cancellation degrees and controller gains of the paper's loop.

    Parameters
    ----------
    G : FracTF or control.TransferFunction
        Integer-order plant with real right-half-plane zeros.
    controller : {"pd", "pid", "fopid"}
        ``C2``: ``kp + kd s`` (ideal, as in the paper), ``kp + ki/s + kd s``,
        or ``kp + ki/s**lam + kd s**mu``.
    v : None, int or sequence of int
        ``None``: search the degrees (module docstring); an int or a tuple
        (one per zero, in the descending order of :func:`fracapprox.nmp_zeros`):
        fixed degrees, only ``C2`` is searched.
    objective : {"itae", "iae", "settling_time"}
        Metric of the exact step response to minimise.
    constraints : dict, optional
        Bounds on ``undershoot`` (fraction, default 0.01), ``overshoot``
        (fraction), ``peak_u``, ``settling_time`` (s) and ``phase_margin``
        (deg, lower bound); ``None`` for no bound.
    horizon : float, optional
        Time window ``[0, horizon]`` of the metrics (s). Default: the paper's
        (60 s for Example 1, 10 s for Example 2); required for other plants.
    start : dict, optional
        Starting controller parameters (default: the paper's ``C2`` for its
        plants; required otherwise). Missing ``ki`` defaults to ``kp/100``,
        ``lam``, ``mu`` to 1.
    v_values : sequence of int
        Uniform degrees screened when ``v is None`` (default 1..25, 12 values);
        the dissimilar search stays within ``1 .. max(v_values)``.
    dissimilar : bool
        With several zeros and ``v is None``, also search dissimilar degrees.
    maxfev, polish_maxfev : int
        Nelder-Mead evaluations per degree tuple, and for the final polish.
    max_degree : int
        Candidates whose Matignon polynomial exceeds this degree are skipped.
    executor : concurrent.futures.Executor, optional
        Runs the screening of ``v_values`` in parallel (:func:`fracapprox.sweep`).
    progress : bool
        tqdm progress bar for the screening.

    Returns
    -------
    Design
        The best feasible candidate (``.feasible`` False with an
        :class:`InfeasibleDesignWarning` when none is; an
        :class:`fracapprox.AccuracyWarning` when it has not settled within
        ``horizon``).
    """
    H, zeros = _check_plant(G, controller)
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
    cons = _check_constraints(constraints)
    vfix = _check_v_arg(v, len(zeros))
    if isinstance(v_values, (str, bytes)) or not isinstance(v_values, (Sequence, np.ndarray)):
        raise TypeError(f"v_values must be a sequence of integers >= 1, e.g. (5, 10, 20), got "
                        f"{v_values!r}")
    vals = tuple(sorted({_check_v(x, "v_values") for x in v_values}))
    if not vals:
        raise ValueError("v_values: give at least one degree, e.g. (5, 10, 20)")
    for name, n in (("maxfev", maxfev), ("polish_maxfev", polish_maxfev),
                    ("max_degree", max_degree)):
        if isinstance(n, (bool, np.bool_)) or not isinstance(n, numbers.Integral) or n < 0:
            raise ValueError(f"{name} must be an integer >= 0, got {n!r}")
    paper = _paper_start(H)
    if start is None and paper is None:
        raise ValueError("start: give starting controller parameters for this plant, e.g. "
                         "start={'kp': 1.0, 'kd': 0.1}")
    if horizon is None and paper is None:
        raise ValueError("horizon: give the time window of the metrics (s) for this plant")
    st = _full_start(controller, start if start is not None else paper[1])
    hz = _check_horizon(horizon) if horizon is not None else paper[2]
    maxfev, polish_maxfev, max_degree = int(maxfev), int(polish_maxfev), int(max_degree)
    v0 = vfix or ((paper[0],) * len(zeros) if paper else (vals[len(vals) // 2],) * len(zeros))

    ev = _Evaluator(H, zeros, controller, objective, cons, hz, max_degree, None)
    c0 = ev.evaluate(v0, st)
    ref = objective_value(c0.metrics, objective, hz) if c0.status == "ok" else math.nan
    ev.weight = PENALTY_FACTOR * (ref if math.isfinite(ref) and ref > 0 else hz)
    ev.cache.clear()
    ev.history.clear()

    if vfix is not None:
        ev.optimise(vfix, _seeds(st), maxfev + polish_maxfev)
        return _finish(ev, H, zeros, controller, objective, cons)

    # 1. screen uniform degrees
    jobs = [(ev, (vi,) * len(zeros), _seeds(st), maxfev) for vi in vals]
    for hist in sweep(_screen, jobs, executor=executor, progress=progress, desc="design v"):
        for c in hist:
            key = _cache_key(c.v, c.params)
            if key not in ev.cache:
                ev.cache[key] = c
                ev.history.append(c)
    best = ev.best()
    # 2. dissimilar degrees: coordinate search from the best uniform tuple
    if dissimilar and len(zeros) > 1:
        improved = True
        while improved:
            improved = False
            for i in range(len(zeros)):
                for step in (-1, 1):
                    vi = best.v[i] + step
                    if not 1 <= vi <= max(vals):
                        continue
                    vt = best.v[:i] + (vi,) + best.v[i + 1:]
                    if any(c.v == vt for c in ev.history):
                        continue
                    cand = ev.optimise(vt, [best.params] + _seeds(st), maxfev)
                    if _rank(cand) < _rank(best):
                        best, improved = cand, True
    # 3. polish
    ev.optimise(best.v, [best.params], polish_maxfev)
    return _finish(ev, H, zeros, controller, objective, cons)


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
        The loop is unstable (exact test).
    """
    from .exceptions import UnstableSystemError

    H, zeros = _check_plant(G, controller)
    vt = _check_v_arg(v, len(zeros))
    paper = _paper_start(H)
    if horizon is None and paper is None:
        raise ValueError("horizon: give the time window of the metrics (s) for this plant")
    hz = _check_horizon(horizon) if horizon is not None else paper[2]
    cons = _check_constraints(constraints)
    ev = _Evaluator(H, zeros, controller, "itae", cons, hz, 10**9, 0.0)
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
    c = ev.evaluate(vt, p)
    if c.status == "improper":
        raise ImproperSystemError(
            f"C2params: with v={vt} the control effort of {controller} {p} contains derivatives "
            f"of impulses (U(s)/s improper); lower the derivative order mu or raise v")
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
