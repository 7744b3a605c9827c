"""Exact derivatives of the polish's sampled errors: modal sensitivities of the loop.

The time-domain polish (:mod:`._time_polish`) needs the Jacobian of the sampled step
errors ``e(t_i; x) = y_a(t_i; x) - y(t_i)`` (and of ``u``) with respect to the
approximant's parameters ``x`` (:class:`._polish_problem.Params`). Central differences
cost ``2 m`` loop simulations a step and carry the simulations' rounding divided by the
step; here the derivative is taken once, in closed form, from the eigen-decomposition of
the approximated loop.

Method. A SISO realisation ``(A, B, C, D)`` with distinct eigenvalues ``A = V diag(l)
V^-1`` has the step response ``y(t) = D + sum_i g_i phi(l_i, t)``, ``g_i = (C V)_i
(V^-1 B)_i``, ``phi(l, t) = (exp(l t) - 1) / l``. With ``M = V^-1 (dA) V`` (first-order
perturbation theory; Golub and Van Loan 2013, sec. 7.2.2; the eigenvector derivative of
Magnus 1985, normalised so that ``dV = V Omega``, ``Omega_ij = M_ij / (l_j - l_i)``,
``Omega_ii = 0``: ``g`` does not depend on the eigenvectors' scaling):

    dl_i = M_ii,
    dg_i = ((dC) V + (C V) Omega)_i (V^-1 B)_i + (C V)_i (V^-1 dB - Omega V^-1 B)_i,
    dy(t) = dD + sum_i dg_i phi(l_i, t) + g_i dl_i dphi/dl(l_i, t).

The matrices' derivatives ``dA, dB, dC, dD`` are exact: the loop is assembled from a
realisation of the approximant that is analytic in ``x`` (``exp`` of the log pole
positions, linear in the residues) by products and one division only, so a complex step
(Squire and Trapp 1998; Martins, Sturdza and Alonso 2003) ``dM = Im M(x + i h e_k) / h``
with ``h = 1e-30`` has no truncation error above rounding and no subtraction. The result
is accurate to the conditioning of the eigen-decomposition (``cond(V)``, at most
:data:`._loop_sim.MODAL_COND` where it is used) times the eigenvalue gaps; where the loop
has no modal form (near-defective ``A``, an improper ``P``) :func:`modal_jacobian`
returns None and the polish takes central differences instead.

References
----------
G. H. Golub, C. F. Van Loan, Matrix Computations, 4th ed., Johns Hopkins, 2013, sec. 7.2.
J. R. Magnus, "On differentiating eigenvalues and eigenvectors", Econometric Theory 1
(1985) 179-191.
W. Squire, G. Trapp, "Using complex variables to estimate derivatives of real
functions", SIAM Review 40 (1998) 110-112.
J. R. R. A. Martins, P. Sturdza, J. J. Alonso, "The complex-step derivative
approximation", ACM Trans. Math. Software 29 (2003) 245-262.
"""

from __future__ import annotations

import numpy as np

from ._loop_sim import MODAL_COND

__all__ = ["modal_jacobian", "c1_realisation", "loop_matrices", "COMPLEX_STEP"]

#: Complex step: exact to rounding for any tiny h (no subtraction).
COMPLEX_STEP = 1e-30
#: Below this |l t| the derivative of phi is taken from its Taylor series (the closed
#: form cancels): t^2/2 (1 + 2 l t/3 + (l t)^2/4), error below (l t)^3 t^2 / 30.
_SERIES_LT = 1e-3


def c1_realisation(params, x: np.ndarray):
    """``(A, B, C, D)`` of the approximant ``C1a`` at ``x``, analytic in ``x``.

    A real pole ``p = -exp(x_p)`` with residue ``r``: ``A = p, B = 1, C = r``; a pair
    ``p = -exp(x_a) + i exp(x_b)`` with residue ``c + i e``: ``A = [[Re p, -Im p], [Im p,
    Re p]], B = [1, 0]', C = [2c, -2e]`` (``r/(s - p) + conj(r)/(s - conj(p))``); ``D``
    the direct term. Complex ``x`` gives complex matrices (the complex step); a 2-D ``x``
    (one parameter vector per row) gives stacks of matrices (leading axis).
    """
    X = np.atleast_2d(np.asarray(x, dtype=complex))
    K = X.shape[0]
    nr, nc = params.nr, params.nc
    k = np.cumsum([0, nr, nc, nc, nr, nc, nc])
    n = nr + 2 * nc
    A = np.zeros((K, n, n), dtype=complex)
    B = np.zeros((K, n, 1), dtype=complex)
    C = np.zeros((K, 1, n), dtype=complex)
    idx = np.arange(nr)
    A[:, idx, idx] = -np.exp(X[:, k[0]:k[1]])
    B[:, idx, 0] = 1.0
    C[:, 0, idx] = X[:, k[3]:k[4]]
    re, im = -np.exp(X[:, k[1]:k[2]]), np.exp(X[:, k[2]:k[3]])
    i = nr + 2 * np.arange(nc)
    A[:, i, i] = re
    A[:, i + 1, i + 1] = re
    A[:, i, i + 1], A[:, i + 1, i] = -im, im
    B[:, i, 0] = 1.0
    C[:, 0, i], C[:, 0, i + 1] = 2.0 * X[:, k[4]:k[5]], -2.0 * X[:, k[5]:k[6]]
    D = np.zeros((K, 1, 1), dtype=complex)
    if params.biproper:
        D[:, 0, 0] = X[:, k[6]]
    out = (A, B, C, D)
    return out if np.ndim(x) == 2 else tuple(m_[0] for m_ in out)


