"""Convex residue step of the loop-weighted fit: weighted L1 / minimax of ``eps``, minimum phase.

With the poles ``p_k`` fixed (stable), the approximant
``A(s) = d + sum_k r_k/(s - p_k)`` and the ratio ``q = A / C1 = 1 + eps`` are
linear in the real residue parameters ``x`` (:class:`~.convex.PoleBasis`), so

    minimise   max_o  sum_i w_{o,i} |eps_i|        ("l1", o over the outputs y, u)
    or         max_{o,i} w_{o,i} |eps_i|             ("minimax")
    subject to |T_i| |eps_i| <= SMALL_GAIN           (approximated loop stable)
               sin(MP_ANGLE) |q_i| <= Re q_i          (|phase error| <= 90 deg - margin)
               relative-degree and leading-sign constraints (below)

is a second-order cone program (cvxpy + Clarabel, built once per shape with
DPP parameters and re-solved cold: Clarabel's warm path through cvxpy returned
"optimal" fits 500x worse, see :mod:`fracapprox.approx._convex`).

Why this makes the fit minimum phase (argument principle). Let ``C1`` be
analytic and zero-free in the open right half-plane (true for the paper's
cancellers ``1/prod Q_{z,v}``: ``Q`` has no zero on the principal sheet) with
``C1(s) ~ k s^-rho`` at infinity. Give ``A`` the integer relative degree
``r = round(rho)`` (``d = 0`` and the first ``r - 1`` moments ``sum r_k p_k^m``
zero) and a leading coefficient ``c_r`` with ``c_r / k > 0``; then on a large
half-circle ``arg q -> (rho - r) theta`` stays within 45 deg. If also
``Re q(jw) > 0`` for all ``w >= 0``, ``q`` maps the whole Nyquist contour into the
open right half-plane, its winding number is 0, and ``A`` (stable) has no zero
in the closed right half-plane. The cone constraint enforces ``Re q > 0`` with
a margin on a grid from ``w = 0`` to far beyond the poles and the target's
break frequencies; the fitter then verifies the zeros of the result.
Likewise ``(1 + L_a)/(1 + L) = 1 + T eps`` with ``|T eps| < 1`` cannot encircle
0, so the approximated loop is stable when the exact one is.

References
----------
B. D. O. Anderson, S. Vongpanitlerd, Network Analysis and Synthesis: A Modern Systems
Theory Approach, Prentice-Hall, 1973 (positive-real functions).
K. Zhou, J. C. Doyle, K. Glover, Robust and Optimal Control, Prentice-Hall, 1996, ch. 9
(small-gain theorem).
S. Boyd, L. Vandenberghe, Convex Optimization, Cambridge University Press, 2004, sec. 4.4.
S. Diamond, S. Boyd, "CVXPY: a Python-embedded modeling language for convex optimization",
J. Machine Learning Research 17(83):1-5, 2016.
"""

from __future__ import annotations

import time
import warnings
from collections import OrderedDict

import numpy as np

from ..approx._convex import PoleBasis

__all__ = ["fit_loop_residues", "SMALL_GAIN", "MP_ANGLE_DEG"]

#: Bound on ``|T eps|`` on the grid (small-gain margin: any value < 1 certifies stability).
SMALL_GAIN = 0.95
#: The small-gain constraint is imposed where ``|T| >=`` this (elsewhere ``|T eps| < 1`` is
#: implied by the phase constraint for ``|eps| <= 1/SMALL_GAIN_ROWS``, checked afterwards).
SMALL_GAIN_ROWS = 1e-2
#: ``|arg(A / C1)| <= 90 - margin`` degrees on the grid, ``margin = min(MP_ANGLE_DEG,
#: (1 - |rho - r|) 45)``: the asymptote ``(rho - r) 90`` deg must stay inside.
MP_ANGLE_DEG = 5.0
#: Leading coefficient floor: ``|q|`` at the top grid frequency at least this (asymptotically).
LEAD_FLOOR = 1e-3
#: Clarabel settings tried in turn until one solves to "optimal": its defaults, then a
#: larger static regularisation of the KKT system (1e-7 for 1e-8) with tighter iterative
#: refinement. On Example 2's loop (v = 5, 12 states) the defaults fail ("Solver
#: 'CLARABEL' failed") on an SOCP whose optimum (3.46e-5) they reach on another BLAS
#: kernel from poles 4.5e-6 apart; the second settings solve both to 3.4597e-5.
SOLVER_SETTINGS = ({}, {"static_regularization_constant": 1e-7,
                        "iterative_refinement_max_iter": 50,
                        "iterative_refinement_reltol": 1e-14,
                        "iterative_refinement_abstol": 1e-14})
