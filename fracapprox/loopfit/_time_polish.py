"""Time-domain polish of a loop-weighted fit: minimax of the simulated step errors.

The frequency-domain loop fit (:mod:`._loop_fit`) minimises a certified bound on
``sup_t |y_a - y|``; the bound is an L1 norm of ``|dT(jw)| / w`` and sits 1.0-3.6x above
the step error the loop really shows. The polish minimises that error itself:

    min_x  max( max_i |y_a(t_i; x) - y(t_i)|,  max_{t_i >= t_u} |u_a(t_i; x) - u(t_i)| )

over the approximant's parameters ``x``: log pole positions (``log(-p)`` of a real pole,
``log(-Re p)`` and ``log(Im p)`` of a pair), residues and, for a biproper fit, the direct
term. ``y``/``u`` are the exact fractional loop's responses (:func:`fracapprox.closed_loop`,
computed once), ``y_a``/``u_a`` the python-control loop (:mod:`._loop_sim`), stepped by
its eigen-decomposition (:func:`._loop_sim.modal_step`, python-control's ``forced_response``
when that is ill-conditioned).

Method: sequential quadratic programming for a minimax problem with the exact Hessian
of the Lagrangian and a trust region (Han 1981; Powell 1978; Nocedal and Wright 2006,
ch. 18); each subproblem is a strictly convex QP solved by Clarabel. A sequential
*linear* programme (Madsen 1975) was used before: it crept (0.1 % a step for 60 steps on
Example 1), stopped wherever its step budget ran out, and so ended where rounding had
steered it (max |dy| 6.61e-4 with one BLAS kernel and 6.48e-4 with another, from the
same start). A quasi-Newton (damped BFGS) version carried its path's history in its
Hessian and stopped, at its budget or on a plateau, up to 4x apart between kernels.
Here the step depends on the current point only, every decision sits well above
rounding noise, and the iteration runs until the model predicts no further gain:

1. Jacobian of the sampled errors on the QP's rows (step 2), exact: the modal
   sensitivities of the approximated loop (:mod:`._polish_jacobian`, one
   eigen-decomposition and complex-step derivatives of the realisation, no simulation),
   in the scaled variables ``xi = x / x_unit`` (``x_unit`` the variables' natural sizes
   at the start, :meth:`._polish_problem.Params.typical`: 1 for a log pole position, the
   largest residue for a residue, so that the steps follow the loop's scale). The
   Hessian of the Lagrangian ``sum_i mu_i e_i`` (``mu`` the last QP's multipliers) from
   forward differences of that Jacobian (step ``HESS_STEP``), its eigenvalues floored at
   ``HESS_FLOOR`` of the largest; the first step, before any multipliers, uses the
   curvature ``INITIAL_CURVATURE f`` (without it the first QP is nearly an LP, whose
   solution jumps with its data). Where the loop has no well-conditioned modal form the
   Jacobian comes from central differences (step ``FD_STEP``; a parameter whose perturbed
   models are unstable or give non-finite errors on both sides is held fixed for that
   step, one-sided differences if one side works, and the record counts it,
   ``frozen``) and the Hessian from damped BFGS (Nocedal and Wright, Procedure 18.2).
2. QP in ``d = dxi`` (columns scaled so that each variable moves the errors by at most
   ``Delta f``): minimise ``z + d' B d / 2 + REGULARISATION f |d_s|^2`` subject to
   ``|e + J d| <= z`` at the local maxima of ``|e|`` above ``ACTIVE_FRACTION max |e|``
   (with ``PEAK_NEIGHBOURS`` samples either side), about ``SPREAD_ROWS`` others and the
   rows active at the previous step; the linearised phase constraint
   ``Re(C1a(jw)/C1(jw)) >= m`` on ``PHASE_POINTS`` frequencies over ``wc 1e-8 .. wc 1e8``
   (``m = min(PHASE_MARGIN, q_min / 2)`` of the start); the relative degree kept (``d``
   of a biproper fit keeps its sign or becomes 0, the leading numerator coefficient of a
   strictly proper fit keeps its sign or becomes 0; a relative degree 2 fit may become
   relative degree 1 if 1 is within 1 of C1's, as in the loop fit's candidates; fits of
   relative degree > 2 are not polished); the trust region and the poles' moduli (and
   imaginary parts) within the phase grid. The QP is solved by cutting planes
   (:func:`_qp_cuts`: the rows near the peak first, then every row the solution
   violates, until none is; phase rows no step in the box can violate are left out):
   the same solution as the whole QP at a fraction of its size. The tiny
   regularisation makes the QP's
   solution unique, so it moves continuously with its data: a linear programme's vertex
   can jump between the corners of a degenerate optimal face when its data change by
   rounding.
   The cutting planes start from the local maxima of ``|e|`` above ``CUT_START f`` and
   the rows active at the last QP (:func:`_cut_start`), a tenth of the rows.
   Second-order correction (Fletcher 1982; Nocedal and Wright 2006, sec. 15.4): when the
   simulated gain of the step ``d`` falls short of ``GROW_RATIO`` of the predicted one,
   the QP is solved once more with its constant terms taken at the trial point,
   ``e(x + d) - J d`` (and the phase rows likewise), and the better of the two trial
   points is judged. The Lagrangian's Hessian weighs each active peak's curvature by its
   multiplier, but a step that keeps the linearised peaks level leaves them apart by
   their own curvatures (the Maratos effect): without the correction the steps realised
   half their predicted gain, the trust region stayed where the gain ratio sat between
   ``SHRINK_RATIO`` and ``GROW_RATIO`` and the polish of Example 1, order 10, crept
   0.2 % a step for its whole 300-step budget (2.89e-5); with it, it converges in about
   40 steps (2.90e-5). With u among the outputs a biproper fit's direct term falls by
   at most ``DIRECT_SHRINK`` of itself in a step (``d = 0`` leaves no certifiable u
   bound), and a direct term within ``DIRECT_SNAP`` of 0 is set to 0.
3. The step is taken only if the simulated peak error falls by more than a relative
   ``ACCEPT_GAIN`` (1e-6: 200x the rounding noise of the peak error, which moves by
   about 5e-9 of itself when the start is changed by 1e-14 on Example 2, order 7) and
   the new model is stable and minimum phase (computed zeros) with a stable loop;
   ``Delta`` doubles (at most ``DELTA_MAX``) when the gain is at least 3/4 of the
   prediction with the step on the trust region, halves below 1/4, and falls to
   ``REJECT_SHRINK`` of the step's length on a rejected step.
4. Stop when the QP predicts a relative gain below ``CONVERGED`` from a step inside the
   trust region (a local minimax point), when ``STOP_WINDOW`` steps together gained less
   than a relative ``STOP_GAIN`` (1e-4), when ``Delta < DELTA_MIN``, after
   ``iterations`` steps, or, with a target, once the sampled error is
   ``<= TARGET_MARGIN target``. ``record["stopped"]`` says which.

Peaks between samples: each local maximum of ``|e|`` is replaced, in the objective, the
QP rows and the acceptance test, by the vertex of the parabola through it and its two
neighbours (its gradient by the chain rule; in the Hessian from the perturbed errors of
the three samples, so that the peak's motion enters). The sampled maximum has a kink each
time a peak passes a sample, which the QP's model does not see: there the trust region
collapsed and the polish crept one sample a step (Example 2, y, 5 states, stalled at
1.07e-3; with the vertices it converges to 7.35e-4 in 88 steps).

A non-finite value anywhere (errors, Jacobian, scaling, QP data) never reaches the QP:
its column is frozen or the step rejected; a numerical failure that remains (a singular
decomposition, a QP the solver cannot finish) ends the polish with the best model so
far, and ``record["stopped"]`` says why.

Samples: ``COARSE_POINTS`` uniform times on ``[0, horizon]`` plus a fine segment (step
``min(horizon / FINE_DIVISIONS, t_u / 10)``) on ``[0, max(horizon / 80, 50 t_u)]``, where
the responses move fastest (the u window opens at ``t_u``). The polish is local: it
keeps the loop fit's structure (order, pole types, relative degree) and starts from it.
Its result carries no new certificate of its own; :func:`._loop_fit.loop_weighted_fit`
recomputes the certified bound of the polished model.

References
----------
S.-P. Han, "Variable metric methods for minimizing a class of nondifferentiable
functions", Math. Programming 20 (1981) 1-13.
M. J. D. Powell, "A fast algorithm for nonlinearly constrained optimization
calculations", Numerical Analysis, Lecture Notes in Math. 630 (1978) 144-157.
J. Nocedal, S. J. Wright, Numerical Optimization, 2nd ed., Springer, 2006, sec. 15.4
and ch. 18.
R. Fletcher, "Second order corrections for non-differentiable optimization", Numerical
Analysis (Dundee 1981), Lecture Notes in Math. 912 (1982) 85-114.
K. Madsen, "An algorithm for minimax solution of overdetermined systems of non-linear
equations", IMA J. Appl. Math. 16 (1975) 321-328.
P. J. Goulart, Y. Chen, "Clarabel: an interior-point solver for conic programs with
quadratic objectives", arXiv:2405.12762, 2024.
"""

