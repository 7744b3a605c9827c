"""Convex fits with fixed stable poles: weighted least squares and minimax (SOCP).

With the poles ``p_k`` fixed in the open left half-plane, the model
``H~(s) = d + sum_k r_k/(s - p_k)`` is linear in its real parameters
(the residue of a real pole; real and imaginary part of the residue of a
complex pair, whose conjugate gets the conjugate residue; the direct term
``d``), so fitting it is convex and the result is stable by construction.

- ``"lsq"``: ``min sum_i |w_i (H~(jw_i) - H(jw_i))|^2`` (numpy ``lstsq``, or a
  cvxpy QP when constraints are active);
- ``"minimax"``: ``min t`` s.t. ``|w_i (H~(jw_i) - H(jw_i))| <= t`` for every grid
  point: one 3-dimensional second-order cone per frequency, solved by Clarabel.

``w_i = weight(w_i) / |H(jw_i)|``: relative error, the right measure across
decades (Gustavsen and Semlyen, IEEE Trans. Power Delivery 14(3), 1999). The cvxpy
problem is built once per shape with ``cvxpy.Parameter`` data (DPP) and cached, so
refitting targets of the same shape (a sweep over ``v``, gains, weights) only re-solves it.

Optional linear constraints: ``H~(0) = H(0)`` (DC gain), residue signs that make
the model minimum-phase with a stable inverse (real poles only: residues of one
sign ``sigma`` and ``d >= 0`` make the zeros interlace the poles; for
``sigma < 0`` also ``H~(0) >= 1e-4 |H(jw_1)|``), and ``|d| <= hf_bound``. Sign
violations at the solver's tolerance are clipped to zero after the solve.

References
----------
S. Boyd, L. Vandenberghe, Convex Optimization, Cambridge University Press, 2004, ch. 6
(least-squares and Chebyshev approximation) and sec. 4.4 (second-order cone programmes).
B. Gustavsen, A. Semlyen, "Rational approximation of frequency domain responses by vector
fitting", IEEE Trans. Power Delivery 14(3):1052-1061, 1999.
S. Diamond, S. Boyd, "CVXPY: a Python-embedded modeling language for convex optimization",
J. Machine Learning Research 17(83):1-5, 2016.
P. J. Goulart, Y. Chen, "Clarabel: an interior-point solver for conic programs with
quadratic objectives", arXiv:2405.12762, 2024.
"""

from __future__ import annotations

import time
import warnings
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from .._shared.blas import single_thread_blas

__all__ = ["PoleBasis", "fit_residues", "FitResult"]