_CACHE: OrderedDict = OrderedDict()
CACHE_SIZE = 16


def moment_rows(basis: PoleBasis, upto: int) -> np.ndarray:
    """Rows ``m = 0..upto-1`` of ``sum_k r_k p_k^m`` (coefficient of ``s^-(m+1)``) in ``x``."""
    rows = np.zeros((upto, basis.ncol))
    nr, nc = basis.real.size, basis.upper.size
    for m in range(upto):
        rows[m, :nr] = basis.real**m
        pm = basis.upper**m
        rows[m, nr:nr + nc] = 2 * pm.real
        rows[m, nr + nc:nr + 2 * nc] = -2 * pm.imag
    return rows


def mp_margin_deg(rho: float, r: int) -> float:
    """Phase margin (deg) of the ``Re q > 0`` constraint for relative degrees ``rho``, ``r``."""
    return min(MP_ANGLE_DEG, (1.0 - abs(rho - r)) * 45.0)


def _build(kind: str, m: int, me: int, ncol: int, r: int):
    import cvxpy as cp

    P = {"Qre": cp.Parameter((m, ncol)), "Qim": cp.Parameter((m, ncol)),
         "Ere": cp.Parameter((me, ncol)), "Eim": cp.Parameter((me, ncol)),
         "wy": cp.Parameter(me, nonneg=True), "wu": cp.Parameter(me, nonneg=True),
         "absT": cp.Parameter(me, nonneg=True), "lead": cp.Parameter(ncol),
         "floor": cp.Parameter(nonneg=True), "Qmp": cp.Parameter((m, ncol))}
    x = cp.Variable(ncol)
    e = cp.Variable(me)
    t = cp.Variable()
    qre, qim = P["Qre"] @ x, P["Qim"] @ x
    # |eps| only where it is weighted or where |T| matters (an unbounded e elsewhere
    # made Clarabel fail for lack of progress)
    cons = [cp.SOC(e, cp.vstack([P["Ere"] @ x - 1.0, P["Eim"] @ x]), axis=0),
            cp.multiply(P["absT"], e) <= SMALL_GAIN,
            cp.SOC(P["Qmp"] @ x, cp.vstack([qre, qim]), axis=0),  # Qmp = Qre / sin(margin)
            P["lead"] @ x >= P["floor"]]
    if r >= 1:
        cons.append(x[ncol - 1] == 0)
    if r >= 2:
        P["mom"] = cp.Parameter((r - 1, ncol))
        cons.append(P["mom"] @ x == 0)
    if kind == "l1":
        cons += [P["wy"] @ e <= t, P["wu"] @ e <= t]
    else:
        cons += [cp.multiply(P["wy"], e) <= t, cp.multiply(P["wu"], e) <= t]
    prob = cp.Problem(cp.Minimize(t), cons)
    if not prob.is_dcp(dpp=True):  # pragma: no cover - guards the construction above
        raise RuntimeError("internal error: the loop-fit problem is not DPP")
    return prob, P, x