from __future__ import annotations

import time

import clarabel
import numpy as np
import scipy.sparse as sp

from ..approx._result import Approximation
from ..exact._fractf import FracTF
from ._polish_jacobian import c1_derivatives, modal_jacobian
from ._polish_problem import COARSE_POINTS, FINE_DIVISIONS, Params, Problem, polish_grid

__all__ = ["polish_in_time", "polish_grid", "COARSE_POINTS", "FINE_DIVISIONS", "POLISH_PERIODS"]

#: Without a horizon the polish samples [0, POLISH_PERIODS 2 pi / wc] (wc: loop crossover).
POLISH_PERIODS = 2.0
#: Phase-constraint frequencies (over wc 1e-8 .. wc 1e8) and margin on Re(C1a / C1).
PHASE_POINTS, PHASE_DECADES, PHASE_MARGIN = 800, 8.0, 0.02
#: QP rows: the local maxima of |e| above ACTIVE_FRACTION max|e| with PEAK_NEIGHBOURS
#: samples either side, plus about SPREAD_ROWS samples spread evenly.
ACTIVE_FRACTION, PEAK_NEIGHBOURS, SPREAD_ROWS = 0.25, 3, 400
#: A step is accepted only if it lowers the peak error by more than ACCEPT_GAIN
#: (relative): the peak error carries about 5e-9 of itself in rounding noise (step 3).
ACCEPT_GAIN = 1e-6
#: Stop when STOP_WINDOW steps together gained less than STOP_GAIN (relative), or when
#: the QP predicts less than CONVERGED (relative) from a step inside the trust region.
STOP_WINDOW, STOP_GAIN, CONVERGED = 5, 1e-4, 1e-6
#: With a target, stop once the sampled error is <= TARGET_MARGIN target (room for the
#: error between samples).
TARGET_MARGIN = 0.8
#: Central-difference step in the scaled variables; trust region's start, ceiling and
#: floor; shrink factor (of the step's length) on a rejected step; most QP tries a step.
FD_STEP, DELTA_START, DELTA_MAX, DELTA_MIN = 1e-5, 1.0, 1e3, 1e-6
REJECT_SHRINK, TRIES = 0.3, 12
#: Trust-region update: double on the boundary at a gain ratio above GROW_RATIO, halve
#: below SHRINK_RATIO.
GROW_RATIO, SHRINK_RATIO = 0.75, 0.25
#: Regularisation of the QP (relative to f, in the scaled step): makes its solution
#: unique, 1e-6 of the objective at most.
REGULARISATION = 1e-6
#: Curvature of the first step's QP (relative to f, in the scaled step), before any
#: multipliers exist: ``f |d_s|^2 / 2``. Without it the first QP is nearly an LP, whose
#: solution jumps with its data (a start changed by 1e-12 moved the first step's error
#: by 3.5e-3; with it, 6e-6).
INITIAL_CURVATURE = 1.0
#: Forward-difference step (scaled variables) of the exact Jacobian for the Lagrangian's
#: Hessian, and the floor of its eigenvalues (relative to the largest) that keeps the QP
#: convex.
HESS_STEP, HESS_FLOOR = 1e-6, 1e-8
#: Cutting planes for the QP (:func:`_qp_cuts`): first error rows those above CUT_START f,
#: a row is added when violated by more than CUT_TOL (relative), at most CUT_ROUNDS rounds.
CUT_START, CUT_TOL, CUT_ROUNDS = 0.5, 1e-8, 8
#: A biproper fit's direct term below this fraction of its natural size is the QP's
#: bound ``d = 0`` met to the QP's tolerance: set to 0 (:func:`_snap_direct`).
DIRECT_SNAP = 1e-6
#: With u among the outputs a biproper fit's direct term falls by at most this fraction of
#: itself in a step: a step onto d = 0 made C1a strictly proper, its u error F then
#: settles only as w^(rho - 1) above the band and the certified u bound was infinite
#: (the polished model not kept); a geometric approach keeps the zero it leaves within
#: reach of the certificate while the errors still gain.
DIRECT_SHRINK = 0.5
#: Clarabel's tolerances for the QP: far below the step's own accuracy, far above rounding.
#: 1e-10 left the steps of a QP with a flat direction (regularised by 1e-6 only) defined
#: to about 1e-5, which a path amplified (the same loop at the scales 1 and 10 apart by
#: 4e-5 after 8 steps); 1e-12: 1e-6.
_QP_TOL = 1e-12
#: Multipliers below this fraction of the largest are taken as zero (inactive rows).
_ACTIVE_MU = 1e-6