def _stack(m, K):
    m = np.asarray(m)
    return m if m.ndim == 3 else np.broadcast_to(m, (K,) + m.shape)


def _series(first, second):
    """``second * first`` (input into ``first``) of stacks of ``(A, B, C, D)``."""
    K = max(np.asarray(m).shape[0] if np.ndim(m) == 3 else 1 for m in (*first, *second))
    A1, B1, C1, D1 = (_stack(m, K) for m in first)
    A2, B2, C2, D2 = (_stack(m, K) for m in second)
    n1, n2 = A1.shape[1], A2.shape[1]
    top = np.concatenate([A1, np.zeros((K, n1, n2), dtype=A1.dtype)], axis=2)
    bottom = np.concatenate([B2 @ C1, A2], axis=2)
    return (np.concatenate([top, bottom], axis=1), np.concatenate([B1, B2 @ D1], axis=1),
            np.concatenate([D2 @ C1, C2], axis=2), D2 @ D1)


def _times_polynomial(sys, q):
    """Proper part of ``q(s) H(s)`` (as
    :func:`fracapprox.approx._improper_factors.times_polynomial`, for stacks, complex-safe):
    ``(A, B, sum_k q_k C A^k, q_0 D + sum_{k>=1} q_k C A^(k-1) B)``."""
    A, B, C, D = sys
    qa = np.asarray(q, dtype=float)[::-1]
    CAk = [C]
    for _ in range(qa.size - 1):
        CAk.append(CAk[-1] @ A)
    Cn = sum(qa[k] * CAk[k] for k in range(qa.size))
    Dn = qa[0] * D
    for k in range(1, qa.size):
        Dn = Dn + qa[k] * (CAk[k - 1] @ B)
    return A, B, Cn, Dn


def loop_matrices(fast, c1, with_u: bool):
    """``T`` and the proper part of ``U`` of :class:`._polish_problem.FastLoop` ``fast``
    for stacks of approximant realisations ``c1`` (the same transfer functions as
    :meth:`~._polish_problem.FastLoop.systems`, complex-safe; leading axis the stack)."""
    A, B, C, D = _series(c1, fast.P)
    k = (1.0 / (1.0 + D[:, 0, 0]))[:, None, None]
    At = A - k * (B @ C)
    T = (At, k * B, k * C, k * D)
    if not with_u:
        return T, None
    S = (At, k * B, -k * C, k)
    U = _times_polynomial(_series(_series(S, c1), fast.d2), fast.n2)
    return T, U


