"""Exact time responses of integer-order systems through python-control.

Integer-order systems (and the integer-order route of fractional ones) are
never inverted numerically: a uniform grid from 0 goes to python-control's
``step_response`` / ``impulse_response`` (zero-order hold by the matrix
exponential, exact for these inputs); other time vectors use the same exact
formulas on the state-space realisation, all times at once.
"""

from __future__ import annotations

import numpy as np

__all__ = ["control_error", "control_response", "expm_times", "CONTROL_REL_ERROR",
           "simulation_error"]

#: Nominal relative error reported for python-control's exact simulation (round-off level).
CONTROL_REL_ERROR = 1e3 * np.finfo(float).eps


def control_error(y: np.ndarray) -> np.ndarray:
    """Error estimate of an exact (matrix-exponential) simulation: round-off only.

    ``eps (1000 + n) max|y|`` per point: ``CONTROL_REL_ERROR`` plus ``eps`` per
    time step of python-control's recursion ``x_(k+1) = Ad x_k + Bd u_k``, whose
    round-off accumulates over the ``n`` steps (measured: 6e-12 after 4e5 steps
    of a mode with damping 1e-5, where ``1000 eps max|y|`` alone gave 4e-13).
    """
    n = y.size
    return (CONTROL_REL_ERROR + n * np.finfo(float).eps) * np.max(np.abs(y)) * np.ones(y.shape)


#: Time points sampled to size ``||e^(M t)||`` in :func:`simulation_error`.
NORM_SAMPLES = 48


def simulation_error(sys, t: np.ndarray, y: np.ndarray, kind: str) -> np.ndarray:
    """Error estimate of :func:`control_response` that grows with ``t`` and conditioning.

    ``control_error(y) + eps kappa(V) ||M||_1 t S`` with ``M = [[A, B], [0, 0]]`` (step)
    or ``A`` (impulse) of python-control's realisation, ``kappa(V)`` the condition number
    of the eigenvectors of ``A`` (a perturbation ``eps ||A||`` of the realisation moves an
    eigenvalue by up to ``kappa eps ||A||``, whose effect on ``e^(lambda t)`` grows like
    ``t``; scaling and squaring amplifies round-off by about ``2**s ~ ||M|| t``) and
    ``S = ||C||_1 max_t ||e^(M t)||_max`` sampled at ``NORM_SAMPLES`` times. Measured on
    random lightly damped sixth-order systems (damping 1e-4 .. 1e-1, 40 random times in
    [0, 60]; mpmath residues at 40 digits): the former round-off-only estimate was up to
    3.5e4x below the true error (2.5e-6 against 7e-11 at ``kappa = 1.2e4``); this one was
    above it everywhere, by 2.5x to 1e3x.
    """
    import control

    base = control_error(y)
    ss = control.ss(sys)
    A, B, C = (np.asarray(x, dtype=float) for x in (ss.A, ss.B, ss.C))
    n = A.shape[0]
    if n == 0 or t.size == 0:
        return base
    with np.errstate(all="ignore"):
        kappa = float(np.linalg.cond(np.linalg.eig(A)[1]))
    if not np.isfinite(kappa):
        kappa = 1.0 / np.finfo(float).eps
    if kind == "step":
        M = np.zeros((n + 1, n + 1))
        M[:n, :n], M[:n, n:] = A, B
    else:
        M = A
    idx = np.unique(np.linspace(0, t.size - 1, min(t.size, NORM_SAMPLES)).astype(int))
    E = expm_times(M, t[idx])[:, :n, :]
    S = float(np.abs(C[0]).sum() * np.max(np.abs(E))) if kind == "step" else float(
        np.abs(C[0]).sum() * np.max(np.abs(E)) * np.abs(B).max())
    norm = float(np.abs(M).sum(axis=0).max())
    return base + np.finfo(float).eps * kappa * norm * t * S