def _phase(a: Approximation, jw: np.ndarray, c1: np.ndarray) -> np.ndarray:
    return np.real(a(jw) / c1)


def _rows(e: np.ndarray, f: float) -> np.ndarray:
    """QP rows: the samples near the error peaks plus an even spread (module docstring)."""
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


def _qp(H, Js, er, Qs, q_rhs, eq, ub, lo, hi):
    """The QP of step 2 in the scaled step ``d``: ``min z + d'Hd/2`` subject to
    ``|er + Js d| <= z``, ``-Qs d <= q_rhs``, the rows ``eq`` (``g d = c``) and ``ub``
    (``g d <= c``), ``lo <= d <= hi``. Returns ``(d, z, mu, nu)`` (``mu`` the multipliers
    of ``er + Js d <= z`` minus those of ``-(er + Js d) <= z``, ``nu`` those of the phase
    rows) or None when Clarabel does not solve it."""
    m, nr = Js.shape[1], er.size
    P = sp.csc_matrix(np.triu(np.pad(H, ((0, 1), (0, 1)))))
    c = np.r_[np.zeros(m), 1.0]
    one = np.ones((nr, 1))
    blocks = [np.hstack([Js, -one]), np.hstack([-Js, -one]),
              np.hstack([-Qs, np.zeros((Qs.shape[0], 1))])]
    rhs = [-er, er, q_rhs]
    for g, cc in ub:
        blocks.append(np.r_[g, 0.0][None, :])
        rhs.append([cc])
    eye = np.hstack([np.eye(m), np.zeros((m, 1))])
    blocks += [eye, -eye]
    rhs += [hi, -lo]
    A_ub, b_ub = np.vstack(blocks), np.concatenate([np.asarray(r, dtype=float) for r in rhs])
    A_eq = np.array([np.r_[g, 0.0] for g, _ in eq]).reshape(len(eq), m + 1)
    b_eq = np.array([cc for _, cc in eq], dtype=float)
    A = sp.csc_matrix(np.vstack([A_eq, A_ub]))
    b = np.concatenate([b_eq, b_ub])
    if not (np.all(np.isfinite(A.data)) and np.all(np.isfinite(b)) and np.all(np.isfinite(H))):
        return None
    cones = ([clarabel.ZeroConeT(len(eq))] if eq else []) + [clarabel.NonnegativeConeT(b_ub.size)]
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = _QP_TOL
    settings.max_threads = 1
    sol = clarabel.DefaultSolver(P, c, A, b, cones, settings).solve()
    if sol.status not in (clarabel.SolverStatus.Solved, clarabel.SolverStatus.AlmostSolved):
        return None
    v, y = np.asarray(sol.x), np.asarray(sol.z)[len(eq):]
    if not (np.all(np.isfinite(v)) and np.all(np.isfinite(y))):
        return None
    return v[:m], float(v[m]), y[:nr] - y[nr:2 * nr], y[2 * nr:2 * nr + Qs.shape[0]]


