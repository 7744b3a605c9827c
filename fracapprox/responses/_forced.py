"""Exact forced response of a fractional system to a sampled input (first-order hold).

:func:`forced_response` is python-control's ``forced_response(sys, T, U)`` for a
:class:`~fracapprox.FracTF`. The input between the samples is the
piecewise-linear interpolant of ``(t_i, u_i)`` (first-order hold, the model
python-control uses for continuous-time systems), zero before ``t_0``; the
system is at rest before ``t_0``. Such an input is, exactly,

    u(tau) = u_0 H(tau - t_0) + sum_{i=0..n-2} c_i R(tau - t_i),
    c_i = m_i - m_{i-1},  m_i = (u_{i+1} - u_i) / (t_{i+1} - t_i),  m_{-1} = 0,

with ``H`` the unit step and ``R(tau) = tau H(tau)`` the unit ramp, so

    y(t_k) = u_0 s(t_k - t_0) + sum_{i<k} c_i r(t_k - t_i),

with ``s`` and ``r`` the exact step and ramp responses (inverse Laplace
transforms of ``G/s`` and ``G/s**2`` by pole subtraction and the parabolic
contour, :func:`fracapprox.responses._timeresp.invert_fractf`; the poles are found once).
On a uniform grid the sum is a Toeplitz (discrete) convolution of ``c`` with
``r_j = r(j dt)``: done by FFT (``scipy.fft``, O(n log n)) when dense, directly
(``numpy.convolve``) when ``c`` has few non-zero entries (a ramp, a hold, a
few breakpoints) or the grid is short. On a non-uniform grid ``r`` is
evaluated at every distinct difference ``t_k - t_i`` with ``c_i != 0``
(O(n**2) evaluations in the worst case, capped by ``NONUNIFORM_MAX_PAIRS``).
"""

from __future__ import annotations

import math

import numpy as np

from .._shared.checks import check_real, check_times
from ..exact._delay import LoopTransfer
from ..exact._fractf import FracTF, frac
from ..exceptions import ImproperSystemError
from ._integer_order import NORM_SAMPLES, expm_times, simulate, simulation_error
from ._timeresp import (
    TimeResponse,
    _clear_negative,
    _raise_unstable,
    invert_fractf,
    nodes_for,
    principal_poles,
)

__all__ = ["forced_response", "FORCED_METHODS", "DIRECT_MAX_WORK", "NONUNIFORM_MAX_PAIRS"]

#: Accepted values of ``method``.
FORCED_METHODS = ("auto", "contour", "python-control")
#: Uniform grids: direct convolution when (non-zero c_i) x n is at most this (numpy.convolve
#: costs about 1 ns per multiply-add; the direct sum has a componentwise error bound).
DIRECT_MAX_WORK = 4_000_000
#: Non-uniform grids: largest number of kernel values r(t_k - t_i) accepted (each costs
#: ``nodes_for(G/s^2) + 1`` evaluations of G, computed in chunks of ``_CHUNK`` times).
NONUNIFORM_MAX_PAIRS = 4_000_000
#: Time points per call of the contour inversion (bounds memory: ~25 complex nodes each).
_CHUNK = 50_000
_EPS = np.finfo(float).eps


