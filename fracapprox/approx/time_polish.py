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

1. Jacobian of the sampled errors by forward differences (one loop simulation per
   parameter, step ``1e-6 max(1, |x_k|)``), columns scaled to unit max norm;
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
from types import SimpleNamespace

import control
import numpy as np
from scipy.optimize import linprog

from ..exact.fractf import FracTF, frac
from ..responses.loop import closed_loop
from .improper_factors import plant_ss, split_c2, times_polynomial
from .loop_sim import approximated_loop, modal_step, step_on_grid
from .result import Approximation
from .statespace import _modal

__all__ = ["polish_in_time", "polish_grid", "COARSE_POINTS", "FINE_DIVISIONS", "POLISH_PERIODS"]

#: Without a horizon the polish samples [0, POLISH_PERIODS 2 pi / wc] (wc: loop crossover).
POLISH_PERIODS = 2.0
#: Uniform samples on [0, horizon]; step of the fine segment as a fraction of the horizon.
COARSE_POINTS, FINE_DIVISIONS = 4001, 40000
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
#: Forward-difference step (relative, floor 1) and the trust region's floor.
FD_STEP, DELTA_MIN = 1e-6, 1e-6


def polish_grid(horizon: float, u_t_min: float) -> np.ndarray:
    """Sample times of the polish: coarse uniform grid plus a fine start segment."""
    coarse = np.linspace(0.0, horizon, COARSE_POINTS)
    dt = min(horizon / FINE_DIVISIONS, u_t_min / 10.0)
    end = min(max(horizon / 80.0, 50.0 * u_t_min), horizon)
    fine = np.linspace(0.0, end, int(np.ceil(end / dt)) + 1)
    return coarse, fine


class _Params:
    """Pack/unpack of the approximant's parameters (module docstring)."""

    def __init__(self, a: Approximation, biproper: bool):
        p, r = a.poles, a.residues
        self.real = np.abs(p.imag) == 0
        self.upper = p.imag > 0
        self.pr, self.rr = p[self.real].real, r[self.real].real
        self.pc, self.rc = p[self.upper], r[self.upper]
        self.biproper = biproper
        self.band = a.band
        self.nr, self.nc = self.pr.size, self.pc.size

    def pack(self, a: Approximation) -> np.ndarray:
        p, r = a.poles, a.residues
        pr, rr = p[self.real].real, r[self.real].real
        pc, rc = p[self.upper], r[self.upper]
        x = [np.log(-pr), np.log(-pc.real), np.log(pc.imag), rr, rc.real, rc.imag]
        if self.biproper:
            x.append([a.direct])
        return np.concatenate(x)

    def split(self, x: np.ndarray):
        nr, nc = self.nr, self.nc
        k = np.cumsum([0, nr, nc, nc, nr, nc, nc])
        pr = -np.exp(x[k[0]:k[1]])
        pc = -np.exp(x[k[1]:k[2]]) + 1j * np.exp(x[k[2]:k[3]])
        rr = x[k[3]:k[4]]
        rc = x[k[4]:k[5]] + 1j * x[k[5]:k[6]]
        d = float(x[k[6]]) if self.biproper else 0.0
        return pr, pc, rr, rc, d

    def residue_slice(self) -> slice:
        return slice(self.nr + 2 * self.nc, 2 * self.nr + 4 * self.nc)

    def lead_row(self) -> np.ndarray:
        """Row ``g`` with ``g @ x`` = the s^(n-1) numerator coefficient (sum of residues)."""
        g = np.zeros(self.size)
        k = self.nr + 2 * self.nc
        g[k:k + self.nr] = 1.0
        g[k + self.nr:k + self.nr + self.nc] = 2.0  # r + conj(r) = 2 Re r
        return g

    @property
    def size(self) -> int:
        return 2 * self.nr + 4 * self.nc + (1 if self.biproper else 0)

    def model(self, x: np.ndarray) -> Approximation:
        pr, pc, rr, rc, d = self.split(x)
        p = np.concatenate([pr, pc, np.conj(pc)])
        r = np.concatenate([rr, rc, np.conj(rc)])
        return Approximation.from_pole_residue(p, r, d, band=self.band, method="loop",
                                               warn=False)


def _series(first, second):
    """``second * first`` (input into ``first``) of ``(A, B, C, D)`` tuples, in numpy."""
    A1, B1, C1, D1 = first
    A2, B2, C2, D2 = second
    n1, n2 = A1.shape[0], A2.shape[0]
    A = np.block([[A1, np.zeros((n1, n2))], [B2 @ C1, A2]])
    return A, np.vstack([B1, B2 @ D1]), np.hstack([D2 @ C1, C2]), D2 @ D1