class PoleBasis:
    """Real parametrisation of ``d + sum r_k/(s - p_k)`` for conjugate-closed poles."""

    def __init__(self, poles: np.ndarray, tol: float = 1e-9):
        p = np.asarray(poles, dtype=complex).ravel()
        is_real = np.abs(p.imag) <= tol * np.maximum(np.abs(p), 1e-300)
        self.real = p[is_real].real
        self.upper = p[~is_real & (p.imag > 0)]
        if self.upper.size * 2 != np.count_nonzero(~is_real):
            raise ValueError("poles: complex poles must come in conjugate pairs")
        self.n_states = self.real.size + 2 * self.upper.size
        self.ncol = self.real.size + 2 * self.upper.size + 1  # + direct term

    def matrix(self, s: np.ndarray) -> np.ndarray:
        """Complex design matrix (len(s) x ncol); last column is the direct term."""
        s = np.asarray(s, dtype=complex)[:, None]
        cols = [1.0 / (s - self.real[None, :])]
        if self.upper.size:
            a = 1.0 / (s - self.upper[None, :])
            b = 1.0 / (s - self.upper.conj()[None, :])
            cols += [a + b, 1j * (a - b)]
        cols.append(np.ones((s.shape[0], 1)))
        return np.hstack(cols)

    def unpack(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """Poles, residues (conjugate-closed) and direct term from the real parameters."""
        nr, nc = self.real.size, self.upper.size
        rr = x[:nr].astype(complex)
        ru = x[nr:nr + nc] + 1j * x[nr + nc:nr + 2 * nc]
        poles = np.concatenate([self.real.astype(complex), self.upper, self.upper.conj()])
        res = np.concatenate([rr, ru, ru.conj()])
        return poles, res, float(x[-1])


def _times(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``A @ x`` for a complex matrix and a real vector, as complex @ complex: numpy's
    mixed-type matmul does not use BLAS and cost 0.5-14 ms for a 772 x 13 fit matrix
    (0.02 ms as complex @ complex) -- most of the time of a fit's pole relocation."""
    return A @ np.asarray(x, dtype=complex)


@dataclass
class FitResult:
    poles: np.ndarray
    residues: np.ndarray
    direct: float
    objective: float  # max (minimax) or rms (lsq) weighted error on the grid
    info: dict


#: Compiled problems by shape, least recently used dropped beyond ``CACHE_SIZE``.
_CACHE: OrderedDict = OrderedDict()
CACHE_SIZE = 32
#: Lower bound on ``gain_sign * H~(0)`` for sign-constrained fits with negative residues,
#: relative to ``|H|`` at the first grid point (out of band, so harmless to the fit).
MP_DC_MARGIN = 1e-4


def _build(kind: str, m: int, ncol: int, n_real: int, dc: bool, mp: bool, hf: bool):
    """Build (once per shape) the DPP problem; returns (problem, parameters, x, t)."""
    import cvxpy as cp

    par = {"Mre": cp.Parameter((m, ncol), name="Mre"), "Mim": cp.Parameter((m, ncol), name="Mim"),
           "bre": cp.Parameter(m, name="bre"), "bim": cp.Parameter(m, name="bim")}
    x = cp.Variable(ncol, name="x")
    res_re = par["Mre"] @ x - par["bre"]
    res_im = par["Mim"] @ x - par["bim"]
    cons = []
    t = None
    if kind == "minimax":
        t = cp.Variable(name="t")
        # one 3-dimensional cone per frequency: |res_i| <= t
        cons.append(cp.SOC(t * np.ones(m), cp.vstack([res_re, res_im]), axis=0))
        obj = cp.Minimize(t)
    else:
        obj = cp.Minimize(cp.sum_squares(res_re) + cp.sum_squares(res_im))
    if dc:
        par["a0"] = cp.Parameter(ncol, name="a0")
        par["h0"] = cp.Parameter(name="h0")
        cons.append(par["a0"] @ x == par["h0"])
    if mp:
        par["sgn"] = cp.Parameter(n_real, name="sgn")
        par["gsgn"] = cp.Parameter(name="gsgn")
        par["a0mp"] = cp.Parameter(ncol, name="a0mp")
        cons.append(cp.multiply(par["sgn"], x[:n_real]) >= 0)
        cons.append(par["gsgn"] * x[-1] >= 0)
        par["mp0"] = cp.Parameter(nonneg=True, name="mp0")
        cons.append(par["a0mp"] @ x >= par["mp0"])
    if hf:
        par["hf"] = cp.Parameter(nonneg=True, name="hf")
        cons.append(cp.abs(x[-1]) <= par["hf"])
    prob = cp.Problem(obj, cons)
    if not prob.is_dcp(dpp=True):  # pragma: no cover - guards the construction above
        raise RuntimeError("internal error: the fitting problem is not DPP")
    return prob, par, x, t


def _minimax_clarabel(A, y, cs, basis, h, dc_gain, residue_sign, gain_sign, hf_bound):
    """The minimax SOCP in Clarabel's standard form, solved cold; (status, scaled x or None).

    Unknowns ``z = (x, t)`` with ``x`` the column-scaled parameters (``A / cs``).
    Clarabel solves ``min q'z`` s.t. ``b - G z in K``; the cones, in order: the
    equality ``a0 x = H(0)`` (zero cone, with ``dc_gain``), the sign and bound rows
    (non-negative cone: the same constraints as the cvxpy model of :func:`_build`),
    then one 3-dimensional second-order cone ``(t, Re r_i, Im r_i)`` per frequency,
    ``r_i = (A x / cs - y)_i``. This is the problem cvxpy hands to Clarabel, built in
    numpy: cvxpy's canonicalisation of a new shape (every order of
    :func:`fracapprox.choose_order` is one) cost 5-10x the solve. No warm start
    (see :func:`_solve_once`).
    """
    import clarabel
    import scipy.sparse as sp

    As = A / cs
    m, ncol = As.shape
    nz = ncol + 1
    a0 = basis.matrix(np.zeros(1))[0].real / cs
    zero_rows, zero_b, nn_rows, nn_b = [], [], [], []
    if dc_gain is not None:
        zero_rows.append(np.append(a0, 0.0))
        zero_b.append(float(dc_gain))
    if residue_sign is not None:
        nr = basis.real.size
        for k in range(nr):  # gain_sign * residue_sign * x_k >= 0
            row = np.zeros(nz)
            row[k] = -gain_sign * residue_sign
            nn_rows.append(row)
            nn_b.append(0.0)
        row = np.zeros(nz)
        row[ncol - 1] = -gain_sign  # gain_sign * d >= 0
        nn_rows.append(row)
        nn_b.append(0.0)
        if residue_sign < 0:  # gain_sign * H~(0) >= MP_DC_MARGIN |h_0|
            nn_rows.append(np.append(-gain_sign * a0, 0.0))
            nn_b.append(-MP_DC_MARGIN * abs(h[0]))
    if hf_bound is not None:  # |d| <= hf_bound (scaled units)
        for sgn in (1.0, -1.0):
            row = np.zeros(nz)
            row[ncol - 1] = sgn
            nn_rows.append(row)
            nn_b.append(float(hf_bound) * cs[-1])
    # SOC rows, interleaved per frequency: s = (t, Re r_i, Im r_i) = b - G z
    soc = np.zeros((3 * m, nz))
    soc[0::3, ncol] = -1.0
    soc[1::3, :ncol] = -As.real
    soc[2::3, :ncol] = -As.imag
    bsoc = np.zeros(3 * m)
    bsoc[1::3] = -y.real
    bsoc[2::3] = -y.imag
    G = sp.csc_matrix(np.vstack([np.reshape(zero_rows, (-1, nz)), np.reshape(nn_rows, (-1, nz)),
                                 soc]))
    b = np.concatenate([zero_b, nn_b, bsoc])
    cones = ([clarabel.ZeroConeT(len(zero_b))] if zero_b else []) + \
        ([clarabel.NonnegativeConeT(len(nn_b))] if nn_b else []) + \
        [clarabel.SecondOrderConeT(3)] * m
    q = np.zeros(nz)
    q[ncol] = 1.0
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    sol = clarabel.DefaultSolver(sp.csc_matrix((nz, nz)), q, G, b, cones, settings).solve()
    status = {clarabel.SolverStatus.Solved: "optimal",
              clarabel.SolverStatus.AlmostSolved: "optimal_inaccurate"}.get(sol.status)
    if status is None:
        return str(sol.status).split(".")[-1].lower(), None
    x = np.asarray(sol.x, dtype=float)[:ncol]
    if not np.all(np.isfinite(x)):
        return "numerical_error", None
    return status, x


def _solve_once(compiled, A, y, cs, basis, h, dc_gain, residue_sign, gain_sign, hf_bound):
    """Solve the compiled problem with column scaling ``cs``; (status, scaled x or None)."""
    import cvxpy as cp

    prob, par, x, _ = compiled
    As = A / cs
    par["Mre"].value, par["Mim"].value = As.real, As.imag
    par["bre"].value, par["bim"].value = y.real, y.imag
    a0 = basis.matrix(np.zeros(1))[0].real / cs
    if dc_gain is not None:
        par["a0"].value = a0
        par["h0"].value = float(dc_gain)
    if residue_sign is not None:
        par["sgn"].value = gain_sign * residue_sign * np.ones(basis.real.size)
        par["gsgn"].value = float(gain_sign)
        par["a0mp"].value = gain_sign * a0 if residue_sign < 0 else np.zeros(basis.ncol)
        # H~(0) strictly positive (MP_DC_MARGIN |H(s_0)|) keeps the zero nearest the
        # origin strictly in the left half-plane
        par["mp0"].value = MP_DC_MARGIN * abs(h[0]) if residue_sign < 0 else 0.0
    if hf_bound is not None:
        par["hf"].value = float(hf_bound) * cs[-1]
    with warnings.catch_warnings():
        # "Solution may be inaccurate": recorded in info["status"]; the error the
        # user sees is recomputed from the exact target anyway
        warnings.filterwarnings("ignore", message="Solution may be inaccurate")
        try:
            # warm_start=False: re-solving a cached problem through cvxpy's Clarabel warm
            # path returned status 'optimal' for fits 500x worse than a cold solve
            # (s^0.5, order 15, after a minimax fit of the same shape); the DPP
            # canonicalisation is still reused.
            prob.solve(solver=cp.CLARABEL, warm_start=False)
        except cp.error.SolverError:
            return "solver_error", None
    if prob.status not in ("optimal", "optimal_inaccurate") or x.value is None:
        return prob.status, None
    return prob.status, np.asarray(x.value, dtype=float)


def _clip_signs(x_full, basis, residue_sign, gain_sign):
    """Remove sign violations at the solver's tolerance so the constraints hold exactly."""
    if residue_sign is None:
        return x_full
    x_full = x_full.copy()
    nr = basis.real.size
    bad = gain_sign * residue_sign * x_full[:nr] < 0
    x_full[:nr][bad] = 0.0
    if gain_sign * x_full[-1] < 0:
        x_full[-1] = 0.0
    return x_full


def fit_residues(poles: np.ndarray, s: np.ndarray, h: np.ndarray, wt: np.ndarray, *,
                 kind: str = "minimax", dc_gain: float | None = None,
                 residue_sign: int | None = None, gain_sign: int = 1,
                 hf_bound: float | None = None) -> FitResult:
    """Fit residues and direct term to ``h = H(s)`` with fixed ``poles``.

    Parameters
    ----------
    poles : complex array, conjugate-closed, ``Re p < 0``.
    s : complex array of evaluation points (``1j * omega``).
    h : target values; ``wt`` : non-negative row weights (``weight / |H|``).
    kind : ``"lsq"`` or ``"minimax"``.
    dc_gain : impose ``H~(0) = dc_gain``.
    residue_sign : ``+1`` / ``-1`` imposes ``gain_sign * sign * r_k >= 0`` on every
        (real) residue, ``gain_sign * d >= 0`` and ``gain_sign * H~(0) >= MP_DC_MARGIN |h_0|``
        (minimum-phase with stable inverse, see module notes).
    hf_bound : impose ``|d| <= hf_bound``.
    """
    basis = PoleBasis(poles)
    if residue_sign is not None and basis.upper.size:
        raise ValueError("residue sign constraints need real poles only")
    with single_thread_blas():  # small products: threads only wait (fracapprox._shared.blas)
        return _fit(basis, s, h, wt, kind, dc_gain, residue_sign, gain_sign, hf_bound)


def _fit(basis, s, h, wt, kind, dc_gain, residue_sign, gain_sign, hf_bound) -> FitResult:
    A = basis.matrix(s) * wt[:, None]
    y = h * wt
    # column scaling for conditioning (undone on output)
    cs = np.sqrt(np.sum(np.abs(A) ** 2, axis=0))
    cs[cs == 0] = 1.0
    As = A / cs
    Mr = np.vstack([As.real, As.imag])
    br = np.concatenate([y.real, y.imag])
    constrained = dc_gain is not None or residue_sign is not None or hf_bound is not None
    t0 = time.perf_counter()
    info = {"kind": kind, "grid_points": int(s.size), "unknowns": int(basis.ncol)}
    if kind == "lsq" and not constrained:
        xs, *_ = np.linalg.lstsq(Mr, br, rcond=None)
        x_full = xs / cs
        info.update(solver="numpy.linalg.lstsq")
    else:
        key = (kind, s.size, basis.ncol, basis.real.size, dc_gain is not None,
               residue_sign is not None, hf_bound is not None)
        if kind == "minimax":  # the SOCP straight to Clarabel (no cvxpy canonicalisation)
            solve = _minimax_clarabel
        else:  # constrained least squares: the cached cvxpy QP
            if key not in _CACHE:
                _CACHE[key] = _build(kind, s.size, basis.ncol, basis.real.size, *key[4:])
                info["compiled"] = True
                while len(_CACHE) > CACHE_SIZE:
                    _CACHE.popitem(last=False)
            _CACHE.move_to_end(key)

            def solve(*args):
                return _solve_once(_CACHE[key], *args)
        # Variable scaling for the conic solver: first unknowns of the size of the
        # unconstrained least-squares solution (O(1) for the solver), then, if that solve
        # is not cleanly optimal, plain column scaling; the better fit is kept. With column
        # scaling alone the direct term of a rising target (~1e5 in scaled units, cancelling
        # the residues at low frequency) met Clarabel's regularisation: "optimal" fits 10-20x
        # worse than a feasible point (s^0.5 on 8 decades with minimum_phase: 26 deg, not 1.5).
        xl = np.linalg.lstsq(Mr, br, rcond=None)[0]
        sc = np.maximum(np.abs(xl), 1e-6 * np.max(np.abs(xl)))
        scalings = [cs / sc, cs] if np.all(np.isfinite(sc)) and np.all(sc > 0) else [cs]
        best = None
        for c in scalings:
            status, xc = solve(A, y, c, basis, h, dc_gain, residue_sign, gain_sign, hf_bound)
            if xc is not None:
                xf = _clip_signs(xc / c, basis, residue_sign, gain_sign)
                e = np.abs(_times(A, xf) - y)
                err = float(np.max(e)) if kind == "minimax" else float(np.sum(e**2))
                if best is None or err < best[0]:
                    best = (err, xf, status)
            if status == "optimal":
                break
        if best is None:
            raise ValueError(
                f"the convex {kind} fit failed ({status}); the constraints may be "
                f"infeasible for these poles (relax dc_gain / minimum_phase / hf_bound)")
        x_full = best[1]
        info.update(solver="cvxpy+CLARABEL", status=best[2])
    info["solve_time_s"] = time.perf_counter() - t0
    e = np.abs(_times(A, x_full) - y)
    obj = float(np.max(e)) if kind == "minimax" else float(np.sqrt(np.mean(e**2)))
    poles_out, res, d = basis.unpack(x_full)
    return FitResult(poles_out, res, d, obj, info)