def expm_times(M: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``expm(M t_i)`` for every ``t_i``, vectorised: shape ``(t.size, n, n)``.

    Scaling and squaring with a degree-16 Taylor polynomial (Moler-Van Loan
    1978/2003, "method 3"): ``X_i = M t_i / 2**s_i`` with ``||X_i||_1 <= 1/4``
    (truncation error ``< 0.25**17 / 17! ~ 1e-24`` relative), then ``s_i``
    squarings, all points at once (batched matmul; per-point squaring counts).
    """
    n = M.shape[0]
    theta = float(np.abs(M).sum(axis=0).max()) * t
    with np.errstate(divide="ignore"):
        sq = np.maximum(0, np.ceil(np.log2(theta / 0.25))).astype(int)
    sq[theta == 0] = 0
    X = M[None, :, :] * (t / 2.0**sq)[:, None, None]
    eye = np.broadcast_to(np.eye(n), X.shape)
    E = eye.copy()
    for k in range(16, 0, -1):
        E = eye + (X @ E) / k
    for j in range(int(sq.max()) if sq.size else 0):
        sel = sq > j
        E[sel] = E[sel] @ E[sel]
    return E


#: Longest uniform grid handed to python-control's own simulation loop (one Python-level
#: step per sample: 0.4-0.6 s for the 24,001 samples of a design's integer-order loop);
#: longer ones use the same recursion in blocks (:func:`_blocked_recursion`).
UNIFORM_BLOCK = 2048


def _blocked_recursion(A, B, C, D: float, t: np.ndarray, kind: str) -> np.ndarray:
    """python-control's recursion on a uniform grid from 0, evaluated in blocks of ``b``.

    ``x_(k+1) = Ad x_k + Bd u_k`` with ``[[Ad, Bd], [0, 1]] = expm([[A, B], [0, 0]] dt)``
    (the zero-order hold of ``control.forced_response``, exact for a step; its
    first-order hold coincides for a constant input), step: ``x_0 = 0``, ``u = 1``,
    ``y = C x + D``; impulse: ``x_0 = B``, ``u = 0``, ``y = C x`` (as
    ``control.impulse_response``). With ``P_j = Ad**j`` and ``Q_j = sum_(i<j) Ad**i Bd``
    (``j < b``, built by the same recursion), ``x_(m b + j) = P_j S_m + Q_j`` where
    ``S_(m+1) = Ad**b S_m + Q_b``: every sample is at most ``N / b + b`` recursion
    steps from ``x_0`` (``N`` in the loop of python-control), so the round-off
    model of :func:`control_error` still covers it.
    """
    from scipy.linalg import expm

    n, N = A.shape[0], t.size
    b = max(2, int(np.ceil(np.sqrt(N))))
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = A, B
    E = expm(M * (t[1] - t[0]))
    Ad, Bd = E[:n, :n], (E[:n, n] if kind == "step" else np.zeros(n))
    P = np.empty((b + 1, n, n))
    Q = np.empty((b + 1, n))
    P[0], Q[0] = np.eye(n), 0.0
    for j in range(b):
        P[j + 1] = Ad @ P[j]
        Q[j + 1] = Ad @ Q[j] + Bd
    nb = -(-N // b)
    S = np.empty((nb, n))
    S[0] = 0.0 if kind == "step" else B
    for m in range(nb - 1):
        S[m + 1] = P[b] @ S[m] + Q[b]
    CP = np.einsum("i,jik->jk", C, P[:b])  # (b, n): C Ad**j
    y = (S @ CP.T + (Q[:b] @ C)[None, :]).reshape(-1)[:N]
    return y + D if kind == "step" else y


def control_response(sys, t: np.ndarray, kind: str) -> np.ndarray:
    """Exact simulation of an integer-order system at times ``t`` (from rest at 0).

    A uniform grid starting at 0 goes to ``control.step_response`` /
    ``control.impulse_response`` (zero-order hold by the matrix exponential,
    exact for these inputs). Other times (non-uniform, or not starting at 0),
    which python-control does not accept, use the same exact formulas on
    python-control's state-space realisation ``(A, B, C, D)``, evaluated at
    all times at once (:func:`expm_times`): step ``y(t) = C Gamma(t) + D``
    with ``[[e^(At), Gamma(t)], [0, 1]] = expm([[A, B], [0, 0]] t)``,
    impulse ``y(t) = C e^(At) B``.
    """
    import control

    fn = control.step_response if kind == "step" else control.impulse_response
    # strictly uniform only (np.allclose's absolute tolerance 1e-8 let tiny non-uniform grids
    # through, and python-control then silently simulated them as uniform)
    uniform = t.size > 2 and bool(np.max(np.abs(t - np.linspace(t[0], t[-1], t.size)))
                                  <= 16 * np.finfo(float).eps * t[-1])
    if t[0] == 0 and t.size <= UNIFORM_BLOCK:
        if uniform or t.size == 2:
            return np.asarray(fn(sys, T=t).outputs, dtype=float).reshape(-1)
    ss = control.ss(sys)
    A, B, C, D = (np.asarray(x, dtype=float) for x in (ss.A, ss.B, ss.C, ss.D))
    n = A.shape[0]
    if n == 0:
        return np.full(t.shape, float(D[0, 0]) if kind == "step" else 0.0)
    if t[0] == 0 and uniform:
        return _blocked_recursion(A, B[:, 0], C[0], float(D[0, 0]), t, kind)
    out = np.empty(t.shape)
    chunk = max(1, 2_000_000 // (n + 1) ** 2)  # bounded memory for long time vectors
    for i in range(0, t.size, chunk):
        tc = t[i:i + chunk]
        if kind == "step":
            M = np.zeros((n + 1, n + 1))
            M[:n, :n], M[:n, n:] = A, B
            out[i:i + chunk] = expm_times(M, tc)[:, :n, n] @ C[0] + float(D[0, 0])
        else:
            out[i:i + chunk] = np.einsum("i,mij,j->m", C[0], expm_times(A, tc), B[:, 0])
    return out