def _reachable(Qs, slack, lo, hi):
    """Phase rows ``slack + Qs d >= 0`` that some ``d`` in the box ``[lo, hi]`` can
    violate: ``slack <= max_d (-Qs d) = sum_j max(-Qs_ij lo_j, -Qs_ij hi_j)`` (with a
    factor 2 and a rounding margin). The others hold for every step in the trust region,
    so the QP leaves them out: same solution, a QP a quarter the size (800 -> about 200
    rows on Example 2)."""
    worst = np.maximum(-Qs * lo, -Qs * hi).sum(axis=1)
    return slack <= 2.0 * np.maximum(worst, 0.0) + 1e-12 * np.abs(slack)


def _qp_cuts(H, Js, er, Qs, slack, eq, ub, lo, hi, start):
    """The QP of step 2 by cutting planes: solved on the error rows ``start`` and no phase
    rows, then again with every row the solution violates (beyond a relative
    ``CUT_TOL``) added, until none is; a convex QP whose solution satisfies the rows it
    left out is the solution of the whole QP. Phase rows no step in the box can violate
    (:func:`_reachable`) are never added. After ``CUT_ROUNDS`` rounds the whole QP is
    solved. Returns :func:`_qp`'s ``(d, z, mu, nu)`` with ``mu``, ``nu`` on all rows."""
    work_e = start.copy()
    reach = _reachable(Qs, slack, lo, hi)
    work_q = np.zeros(slack.size, dtype=bool)
    for _ in range(CUT_ROUNDS):
        sol = _qp(H, Js[work_e], er[work_e], Qs[work_q], slack[work_q], eq, ub, lo, hi)
        if sol is None:
            return None
        d, z, mu_w, nu_w = sol
        scale = max(abs(z), float(np.max(np.abs(er))))
        # rows violated or within CUT_TOL of active: a row left out is inactive by a margin,
        # so whether it is in the QP does not move the solution (one left out while active
        # to within the tolerance moved it by up to CUT_TOL, and a path amplifies that)
        add_e = ~work_e & (np.abs(er + Js @ d) > z - CUT_TOL * scale)
        add_q = reach & ~work_q & (slack + Qs @ d < CUT_TOL * scale)
        if not (np.any(add_e) or np.any(add_q)):
            mu, nu = np.zeros(er.size), np.zeros(slack.size)
            mu[work_e], nu[work_q] = mu_w, nu_w
            return d, z, mu, nu
        work_e |= add_e
        work_q |= add_q
    return _qp(H, Js, er, Qs, slack, eq, ub, lo, hi)


def _cut_start(er, f, prev):
    """First rows of the cutting planes: the local maxima of ``|er|`` (along the rows)
    above ``CUT_START f`` and the rows ``prev`` (active at the last QP). The rows between
    the peaks are added only where the solution violates them (:func:`_qp_cuts`): a tenth
    of the rows, each QP several times cheaper, the same solution."""
    ae = np.abs(er)
    loc = ae >= CUT_START * f
    loc[1:] &= ae[1:] >= ae[:-1]
    loc[:-1] &= ae[:-1] >= ae[1:]
    return loc | prev


def _peaks(e, ends):
    """Interior local maxima of ``|e|`` within each block, where the parabola through the
    sample and its two neighbours is concave towards ``|e|``: their indices."""
    ae = np.abs(e)
    interior = np.zeros(e.size, dtype=bool)
    for lo_, hi_ in zip(ends[:-1], ends[1:]):
        if hi_ - lo_ >= 3:
            interior[lo_ + 1:hi_ - 1] = True
    i = np.flatnonzero(interior)
    pk = i[(ae[i] >= ae[i - 1]) & (ae[i] > ae[i + 1])]
    curv = (e[pk - 1] - 2 * e[pk] + e[pk + 1]) * np.sign(e[pk])
    return pk[curv < 0]


