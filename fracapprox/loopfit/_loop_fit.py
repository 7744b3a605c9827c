"""Loop-weighted fit of a canceller: minimise the closed-loop step error, not the band error.

With ``eps = C1a/C1 - 1`` the step error of the loop obeys
``|dy(t)| <= (1/pi) int |T S_a| |eps| d(ln w)`` (:mod:`._loop_weight`), and the
control effort after the window ``t >= t_u`` is weighted by ``|U S_a|`` below
``1/t_u`` and by ``|U S_a| / (w t_u)`` above (the integration-by-parts bound
of :mod:`._loop_weight`). The fit minimises the largest of these weighted
integrals over the chosen outputs:

1. grid: 40 points per decade over ``[wc 1e-4, wc 1e4]`` (``wc`` the loop's
   crossover), up to ``max(wc 1e4, 10 / t_u)`` with ``u``, plus ``w = 0`` and
   three decades of constraint-only points either side (minimum phase);
2. poles: vector fitting with Lawson reweighting
   (:func:`fracapprox.approx._relocate.relocate_poles`, its Lawson phase stopped after
   ``LAWSON_PATIENCE`` steps without a gain, as ``method="optimal"``) on the
   relative error weighted by
   ``(|T S_a| + |U S_a|_window)``, kept within a decade of the grid;
3. residues: the SOCP of :func:`._loop_convex.fit_loop_residues` (weighted minimax or
   weighted L1 of ``eps``, minimum phase and small-gain constraints);
4. ``S_a`` is re-evaluated with the new fit and steps 2-3 repeated
   (``iterations``, default 2, starting from ``S_a = S``); the iterate with the
   smallest weighted objective that is stable and minimum phase ends the round;
5. rounds, each judged by its certified bounds (:func:`._loop_weight.loop_error_bound`,
   the larger of ``bound_y`` and ``bound_u`` over the outputs), the best kept:
   with y and u, ``BALANCE_ROUNDS`` minimax rounds in which ``wu`` is rescaled by
   ``(bound_u / bound_y) (obj_y / obj_u)`` (the objectives made to weigh the two outputs
   as their bounds do; a fixed ``|T S_a| + |U S_a|`` sum left one output 2-3x over the
   other); with ``norm="auto"`` (default) one more round with the L1 norm (from the best
   round's weights; on the paper's loops neither norm wins every order: Example 2,
   y alone, 5 states: minimax 2.5e-3, L1 1.5e-3; Example 1, 4 states: 0.97e-3 / 1.07e-3).

6. with an integer-order ``G`` and ``C2`` without dead time (``polish="auto"``; a delayed
   loop is not simulated, ``info["polish"]["skipped"]`` says so), the chosen fit is polished in
   time (:mod:`._time_polish`: a minimax of the simulated step errors over poles, residues
   and direct term, stable and minimum phase, by SQP) over ``[0, horizon]``, or without a
   horizon over ``POLISH_PERIODS`` periods of the crossover or ``SETTLE_COVER`` times the
   exact loop's settling time, whichever is longer; its certified bounds are recomputed
   and the polished model is kept only if no output's bound exceeds the largest finite
   bound of the unpolished fit.

The result's ``.error`` is a :class:`LoopFitError`: the band error plus the
loop bound (:func:`._loop_weight.loop_error_bound`).

References
----------
B. Gustavsen, A. Semlyen, "Rational approximation of frequency domain responses by vector
fitting", IEEE Trans. Power Delivery 14(3):1052-1061, 1999.
C. L. Lawson, Contributions to the Theory of Linear Least Maximum Approximation, PhD
thesis, UCLA, 1961 (the reweighting towards a minimax fit).
S. Boyd, L. Vandenberghe, Convex Optimization, Cambridge University Press, 2004, sec. 4.4.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from fractions import Fraction

import numpy as np

from .._shared.blas import single_thread_blas
from ..approx._convex import PoleBasis
from ..approx._grid import ERROR_POINTS, log_grid
from ..approx._relocate import initial_poles, relocate_poles
from ..approx._result import Approximation, LoopFitError, approximation_error
from ..exceptions import ImproperSystemError
from ..responses._loop import closed_loop
from ..responses._step_grid import settling_time
from ._loop_args import LOOP_NORMS, OUTPUTS, check_fit_args
from ._loop_convex import LEAD_FLOOR, fit_loop_residues, mp_margin_deg
from ._loop_weight import (
    DEFAULT_U_T_MIN,
    LoopData,
    LoopErrorBound,
    loop_error_bound,
    u_error_bound,
)
from ._time_polish import POLISH_PERIODS, polish_in_time
from ._u_window import u_window_start

__all__ = ["loop_weighted_fit", "LoopFitError", "OUTPUTS", "LOOP_NORMS", "POLISH_PERIODS"]

#: Grid: points per decade, decades around the crossover, decades above 1/t_u for u,
#: constraint-only decades beyond each end (and their density).
_PPD, _DECADES, _U_DECADES, _EXT_DECADES, _EXT_PPD = 40, 4.0, 1.0, 3.0, 8
#: The default band (for the band error and the initial poles): where the weight is at
#: least this fraction of its maximum.
_BAND_LEVEL = 1e-3
#: Relative floor of the pole-relocation weight (outside the loop's band).
VF_FLOOR = 1e-3
#: The Lawson phase of each pole relocation stops after this many steps without a gain
#: (``patience`` of :func:`fracapprox.approx._relocate.relocate_poles`): on Example 1
#: (orders 4-10, y and u)
#: every relocation's best poles came within its first 8 Lawson steps, and the steps
#: after them (up to 40) only wandered, chaotically, without ever winning; stopping
#: halves the relocation's cost and gives the same poles.
LAWSON_PATIENCE = 10
#: y and u: rounds of the balance between the two outputs' weights (each round one fit
#: and its certified bounds; ``wu`` rescaled by the ratio of the bounds to the
#: objectives, at most ``BALANCE_STEP`` times per round); the round with the smallest
#: larger bound wins.
BALANCE_ROUNDS, BALANCE_STEP = 3, 10.0


def _grid(wc: float, u_t_min: float, with_u: bool):
    w_lo = wc * 10**-_DECADES
    w_hi = wc * 10**_DECADES
    if with_u:
        w_hi = max(w_hi, 10**_U_DECADES / u_t_min)
    n = int(np.ceil(_PPD * np.log10(w_hi / w_lo))) + 1
    w_fit = np.geomspace(w_lo, w_hi, n)
    ne = int(_EXT_PPD * _EXT_DECADES)
    below = np.geomspace(w_lo * 10**-_EXT_DECADES, w_lo, ne + 1)[:-1]
    above = np.geomspace(w_hi, w_hi * 10**_EXT_DECADES, ne + 1)[1:]
    w_all = np.concatenate([[0.0], below, w_fit, above])
    fit = np.zeros(w_all.size, dtype=bool)
    fit[1 + below.size:1 + below.size + w_fit.size] = True
    dlnw = np.log(w_fit[1] / w_fit[0])
    return w_all, fit, dlnw


def _weights(loop: LoopData, w_all, fit, dlnw, outputs, u_t_min, approx, horizon=None,
             u_scale=1.0):
    wy = np.zeros(w_all.size)
    wu = np.zeros(w_all.size)
    w = w_all[fit]
    ts, us = loop.sensitivity_weights(w, approx)
    trap = np.full(w.size, dlnw)
    trap[[0, -1]] *= 0.5
    if horizon is not None:
        # errors for t <= horizon: |sin(w t)| <= w t makes the weight min(1, w horizon)
        trap = trap * np.minimum(1.0, w * horizon)
    if "y" in outputs:
        wy[fit] = np.abs(ts) * trap / np.pi
    if "u" in outputs:
        wu[fit] = u_scale * np.abs(us) * np.minimum(1.0, 1.0 / (w * u_t_min)) * trap / np.pi
    bad = ~np.isfinite(wy) | ~np.isfinite(wu)
    wy[bad] = 0.0
    wu[bad] = 0.0
    return wy, wu


def _relocate(poles, w, h, comb, floor, vf_iterations, lawson_iterations):
    """Pole relocation on the relative error weighted by ``comb`` (+ ``floor`` max)."""
    wt = (comb + floor * np.max(comb)) / np.abs(h)
    p, _ = relocate_poles(poles, 1j * w, h, wt / np.max(wt), vf_iterations=vf_iterations,
                          lawson_iterations=lawson_iterations, patience=LAWSON_PATIENCE)
    return p


def _clip_poles(p: np.ndarray, lo: float, hi: float) -> np.ndarray:
    r = np.abs(p)
    k = np.clip(r, lo, hi) / np.where(r > 0, r, 1.0)
    return p * k


@dataclass(frozen=True)
class _Problem:
    """The fit's fixed data: the exact loop, its grid, ``C1`` there, and the options."""

    ld: LoopData
    s_all: np.ndarray  # j w on the whole grid (w = 0, constraint-only decades, fit band)
    h_all: np.ndarray  # C1 there
    absT: np.ndarray  # |T| of the exact loop there (small-gain constraint)
    k_inf: float  # C1 ~ k_inf s^-rho at infinity
    w_top: float
    rho: Fraction  # relative degree of C1
    outputs: tuple[str, ...]
    w_all: np.ndarray
    fit: np.ndarray  # mask of the weighted band in w_all
    dlnw: float
    u_t_min: float
    band: tuple[float, float]
    horizon: float | None