class _FastLoop:
    """T and the proper part of U of the approximated loop, built in numpy.

    The same transfer functions as :func:`.loop_sim.approximated_loop` (another
    realisation: ``L = P C1a`` with ``P = N2 (1/D2) G`` folded once), about 10x cheaper to
    build; None from :meth:`systems` when ``P`` is improper (then the python-control loop
    is used).
    """

    def __init__(self, G, C2):
        g = plant_ss(G)
        self.n2, inv_d2 = split_c2(C2)
        P, rem = times_polynomial(control.series(g, inv_d2), self.n2)
        self.proper = not np.any(rem)
        self.P = tuple(np.asarray(m, dtype=float) for m in (P.A, P.B, P.C, P.D))
        self.d2 = tuple(np.asarray(m, dtype=float) for m in (inv_d2.A, inv_d2.B, inv_d2.C,
                                                             inv_d2.D))

    def systems(self, a: Approximation):
        if not self.proper:
            return None
        c1 = tuple(np.asarray(m, dtype=float) for m in _modal(a.poles, a.residues, a.direct))
        A, B, C, D = _series(c1, self.P)
        k = 1.0 / (1.0 + D[0, 0])
        At = A - k * B @ C
        T = SimpleNamespace(A=At, B=k * B, C=k * C, D=k * D)
        S = (At, k * B, -k * C, np.array([[k]]))
        chain = _series(_series(S, c1), self.d2)
        U, _ = times_polynomial(SimpleNamespace(A=chain[0], B=chain[1], C=chain[2],
                                                D=chain[3]), self.n2)
        return T, U


class _Problem:
    """Sampled errors of the approximated loop against the exact one."""

    def __init__(self, G, C2, C1: FracTF, outputs, horizon: float, u_t_min: float):
        self.G, self.C2, self.outputs = G, C2, outputs
        self.fast = _FastLoop(G, C2)
        self.grids = polish_grid(horizon, u_t_min)
        exact = closed_loop(G, frac(C2) * C1)
        self.ref, self.sel = [], []
        for t in self.grids:
            ex = exact.step(t)
            self.ref.append((np.asarray(ex.y, dtype=float), np.asarray(ex.u, dtype=float)))
            self.sel.append(t >= u_t_min)

    def errors(self, a: Approximation) -> np.ndarray | None:
        """Stacked sampled errors (y, then u after the window), or None if unusable."""
        if not a.is_stable:
            return None
        pair = self.fast.systems(a)
        if pair is None:
            loop = approximated_loop(self.G, self.C2, a)
            if not loop.is_stable:
                return None
            pair = (loop.T, loop.U)
        elif not (np.all(np.linalg.eigvals(pair[0].A).real < 0) and _no_growth(pair[1].A)):
            return None
        loop = SimpleNamespace(T=pair[0], U=pair[1])
        parts = []
        for t, (y, u), sel in zip(self.grids, self.ref, self.sel):
            if "y" in self.outputs:
                parts.append(_step(loop.T, t) - y)
            if "u" in self.outputs:
                parts.append((_step(loop.U, t) - u)[sel])
        e = np.concatenate(parts)
        return e if np.all(np.isfinite(e)) else None


def _no_growth(A: np.ndarray) -> bool:
    """No growing mode in U's realisation (the integrator of a PID, cancelled by S, sits
    at 0 up to rounding and is allowed)."""
    lam = np.linalg.eigvals(A)
    return bool(np.all(lam.real <= 1e-9 * max(1.0, float(np.max(np.abs(lam))))))


def _step(sys, t: np.ndarray) -> np.ndarray:
    y = modal_step(sys, t)
    return step_on_grid(sys, t) if y is None else y


def _phase(a: Approximation, jw: np.ndarray, c1: np.ndarray) -> np.ndarray:
    return np.real(a(jw) / c1)


def _lp_step(e, J, Q, q, marg, delta, f, params: _Params, x, lead_sign, fixed_lead,
             log_range):
    """One trust-region LP (module docstring, step 2): the scaled step or None."""
    m = x.size
    # rows: the samples near the peak plus an even spread (the full objective judges the step)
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
    e, J = e[keep], J[keep]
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
    prob = _Problem(G, C2, C1, outputs, horizon, u_t_min)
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
    params = _Params(a, biproper)
    w = np.geomspace(wc * 10**-PHASE_DECADES, wc * 10**PHASE_DECADES, PHASE_POINTS)
    jw = 1j * w
    c1 = np.asarray(C1(jw), dtype=complex)
    x = params.pack(a)
    log_range = (float(np.log(w[0])), float(np.log(w[-1])))
    e = prob.errors(params.model(x))
    record = {"outputs": tuple(outputs), "horizon": horizon, "samples": int(
        sum(t.size for t in prob.grids)), "iterations": 0, "simulations": 1}
    if e is None:
        record.update(start=float("inf"), error=float("inf"), time_s=time.perf_counter() - t0)
        return a, record
    f = f0 = float(np.max(np.abs(e)))
    q = _phase(params.model(x), jw, c1)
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
        J = np.empty((e.size, m))
        Q = np.empty((w.size, m))
        ok = True
        for k in range(m):
            h = FD_STEP * max(1.0, abs(x[k]))
            xk = x.copy()
            xk[k] += h
            mk = params.model(xk)
            ek = prob.errors(mk)
            record["simulations"] += 1
            if ek is None:
                ok = False
                break
            J[:, k] = (ek - e) / h
            Q[:, k] = (_phase(mk, jw, c1) - q) / h
        if not ok:
            break
        accepted = False
        while delta >= DELTA_MIN:
            dx, pred = _lp_step(e, J, Q, q, marg, delta, f, params, x, lead_sign, fixed_lead,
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
        for o in outputs:
            n = t.size if o == "y" else int(np.count_nonzero(sel))
            per[o] = max(per.get(o, 0.0), float(np.max(np.abs(e[k0:k0 + n]))) if n else 0.0)
            k0 += n
    record.update(start=f0, error=f, errors=per, restarts=restarts, history=history,
                  time_s=time.perf_counter() - t0)
    return best, record