def _vertex(a, b, c):
    """Value of the parabola through ``(-1, a), (0, b), (1, c)`` at its vertex and its
    derivatives in ``a, b, c`` (columns)."""
    D, N = a - 2 * b + c, a - c
    P = b - N**2 / (8 * D)
    W = np.column_stack([-N * (2 * D - N) / (8 * D**2), 1 - N**2 / (4 * D**2),
                         N * (2 * D + N) / (8 * D**2)])
    return P, W


def _refine(e, pk):
    """The sampled errors with each peak ``pk`` replaced by its parabola's vertex: the
    peak's height between samples, a smooth function of the parameters while the peak
    stays between its neighbours (a sampled maximum has a kink each time the peak passes
    a sample). Returns ``(refined, W)``, ``W`` the vertex's weights of ``e[pk-1], e[pk],
    e[pk+1]``."""
    out = e.copy()
    if pk.size == 0:
        return out, np.zeros((0, 3))
    P, W = _vertex(e[pk - 1], e[pk], e[pk + 1])
    out[pk] = P
    return out, W


def _refined_jacobian(J, rows, pk, W):
    """Rows of ``J`` (on the mask ``rows``) at the peaks replaced by the vertex's gradient
    (chain rule through :func:`_vertex`); a peak whose neighbours are not rows keeps its
    own row."""
    pos = np.cumsum(rows) - 1
    Jr = J.copy()
    for k, i in enumerate(pk):
        if rows[i] and rows[i - 1] and rows[i + 1]:
            Jr[pos[i]] = W[k, 0] * J[pos[i - 1]] + W[k, 1] * J[pos[i]] + W[k, 2] * J[pos[i + 1]]
    return Jr


def _bfgs(B, s, yv):
    """Damped BFGS update of ``B`` (Powell's damping: ``B`` stays positive definite;
    Nocedal and Wright, Procedure 18.2); the first update starts from ``(y'y/y's) I``."""
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(yv))) or not np.any(s):
        return B
    if B is None:
        sy = float(s @ yv)
        gamma = float(yv @ yv) / sy if sy > 0 else float(np.linalg.norm(yv) / np.linalg.norm(s))
        if not (np.isfinite(gamma) and gamma > 0):
            return None
        B = gamma * np.eye(s.size)
    Bs = B @ s
    sBs = float(s @ Bs)
    sy = float(s @ yv)
    theta = 1.0 if sy >= 0.2 * sBs else 0.8 * sBs / (sBs - sy)
    r = theta * yv + (1.0 - theta) * Bs
    sr = float(s @ r)
    if not (sBs > 0 and sr > 0):
        return B
    Bn = B - np.outer(Bs, Bs) / sBs + np.outer(r, r) / sr
    return Bn if np.all(np.isfinite(Bn)) else B


class _Stop(Exception):
    """Ends the polish with the best model so far; the message says why."""


def polish_in_time(a: Approximation, C1: FracTF, G, C2, *, outputs=("y", "u"),
                   horizon: float, u_t_min: float, wc: float, iterations: int = 300,
                   target: float | None = None, progress=None) -> tuple[Approximation, dict]:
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
        Most SQP steps (the stopping rules of the module docstring usually end it
        earlier).
    target : float, optional
        Stop once the sampled error is ``<= TARGET_MARGIN target``.
    progress : callable, optional
        Called after each step as ``progress(step, iterations, error)`` (the sampled
        error after the step).

    Returns
    -------
    (Approximation, dict)
        The polished model (``a`` itself if no step was accepted) and a record:
        ``start`` and ``error`` (largest sampled error before and after), ``errors``
        and ``start_errors`` (per output, after and before), ``iterations``,
        ``stopped`` (why the polish ended), ``frozen`` (parameters held fixed for a
        step, non-finite or unstable perturbations),
        ``rejected`` (steps refused), ``corrections`` (second-order corrections tried),
        ``history`` (sampled error and trust radius after
        each step), ``simulations``, ``samples``, ``method``, ``time_s``.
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
    record = {"outputs": tuple(outputs), "horizon": horizon, "iterations": 0,
              "simulations": 0, "corrections": 0,
              "jacobians": {"modal": 0, "central differences": 0},
              "method": "SQP, exact Jacobian and Lagrangian Hessian (modal "
                        "sensitivities), trust region, Clarabel QPs"}
    if int(degree) > 2:
        record.update(start=float("nan"), error=float("nan"), time_s=0.0,
                      skipped=f"relative degree {degree} > 2 (the polish keeps at most one "
                              f"vanishing numerator coefficient)")
        return a, record
    params = Params(a, biproper)
    w = np.geomspace(wc * 10**-PHASE_DECADES, wc * 10**PHASE_DECADES, PHASE_POINTS)
    jw = 1j * w
    c1 = np.asarray(C1(jw), dtype=complex)
    x = params.pack(a)
    unit = params.typical(x)  # the scaled variables xi = x / unit (fixed for the polish)
    n_log = params.nr + 2 * params.nc
    log_range = (float(np.log(w[0])), float(np.log(w[-1])))
    start = params.model(x)
    ends = prob.block_ends()
    e = prob.errors(start)
    record["samples"] = int(sum(t.size for t in prob.grids))
    record["simulations"] = 1
    if e is None:
        record.update(start=float("inf"), error=float("inf"), stopped="the start's loop "
                      "cannot be simulated (unstable or non-finite)",
                      time_s=time.perf_counter() - t0)
        return a, record
    raw, e = e, _refine(e, _peaks(e, ends))[0]  # state["e"]: the errors, peaks refined
    e0 = e
    f = f0 = float(np.max(np.abs(e)))
    q = _phase(start, jw, c1)
    marg = min(PHASE_MARGIN, 0.5 * float(np.min(q)))
    state = {"x": x, "e": e, "f": f, "q": q, "best": a, "B": None, "mu": None,
             "nu": None, "grad": None, "delta": DELTA_START, "frozen": 0, "rejected": 0,
             "ends": ends, "raw": raw}
    trace, history = [f], [(f, DELTA_START)]
    stopped = f"{iterations} iterations (the step budget)"
    with np.errstate(all="ignore"):
        try:
            for it in range(iterations):
                if target is not None and state["f"] <= TARGET_MARGIN * target:
                    stopped = f"target: sampled error <= {TARGET_MARGIN} x {target:.3g}"
                    break
                if len(trace) > STOP_WINDOW and (
                        state["f"] > (1 - STOP_GAIN) * trace[-1 - STOP_WINDOW]):
                    stopped = (f"stalled: {STOP_WINDOW} steps gained less than "
                               f"{STOP_GAIN:g} together")
                    break
                _iterate(state, prob, params, record, unit, n_log, jw, c1, marg, lead_sign,
                         fixed_lead, log_range)
                record["iterations"] = it + 1
                if progress is not None:
                    progress(it + 1, iterations, state["f"])
                trace.append(state["f"])
                history.append((state["f"], state["delta"]))
        except _Stop as why:
            stopped = str(why)
        except (np.linalg.LinAlgError, ValueError, ArithmeticError) as exc:
            stopped = f"numerical failure ({type(exc).__name__}: {exc}); best model kept"
    e, f = state["e"], state["f"]
    record.update(start=f0, error=f, errors=_per_output(prob, ends, e),
                  start_errors=_per_output(prob, ends, e0), stopped=stopped, history=history,
                  frozen=state["frozen"], rejected=state["rejected"],
                  time_s=time.perf_counter() - t0)
    return state["best"], record