@dataclass(frozen=True)
class _Candidate:
    """A stable, minimum-phase iterate: its weighted objective and what it was made of."""

    value: float  # the larger weighted objective over the outputs
    approx: Approximation
    iteration: tuple[int, int]  # (round, iteration)
    degree: int  # relative degree imposed
    wy: np.ndarray  # the weights with its S_a (the next iterate's)
    wu: np.ndarray
    objective: dict  # per output


@dataclass(frozen=True)
class _Round:
    """The best candidate of a round and its certified bound."""

    score: float  # the larger certified bound over the outputs
    candidate: _Candidate
    bound: LoopErrorBound
    index: int
    u_scale: float


def _try(candidates, it, best, history, pb: _Problem, wy, wu, norm, u_scale):
    """Residue SOCPs for (poles, relative degree) candidates; the best stable MP one wins."""
    for poles, r in candidates:
        try:
            x, sinfo = fit_loop_residues(
                poles, pb.s_all, pb.h_all, wy, wu, pb.absT, rel_degree=r,
                lead_sign=float(np.sign(pb.k_inf)),
                lead_floor=LEAD_FLOOR * abs(pb.k_inf) * pb.w_top ** float(r - pb.rho),
                mp_margin_deg=mp_margin_deg(float(pb.rho), r), kind=norm)
        except ValueError as exc:
            history.append({"iteration": it, "relative_degree": r, "failed": str(exc)})
            continue
        p, res, d = PoleBasis(poles).unpack(x)
        a = Approximation.from_pole_residue(p, res, d, band=pb.band, method="loop",
                                            warn=False)
        wy_a, wu_a = _weights(pb.ld, pb.w_all, pb.fit, pb.dlnw, pb.outputs, pb.u_t_min, a,
                              pb.horizon, u_scale)
        eps = np.abs(a(pb.s_all) / pb.h_all - 1.0)
        obj = {"y": float(wy_a @ eps), "u": float(wu_a @ eps)}
        value = max(obj[o] for o in pb.outputs)
        ok = a.is_stable and a.is_minimum_phase
        history.append({"iteration": it, "relative_degree": r, "objective": obj,
                        "u_scale": u_scale,
                        "minimum_phase": a.is_minimum_phase,
                        "solve_time_s": sinfo["solve_time_s"], "status": sinfo["status"],
                        "solver_settings": sinfo["solver_settings"]})
        if ok and (best is None or value < best.value):
            best = _Candidate(value, a, it, r, wy_a, wu_a, obj)
    return best


