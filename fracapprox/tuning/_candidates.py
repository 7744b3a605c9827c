"""Design candidates and results: controller families, constraints, :class:`Design`.

The pieces of :func:`fracapprox.design` that describe *what* is searched
(controller families and their parameters, constraint checks, starting
designs, the :class:`Candidate` and :class:`Design` records); the exact
evaluation is in :mod:`fracapprox.tuning._evaluator` and the search in
:mod:`fracapprox.tuning._search`.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from ..exact import plants
from ..exact._cancellation import check_v, nmp_zeros
from ..exact._controllers import fopid, pid
from ..exact._fractf import FracTF, frac
from ..exceptions import ImproperSystemError
from ..responses._loop import closed_loop
from ._objectives import time_grid

#: Parameters of each controller family (``C2``), in optimisation order.
CONTROLLERS = {
    "pd": ("kp", "kd"),
    "pi": ("kp", "ki"),
    "pid": ("kp", "ki", "kd"),
    "fopid": ("kp", "ki", "lam", "kd", "mu"),
}
#: Default bounds: initial undershoot <= 1 % of the reference; others unbounded.
DEFAULT_CONSTRAINTS = {"undershoot": 0.01, "overshoot": None, "peak_u": None,
                       "settling_time": None, "phase_margin": None, "delay_margin": None}
#: Constraints that are lower bounds (the others are upper bounds).
LOWER_BOUNDS = ("phase_margin", "delay_margin")
#: Penalty weight relative to the starting design's objective (10: a 10 % relative violation
#: costs as much as the whole starting objective, so feasible regions dominate quickly).
PENALTY_FACTOR = 10.0
#: Floors of the relative-violation scales (a bound of 0 still gives a finite scale); the
#: settling-time and delay-margin floors are fractions of the horizon (times of the design's
#: own scale).
_FLOORS = {"undershoot": 1e-3, "overshoot": 1e-3, "peak_u": 1e-9, "settling_time": 1e-9,
           "phase_margin": 1.0, "delay_margin": 1e-9}
#: Constraint floors that are fractions of the horizon.
_TIME_FLOORS = ("settling_time", "delay_margin")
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
#: Screening grid of :func:`fracapprox.design` (coarse-to-fine): uniform intervals and early
#: log-spaced samples on [0, horizon]. 240 intervals (Example 1: 0.25 s) move the ITAE of the
#: paper's loops by < 1e-3 relative (Richardson estimate) -- ranks, not final figures; the
#: extrema behind the constraints are refined between samples as on the fine grid.
COARSE_UNIFORM = 240
COARSE_EARLY = 40
#: Candidates re-evaluated on the fine grid after the coarse search (best of distinct v).
PROMOTE = 3
#: Nelder-Mead evaluations of the final polish on the fine grid (after the coarse polish),
#: from a simplex this fraction of the search's (the coarse optimum is within a few 0.1 % of
#: the fine one; the full factor-3 simplex would leave it): 0.02 -> steps of ~2 % in each gain.
#: 60: Example 1's optimum lies on the undershoot bound, where the simplex creeps; 24 stopped
#: at ITAE 28.3752, 9x the quadrature estimate above 0.1.0's 28.3718; 60 reach 28.3719.
FINE_POLISH_MAXFEV = 60
FINE_SIMPLEX_SCALE = 0.02


class InfeasibleDesignWarning(UserWarning):
    """No candidate met every constraint; the design returned is the least infeasible."""


@dataclass(frozen=True)
class Candidate:
    """One evaluated candidate of a search (an entry of :attr:`Design.history`).

    ``status`` is ``"ok"``, ``"unstable"`` (rejected by the exact stability test,
    not simulated), ``"skipped"`` (Matignon degree above ``max_degree``, or more than
    ``MAX_CANCELLER_TERMS`` products of canceller terms, which
    :func:`fracapprox.partial_cancel` refuses) or
    ``"improper"`` (``U(s)/s`` improper, e.g. a FOPID with ``mu > 2 - 1/v``: ``u``
    would contain derivatives of impulses; with a dead time, an improper ``L0 = C G0``
    is a loop of advanced type; rejected) or ``"neutral"`` (a plant with a dead time
    and a biproper ``L0 = C2 C1 G0`` with ``|L0(inf)| >= 1``, e.g. an ideal PD with
    ``v = 1`` on a plant of relative degree 1 and ``|kd G0(inf) s| >= 1``: a chain of
    characteristic roots tends to ``Re s = ln|L0(inf)|/tau >= 0``, unstable for every
    delay (Bonnet and Partington 2002); rejected, not simulated).
    ``value`` is the penalised objective (``inf`` unless ``status == "ok"``).
    ``grid`` is ``"fine"`` (the metrics' grid, :func:`~fracapprox.tuning._objectives.time_grid`)
    or ``"coarse"`` (the screening grid of :func:`fracapprox.design`, ``COARSE_UNIFORM``
    intervals; ``peak_u`` is ``nan`` there when it is not constrained). The design returned
    is always a ``"fine"`` candidate.
    """

    v: tuple[int, ...]
    params: dict
    status: str
    value: float
    feasible: bool
    metrics: dict | None
    grid: str = "fine"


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
        ``"pd"``, ``"pi"``, ``"pid"`` or ``"fopid"``.
    params : dict
        Controller parameters (``kp``, ``kd``; ``ki``; ``lam``, ``mu`` as
        ``Fraction``).
    C2 : FracTF
        The controller; ``C1`` the canceller; ``C = C2 * C1``.
    metrics : dict
        ``itae``, ``iae``, ``undershoot``, ``overshoot``, ``settling_time``,
        ``peak_u`` (definitions in :mod:`fracapprox.tuning._objectives`) on
        ``[0, horizon]``, plus ``itae_error``, ``iae_error`` (quadrature error
        estimates), ``peak_u_time`` (s), ``extrema_refined`` (fractional loops),
        ``response_error`` (largest error estimate of the exact ``y``, ``u``),
        ``phase_margin`` (deg) and ``delay_margin`` (s, :attr:`fracapprox.Margins.dm`)
        when constrained, and ``stability_margin`` (Matignon; a plant with a dead time:
        ``spectral_abscissa`` instead, the largest real part of the characteristic
        roots, 1/s).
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
    if kind == "pi":
        p = {"kp": float(params["kp"]), "ki": float(params["ki"])}
        return pid(p["kp"], p["ki"]), p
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
                    or not math.isfinite(b) or (b < 0 and k != "phase_margin"):  # pm may be < 0
                raise ValueError(f"constraints[{k!r}] must be a finite number >= 0 or None, "
                                 f"got {b!r}")
            b = float(b)
        out[k] = b
    return out


def _paper_start(G: FracTF) -> tuple[tuple[int, ...], dict, float] | None:
    """The paper's design (v, PD gains, horizon) when ``G`` is one of its plants (with no
    dead time: a delayed plant is another plant, with another time scale)."""
    if G.delay:
        return None
    for ref, v, kp, kd, horizon in ((plants.example1(), 20, 0.1, 0.5, 60.0),
                                    (plants.example2(), 5, 5.0, 2.0, 10.0)):
        if (G.num.exponents == ref.num.exponents and G.den.exponents == ref.den.exponents
                and np.allclose(G.num.coefficients, ref.num.coefficients, rtol=1e-12)
                and np.allclose(G.den.coefficients, ref.den.coefficients, rtol=1e-12)):
            return v, {"kp": kp, "kd": kd}, horizon
    return None


def _seeds(start: dict) -> list[dict]:
    """The start and scaled variants (``SEED_GAIN_FACTORS``, ``SEED_KD_FACTORS``; a PI has
    no derivative gain: the gain factors only)."""
    gains = [k for k in start if k not in ("lam", "mu")]
    out = [{k: (x * f if k in gains else x) for k, x in start.items()} for f in SEED_GAIN_FACTORS]
    if "kd" in start:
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
    if kind == "pi":
        if "kp" not in p:
            raise ValueError(f"start: needs at least 'kp' (got {sorted(p)})")
    elif "kp" not in p or "kd" not in p:
        raise ValueError(f"start: needs at least 'kp' and 'kd' (got {sorted(p)})")
    if kind in ("pi", "pid", "fopid"):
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
        vs = tuple(check_v(x) for x in v)
        if len(vs) != m:
            raise ValueError(f"v: give one degree per right-half-plane zero ({m}) or one integer, "
                             f"got {len(vs)}")
        return vs
    return (check_v(v),) * m