def _per_output(prob, ends, e):
    """Largest ``|e|`` of each output (its blocks of the stacked errors)."""
    per = {}
    for (o, _, _, _), lo, hi in zip(prob.blocks(), ends[:-1], ends[1:]):
        per[o] = max(per.get(o, 0.0), float(np.max(np.abs(e[lo:hi]))) if hi > lo else 0.0)
    return per


def _jacobian(prob, params, x, er, rows, unit, jw, c1, q, record):
    """Jacobians of the errors and of the phase in the scaled variables (step 1):
    ``(J, Q, frozen, modal)``. Exact (:func:`._polish_jacobian.modal_jacobian`, ``modal``
    True) wherever the loop has a well-conditioned modal form, a non-finite column frozen;
    else central differences, a column whose perturbed models fail on both sides zero and
    frozen."""
    J = modal_jacobian(prob, params, x, rows)
    if J is not None:
        record["jacobians"]["modal"] += 1
        Q = np.real(c1_derivatives(params, x, jw) / c1[:, None])
        J, Q = J * unit, Q * unit  # d/dxi = unit d/dx
        frozen = ~(np.all(np.isfinite(J), axis=0) & np.all(np.isfinite(Q), axis=0))
        J[:, frozen] = 0.0
        Q[:, frozen] = 0.0
        return J, Q, frozen, True
    record["jacobians"]["central differences"] += 1
    m = x.size
    J = np.zeros((er.size, m))
    Q = np.zeros((jw.size, m))
    frozen = np.zeros(m, dtype=bool)
    for k in range(m):
        h = FD_STEP * max(unit[k], abs(x[k])) if k >= params.nr + 2 * params.nc else FD_STEP
        side = []
        for sign in (1.0, -1.0):
            xk = x.copy()
            xk[k] += sign * h
            mk = params.model(xk)
            ek = prob.errors(mk, rows)
            record["simulations"] += 1
            qk = _phase(mk, jw, c1)
            ok = ek is not None and np.all(np.isfinite(qk))
            side.append((ek, qk) if ok else None)
        if side[0] is not None and side[1] is not None:
            dj = (side[0][0] - side[1][0]) / (2 * h)
            dq = (side[0][1] - side[1][1]) / (2 * h)
        elif side[0] is not None or side[1] is not None:  # one-sided where one side fails
            sgn = 1.0 if side[0] is not None else -1.0
            ek, qk = side[0] if side[0] is not None else side[1]
            dj, dq = sgn * (ek - er) / h, sgn * (qk - q) / h
        else:
            frozen[k] = True
            continue
        col_j, col_q = dj * unit[k], dq * unit[k]  # d/dxi = unit d/dx
        if np.all(np.isfinite(col_j)) and np.all(np.isfinite(col_q)):
            J[:, k], Q[:, k] = col_j, col_q
        else:
            frozen[k] = True
    return J, Q, frozen, False