def _pipeline(poles, u_scale, norm, iterations, degrees, history, pb: _Problem, rnd,
              vf_iterations, lawson_iterations, pole_range) -> _Candidate | None:
    """Steps 2-4 of the module docstring from ``poles``: the best stable MP iterate or None."""
    wy, wu = _weights(pb.ld, pb.w_all, pb.fit, pb.dlnw, pb.outputs, pb.u_t_min, None,
                      pb.horizon, u_scale)
    w_fit, h_fit = pb.w_all[pb.fit], pb.h_all[pb.fit]
    best = None
    for it in range(iterations):
        comb = (wy + wu)[pb.fit]
        # first iterate: also with a floor that keeps some poles where the weight is small
        # (the phase constraint needs the model to follow C1 everywhere within 85 deg)
        floors = (0.0, VF_FLOOR) if best is None else (0.0,)
        for f in floors:
            start = _clip_poles(_relocate(poles, w_fit, h_fit, comb, f, vf_iterations,
                                          lawson_iterations), *pole_range)
            candidates = [(start, r_) for r_ in (degrees if best is None else [best.degree])]
            best = _try(candidates, (rnd, it), best, history, pb, wy, wu, norm, u_scale)
        if best is None:
            continue
        # next iterate: S_a of the best fit so far, its poles as the start
        poles, wy, wu = best.approx.poles, best.wy, best.wu
    return best