def _check_input(u, t: np.ndarray) -> np.ndarray:
    if u is None:
        raise TypeError("u: the input samples are required (one per time, or a number for a "
                        "constant input), e.g. forced_response(sys, t, numpy.ones_like(t)); "
                        "use fracapprox.step(sys, t) for a unit step")
    check_real(u, "u")
    try:
        arr = np.asarray(u, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"u: expected an array of real input samples, got {type(u).__name__}"
                        ) from None
    if arr.ndim == 0:
        arr = np.full(t.shape, float(arr))
    if arr.shape != t.shape:
        raise ValueError(
            f"u: expected one input sample per time ({t.size}) or a scalar, got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError("u: input samples must be finite (found NaN or inf)")
    return arr


def _is_uniform(tau: np.ndarray) -> bool:
    """Whether the elapsed times ``tau = t - t[0]`` are equally spaced to ``16 eps`` of the span.

    The tolerance is relative to the span ``tau[-1]``, not to ``|t|``: time stamps far from 0
    (``t = 1.7e9 + linspace(0, 1e-3, 101)``) are spaced by ``dt`` only to ``eps |t|`` (here
    4e-7, 4 % of ``dt``), which a tolerance relative to ``|t|`` accepted, and ``k dt`` was
    then used in place of the true ``t_k - t_0`` (relative error 1.4e-3 reported as 1e-17).
    """
    if tau.size <= 2:
        return True
    ref = np.linspace(0.0, tau[-1], tau.size)
    return bool(np.max(np.abs(tau - ref)) <= 16 * _EPS * tau[-1])


class _Kernels:
    """Step and ramp responses of one system at arbitrary ``tau >= 0``, poles found once."""

    def __init__(self, G: FracTF, method: str, allow_unstable: bool, poles=None, cut=None):
        self.G = G
        self.integer = G.is_integer_order and method in ("auto", "python-control")
        if poles is None:
            poles, cut = principal_poles(G.den)
        _raise_unstable(poles, "sys", allow_unstable, False)
        self.poles, self.cut = poles, cut
        self.F1 = FracTF(G.num, G.den.shift(1))  # step: G / s
        self.F2 = FracTF(G.num, G.den.shift(2))  # ramp: G / s**2

    def _eval(self, F: FracTF, taus: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        y = np.empty(taus.shape)
        e = np.empty(taus.shape)
        if taus.size == 0:
            return y, e
        if self.integer:  # exact matrix exponential (impulse response of G/s or G/s**2)
            sysF = F.to_control()
            return simulate(sysF, taus, "impulse")
        n = nodes_for(F)
        for i in range(0, taus.size, _CHUNK):  # bounded memory: _CHUNK contours at a time
            sl = slice(i, i + _CHUNK)
            r = invert_fractf(F, taus[sl], poles=self.poles, cut=self.cut, nodes=n)
            y[sl], e[sl] = r.outputs, r.error_estimate
        return y, e

    def step(self, taus):
        return self._eval(self.F1, taus)

    def ramp(self, taus):
        return self._eval(self.F2, taus)


class ShiftedKernels:
    """The kernels of ``exp(-delay s) G0`` from those of ``G0`` (``kernels``), or of any
    source with ``.step(taus)`` / ``.ramp(taus)``: 0 before ``delay``, shifted after (exact)."""

    def __init__(self, kernels, delay: float):
        self.kernels, self.delay = kernels, float(delay)
        self.integer = getattr(kernels, "integer", False)

    def _shift(self, fun, taus):
        y, e = np.zeros(taus.shape), np.zeros(taus.shape)
        live = taus >= self.delay
        if np.any(live):
            y[live], e[live] = fun(taus[live] - self.delay)
        return y, e

    def step(self, taus):
        return self._shift(self.kernels.step, taus)

    def ramp(self, taus):
        return self._shift(self.kernels.ramp, taus)


def _slopes(t: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``c_i = m_i - m_{i-1}`` (``i = 0..n-2``) and a bound on their rounding error."""
    m = np.diff(u) / np.diff(t)
    mprev = np.concatenate([[0.0], m[:-1]])
    c = m - mprev
    # |fl(m_i) - m_i| <= 3 eps |m_i| (difference of u, of t, quotient); one more eps for c
    dc = 4 * _EPS * (np.abs(m) + np.abs(mprev))
    return c, dc


def _fft_convolve(a: np.ndarray, b: np.ndarray, n: int) -> tuple[np.ndarray, float]:
    """First ``n`` terms of the linear convolution ``a * b`` by FFT, and a normwise error bound.

    Bound (Higham, *Accuracy and Stability of Numerical Algorithms*, 2nd ed., Thm 24.2,
    for each forward/inverse FFT ``||fl(FFT x) - FFT x||_2 <= log2(N) eta ||FFT x||_2``
    with ``eta ~ 5 eps`` for accurately computed twiddles; the pointwise product adds
    ``eps``): ``max_k |err_k| <= ||err||_2 <= 8 eps (log2 N + 1) (||a||_2 ||b||_1 +
    ||a||_1 ||b||_2 + ||a * b||_2)``.
    """
    from scipy import fft

    N = fft.next_fast_len(a.size + b.size - 1, real=True)
    out = fft.irfft(fft.rfft(a, N) * fft.rfft(b, N), N)[:n]
    l1 = lambda x: float(np.sum(np.abs(x)))  # noqa: E731
    l2 = lambda x: float(np.sqrt(np.sum(x * x)))  # noqa: E731
    bound = 8 * _EPS * (math.log2(N) + 1) * (l2(a) * l1(b) + l1(a) * l2(b) + l2(out))
    return out, bound


def _convolve(c: np.ndarray, r: np.ndarray, n: int, nnz: int) -> tuple[np.ndarray, np.ndarray]:
    """``y_k = sum_{i<=k} c_i r_{k-i}`` (``k < n``) and its rounding-error bound per point."""
    if nnz * n <= DIRECT_MAX_WORK:
        y = np.convolve(c, r)[:n]
        # componentwise bound of a recursive sum of k products: gamma_k sum |c_i| |r_(k-i)|
        mag = np.convolve(np.abs(c), np.abs(r))[:n]
        return y, 1.01 * (np.arange(n) + 2) * _EPS * mag
    y, bound = _fft_convolve(c, r, n)
    return y, np.full(n, bound)


def _uniform(K: _Kernels, t: np.ndarray, u: np.ndarray, c: np.ndarray, dc: np.ndarray,
             want_step: bool) -> tuple[np.ndarray, np.ndarray]:
    """Toeplitz superposition on a uniform grid; ``t`` is the elapsed time ``t - t[0]``."""
    n = t.size
    dt = t[-1] / (n - 1) if n > 1 else 0.0
    tau = dt * np.arange(n)
    y = np.zeros(n)
    err = np.zeros(n)
    if want_step:
        s, es = K.step(tau)
        y += u[0] * s
        err += abs(u[0]) * es
    if n > 1 and np.any(c):
        r, er = K.ramp(tau)
        cc = np.concatenate([c, [0.0]])  # c_(n-1) (slope after the last sample) is unused
        nnz = int(np.count_nonzero(cc))
        yc, rounding = _convolve(cc, r, n, nnz)
        # kernel errors and slope rounding, carried through with |c| and |r| (non-negative
        # data: the direct or FFT sum of them is accurate to a few eps, hence the 1.01)
        prop, _ = _convolve(np.abs(cc), er, n, nnz)
        prop2, _ = _convolve(np.concatenate([dc, [0.0]]), np.abs(r), n, nnz)
        y += yc
        err += rounding + 1.01 * (np.abs(prop) + np.abs(prop2))
    return y, err


def _nonuniform(K: _Kernels, t: np.ndarray, u: np.ndarray, c: np.ndarray, dc: np.ndarray,
                want_step: bool) -> tuple[np.ndarray, np.ndarray]:
    n = t.size
    y = np.zeros(n)
    err = np.zeros(n)
    if want_step:
        s, es = K.step(t - t[0])
        y += u[0] * s
        err += abs(u[0]) * es
    idx = np.nonzero(c)[0]
    pairs = int(np.sum(n - 1 - idx))
    if pairs > NONUNIFORM_MAX_PAIRS:
        raise ValueError(
            f"t: a non-uniform grid needs the ramp response at every t_k - t_i ({pairs} "
            f"values, more than NONUNIFORM_MAX_PAIRS = {NONUNIFORM_MAX_PAIRS}); use equally "
            f"spaced times (numpy.linspace) for long inputs (FFT convolution). Time stamps "
            f"far from 0 are equally spaced only to eps*|t| in floating point: pass "
            f"numpy.linspace(0, span, n) and add the start time to the result's t"
        )
    if pairs == 0:
        return y, err
    ks = np.concatenate([np.arange(i + 1, n) for i in idx])
    iis = np.concatenate([np.full(n - 1 - i, i) for i in idx])
    taus = t[ks] - t[iis]
    uniq, inv = np.unique(taus, return_inverse=True)
    r, er = K.ramp(uniq)
    r, er = r[inv], er[inv]
    terms = c[iis] * r
    y += np.bincount(ks, weights=terms, minlength=n)
    cnt = np.bincount(ks, minlength=n)
    mag = np.bincount(ks, weights=np.abs(terms), minlength=n)
    err += np.bincount(ks, weights=np.abs(c[iis]) * er + dc[iis] * np.abs(r), minlength=n)
    err += 1.01 * (cnt + 2) * _EPS * mag
    return y, err


def _simulation_error(ss, t: np.ndarray, y: np.ndarray, u: np.ndarray,
                      x: np.ndarray) -> np.ndarray:
    """Error estimate of python-control's forced response (integer order, uniform grid).

    ``simulation_error(step) max(1, max|u|)`` (the step model scaled by the input's size,
    superposition) plus the state term
    ``eps kappa(V) (||M||_1 t + (n + 2) k) ||C||_1 S (max_j ||x_j||_1 + max|u|)`` at the
    ``k``-th sample: an error ``eps kappa ||M||`` per unit time of the discretised
    propagator and ``(n + 2) eps`` per step of the recursion, applied to the state and
    carried to ``t`` by ``e^(A (t - tau))`` (``S = max ||e^(M t)||_max``
    sampled as in :func:`~fracapprox.responses._integer_order.simulation_error`). The step
    model alone assumes states of the size of the step response's; a lightly damped mode
    driven at resonance has states ``1/zeta`` times larger: measured against mpmath
    (partial fractions at 40 digits, the same first-order-hold input), ``z = 1e-4`` driven
    by ``sin t`` on ``[0, 2e4]`` (4001 samples) had an error 5.2x *above* the step model
    (1.5e-9 against 2.8e-10). With the state term every case of
    ``benchmarks/bench_forced_accuracy.py`` is below its estimate.
    """
    base = simulation_error(ss, t, y, "step") * max(1.0, float(np.max(np.abs(u))))
    A, B, C = (np.asarray(m, dtype=float) for m in (ss.A, ss.B, ss.C))
    n = A.shape[0]
    if n == 0 or t.size < 2:
        return base
    with np.errstate(all="ignore"):
        kappa = float(np.linalg.cond(np.linalg.eig(A)[1]))
    if not np.isfinite(kappa):
        kappa = 1.0 / _EPS
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n:] = A, B
    idx = np.unique(np.linspace(0, t.size - 1, min(t.size, NORM_SAMPLES)).astype(int))
    S = float(np.max(np.abs(expm_times(M, t[idx] - t[0])[:, :n, :])))
    xmax = float(np.max(np.abs(x).sum(axis=0))) + float(np.max(np.abs(u)))
    norm = float(np.abs(M).sum(axis=0).max())
    # propagator error per unit time (norm t) and rounding per recursion step ((n + 2) k)
    growth = norm * (t - t[0]) + (n + 2) * np.arange(t.size)
    return base + _EPS * kappa * growth * float(np.abs(C[0]).sum()) * S * xmax


def forced_response(sys, t, u, *, method: str = "auto", allow_unstable: bool = False
                    ) -> TimeResponse:
    """Exact response of a (fractional) system to a sampled input, first-order hold.

    Parameters
    ----------
    sys : FracTF or control.TransferFunction / control.StateSpace
        The system, at rest before ``t[0]``. Integer-order systems go to
        python-control (``control.forced_response``, matrix exponential with
        the same first-order hold) on a uniform grid.
    t : array_like
        Sample times (1-D, finite, ``>= 0``, strictly increasing); uniform
        grids use the FFT convolution, non-uniform ones are accepted (module
        docstring: O(n**2) kernel evaluations).
    u : array_like or float
        Input samples ``u(t_i)`` (a scalar means a constant input).
    method : {"auto", "contour", "python-control"}
        ``"auto"``: python-control for integer-order systems on a uniform grid,
        otherwise exact step/ramp responses by the contour (integer-order
        kernels by python-control's matrix exponential). ``"contour"`` forces the
        contour kernels for any system.
    allow_unstable : bool
        Allow poles with ``Re p > 0`` (the response then grows; poles on the
        imaginary axis, e.g. integrators, are always allowed).

    Returns
    -------
    TimeResponse
        ``.outputs[k] = y(t_k)`` (``.inputs`` the samples ``u``, as
        ``control.forced_response``) and ``.error_estimate``: the step/ramp inversion
        estimates carried through the superposition with weights ``|u_0|`` and
        ``|c_i|``, the rounding of the slopes ``c_i``, and a rounding bound of
        the convolution (componentwise for the direct sum, normwise for the FFT,
        see :func:`_fft_convolve`). It bounds the error **for the
        piecewise-linear input**; the hold error of a smooth ``u`` sampled at
        step ``dt`` is not included (it is at most ``dt**2/8 max|u''|`` times the
        L1 norm of the impulse response).

    Notes
    -----
    Hold model: ``u`` is linear between consecutive samples and 0 before
    ``t[0]`` (a non-zero ``u[0]`` is a jump at ``t[0]``), exactly as in
    python-control. The method is in the module docstring:
    ``y(t_k) = u_0 s(t_k - t_0) + sum_{i<k} (m_i - m_{i-1}) r(t_k - t_i)``
    with the exact step ``s`` and ramp ``r`` responses.
    The system may have relative degree ``rho > -1`` (e.g. ``C/(1 + C G)`` of an
    ideal PD with the canceller, ``rho = -1/v``); at ``t_0`` its response to a
    jump ``u[0] != 0`` is then ``inf`` (as :func:`fracapprox.step`).

    Raises
    ------
    ImproperSystemError
        Relative degree ``<= -1`` (the response to a first-order-hold input
        has jumps or impulses at the samples).
    UnstableSystemError
        A pole with ``Re p > 0`` and not ``allow_unstable``.
    """
    return forced_with_poles(sys, t, u, method=method, allow_unstable=allow_unstable)


def forced_with_poles(sys, t, u, *, method: str = "auto", allow_unstable: bool = False,
                      poles=None, cut: bool | None = None) -> TimeResponse:
    """:func:`forced_response` with the zeros of ``sys``'s denominator given (``poles``,
    principal sheet, and whether it has a branch cut), e.g. shared by the four transfers
    of a closed loop (:mod:`fracapprox.responses._loop_inputs`)."""
    import control

    if method not in FORCED_METHODS:
        raise ValueError(f"method must be one of {FORCED_METHODS}, got {method!r}")
    t = check_times(t)
    u = _check_input(u, t)
    if isinstance(sys, LoopTransfer):  # a transfer of a delayed loop: its exact kernels
        from ._delay_loop import LoopKernels

        if method == "python-control":
            raise ValueError("method='python-control': python-control has no dead time")
        if sys.num.is_zero:
            return TimeResponse(t=t, y=np.zeros(t.shape), error_estimate=np.zeros(t.shape),
                                method="delay-series")
        return _superpose(LoopKernels(sys, allow_unstable), t - t[0], u, t,
                          _is_uniform(t - t[0]))
    is_control = isinstance(sys, (control.TransferFunction, control.StateSpace))
    if isinstance(sys, control.StateSpace):
        sys = control.ss2tf(sys)
    G = _clear_negative(frac(sys))
    if method == "python-control" and not G.is_integer_order:
        raise ValueError("method='python-control' needs an integer-order system; this one has "
                         "fractional exponents (use method='auto')")
    if G.num.is_zero:
        return TimeResponse(t=t, y=np.zeros(t.shape), error_estimate=np.zeros(t.shape),
                            method="contour" if not G.is_integer_order else "python-control",
                            kind="forced", u=u)
    rho = G.relative_degree
    if G.delay and method == "python-control":
        raise ValueError("method='python-control': python-control has no dead time; use "
                         "method='auto' (the exact kernels of the rational part, shifted)")
    if rho <= -1:
        raise ImproperSystemError(
            f"sys: relative degree {rho} <= -1; its response to a first-order-hold input has "
            f"jumps or impulses at every sample. Add a derivative filter (pid(..., tau=...)) "
            f"so that the relative degree exceeds -1"
        )
    # elapsed times: exact (Sterbenz) for stamps of one magnitude, and what the hold model
    # and the kernels need; the result reports the original stamps
    tau = t - t[0]
    uniform = _is_uniform(tau)
    if G.delay:  # the kernels of the rational part, shifted by the dead time (exact)
        K = ShiftedKernels(_Kernels(G.without_delay(), method, allow_unstable, poles, cut),
                           G.delay)
        return _superpose(K, tau, u, t, uniform)
    if G.is_integer_order and method in ("auto", "python-control") and uniform and t.size > 1:
        if not G.is_proper:
            raise ImproperSystemError(
                "sys: an improper integer-order system has no state-space realisation for "
                "python-control; add a derivative filter"
            )
        p = principal_poles(G.den)[0] if poles is None else np.asarray(poles, dtype=complex)
        _raise_unstable(p, "sys", allow_unstable, False)
        ctl = control.ss(sys if is_control else G.to_control())
        # python-control's own spacing test is relative to |t| (np.allclose): give it the
        # elapsed times, which are uniform to 16 eps of the span
        grid = np.linspace(0.0, tau[-1], tau.size)
        sim = control.forced_response(ctl, T=grid, U=u, return_x=True)
        y = np.asarray(sim.outputs, dtype=float).reshape(-1)
        err = _simulation_error(ctl, tau, y, u, np.asarray(sim.states, dtype=float))
        return TimeResponse(t=t, y=y, error_estimate=err, method="python-control",
                            kind="forced", u=u)
    K = _Kernels(G, method, allow_unstable, poles, cut)
    return _superpose(K, tau, u, t, uniform)


def _superpose(K, tau: np.ndarray, u: np.ndarray, t: np.ndarray, uniform: bool
               ) -> TimeResponse:
    """``y = u_0 s + sum (m_i - m_{i-1}) r`` from the kernels ``K`` (step ``s``, ramp ``r``)."""
    c, dc = _slopes(tau, u) if t.size > 1 else (np.zeros(0), np.zeros(0))
    want_step = u[0] != 0
    if uniform:
        y, err = _uniform(K, tau, u, c, dc, want_step)
    else:
        y, err = _nonuniform(K, tau, u, c, dc, want_step)
    return TimeResponse(t=t, y=y, error_estimate=err,
                        method="python-control" if K.integer else "contour", kind="forced", u=u)