def _lagrangian_hessian(prob, params, x, rows, unit, mu, pk):
    """Hessian of ``sum_i mu_i e_i`` in the scaled variables (step 1): forward differences
    of the exact gradient (:func:`._polish_jacobian.modal_jacobian`; at a refined peak
    ``pk`` the vertex's gradient, from the perturbed errors and Jacobian of its three
    samples, so that the peak's motion enters) on the rows with a multiplier, step
    ``HESS_STEP``, symmetrised, its eigenvalues floored at ``HESS_FLOOR`` of the largest
    (a convex QP); None where the modal Jacobian is not available or not finite."""
    m = x.size
    H = np.zeros((m, m))
    act = mu != 0  # only the rows with a multiplier enter the Lagrangian
    if not np.any(act):
        return None
    sub = rows.copy()
    sub[rows] = act
    peaks = pk[sub[pk]]  # active refined peaks: their neighbours are rows too
    sub[peaks - 1] = sub[peaks + 1] = True
    mu_sub = np.zeros(int(sub.sum()))
    pos_rows, pos_sub = np.cumsum(rows) - 1, np.cumsum(sub) - 1
    idx = np.flatnonzero(rows)[act]
    mu_sub[pos_sub[idx]] = mu[pos_rows[idx]]

    def gradient(xk):
        """The Lagrangian's gradient at ``xk``: errors and Jacobian on ``sub`` from one
        eigen-decomposition, the active peaks refined."""
        out = modal_jacobian(prob, params, xk, sub, with_errors=True)
        if out is None:
            return None
        Jk, ek = out
        if peaks.size:
            full = np.zeros(rows.size)
            full[sub] = ek
            Jk = _refined_jacobian(Jk, sub, peaks, _refine(full, peaks)[1])
        return (Jk * unit).T @ mu_sub

    grad0 = gradient(x)
    if grad0 is None:
        return None
    for k in range(m):
        xk = x.copy()
        xk[k] += HESS_STEP * unit[k]
        gk = gradient(xk)
        if gk is None:
            return None
        H[:, k] = (gk - grad0) / HESS_STEP
    H = 0.5 * (H + H.T)
    if not np.all(np.isfinite(H)):
        return None
    lam, V = np.linalg.eigh(H)
    top = float(np.max(np.abs(lam)))
    if not top > 0:
        return None
    lam = np.maximum(lam, HESS_FLOOR * top)
    return (V * lam) @ V.T


def _snap_direct(xn, params, unit):
    """A biproper fit's direct term within ``DIRECT_SNAP`` of its natural size of 0 (the QP
    put it on its bound ``d = 0`` to its tolerance) is set to 0: a direct term of 1e-11
    left a zero near -1e11, which the certified u bound cannot settle (infinite bound, the
    polished model not kept)."""
    if params.biproper and abs(xn[-1]) <= DIRECT_SNAP * unit[-1]:
        xn = xn.copy()
        xn[-1] = 0.0
    return xn


def _trial(prob, params, xn, ends, record):
    """The model at ``xn``, its raw and refined sampled errors and their peak (``inf``
    when it is not minimum phase or its loop cannot be simulated)."""
    an = params.model(xn)
    raw_n = prob.errors(an) if an.is_minimum_phase else None
    en = _refine(raw_n, _peaks(raw_n, ends))[0] if raw_n is not None else None
    record["simulations"] += 1
    fn = float(np.max(np.abs(en))) if en is not None else np.inf
    return an, raw_n, en, fn