#: Without a horizon the polish window covers the exact loop's 2 % settling time this many
#: times over (and at least ``POLISH_PERIODS`` periods of the crossover).
SETTLE_COVER = 1.25


def _polish_span(ld, horizon):
    """The polish window (s) and how it was chosen."""
    if horizon is not None:
        return float(horizon), "the horizon"
    span = POLISH_PERIODS * 2 * np.pi / ld.wc
    try:
        ts = settling_time(closed_loop(ld.G, ld.C2 * ld.C1).T)
    except (ValueError, ArithmeticError) as exc:
        return span, (f"{POLISH_PERIODS:g} periods of the crossover (the exact loop's "
                      f"settling time is unknown: {exc})")
    if SETTLE_COVER * ts > span:
        return SETTLE_COVER * ts, (f"{SETTLE_COVER:g} x the exact loop's 2 % settling "
                                   f"time {ts:.4g} s")
    return span, (f"{POLISH_PERIODS:g} periods of the crossover (covers {SETTLE_COVER:g} x "
                  f"the exact loop's settling time {ts:.4g} s)")


def _report_start(rec):
    """A polish not kept: ``errors`` are the returned (unpolished) model's, the polished
    candidate's move to ``rejected_errors``."""
    if "start_errors" in rec:
        if "errors" in rec:
            rec["rejected_errors"] = rec["errors"]
        rec["errors"] = rec["start_errors"]


def _polish(a, bound, C1, G, C2, ld, outputs, horizon, u_t_min, iterations, target,
            progress=None):
    """Step 6: the polished model and its certified bound, or ``a`` if it did not help."""
    span, why = _polish_span(ld, horizon)
    try:
        # one BLAS thread: the polish's path amplifies any difference in the last digits,
        # and a threaded product (its exact references, its Jacobians' time sums) rounds
        # differently with another thread count (1 and 2 threads were 1 % apart)
        with single_thread_blas():
            b, rec = polish_in_time(a, C1, G, C2, outputs=outputs, horizon=span,
                                    u_t_min=u_t_min, wc=ld.wc, iterations=iterations,
                                    target=target, progress=progress)
    except ImproperSystemError as exc:  # the loop cannot be realised: frequency fit only
        return a.replace(info={**a.info, "polish": {
            "kept": False, "skipped": f"the loop cannot be simulated: {exc}"}}), bound
    rec["window"] = why
    rec["bound_y_unpolished"], rec["bound_u_unpolished"] = bound.y, bound.u
    if b is a or not rec["error"] < rec["start"]:
        rec["kept"] = False
        _report_start(rec)
        return a.replace(info={**a.info, "polish": rec}), bound
    nb = loop_error_bound(ld, b, u_t_min=u_t_min, horizon=horizon, with_u="u" in outputs)
    # the polish judges samples of [0, span]; the certificate covers every t (or the
    # horizon): a polished model is kept only if no output's certified bound exceeds the
    # largest finite bound of the unpolished fit (or its own, if that is larger): the
    # minimax may trade the outputs below that level, but comparing only the largest
    # bounds let y's grow tenfold under an infinite u bound
    old = {o: getattr(bound, o) for o in outputs}
    finite = [v for v in old.values() if np.isfinite(v)]
    top = max(finite) if finite else np.inf
    grew = [f"{o}: {getattr(nb, o):.3g} > {max(old[o], top):.3g}" for o in outputs
            if not getattr(nb, o) <= max(old[o], top)]
    if grew:
        rec["kept"] = False
        rec["not_kept"] = (f"the polished model's certified bound exceeds the unpolished "
                           f"fit's ({'; '.join(grew)})")
        _report_start(rec)
        return a.replace(info={**a.info, "polish": rec}), bound
    rec["kept"] = True
    return b.replace(info={**b.info, **a.info, "polish": rec}), nb


