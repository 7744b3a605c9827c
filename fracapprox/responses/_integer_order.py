"""Exact time responses of integer-order systems through python-control.

Integer-order systems (and the integer-order route of fractional ones) are
never inverted numerically: a uniform grid from 0 goes to python-control's
``step_response`` / ``impulse_response`` (zero-order hold by the matrix
exponential, exact for these inputs); other time vectors use the same exact
formulas on the state-space realisation, all times at once.

Every system is first put on its own time scale: with ``sigma`` the power of two nearest
the geometric mean of its nonzero pole magnitudes, ``H'(s') = H(sigma s')`` has poles of
order one and ``y(t) = y'(sigma t)`` (step), ``h(t) = sigma h'(sigma t)`` (impulse). A power
of two scales the coefficients without rounding, so ``H(s/k)`` gives the response of ``H``
at ``k t`` to the last digit for ``k = 2^j``, and to rounding for any ``k``. Without it a
loop on a time scale of 1e6 s (``G = 1/s^2``, a filtered PID, both at ``s/k``,
``k = 1e-6``) had transfer coefficients spanning 1e30, python-control's realisation was
ill-conditioned and its control signal came out as -4.7e20 for 0.
"""

from __future__ import annotations

import numpy as np

__all__ = ["control_error", "control_response", "expm_times", "CONTROL_REL_ERROR",
           "simulation_error", "normalised", "simulate"]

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


def _time_unit(poles: np.ndarray) -> float:
    """Power of two nearest the geometric mean of the nonzero, finite ``|poles|`` (1: none)."""
    r = np.abs(np.asarray(poles, dtype=complex))
    r = r[(r > 0) & np.isfinite(r)]
    if r.size == 0:
        return 1.0
    return float(2.0 ** np.round(np.mean(np.log2(r))))


def normalised(sys):
    """``(H', sigma, g)`` with ``H'(s') = H(sigma s') / g`` on its own scales (module docstring).

    ``sys`` is a SISO python-control ``TransferFunction`` (coefficients scaled by powers of
    ``sigma``, the denominator made monic, the numerator's largest coefficient brought to
    within a factor 2 of 1 by ``g``: python-control's realisation of a transfer whose
    numerator is 1e6 times its denominator was balanced into eigenvectors of condition
    1e4) or anything ``control.ss`` accepts (``A/sigma, B/sigma, C, D``, ``g = 1``).
    ``sigma`` and ``g`` are powers of two, so no coefficient is rounded.
    """
    import control

    if isinstance(sys, control.TransferFunction) and sys.ninputs == sys.noutputs == 1:
        num = np.atleast_1d(np.asarray(sys.num[0][0], dtype=float))
        den = np.atleast_1d(np.asarray(sys.den[0][0], dtype=float))
        den_t = np.trim_zeros(den, "f")
        if den_t.size == 0:
            return sys, 1.0, 1.0
        sig = _time_unit(np.roots(den_t) if den_t.size > 1 else np.zeros(0))
        pn = sig ** np.arange(num.size - 1, -1, -1, dtype=float)  # s^j -> sigma^j s'^j
        pd = sig ** np.arange(den.size - 1, -1, -1, dtype=float)
        lead = den_t[0] * sig ** (den_t.size - 1)
        num, den = num * pn / lead, den * pd / lead
        top = float(np.max(np.abs(num)))
        g = float(2.0 ** np.round(np.log2(top))) if top > 0 and np.isfinite(top) else 1.0
        if sig == 1.0 and g == 1.0 and lead == 1.0:
            return sys, 1.0, 1.0
        return control.tf(num / g, den), sig, g
    ss = control.ss(sys)
    A, B, C, D = (np.asarray(x, dtype=float) for x in (ss.A, ss.B, ss.C, ss.D))
    if A.shape[0] == 0:
        return ss, 1.0, 1.0
    sig = _time_unit(np.linalg.eigvals(A))
    if sig == 1.0:
        return ss, 1.0, 1.0
    return control.ss(A / sig, B / sig, C, D), sig, 1.0


#: Time points sampled to size ``||e^(M t)||`` in :func:`simulation_error`.
NORM_SAMPLES = 48


def simulation_error(sys, t: np.ndarray, y: np.ndarray, kind: str) -> np.ndarray:
    """Error estimate of :func:`control_response`, on the system's own time scale.

    :func:`_simulation_error` of ``H'(s') = H(sigma s') / g`` (:func:`normalised`) at
    ``sigma t``, times ``g`` (``g sigma`` for an impulse response); every term of the
    estimate is then free of the time unit.
    """
    sysn, sig, g = normalised(sys)
    f = g if kind == "step" else g * sig  # y = f y'
    return f * _simulation_error(sysn, t * sig, y / f, kind)


def _simulation_error(sys, t: np.ndarray, y: np.ndarray, kind: str) -> np.ndarray:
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
    """Exact simulation of an integer-order system at times ``t``, on its own time scale.

    :func:`_control_response` of ``H'(s') = H(sigma s') / g`` (:func:`normalised`) at
    ``sigma t``: ``y(t) = g y'(sigma t)`` for a step, ``g sigma h'(sigma t)`` for an
    impulse.
    """
    sysn, sig, g = normalised(sys)
    y = _control_response(sysn, np.asarray(t, dtype=float) * sig, kind)
    return g * y if kind == "step" else (g * sig) * y


def simulate(sys, t: np.ndarray, kind: str) -> tuple[np.ndarray, np.ndarray]:
    """:func:`control_response` and its :func:`simulation_error`, normalising ``sys`` once.

    The same values as calling the two in turn; the time and gain scales (a polynomial's
    roots and python-control's realisation of the normalised system) are found once.
    """
    sysn, sig, g = normalised(sys)
    f = g if kind == "step" else g * sig  # y = f y'
    ts = np.asarray(t, dtype=float) * sig
    y = f * _control_response(sysn, ts, kind)
    return y, f * _simulation_error(sysn, ts, y / f, kind)


def _control_response(sys, t: np.ndarray, kind: str) -> np.ndarray:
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
