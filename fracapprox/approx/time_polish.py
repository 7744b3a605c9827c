"""Time-domain polish of a loop-weighted fit: minimax of the simulated step errors.

The frequency-domain loop fit (:mod:`.loop_fit`) minimises a certified bound on
``sup_t |y_a - y|``; the bound is an L1 norm of ``|dT(jw)| / w`` and sits 1.0-3.6x above
the step error the loop really shows. The polish minimises that error itself:

    min_x  max( max_i |y_a(t_i; x) - y(t_i)|,  max_{t_i >= t_u} |u_a(t_i; x) - u(t_i)| )

over the approximant's parameters ``x``: log pole positions (``log(-p)`` of a real pole,
``log(-Re p)`` and ``log(Im p)`` of a pair), residues and, for a biproper fit, the direct
term. ``y``/``u`` are the exact fractional loop's responses (:func:`fracapprox.closed_loop`,
computed once), ``y_a``/``u_a`` the python-control loop (:mod:`.loop_sim`), stepped by
its eigen-decomposition (:func:`.loop_sim.modal_step`, python-control's ``forced_response``
when that is ill-conditioned). Method: a
sequential linear programme with a trust region (the classical minimax Gauss-Newton
method; Madsen, "An algorithm for minimax solution of overdetermined systems of
non-linear equations", IMA J. Appl. Math. 16, 1975), each LP solved by HiGHS
(``scipy.optimize.linprog``):

1. Jacobian of the sampled errors on the LP's rows (step 2) by forward differences (one
   loop simulation per parameter at those times only, step ``1e-6`` for a log pole
   position and ``1e-6 max(u_k, |x_k|)`` for a residue or direct term, ``u_k`` the
   variable's natural size, :meth:`.polish_problem.Params.typical`: the steps follow the
   loop's scale),
   columns scaled to unit max norm;
2. LP: minimise ``z`` subject to ``|e + J dx| <= z`` at the local maxima of ``|e|`` above
   ``ACTIVE_FRACTION max |e|`` (with ``PEAK_NEIGHBOURS`` samples either side) and about
   ``SPREAD_ROWS`` others, the linearised
   phase constraint ``Re(C1a(jw)/C1(jw)) >= m`` on ``PHASE_POINTS`` frequencies over
   ``wc 1e-8 .. wc 1e8`` (``m = min(PHASE_MARGIN, q_min / 2)`` of the start), the
   relative degree kept (``d`` of a biproper fit keeps its sign or becomes 0, the leading
   numerator coefficient of a strictly proper fit keeps its sign or becomes 0; a relative
   degree 2 fit may become relative degree 1 if 1 is within 1 of C1's, as in the loop
   fit's candidates; fits of relative degree > 2 are not polished), ``|dx| <= Delta e_max``
   and the poles' moduli (and imaginary parts) within the phase grid;
3. the step is taken only if the simulated objective decreases and the new model is
   stable and minimum phase (computed zeros) with a stable loop; ``Delta`` grows (x2)
   when the gain is at least 3/4 of the LP's prediction, shrinks (x1/2 below 1/4, x0.3
   on a rejected step).

Samples: ``COARSE_POINTS`` uniform times on ``[0, horizon]`` plus a fine segment (step
``min(horizon / FINE_DIVISIONS, t_u / 10)``) on ``[0, max(horizon / 80, 50 t_u)]``, where
the responses move fastest (the u window opens at ``t_u``). The polish is local: it
keeps the loop fit's structure (order, pole types, relative degree) and starts from it.
Its result carries no new certificate of its own; :func:`.loop_fit.loop_weighted_fit`
recomputes the certified bound of the polished model.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.optimize import linprog

from ..exact.fractf import FracTF
from .polish_problem import COARSE_POINTS, FINE_DIVISIONS, Params, Problem, polish_grid
from .result import Approximation

__all__ = ["polish_in_time", "polish_grid", "COARSE_POINTS", "FINE_DIVISIONS", "POLISH_PERIODS"]

#: Without a horizon the polish samples [0, POLISH_PERIODS 2 pi / wc] (wc: loop crossover).
POLISH_PERIODS = 2.0
#: Phase-constraint frequencies (over wc 1e-8 .. wc 1e8) and margin on Re(C1a / C1).
PHASE_POINTS, PHASE_DECADES, PHASE_MARGIN = 800, 8.0, 0.02
#: LP rows: the local maxima of |e| above ACTIVE_FRACTION max|e| with PEAK_NEIGHBOURS
#: samples either side, plus about SPREAD_ROWS samples spread evenly.
ACTIVE_FRACTION, PEAK_NEIGHBOURS, SPREAD_ROWS = 0.25, 3, 400
#: Stop when STALL_ITERATIONS steps gained less than STALL_GAIN (relative) together.
STALL_ITERATIONS, STALL_GAIN = 10, 1e-2
#: With a target, stop once the sampled error is <= TARGET_MARGIN target (room for the
#: error between samples).
TARGET_MARGIN = 0.8
#: Trust-region resets (Delta back to 1) after a stall or a rejected step, before stopping.
RESTARTS = 4
#: Forward-difference step (relative to the variable's natural size) and the trust
#: region's floor.
FD_STEP, DELTA_MIN = 1e-6, 1e-6


def _phase(a: Approximation, jw: np.ndarray, c1: np.ndarray) -> np.ndarray:
    return np.real(a(jw) / c1)


def _rows(e: np.ndarray, f: float) -> np.ndarray:
    """LP rows: the samples near the error peaks plus an even spread (module docstring)."""
    ae = np.abs(e)
    peak = np.zeros(e.size, dtype=bool)
    peak[1:-1] = (ae[1:-1] >= ae[:-2]) & (ae[1:-1] >= ae[2:])
    peak[[0, -1]] = True
    peak &= ae >= ACTIVE_FRACTION * f
    keep = peak.copy()
    for k in range(1, PEAK_NEIGHBOURS + 1):  # a peak moves by a sample or two per step
        keep[:-k] |= peak[k:]
        keep[k:] |= peak[:-k]
    keep[::max(1, e.size // SPREAD_ROWS)] = True
    return keep


def _lp_step(e, J, Q, q, marg, delta, f, params: Params, x, lead_sign, fixed_lead,
             log_range):
    """One trust-region LP (module docstring, step 2): the scaled step or None."""
    m = x.size
    scale = 1.0 / np.maximum(np.max(np.abs(J), axis=0), 1e-300)
    Js, Qs = J * scale, Q * scale
    ones = np.ones((e.size, 1))
    A = [np.hstack([Js, -ones]), np.hstack([-Js, -ones]),
         np.hstack([-Qs, np.zeros((Q.shape[0], 1))])]
    b = [-e, e, q - marg]
    A_eq = b_eq = None
    if not params.biproper:
        g = params.lead_row() * scale
        if fixed_lead:  # relative degree 2: the s^(n-1) coefficient stays 0
            A_eq, b_eq = np.r_[g, 0.0][None, :], [0.0]
        else:  # relative degree 1 (or 2 -> 1): it keeps the sign of C1's leading coefficient
            A.append(np.r_[-lead_sign * g, 0.0][None, :])
            b.append([lead_sign * (params.lead_row() @ x)])
    bounds = [(-delta * f, delta * f)] * m + [(0.0, None)]
    for k in range(params.nr + 2 * params.nc):  # log |pole| parts stay in the phase grid
        lo, hi = ((v - x[k]) / scale[k] for v in log_range)
        bounds[k] = (max(-delta * f, lo), min(delta * f, hi))
    if params.biproper:  # d keeps the sign of C1's leading coefficient (d = 0 allowed)
        lo, hi = -delta * f, delta * f
        lim = -x[-1] / scale[-1]
        bounds[m - 1] = (max(lo, lim), hi) if lead_sign > 0 else (lo, min(hi, lim))
    res = linprog(np.r_[np.zeros(m), 1.0], A_ub=np.vstack(A), b_ub=np.concatenate(b),
                  A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs")
    if res.status != 0:
        return None, None
    return scale * res.x[:m], float(res.x[-1])


def polish_in_time(a: Approximation, C1: FracTF, G, C2, *, outputs=("y", "u"),
                   horizon: float, u_t_min: float, wc: float, iterations: int = 150,
                   target: float | None = None) -> tuple[Approximation, dict]:
    """Minimax of the sampled closed-loop step errors from the loop fit ``a`` (module doc).

    Parameters
    ----------
    a : Approximation
        Stable, minimum-phase start (the frequency-domain loop fit).
    C1 : FracTF
        The exact canceller.
    G, C2
        Integer-order plant and controller of the loop ``r -> C2 -> C1 -> G``.
    outputs : tuple of {"y", "u"}
        Errors minimised (``u`` for ``t >= u_t_min``).
    horizon, u_t_min : float
        Sampled window ``[0, horizon]`` and start of the u window (s).
    wc : float
        The loop's crossover (rad/s): centre of the phase-constraint grid.
    iterations : int
        Most LP steps. When ``STALL_ITERATIONS`` steps together gained less than
        ``STALL_GAIN`` (relative), or no step is accepted, the trust region is reset
        (``Delta = 1``), at most ``RESTARTS`` times; then the polish stops.
    target : float, optional
        Stop once the sampled error is ``<= TARGET_MARGIN target``.

    Returns
    -------
    (Approximation, dict)
        The polished model (``a`` itself if no step was accepted) and a record:
        ``start`` and ``error`` (largest sampled error before and after), ``errors``
        (per output), ``iterations``, ``restarts``, ``history`` (sampled error and trust
        radius after each step), ``simulations``, ``samples``, ``time_s``.
    """
    t0 = time.perf_counter()
    prob = Problem(G, C2, C1, outputs, horizon, u_t_min)
    lead_sign = float(np.sign(C1.num.leading_coefficient / C1.den.leading_coefficient))
    degree = a.info.get("relative_degree")
    if degree is None:  # from the model: biproper, or a vanishing s^(n-1) coefficient
        lead = abs(np.sum(a.residues).real)
        degree = 0 if a.direct != 0.0 else (2 if lead <= 1e-12 * np.sum(np.abs(a.residues))
                                            else 1)
    rho = float(C1.relative_degree)
    # a relative degree 2 fit may become 1 (leading coefficient leaves 0 with its sign)
    # when 1 is within 1 of C1's relative degree, as the loop fit's candidates are
    biproper, fixed_lead = int(degree) == 0, int(degree) >= 2 and not abs(rho - 1) < 1
    if int(degree) > 2:
        record = {"outputs": tuple(outputs), "horizon": horizon, "iterations": 0,
                  "simulations": 0, "start": float("nan"), "error": float("nan"),
                  "skipped": f"relative degree {degree} > 2 (the polish keeps at most one "
                             f"vanishing numerator coefficient)", "time_s": 0.0}
        return a, record
    params = Params(a, biproper)
    w = np.geomspace(wc * 10**-PHASE_DECADES, wc * 10**PHASE_DECADES, PHASE_POINTS)
    jw = 1j * w
    c1 = np.asarray(C1(jw), dtype=complex)
    x = params.pack(a)
    log_range = (float(np.log(w[0])), float(np.log(w[-1])))
    start = params.model(x)
    e = prob.errors(start)
    record = {"outputs": tuple(outputs), "horizon": horizon, "samples": int(
        sum(t.size for t in prob.grids)), "iterations": 0, "simulations": 1}
    if e is None:
        record.update(start=float("inf"), error=float("inf"), time_s=time.perf_counter() - t0)
        return a, record
    f = f0 = float(np.max(np.abs(e)))
    q = _phase(start, jw, c1)
    marg = min(PHASE_MARGIN, 0.5 * float(np.min(q)))
    delta, best, restarts = 1.0, a, 0
    trace, history = [f], [(f, delta)]
    for it in range(iterations):
        if target is not None and f <= TARGET_MARGIN * target:
            break
        if len(trace) > STALL_ITERATIONS and f > (1 - STALL_GAIN) * trace[-1 - STALL_ITERATIONS]:
            if restarts >= RESTARTS:
                break
            restarts, delta, trace = restarts + 1, 1.0, [f]  # stalled: trust region reset
        m = x.size
        rows = _rows(e, f)  # the Jacobian is simulated on the LP's rows only
        unit, n_log = params.typical(x), params.nr + 2 * params.nc
        er = e[rows]
        J = np.empty((er.size, m))
        Q = np.empty((w.size, m))
        ok = True
        for k in range(m):
            # log pole positions: an absolute step (they are relative already)
            h = FD_STEP * (1.0 if k < n_log else max(unit[k], abs(x[k])))
            xk = x.copy()
            xk[k] += h
            mk = params.model(xk)
            ek = prob.errors(mk, rows)
            record["simulations"] += 1
            if ek is None:
                ok = False
                break
            J[:, k] = (ek - er) / h
            Q[:, k] = (_phase(mk, jw, c1) - q) / h
        if not ok:
            break
        accepted = False
        while delta >= DELTA_MIN:
            dx, pred = _lp_step(er, J, Q, q, marg, delta, f, params, x, lead_sign, fixed_lead,
                                log_range)
            if dx is None:
                delta *= 0.3
                continue
            xn = x + dx
            an = params.model(xn)
            en = prob.errors(an) if an.is_minimum_phase else None
            record["simulations"] += 1
            fn = float(np.max(np.abs(en))) if en is not None else np.inf
            if fn < f:
                gain = (f - fn) / max(f - pred, 1e-300)
                delta = delta * 2.0 if gain > 0.75 else (delta if gain > 0.25 else delta * 0.5)
                x, e, f, best = xn, en, fn, an
                q = _phase(an, jw, c1)
                accepted = True
                break
            delta *= 0.3
        record["iterations"] = it + 1
        trace.append(f)
        history.append((f, delta))
        if not accepted:
            if restarts >= RESTARTS:
                break
            restarts, delta, trace = restarts + 1, 1.0, [f]
    per = {}
    k0 = 0
    for t, sel in zip(prob.grids, prob.sel):
        for o in [o for o in ("y", "u") if o in outputs]:  # Problem.errors' stacking order
            n = t.size if o == "y" else int(np.count_nonzero(sel))
            per[o] = max(per.get(o, 0.0), float(np.max(np.abs(e[k0:k0 + n]))) if n else 0.0)
            k0 += n
    record.update(start=f0, error=f, errors=per, restarts=restarts, history=history,
                  time_s=time.perf_counter() - t0)
    return best, record