def _iterate(state, prob, params, record, unit, n_log, jw, c1, marg, lead_sign, fixed_lead,
             log_range):
    """One SQP step of the module docstring (steps 1-3), updating ``state`` in place."""
    x, e, f, q = state["x"], state["e"], state["f"], state["q"]
    m = x.size
    rows = _rows(e, f)
    raw = state["raw"]
    pk = _peaks(raw, state["ends"])
    W = _refine(raw, pk)[1]
    rows[pk - 1] |= rows[pk]  # a refined peak needs its neighbours' rows
    rows[pk + 1] |= rows[pk]
    if state["mu"] is not None:  # the rows active last step: BFGS needs J there again
        rows |= state["mu"] != 0
    er = e[rows]
    J, Q, frozen, modal = _jacobian(prob, params, x, raw[rows], rows, unit, jw, c1, q, record)
    J = _refined_jacobian(J, rows, pk, W)
    state["frozen"] += int(np.count_nonzero(frozen))
    if np.all(frozen):
        raise _Stop("every parameter's perturbed models failed (unstable or non-finite)")
    if modal and state["mu"] is not None:  # the Lagrangian's Hessian at x
        hess = _lagrangian_hessian(prob, params, x, rows, unit, state["mu"][rows], pk)
        state["B"] = hess if hess is not None else state["B"]
    elif state["mu"] is not None and state["grad"] is not None:  # BFGS from the last step
        mu_rows = state["mu"][rows]
        grad_new = J.T @ mu_rows - Q.T @ state["nu"]
        state["B"] = _bfgs(state["B"], state["step"], grad_new - state["grad"])
    # column scaling: each variable moves the linearised errors by at most delta f
    colmax = np.max(np.abs(J), axis=0)
    frozen |= ~(np.isfinite(colmax) & (colmax > 0))
    sc = np.where(frozen, 0.0, f / np.where(frozen, 1.0, colmax))  # d = sc * d_s
    Js, Qs = J * sc, Q * sc
    Bs = (state["B"] * np.outer(sc, sc) if state["B"] is not None
          else INITIAL_CURVATURE * f * np.eye(m))
    H = Bs + 2.0 * REGULARISATION * f * np.eye(m)
    eq, ub = [], []
    if not params.biproper:
        g = params.lead_row() * unit  # s^(n-1) coefficient, in the scaled variables
        if fixed_lead:  # relative degree 2: the s^(n-1) coefficient stays 0
            eq.append((g * sc, 0.0))
        else:  # relative degree 1 (or 2 -> 1): it keeps the sign of C1's leading coefficient
            ub.append((-lead_sign * g * sc, lead_sign * float(params.lead_row() @ x)))
    prev = state["mu"][rows] != 0 if state["mu"] is not None else np.zeros(er.size, dtype=bool)
    delta = state["delta"]
    for _ in range(TRIES):
        if delta < DELTA_MIN:
            raise _Stop(f"trust region below {DELTA_MIN:g}")
        lo, hi = np.full(m, -delta), np.full(m, delta)
        lo[frozen] = hi[frozen] = 0.0
        for k in range(n_log):  # log |pole| parts stay in the phase grid
            if not frozen[k]:
                lo[k] = max(lo[k], (log_range[0] - x[k]) / (unit[k] * sc[k]))
                hi[k] = min(hi[k], (log_range[1] - x[k]) / (unit[k] * sc[k]))
        if params.biproper and not frozen[-1]:  # d keeps C1's leading sign (d = 0 allowed)
            # with u: at most DIRECT_SHRINK of d in a step (approached, 0 is never reached)
            lim = -(DIRECT_SHRINK if "u" in prob.outputs else 1.0) * x[-1] / (unit[-1] * sc[-1])
            if lead_sign > 0:
                lo[-1] = max(lo[-1], lim)
            else:
                hi[-1] = min(hi[-1], lim)
        lo, hi = np.minimum(lo, 0.0), np.maximum(hi, 0.0)
        sol = _qp_cuts(H, Js, er, Qs, q - marg, eq, ub, lo, hi, _cut_start(er, f, prev))
        if sol is None:
            delta *= REJECT_SHRINK
            state["rejected"] += 1
            continue
        d_s, z, mu, nu = sol
        dxi = sc * d_s
        model = z + 0.5 * float(d_s @ Bs @ d_s)  # the QP model without its regularisation
        pred = f - model
        inside = float(np.max(np.abs(d_s))) < 0.99 * delta
        if pred <= CONVERGED * f and inside:
            raise _Stop(f"converged: the QP predicts a relative gain below {CONVERGED:g}")
        xn = _snap_direct(x + unit * dxi, params, unit)
        an, raw_n, en, fn = _trial(prob, params, xn, state["ends"], record)
        if en is not None and fn > f - GROW_RATIO * pred:
            # second-order correction (step 3): the same QP with the constant terms taken at
            # the trial point, ``e(x + d) - J d``: the curvature of the active peaks that the
            # Lagrangian's Hessian weighs only by their (small) multipliers
            er2 = en[rows] - Js @ d_s
            q2 = _phase(an, jw, c1) - Qs @ d_s
            active = np.abs(mu) > _ACTIVE_MU * np.max(np.abs(mu))
            sol2 = _qp_cuts(H, Js, er2, Qs, q2 - marg, eq, ub, lo, hi,
                            _cut_start(er2, f, prev | active))
            if sol2 is not None:
                xn2 = _snap_direct(x + unit * (sc * sol2[0]), params, unit)
                trial2 = _trial(prob, params, xn2, state["ends"], record)
                record["corrections"] += 1
                if trial2[3] < (1.0 - ACCEPT_GAIN) * fn:  # better by far more than rounding
                    d_s, z, mu, nu = sol2
                    dxi, xn = sc * d_s, xn2
                    an, raw_n, en, fn = trial2
        if fn < (1.0 - ACCEPT_GAIN) * f:
            ratio = (f - fn) / pred if pred > 0 else 0.0
            if ratio > GROW_RATIO and not inside:
                delta = min(2.0 * delta, DELTA_MAX)
            elif ratio < SHRINK_RATIO:
                delta *= 0.5
            mu = np.where(np.abs(mu) > _ACTIVE_MU * np.max(np.abs(mu)), mu, 0.0)
            nu = np.where(np.abs(nu) > _ACTIVE_MU * max(float(np.max(np.abs(nu), initial=0.0)),
                                                        1e-300), nu, 0.0)
            mu_full = np.zeros(e.size)
            mu_full[np.flatnonzero(rows)] = mu
            state.update(x=xn, e=en, raw=raw_n, f=fn, q=_phase(an, jw, c1), best=an, delta=delta,
                         mu=mu_full, nu=nu, step=dxi, grad=J.T @ mu - Q.T @ nu)
            return
        state["rejected"] += 1
        delta = REJECT_SHRINK * min(delta, float(np.max(np.abs(d_s))))
    state["delta"] = delta
    state["mu"] = None  # no accepted step: no curvature pair for BFGS next time