def _dphi(lam: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``d/dl (exp(l t) - 1) / l`` on the grid ``t`` (rows) for each ``l`` (columns)."""
    lt = np.outer(t, lam)
    small = np.abs(lt) < _SERIES_LT
    safe = np.where(lam == 0, 1.0, lam)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        full = (lt * np.exp(lt) - np.expm1(lt)) / safe**2
    t2 = (t**2)[:, None] * np.ones_like(lt)
    series = 0.5 * t2 * (1.0 + lt * (2.0 / 3.0) + lt**2 / 4.0)
    return np.where(small, series, full)


def _phi(lam: np.ndarray, t: np.ndarray) -> np.ndarray:
    lt = np.outer(t, lam)
    safe = np.where(lam == 0, 1.0, lam)
    with np.errstate(over="ignore", invalid="ignore"):
        out = np.expm1(lt) / safe
    out[:, lam == 0] = t[:, None]
    return out


class _Modal:
    """Eigen-decomposition of one realisation and its sensitivities (module docstring)."""

    def __init__(self, sys0):
        A, B, C, D = (np.real(m) for m in sys0)
        self.lam, self.V = np.linalg.eig(A)
        self.ok = bool(np.all(np.isfinite(self.lam)) and np.linalg.cond(self.V) <= MODAL_COND)
        if not self.ok:
            return
        self.W = np.linalg.inv(self.V)
        self.ct = (C @ self.V)[0]
        self.bt = (self.W @ B)[:, 0]
        self.g = self.ct * self.bt
        gap = self.lam[None, :] - self.lam[:, None]  # l_j - l_i
        np.fill_diagonal(gap, 1.0)
        self.F = 1.0 / gap
        np.fill_diagonal(self.F, 0.0)

    def derivatives(self, dA, dB, dC, dD):
        """``(dl, dg, dD)`` of every parameter: stacks over the first axis."""
        M = self.W @ dA @ self.V
        dl = np.diagonal(M, axis1=1, axis2=2)
        Om = M * self.F
        dct = (dC @ self.V)[:, 0, :] + np.einsum("i,kij->kj", self.ct, Om)
        dbt = (self.W @ dB)[:, :, 0] - np.einsum("kij,j->ki", Om, self.bt)
        dg = dct * self.bt + self.ct * dbt
        return dl, dg, dD[:, 0, 0]

    def response_jacobian(self, deriv, t, phi=None):
        """``d y(t) / d x`` (rows ``t``, one column per parameter); ``phi``:
        ``_phi(lam, t)`` if already computed."""
        dl, dg, dD = deriv
        phi = _phi(self.lam, t) if phi is None else phi
        J = phi @ dg.T + _dphi(self.lam, t) @ (self.g * dl).T
        return np.real(J) + np.real(dD)[None, :]


def modal_jacobian(problem, params, x: np.ndarray, rows: np.ndarray | None = None,
                   with_errors: bool = False):
    """Jacobian of :meth:`._polish_problem.Problem.errors` at ``x`` (same row order; only
    the rows of the boolean mask ``rows`` if given), or None where the loop has no
    well-conditioned modal form (then use central differences). With ``with_errors``
    ``(J, e)``: also the errors themselves on those rows, from the same eigen-decomposition
    (``y = D + sum_i g_i phi(l_i, t)``, no further simulation).

    Parameters
    ----------
    problem : polish_problem.Problem
    params : polish_problem.Params
    x : numpy.ndarray
        Real parameters.
    rows : numpy.ndarray of bool, optional
        Mask of the stacked samples.
    with_errors : bool
        Return the errors on the rows too.
    """
    fast = problem.fast
    if not fast.proper:
        return None
    with_u = "u" in problem.outputs
    m = x.size
    # row 0: x itself; row k + 1: the complex step in parameter k (one stacked assembly,
    # no simulation)
    X = np.tile(x.astype(complex), (m + 1, 1))
    X[1 + np.arange(m), np.arange(m)] += 1j * COMPLEX_STEP
    systems = loop_matrices(fast, c1_realisation(params, X), with_u)
    out = {}
    for j, o in enumerate(("y", "u")):
        if systems[j] is None:
            continue
        modal = _Modal(tuple(mat[0] for mat in systems[j]))
        if not modal.ok:
            return None
        mats = [np.imag(mat[1:]) / COMPLEX_STEP for mat in systems[j]]
        out[o] = (modal, modal.derivatives(*mats), float(np.real(systems[j][3][0, 0, 0])))
    parts, errs = [], []
    for o, t, keep, ref in problem.blocks(rows):
        modal, deriv, d0 = out[o]
        phi = _phi(modal.lam, t[keep])
        parts.append(modal.response_jacobian(deriv, t[keep], phi))
        if with_errors:
            errs.append(d0 + np.real(phi @ modal.g) - ref[keep])
    J = np.vstack(parts) if parts else np.zeros((0, m))
    if not np.all(np.isfinite(J)):
        return None
    if not with_errors:
        return J
    e = np.concatenate(errs) if errs else np.zeros(0)
    return (J, e) if np.all(np.isfinite(e)) else None


def c1_derivatives(params, x: np.ndarray, s: np.ndarray) -> np.ndarray:
    """``d C1a(s) / d x`` at the points ``s`` (rows) for every parameter (columns), in
    closed form: ``r p / (s - p)^2`` for a real pole's log position, ``1 / (s - p)`` for
    its residue, the pair's terms ``r / (s - p) + conj(r) / (s - conj(p))`` differentiated
    in ``log(-Re p)``, ``log(Im p)``, ``Re r``, ``Im r``, and 1 for the direct term."""
    pr, pc, rr, rc, _ = params.split(x)
    s = np.asarray(s, dtype=complex)[:, None]
    a, b = pr[None, :], pc[None, :]
    q1, q2 = 1.0 / (s - b), 1.0 / (s - np.conj(b))
    re, im = pc.real[None, :], pc.imag[None, :]
    cols = [rr[None, :] * a / (s - a) ** 2,
            (rc[None, :] * q1**2 + np.conj(rc)[None, :] * q2**2) * re,
            (rc[None, :] * q1**2 - np.conj(rc)[None, :] * q2**2) * 1j * im,
            1.0 / (s - a), q1 + q2, 1j * (q1 - q2)]
    if params.biproper:
        cols.append(np.ones((s.shape[0], 1), dtype=complex))
    return np.hstack(cols)
