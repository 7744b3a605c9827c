"""Exact fractional loop versus the loop with the approximated canceller.

The paper's loop (Fig. 2) is ``r -> C2 -> C1 -> G -> y`` with unity negative
feedback. :func:`compare` builds

* the **exact** loop with ``C = C2 * C1`` (``fracapprox.closed_loop``: exact
  step responses of ``T`` and ``U`` by pole subtraction and a contour
  integral, with error estimates), and
* the **approximated** loop with ``C1`` replaced by its integer-order
  approximant realised in state space (``approx.ss(form)``), the plant
  realised as a cascade of first/second-order sections and the ideal PD
  folded into the realisation exactly (``fracapprox.realize.improper_factors``): python-control
  ``feedback`` and ``forced_response`` (matrix exponential, exact for a step),
  never a numerical inverse Laplace transform.

``u`` is compared over ``t >= u_t_min`` (default from the loop's own time scale,
``U_T_MIN_CROSSOVER / wc`` with ``wc`` the highest gain crossover of ``C2 C1 G``:
0.00998 s on Example 1, where release 0.1.0 used a fixed 0.01 s): with an ideal PD
and the canceller the exact ``u(t) ~ t**(-1/v)`` is unbounded at ``0+``, and
the approximated ``u`` contains an impulse at ``t = 0`` (weight reported as
``u_impulse``) when the approximant is biproper.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import control
import numpy as np

from ..approx._blas import single_thread_blas
from ..approx.u_window import (
    U_T_MIN_CROSSOVER,
    U_T_MIN_FRACTION,
    default_u_t_min,
    highest_crossover,
)
from ..exact.fractf import FracTF, frac
from ..exceptions import ImproperSystemError, NotIntegerOrderError, UnstableFitWarning
from ..realize.controller import approximant_ss, plant_ss, split_c2, times_polynomial

__all__ = ["Comparison", "compare", "approximated_loop", "ApproximatedLoop", "U_T_MIN",
           "U_T_MIN_CROSSOVER", "U_T_MIN_FRACTION", "default_u_t_min", "highest_crossover"]

#: Release 0.1.0's fixed start (s) of the u window; kept for reference (the default is now
#: derived from the loop, :func:`default_u_t_min` of :mod:`fracapprox.approx.u_window`).
U_T_MIN = 0.01


@dataclass(frozen=True)
class ApproximatedLoop:
    """State-space loop with the approximated canceller (see :func:`approximated_loop`).

    Attributes
    ----------
    L : control.StateSpace
        Loop transfer ``C2 C1a G``.
    T : control.StateSpace
        Reference to output ``y``.
    U : control.StateSpace
        Proper part of reference to control effort ``u``.
    u_remainder : numpy.ndarray
        Polynomial part of ``U`` (descending; ``[c, 0]`` means ``c s``, i.e. a
        step response ``c delta(t)``).
    """

    L: control.StateSpace
    T: control.StateSpace
    U: control.StateSpace
    u_remainder: np.ndarray

    @property
    def poles(self) -> np.ndarray:
        return np.asarray(self.T.poles())

    @property
    def is_stable(self) -> bool:
        return bool(np.all(self.poles.real < 0))

    @property
    def u_impulse(self) -> float:
        """Weight of the Dirac impulse in the step response of ``u`` at ``t = 0``."""
        rem = np.trim_zeros(self.u_remainder, "f")
        return float(rem[-2]) if rem.size == 2 else (0.0 if rem.size < 2 else float("nan"))


#: (G, plant_ss(G)) of the last FracTF plant: choose_order compares one plant at every order,
#: and its sections (roots, Newton polishing) cost a tenth of a comparison. FracTF is immutable.
_LAST_PLANT: list = []


def _plant_ss(G) -> control.StateSpace:
    if _LAST_PLANT and _LAST_PLANT[0][0] is G:
        return _LAST_PLANT[0][1]
    g = plant_ss(G)
    if isinstance(G, FracTF):
        _LAST_PLANT[:] = [(G, g)]
    return g


def approximated_loop(G, C2, approx, *, form: str = "balanced") -> ApproximatedLoop:
    """The python-control loop ``C2 * C1a * G`` with unity negative feedback.

    Parameters
    ----------
    G : FracTF or control.TransferFunction
        Integer-order, proper plant.
    C2 : FracTF or control.TransferFunction
        Integer-order controller (ideal PD allowed: its derivative is folded
        exactly into the state space of ``C1a G``).
    approx : Approximation or control.StateSpace
        Integer-order approximant of the canceller ``C1``.
    form : str
        Realisation of the approximant (``"balanced"`` default).
    """
    if not frac(C2).is_integer_order:
        raise NotIntegerOrderError(
            "C2: compare() needs an integer-order C2 (PD/PID); for a FOPID, realise the whole "
            "controller with fracapprox.realize_controller(C2, approx) and close the loop "
            "with python-control (control.feedback)"
        )
    c1 = approximant_ss(approx, form=form)
    g = _plant_ss(G)
    n2, inv_d2 = split_c2(C2)
    L, rem = times_polynomial(control.series(c1, g, inv_d2), n2)
    if np.any(rem):
        raise ImproperSystemError(
            "C2 * C1a * G is improper: the plant does not have enough relative degree for the "
            "derivative action of C2; add a derivative filter to C2 (pid(..., tau=...))"
        )
    T = control.feedback(L, 1)
    S = control.feedback(control.ss([], [], [], [[1.0]]), L)
    U, urem = times_polynomial(control.series(S, c1, inv_d2), n2)
    return ApproximatedLoop(L, T, U, urem)


def _step(sys: control.StateSpace, t: np.ndarray) -> np.ndarray:
    """Unit step response on a uniform grid (python-control ``forced_response``)."""
    dt = t[1] - t[0]
    if not np.allclose(np.diff(t), dt, rtol=1e-9, atol=0):
        raise ValueError(
            "t: the approximated loop is simulated by python-control, which needs equally "
            "spaced times, e.g. numpy.linspace(0, 40, 4001)"
        )
    x0 = 0.0
    # forced_response steps through t with small products: one BLAS thread (approx/_blas.py)
    with single_thread_blas():
        if t[0] > 0:
            # state at t[0] after a unit step applied at 0 (exact: constant input, expm)
            r0 = control.forced_response(sys, T=[0.0, t[0]], U=[1.0, 1.0], return_x=True)
            x0 = r0.states[:, -1]
        r = control.forced_response(sys, T=t, U=np.ones_like(t), X0=x0)
    return np.asarray(r.outputs, dtype=float).ravel()


@dataclass(frozen=True)
class Comparison:
    """Exact versus approximated step responses of the paper's loop.

    Attributes
    ----------
    t : ndarray
    y_exact, u_exact, y_approx, u_approx : ndarray
        Step responses (``u`` is the controller output; the exact ``u(0)`` may be
        infinite, the approximated one excludes the impulse ``u_impulse``).
    max_abs_error : dict
        ``{"y": max |y_a - y|, "u": max |u_a - u| over t >= u_t_min}``.
    step_info : dict
        ``{"exact": step_info(y), "approx": step_info(y_a)}`` (fractions,
        keys of :func:`fracapprox.step_info`) plus ``peak_u`` in each.
    poles : ndarray
        Closed-loop poles of the approximated loop.
    stable : dict
        ``{"exact": bool, "approx": bool}``. An unstable approximated loop gives
        NaN ``y_approx`` / ``u_approx``, infinite errors and an
        :class:`~fracapprox.exceptions.UnstableFitWarning`.
    order : int
        States of the canceller approximant.
    u_impulse : float
        Weight of the impulse in the approximated ``u`` at ``t = 0``.
    u_t_min : float
    exact_error : dict
        Error estimates of the exact responses ``{"y": max, "u": max}``.
    """

    t: np.ndarray
    y_exact: np.ndarray
    u_exact: np.ndarray
    y_approx: np.ndarray
    u_approx: np.ndarray
    max_abs_error: dict
    step_info: dict
    poles: np.ndarray
    stable: dict
    order: int
    u_impulse: float
    u_t_min: float
    exact_error: dict = field(default_factory=dict)

    def plot(self, fig=None):
        """Figure with y and u (exact dashed, approximated solid) and an error panel."""
        import matplotlib.pyplot as plt

        if fig is None:
            fig = plt.figure(figsize=(8, 8))
        ax = fig.subplots(3, 1, sharex=True)
        t = self.t
        ax[0].plot(t, self.y_approx, "-", label=f"approximated (order {self.order})")
        ax[0].plot(t, self.y_exact, "--", label="exact (fractional)")
        ax[0].set_ylabel("y")
        ax[0].legend(loc="lower right")
        sel = t >= self.u_t_min
        ax[1].plot(t[sel], self.u_approx[sel], "-")
        ax[1].plot(t[sel], self.u_exact[sel], "--")
        ax[1].set_ylabel(f"u (t >= {self.u_t_min:g} s)")
        ey = np.abs(self.y_approx - self.y_exact)
        eu = np.abs(self.u_approx - self.u_exact)
        ax[2].semilogy(t, np.maximum(ey, 1e-17), label="|y_a - y|")
        ax[2].semilogy(t[sel], np.maximum(eu[sel], 1e-17), label="|u_a - u|")
        ax[2].set_ylabel("abs. error")
        ax[2].set_xlabel("t (s)")
        ax[2].legend(loc="upper right")
        for a in ax:
            a.grid(True, alpha=0.3)
        fig.suptitle(
            f"max |dy| = {self.max_abs_error['y']:.2e}, max |du| (t >= {self.u_t_min:g}) = "
            f"{self.max_abs_error['u']:.2e}"
        )
        return fig


def _info(t, y, u, t_min):
    from ..responses.characteristics import peak_effort, step_info

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        info = dict(step_info(t, y, final_value=1.0))
        try:
            info["peak_u"], info["peak_u_time"] = peak_effort(t, u, t_min=t_min)
        except ValueError:
            info["peak_u"], info["peak_u_time"] = float("nan"), float("nan")
    return info


def compare(G, C2, C1, approx, t, *, form: str = "balanced", u_t_min: float | None = None,
            exact=None) -> Comparison:
    """Compare the exact fractional loop with the loop using the approximated canceller.

    Parameters
    ----------
    G : FracTF or control.TransferFunction
        Integer-order plant (e.g. ``fracapprox.plants.example1()``).
    C2 : FracTF or control.TransferFunction
        Integer-order PD/PID (e.g. ``pid(0.1, kd=0.5)``, the ideal PD of the paper).
    C1 : FracTF
        The exact canceller (``partial_cancel(G, v)[0]``).
    approx : Approximation or control.StateSpace
        Its integer-order approximant.
    t : array_like
        Equally spaced times (s), ``>= 0``, e.g. ``numpy.linspace(0, 40, 4001)``.
    form : str
        State-space form of the approximant.
    u_t_min : float, optional
        ``u`` errors and peaks are taken over ``t >= u_t_min``. Default
        :func:`default_u_t_min`: ``U_T_MIN_CROSSOVER / wc`` from the loop's
        highest gain crossover ``wc`` (0.00998 s on Example 1).
    exact : ClosedLoopResponse, optional
        Precomputed exact step response on the same ``t`` (reused by
        :func:`fracapprox.choose_order`).

    Returns
    -------
    Comparison

    Raises
    ------
    UnstableSystemError
        If the exact loop is unstable (no meaningful exact step response).
    ValueError
        Times not equally spaced, negative, or too few; ``u_t_min`` outside
        ``[0, t[-1]]``; ``exact`` computed on other times.
    """
    from ..responses.loop import closed_loop
    from ..responses.timeresp import check_times

    t = check_times(t)
    if t.size < 2:
        raise ValueError("t: give at least two equally spaced times")
    if u_t_min is None:
        u_t_min = default_u_t_min(G, C2, C1, t)
    try:
        u_t_min = float(u_t_min)
    except (TypeError, ValueError):
        raise TypeError(f"u_t_min must be a time in seconds, got {u_t_min!r}") from None
    if not 0 <= u_t_min <= t[-1]:
        raise ValueError(
            f"u_t_min must be in [0, t[-1]] = [0, {t[-1]:g}] s (u errors are taken over "
            f"t >= u_t_min), got {u_t_min!r}"
        )
    loop = approximated_loop(G, C2, approx, form=form)
    if exact is None:
        exact = closed_loop(G, frac(C2) * frac(C1)).step(t)
    else:
        et = getattr(exact, "t", None)
        if et is None or np.shape(et) != t.shape or not np.allclose(et, t, rtol=1e-12, atol=0):
            raise ValueError(
                "exact: the precomputed exact response must be on the same times t "
                "(closed_loop(G, C2 * C1).step(t)); omit exact= to compute it"
            )
    stable_a = loop.is_stable
    if stable_a:
        y_a = _step(loop.T, t)
        u_a = _step(loop.U, t)
    else:
        bad = loop.poles[loop.poles.real >= 0]
        warnings.warn(
            f"the approximated closed loop is unstable ({bad.size} pole(s) with Re >= 0, e.g. "
            f"{complex(bad[np.argmax(bad.real)]):.4g}) although the exact loop is stable: "
            f"y_approx and u_approx are NaN and max_abs_error is inf; raise the order of the "
            f"approximation or widen its band",
            UnstableFitWarning,
            stacklevel=2,
        )
        y_a = np.full(t.shape, np.nan)
        u_a = np.full(t.shape, np.nan)
    sel = t >= u_t_min
    ey = float(np.max(np.abs(y_a - exact.y))) if stable_a else float("inf")
    eu = float(np.max(np.abs(u_a[sel] - exact.u[sel]))) if (stable_a and sel.any()) else float(
        "inf" if not stable_a else "nan")
    info = {"exact": _info(t, exact.y, exact.u, u_t_min)}
    info["approx"] = _info(t, y_a, u_a, u_t_min) if stable_a else {}
    order = int(approx.order) if hasattr(approx, "order") else approximant_ss(approx).nstates
    exact_err = {
        "y": float(np.max(getattr(exact, "error_y", np.zeros(1)))),
        "u": float(np.max(np.asarray(getattr(exact, "error_u", np.zeros(1)))[sel]))
        if sel.any() else float("nan"),
    }
    return Comparison(
        t=t, y_exact=np.asarray(exact.y), u_exact=np.asarray(exact.u), y_approx=y_a,
        u_approx=u_a, max_abs_error={"y": ey, "u": eu}, step_info=info, poles=loop.poles,
        stable={"exact": True, "approx": stable_a}, order=order, u_impulse=loop.u_impulse,
        u_t_min=float(u_t_min), exact_error=exact_err,
    )