def fit_loop_residues(poles: np.ndarray, s: np.ndarray, h: np.ndarray, wy: np.ndarray,
                      wu: np.ndarray, absT: np.ndarray, *, rel_degree: int, lead_sign: float,
                      lead_floor: float, mp_margin_deg: float = MP_ANGLE_DEG,
                      kind: str = "l1") -> tuple[np.ndarray, dict]:
    """Residues and direct term (real parameters ``x`` of ``PoleBasis(poles)``) of the SOCP.

    Parameters
    ----------
    poles : stable, conjugate-closed poles.
    s, h : grid points ``jw`` (``w = 0`` allowed) and ``C1`` there.
    wy, wu : non-negative weights of ``|eps|`` for y and u (zero: constraint-only point).
    absT : ``|T|`` of the exact loop on the grid (small-gain constraint).
    rel_degree : relative degree ``r`` imposed on the model.
    lead_sign, lead_floor : ``lead_sign * c_r >= lead_floor`` (``c_0 = d``).
    mp_margin_deg : ``|arg(A / C1)| <= 90 - mp_margin_deg`` on the grid.
    kind : ``"l1"`` or ``"minimax"``.

    Returns
    -------
    x, info
        ``info`` has ``status``, ``objective`` (in the units of the weights),
        ``solve_time_s`` and ``solver_settings`` (the index in :data:`SOLVER_SETTINGS` of
        the settings that solved it).

    Raises
    ------
    ValueError
        The SOCP is infeasible or the solver failed with every entry of
        :data:`SOLVER_SETTINGS` (too few poles for the constraints).
    """
    import cvxpy as cp

    basis = PoleBasis(poles)
    Q = basis.matrix(s) / h[:, None]
    rows = (wy > 0) | (wu > 0) | (np.asarray(absT) >= SMALL_GAIN_ROWS)
    # columns scaled on the rows that carry |eps|; the phase cone is homogeneous, so each
    # of its rows is scaled to unit norm (|q| spans ~10 decades over the grid)
    cs = np.sqrt(np.sum(np.abs(Q[rows]) ** 2, axis=0))
    cs[cs == 0] = 1.0
    Qs = Q / cs
    rn = np.sqrt(np.sum(np.abs(Qs) ** 2, axis=1))
    Qn = Qs / np.where(rn > 0, rn, 1.0)[:, None]
    lead = (moment_rows(basis, rel_degree)[rel_degree - 1] if rel_degree >= 1
            else np.eye(basis.ncol)[-1]) * lead_sign
    scale = max(float(np.sum(wy) + np.sum(wu)), 1e-300) if kind == "l1" else max(
        float(np.max(np.maximum(wy, wu))), 1e-300)
    key = (kind, s.size, int(np.count_nonzero(rows)), basis.ncol, rel_degree)
    if key not in _CACHE:
        _CACHE[key] = _build(kind, s.size, key[2], basis.ncol, rel_degree)
        while len(_CACHE) > CACHE_SIZE:
            _CACHE.popitem(last=False)
    _CACHE.move_to_end(key)
    prob, P, x = _CACHE[key]
    P["Qre"].value, P["Qim"].value = Qn.real, Qn.imag
    P["Ere"].value, P["Eim"].value = Qs.real[rows], Qs.imag[rows]
    P["wy"].value, P["wu"].value = wy[rows] / scale, wu[rows] / scale
    P["absT"].value = np.asarray(absT, dtype=float)[rows]
    P["Qmp"].value = Qn.real / np.sin(np.radians(mp_margin_deg))
    ls = lead / cs
    nl = max(np.max(np.abs(ls)), 1e-300)
    P["lead"].value = ls / nl
    P["floor"].value = lead_floor / nl
    if rel_degree >= 2:
        mom = moment_rows(basis, rel_degree - 1) / cs
        P["mom"].value = mom / np.maximum(np.max(np.abs(mom), axis=1, keepdims=True), 1e-300)
    t0 = time.perf_counter()
    status, failures, used = None, [], 0
    for k, opts in enumerate(SOLVER_SETTINGS):
        used = k
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Solution may be inaccurate")
            try:
                prob.solve(solver=cp.CLARABEL, warm_start=False, **opts)
            except cp.error.SolverError as exc:
                failures.append(str(exc))
                continue
        status = prob.status
        if status == "optimal" and x.value is not None:
            break
        failures.append(f"status {status}")
    if status not in ("optimal", "optimal_inaccurate") or x.value is None:
        raise ValueError(f"the loop-weighted residue fit failed for these {basis.n_states} "
                         f"poles (relative degree {rel_degree}: {'; '.join(failures)}); "
                         f"try another order")
    xs = np.asarray(x.value, dtype=float) / cs
    if rel_degree >= 1:
        # exact zeros (the solver meets equalities to ~1e-9): d = 0 and the vanishing
        # moments by the least-norm correction, else a tiny s^-1 term of either sign puts
        # a zero far out on the real axis
        xs[-1] = 0.0
        if rel_degree >= 2:
            M = moment_rows(basis, rel_degree - 1)[:, :-1] / cs[None, :-1]
            y = xs[:-1] * cs[:-1]
            y -= M.T @ np.linalg.solve(M @ M.T, M @ y)
            xs[:-1] = y / cs[:-1]
    return xs, {"status": status, "objective": float(prob.value) * scale,
                "solve_time_s": time.perf_counter() - t0, "solver": "cvxpy+CLARABEL",
                "solver_settings": used}
