"""Automatic design: cancellation degrees ``v_i`` and controller ``C2`` for the paper's loop.

The loop is the paper's Fig. 1/2: ``r -> C2 -> C1 -> G -> y`` with unity
feedback, ``C1 = 1 / prod_i Q_{z_i, v_i}`` the partial canceller of the real
right-half-plane zeros ``z_i`` of ``G`` (one integer ``v_i >= 1`` per zero,
dissimilar degrees allowed, Section II of the paper) and ``C2`` a PD, PI, PID or
FOPID controller. ``G`` may have a dead time ``G = G0 exp(-tau s)``: the zeros are
those of ``G0`` (the delay has none) and every stage below is exact with the delay.
The paper picks ``v`` and ``C2`` "by a simple trial and
error"; :func:`design` searches them.

Method
------
* **Candidate evaluation (exact).** For given ``(v, params)`` the loop is
  built exactly (:func:`fracapprox.closed_loop`); its stability is decided
  first by the exact test (:func:`fracapprox.stability`, Matignon on
  ``w = s**(1/N)``): an unstable candidate is **rejected, not simulated**.
  With a dead time the loop is kept by its parts (``L0 = C2 C1 G0``, ``tau``): its
  stability is the argument principle on ``D0 + N0 exp(-tau s)``
  (:func:`fracapprox.exact._delay_roots.delay_stability`), its step the series in
  ``exp(-s tau)`` and the characteristic roots' residues
  (:mod:`fracapprox.responses._delay_loop`); a candidate of neutral type with
  ``|L0(inf)| >= 1`` (an ideal PD with ``v = 1`` on a plant of relative degree 1 and
  ``|kd G0 s|`` at high frequency ``>= 1``) is unstable for every delay and rejected
  (``"neutral"``); an improper ``L0`` (advanced type) is ``"improper"``. The
  metrics' grid gets the times ``k tau`` as quadrature breakpoints (``y'`` has
  kinks there).
  A stable one gets its exact step response ``y`` and control effort ``u``
  on :func:`fracapprox.tuning._objectives.time_grid` (``[0, horizon]``) and the
  metrics of :mod:`fracapprox.tuning._objectives` (ITAE, IAE, undershoot,
  overshoot, 2 % settling time, peak ``|u|`` over ``t >= horizon / 6000`` (0.01 s
  on Example 1's 60 s), ``inf``
  with an impulse in ``u``); the extrema (undershoot, overshoot, peak ``u``)
  of fractional loops are refined between samples
  (:func:`fracapprox.tuning._objectives.refine_extrema`) so that a bound holds
  between grid points too.
  Candidates whose Matignon polynomial would exceed ``max_degree`` in ``w``
  (large ``lcm(v_i)``), or whose canceller would have more than
  ``MAX_CANCELLER_TERMS`` products of terms (``prod(v_i)``, e.g. ``v = 25`` for each
  of Example 2's three zeros), are skipped (recorded in the history).
* **Constraints** (``constraints=``): ``undershoot`` (default 0.01),
  ``overshoot``, ``peak_u``, ``settling_time``, ``phase_margin`` (degrees,
  :func:`fracapprox.margins` of ``L = C2 C1 G``, with its dead time) and
  ``delay_margin`` (s, a lower bound: :attr:`fracapprox.Margins.dm`, the extra dead
  time the loop tolerates). They enter the search as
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
* **Coarse to fine.** Steps 1-3 (screening, dissimilar moves, polish) run on a
  coarse grid (``COARSE_UNIFORM = 240`` uniform intervals and ``COARSE_EARLY = 40``
  early samples instead of 1200 and 120; the extrema behind the constraints refined
  between samples as on the fine grid; ``y`` alone when no constraint reads ``u``:
  half the inversions). Then the best coarse candidates of ``PROMOTE = 3``
  distinct degree tuples are re-evaluated on the fine grid of
  :func:`~fracapprox.tuning._objectives.time_grid`, and the best of those is polished
  there (``FINE_POLISH_MAXFEV = 60`` Nelder-Mead evaluations, at most
  ``polish_maxfev``, from a simplex ``FINE_SIMPLEX_SCALE = 0.02`` times the search's,
  started at the best penalised value so that a coarse optimum on an active bound is
  moved back inside it rather than lost). The returned design, its metrics and its
  feasibility are always those of a fine-grid evaluation (``Candidate.grid``); the
  coarse candidates are kept in the history first.
* **Cache and vectorisation.** Every evaluation is cached by ``(v, params
  rounded to 12 significant digits)`` (per grid); cancellers ``C1`` are cached by
  ``v`` and shared by both grids; each exact response is evaluated for all its
  times at once (vectorised contour sums). The search runs with one BLAS thread
  (:mod:`fracapprox._shared.blas`: its products are small, and spinning threads
  slowed them on a loaded machine).

Reference: F. Merrikh-Bayat and F. Bayat, partial cancellation of NMP zeros
(``shared/paper.md``): Example 1 (``v = 20``, ``C2 = 0.1 + 0.5 s``) and
Example 2 (``v = 5``, ``C2 = 5 + 2 s``) are the starting designs.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence

import numpy as np

from .._shared.blas import single_thread_blas
from .._shared.progress import Reporter, check_progress
from ..exact._cancellation import check_v
from ..exact._matignon import warm_roots
from ._candidates import (
    DEFAULT_V_VALUES,
    FINE_POLISH_MAXFEV,
    FINE_SIMPLEX_SCALE,
    MAX_DEGREE,
    PENALTY_FACTOR,
    PROMOTE,
    Design,
    _check_constraints,
    _check_horizon,
    _check_plant,
    _check_v_arg,
    _controller,
    _full_start,
    _paper_start,
    _seeds,
)
from ._evaluator import _cache_key, _Evaluator, _finish, _rank, _screen
from ._executor import sweep
from ._horizon import default_horizon
from ._objectives import OBJECTIVES, objective_value

__all__ = ["design"]


def design(G, controller: str = "pd", v=None, objective: str = "itae", constraints=None, *,
           horizon: float | None = None, start: Mapping | None = None,
           v_values: Sequence[int] = DEFAULT_V_VALUES, dissimilar: bool = True,
           maxfev: int = 40, polish_maxfev: int = 120, max_degree: int = MAX_DEGREE,
           executor=None, progress=None) -> Design:
    """Search the cancellation degrees and controller gains of the paper's loop.

    Parameters
    ----------
    G : FracTF or control.TransferFunction
        Integer-order plant with real right-half-plane zeros, optionally with a dead
        time (``fa.delay(tau) * G0``, ``fa.frac(G0, delay=tau)``), kept exactly.
    controller : {"pd", "pi", "pid", "fopid"}
        ``C2``: ``kp + kd s`` (ideal, as in the paper), ``kp + ki/s``,
        ``kp + ki/s + kd s``, or ``kp + ki/s**lam + kd s**mu``. With a dead time an
        ideal PD and ``v = 1`` make the loop neutral (rejected when ``|L0(inf)| >= 1``);
        the canceller (``v >= 2``) or a PI makes ``L0`` strictly proper (retarded).
    v : None, int or sequence of int
        ``None``: search the degrees (module docstring); an int or a tuple
        (one per zero, in the descending order of :func:`fracapprox.nmp_zeros`):
        fixed degrees, only ``C2`` is searched.
    objective : {"itae", "iae", "settling_time"}
        Metric of the exact step response to minimise.
    constraints : dict, optional
        Bounds on ``undershoot`` (fraction, default 0.01), ``overshoot``
        (fraction), ``peak_u``, ``settling_time`` (s), ``phase_margin``
        (deg, lower bound) and ``delay_margin`` (s, lower bound); ``None`` for no bound.
    horizon : float, optional
        Time window ``[0, horizon]`` of the metrics (s). Default: the paper's
        (60 s for Example 1, 10 s for Example 2); for other plants three times the 2 %
        settling time of the starting loop ``C2(start) C1(v0)`` (the paper's windows are
        2.0 and 2.8 times its designs'), found from its rightmost characteristic root
        ``sigma`` and dead time ``tau`` (first window ``4 (tau + ln(50)/|sigma|)``,
        doubled until the start settles in its first half;
        :mod:`fracapprox.tuning._horizon`), so at least ``3 tau``. It is
        the design's time scale: every time of the evaluation grid, the peak-effort
        window (``horizon / 6000``) and the settling-time floor are fractions of it
        (:mod:`fracapprox.tuning._objectives`), so the plant ``G(s/k)`` with the
        horizon ``horizon / k`` gives the same design with times divided by ``k``.
    start : dict, optional
        Starting controller parameters (default: the paper's ``C2`` for its
        plants; required otherwise). Missing ``ki`` defaults to ``kp/100``,
        ``lam``, ``mu`` to 1. ``v0``, the degrees of the start, is ``v`` when given,
        else the paper's, else the middle of ``v_values``.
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
    progress : bool, callable or None
        Progress of the whole run in objective evaluation budgets (start, screening,
        polish, fine stage; :mod:`fracapprox._shared.progress`), with a total fixed from
        the start; the dissimilar-degree moves, whose number the search finds, are
        reported as stages (``"dissimilar move k: v=(...)"``) that add no units.
        ``True`` a bar on a terminal, plain lines in a log; a callable gets
        ``{"desc", "done", "total", "stage"}``; ``False`` nothing. Default (``None``):
        shown when ``sys.stderr`` is a terminal.

    Examples
    --------
    >>> import fracapprox as fa
    >>> s = fa.s
    >>> G = fa.delay(1.0) * (1 - s / 2) / ((s + 1) * (0.5 * s + 1))
    >>> d = fa.design(G, "pi", v=1, start={"kp": 0.3, "ki": 0.1}, maxfev=4,
    ...               polish_maxfev=0, progress=False)  # doctest: +SKIP
    >>> d.loop().stability.stable  # doctest: +SKIP
    True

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
    vals = tuple(sorted({check_v(x, "v_values") for x in v_values}))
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
    st = _full_start(controller, start if start is not None else paper[1])
    v0 = vfix or ((paper[0],) * len(zeros) if paper else (vals[len(vals) // 2],) * len(zeros))
    hz = _horizon(H, zeros, controller, v0, st, horizon, paper)
    maxfev, polish_maxfev, max_degree = int(maxfev), int(polish_maxfev), int(max_degree)
    if progress is None:
        progress = _on_terminal()
    check_progress(progress)
    # every stage's budget is known here, so the total is fixed from the start: the
    # dissimilar-degree moves (their number depends on the search) are reported as stages
    fine_budget = min(FINE_POLISH_MAXFEV, polish_maxfev if vfix is None
                      else maxfev + polish_maxfev)
    rep = Reporter(progress, 2 + (maxfev if vfix else len(vals) * maxfev) + polish_maxfev
                   + fine_budget + PROMOTE, "design")

    ev = _Evaluator(H, zeros, controller, objective, cons, hz, max_degree, None)
    # small dense algebra throughout (fracapprox._shared.blas); each candidate's Matignon roots
    # start the next one's (certified Aberth iteration, else the companion matrix)
    with single_thread_blas(), warm_roots():
        c0 = ev.evaluate(v0, st)
        ref = objective_value(c0.metrics, objective, hz) if c0.status == "ok" else math.nan
        ev.weight = PENALTY_FACTOR * (ref if math.isfinite(ref) and ref > 0 else hz)
        ev.cache.clear()
        ev.history.clear()
        rep.update(1, stage="start")
        cev = _search(ev.coarse(), vfix, vals, zeros, st, maxfev, polish_maxfev, executor,
                      rep, dissimilar)
        _refine(ev, cev, st, fine_budget)
        rep.update(fine_budget + PROMOTE, stage="fine grid")
        out = _finish(ev, H, zeros, controller, objective, cons, screened=cev.history)
    rep.update(1, stage="done")
    rep.close()
    return out


def _horizon(H, zeros, controller, v0, st, horizon, paper) -> float:
    """``horizon`` checked, else the paper's, else :func:`~fracapprox.tuning._horizon.\
default_horizon` of the starting loop ``C2(start) C1(v0)``."""
    if horizon is not None:
        return _check_horizon(horizon)
    if paper is not None:
        return paper[2]
    from ..exact._cancellation import partial_cancel

    C1 = partial_cancel(H, v0, zeros=zeros)[0]
    return default_horizon(H, _controller(controller, st, v0)[0] * C1)


def _on_terminal() -> bool:
    """Progress by default when stderr is a terminal (not in scripts, tests or CI logs)."""
    import sys

    try:
        return bool(sys.stderr.isatty())
    except (AttributeError, ValueError):
        return False


def _search(ev, vfix, vals, zeros, st, maxfev, polish_maxfev, executor, rep, dissimilar):
    """The search of the module docstring on ``ev``'s grid; returns ``ev`` (its history)."""
    if vfix is not None:
        ev.optimise(vfix, _seeds(st), maxfev + polish_maxfev)
        rep.update(maxfev + polish_maxfev, stage=f"v={vfix}")
        return ev
    # 1. screen uniform degrees
    jobs = [(ev, (vi,) * len(zeros), _seeds(st), maxfev) for vi in vals]
    screened = (lambda info: rep.update(maxfev, stage="screening v")) if rep.active else False
    for hist in sweep(_screen, jobs, executor=executor, progress=screened, desc="design v"):
        for c in hist:
            key = _cache_key(c.v, c.params)
            if key not in ev.cache:
                ev.cache[key] = c
                ev.history.append(c)
    best = ev.best()
    # 2. dissimilar degrees: coordinate search from the best uniform tuple
    if dissimilar and len(zeros) > 1:
        improved, moves = True, 0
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
                    moves += 1
                    rep.update(0, stage=f"dissimilar move {moves}: v={vt}")
                    cand = ev.optimise(vt, [best.params] + _seeds(st), maxfev)
                    if _rank(cand) < _rank(best):
                        best, improved = cand, True
    # 3. polish
    ev.optimise(best.v, [best.params], polish_maxfev)
    rep.update(polish_maxfev, stage="polish")
    return ev


def _refine(ev, cev, st, maxfev: int) -> None:
    """Fine stage: the best coarse candidates of ``PROMOTE`` distinct ``v`` on the fine grid,
    then a short fine polish (``maxfev``: ``FINE_POLISH_MAXFEV``, at most ``polish_maxfev``)
    of the best of them."""
    ok = sorted((c for c in cev.history if c.status == "ok"), key=_rank)
    promoted, seen = [], set()
    for c in ok:
        if c.v not in seen:
            seen.add(c.v)
            promoted.append(c)
        if len(promoted) == PROMOTE:
            break
    for c in promoted:
        ev.evaluate(c.v, c.params)
    if not any(c.status == "ok" for c in ev.history):  # nothing stable: the start, fine
        ev.evaluate(promoted[0].v if promoted else cev.history[0].v, st)
        return
    # start from the best penalised value, feasible or not: a coarse optimum on an active
    # bound (undershoot 0.99999 %) may exceed it by 1e-5 on the fine grid; the small-simplex
    # polish moves it back inside, where a feasible but worse v would otherwise win
    start = min((c for c in ev.history if c.status == "ok"), key=lambda c: c.value)
    ev.optimise(start.v, [start.params], maxfev, simplex_scale=FINE_SIMPLEX_SCALE)