def loop_weighted_fit(C1, order: int, loop, *, outputs=OUTPUTS,
                      u_t_min: float | None = DEFAULT_U_T_MIN,
                      norm: str = "auto", band=None, iterations: int = 2, widen: float = 3.0,
                      vf_iterations: int = 10, lawson_iterations: int = 20,
                      horizon: float | None = None, target: float | None = None,
                      polish="auto", polish_iterations: int = 300,
                      progress=None) -> Approximation:
    """Loop-weighted, stable, minimum-phase approximation of the canceller ``C1`` (module doc).

    Parameters
    ----------
    C1 : FracTF
        The exact canceller (analytic and zero-free in the right half-plane).
    order : int
        Number of states; at least the relative degree ``round(rho)`` of ``C1``.
    loop : (G, C2)
        Plant and controller of the loop ``r -> C2 -> C1 -> G -> y``.
    outputs : tuple of {"y", "u"}
        Outputs whose errors are minimised (the largest of their certified bounds).
    u_t_min : float, optional
        Start (s) of the window after which ``u`` is judged; default the loop's own
        ``U_T_MIN_CROSSOVER / wc`` (:mod:`fracapprox.loopfit._u_window`).
    norm : {"auto", "l1", "minimax"}
        Weighted L1 of ``eps`` (the bound itself) or weighted minimax; ``"auto"``
        (default): both, the one with the smaller certified bound kept (step 5).
    band : (wb, wh), optional
        Band of the reported band error and of the initial poles; default: where the
        weight exceeds 1e-3 of its maximum.
    iterations : int
        Outer iterations (``S_a`` re-evaluated from the previous iterate).
    widen, vf_iterations, lawson_iterations
        As for ``method="optimal"``.
    horizon : float, optional
        Judge the errors over ``0 <= t <= horizon`` only (s): the weights get the factor
        ``min(1, w horizon)`` (``|sin(w t)| <= w t``) and the reported bound is the one for
        ``0 <= t <= horizon``. Default: all ``t``.
    target : float, optional
        Stop the rounds of step 5 as soon as one's certified bound is ``<= target``
        (:func:`fracapprox.choose_order` passes its ``tol``); default: all rounds.
    polish : {"auto", True, False}
        Step 6: polish the chosen fit in time (:mod:`._time_polish`, a minimax of the
        simulated step errors over ``[0, horizon]``, or without a horizon over the longer of
        ``[0, POLISH_PERIODS 2 pi / wc]`` and ``SETTLE_COVER`` times the exact loop's 2 %
        settling time, ``info["polish"]["window"]`` says which); ``"auto"`` (default) when
        ``G`` and ``C2`` are integer-order (the loop can be simulated). The polished model
        is kept if its simulated error is smaller and no output's recomputed certified
        bound exceeds the largest finite bound of the unpolished fit (or that output's
        own, if larger); ``info["polish"]["not_kept"]`` says when not, and then
        ``errors`` are the unpolished model's (the candidate's: ``rejected_errors``).
    progress : callable, optional
        Called as ``progress(stage, done, total, detail)``: ``stage`` is
        ``"frequency fit"`` (after each round, ``detail`` its certified bound) or
        ``"polish"`` (after each step, ``detail`` the sampled error).
    polish_iterations : int
        Most SQP steps of the polish (it usually stops earlier, when its model predicts
        no further gain; ``info["polish"]["stopped"]`` says why).

    Returns
    -------
    Approximation
        ``method="loop"``; ``.error`` is a :class:`LoopFitError`; ``.info`` records the
        grid, the norm, the outputs, the objective of every iterate, the polish
        (``info["polish"]``: sampled errors before and after, iterations, simulations, the
        bounds of the unpolished fit) and the fit time.

    Raises
    ------
    ValueError
        Bad ``outputs``/``norm``/``order``, an unstable exact loop, or no stable
        minimum-phase iterate (the SOCP infeasible for every iterate).
    """
    t_start = time.perf_counter()
    outputs, n, iterations, G, C2, u_t_min, horizon, target, polish = check_fit_args(
        C1, order, loop, outputs, norm, iterations, u_t_min, horizon, target, polish)
    rho = Fraction(C1.relative_degree)
    if rho < 0:
        raise ValueError(f"C1 is improper (relative degree {rho}); loop-weighted fits "
                         f"approximate proper cancellers")
    # integer relative degrees within 1 of rho keep the argument-principle certificate
    degrees = sorted({r for r in (math.floor(rho), math.ceil(rho)) if abs(rho - r) < 1})
    degrees = [r for r in degrees if r <= n]
    if not degrees:
        raise ValueError(f"order must be >= {math.floor(rho)} (the relative degree the fit "
                         f"takes from C1, whose relative degree is {rho}), got {n}")
    ld = LoopData(G, C2, C1)
    if u_t_min is None:  # the loop's own window, as fracapprox.compare's default
        u_t_min = u_window_start(ld.wc)
    w_all, fit, dlnw = _grid(ld.wc, u_t_min, "u" in outputs)
    s_all = 1j * w_all
    h_all = np.asarray(C1(s_all), dtype=complex)
    if not np.all(np.isfinite(h_all)) or np.any(h_all == 0):
        raise ValueError("C1 must be finite and non-zero on the imaginary axis (w >= 0)")
    absT = np.abs(ld.exact(w_all)["T"])
    absT[~np.isfinite(absT)] = 1.0
    k_inf = C1.num.leading_coefficient / C1.den.leading_coefficient
    w_top = float(w_all[-1])
    wy, wu = _weights(ld, w_all, fit, dlnw, outputs, u_t_min, None, horizon)
    if band is None:
        comb = wy + wu
        sig = w_all[comb >= _BAND_LEVEL * np.max(comb)]
        band = (float(sig[0]), float(sig[-1]))
    w_fit = w_all[fit]
    p_lo, p_hi = w_fit[0] / 10, w_fit[-1] * 10
    history: list = []
    pb = _Problem(ld=ld, s_all=s_all, h_all=h_all, absT=absT, k_inf=float(k_inf),
                  w_top=w_top, rho=rho, outputs=outputs, w_all=w_all, fit=fit, dlnw=dlnw,
                  u_t_min=u_t_min, band=band, horizon=horizon)
    p0 = initial_poles(band, n, widen)
    main = "minimax" if norm == "auto" else norm
    # y and u: the weights of the two outputs are balanced against their certified bounds
    rounds = [main] * (BALANCE_ROUNDS if len(outputs) > 1 else 1)
    if norm == "auto":
        rounds.append("l1")
    u_scale, chosen, poles = 1.0, None, p0
    for k, kind in enumerate(rounds):
        if kind != main:  # the other norm: from the best round's weights and poles
            u_scale = chosen.u_scale if chosen is not None else 1.0
            poles = (chosen.candidate.approx.poles if (chosen is not None and len(outputs) > 1)
                     else p0)
        best = _pipeline(poles, u_scale, kind, iterations, degrees, history, pb, k,
                         vf_iterations, lawson_iterations, (p_lo, p_hi))
        if best is None:
            continue
        bound = loop_error_bound(ld, best.approx, u_t_min=u_t_min, horizon=horizon,
                                 with_u="u" in outputs)
        score = max(bound.y if o == "y" else bound.u for o in outputs)
        history.append({"round": k, "norm": kind, "u_scale": u_scale, "bound_y": bound.y,
                        "bound_u": bound.u, "score": score})
        if progress is not None:
            progress("frequency fit", k + 1, len(rounds), score)
        if chosen is None or score < chosen.score:
            chosen = _Round(score, best, bound, k, u_scale)
        if target is not None and score <= target:
            break
        if k + 1 < len(rounds) and rounds[k + 1] == main:
            obj = best.objective
            if not (np.isfinite(bound.u) and bound.u > 0 and bound.y > 0 and obj["u"] > 0
                    and obj["y"] > 0):
                continue
            # scale wu so that the ratio of the two objectives is that of the two bounds
            f = (bound.u / bound.y) * (obj["y"] / obj["u"])
            u_scale *= float(np.clip(f, 1 / BALANCE_STEP, BALANCE_STEP))
            poles = best.approx.poles
    if chosen is None:
        raise ValueError(f"loop-weighted fit of order {n}: no stable minimum-phase iterate "
                         f"({history[-1] if history else 'no iterations'}); try another order")
    best, bound, best_round = chosen.candidate, chosen.bound, chosen.index
    a = best.approx.replace(info={**best.approx.info, "relative_degree": best.degree})
    if polish == "auto" and (G.delay or C2.delay):
        a = a.replace(info={**a.info, "polish": {
            "kept": False, "skipped": f"dead time exp(-{G.delay + C2.delay:g} s): "
                                      f"python-control cannot simulate the loop "
                                      f"(frequency-domain fit only, certified by the "
                                      f"delay-exact bound)"}})
    elif polish is True or (polish == "auto" and G.is_integer_order and C2.is_integer_order):
        hook = None if progress is None else (
            lambda k, n_, f: progress("polish", k, n_, f))
        a, bound = _polish(a, bound, C1, G, C2, ld, outputs, horizon, u_t_min,
                           polish_iterations, target, hook)
    elif polish == "auto":
        a = a.replace(info={**a.info, "polish": {
            "kept": False, "skipped": "fractional G or C2: python-control cannot simulate "
                                      "the loop (frequency-domain fit only)"}})
    if "u" not in outputs:  # the u bound of the chosen fit only, without the split (0.6 s):
        # y-only fits report the integration-by-parts bound; fa.step_error_bound splits
        u, c, u_parts = u_error_bound(ld, a, u_t_min, float(bound.integral.omega[0]),
                                      float(bound.integral.omega[-1]), horizon=horizon,
                                      split=False)
        bound = replace(bound, u=u, u_impulse=c,
                        y_parts={**bound.y_parts, **{f"u_{k}": v for k, v in u_parts.items()}})
    w_err = log_grid(band, ERROR_POINTS)
    base = approximation_error(a(1j * w_err), np.asarray(C1(1j * w_err)), w_err)
    error = LoopFitError(*(getattr(base, f) for f in ("max_db", "w_db", "max_deg", "w_deg",
                                                     "max_rel", "w_rel", "omega")),
                         bound_y=bound.y, bound_u=bound.u, bound=bound)
    return a.replace(error=error, info={
        **a.info, "outputs": outputs, "norm": norm, "horizon": horizon, "u_t_min": u_t_min,
        "polish": a.info.get("polish"), "loop_wc": ld.wc, "grid_points": int(w_all.size),
        "fit_range": (float(w_fit[0]), float(w_fit[-1])), "history": history,
        "best_iteration": best.iteration, "best_round": best_round,
        "fit_time_s": time.perf_counter() - t_start})
