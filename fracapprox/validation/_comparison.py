"""Exact fractional loop versus the loop with the approximated canceller.

The paper's loop (Fig. 2) is ``r -> C2 -> C1 -> G -> y`` with unity negative
feedback. :func:`compare` builds

* the **exact** loop with ``C = C2 * C1`` (``fracapprox.closed_loop``: exact
  step responses of ``T`` and ``U`` by pole subtraction and a contour
  integral, with error estimates), and
* the **approximated** loop with ``C1`` replaced by its integer-order
  approximant realised in state space (``approx.ss(form)``), the plant
  realised as a cascade of first/second-order sections and the ideal PD
  folded into the realisation exactly (``fracapprox.approx._improper_factors``): python-control
  ``feedback`` and ``forced_response`` (matrix exponential, exact for a step),
  never a numerical inverse Laplace transform.

``u`` is compared over ``t >= u_t_min`` (default from the loop's own time scale,
``U_T_MIN_CROSSOVER / wc`` with ``wc`` the highest gain crossover of ``C2 C1 G``:
0.00998 s on Example 1, where release 0.1.0 used a fixed 0.01 s): with an ideal PD
and the canceller the exact ``u(t) ~ t**(-1/v)`` is unbounded at ``0+``, and
the approximated ``u`` contains an impulse at ``t = 0`` (weight reported as
``u_impulse``) when the approximant is biproper.

**Dead time.** With a delay in the forward path (``G = G0 exp(-tau s)``, or in ``C2`` or
``C1``) the approximated loop cannot be a python-control model (it has no dead time; a
Pade model would add right-half-plane zeros that are not the plant's). Both sides are then
delayed loops of :func:`fracapprox.closed_loop`, the approximated one with ``C2 * C1a``
(the approximant as a rational transfer function, the delay exact:
:func:`fracapprox.loopfit.delayed_approximated_loop`), computed by the series in
``exp(-s tau)`` and the characteristic-root residues, each with its error estimate
(``approx_error``); the approximated loop's stability is that of its quasi-polynomial
(``poles``: its rightmost roots). The u window's default is unchanged: the gain crossover
of ``|L| = |L0|`` does not depend on the delay (and the closed-loop bandwidth that stands in
for it without a crossover is computed with the delay).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from ..approx._improper_factors import approximant_ss
from ..exact._fractf import frac
from ..exceptions import UnstableFitWarning
from ..loopfit import (
    U_T_MIN_CROSSOVER,
    U_T_MIN_FRACTION,
    ApproximatedLoop,
    approximated_loop,
    default_u_t_min,
    delayed_approximated_loop,
    highest_crossover,
)
from ..loopfit import step_on_grid as _step

__all__ = ["Comparison", "compare", "approximated_loop", "ApproximatedLoop", "U_T_MIN",
           "U_T_MIN_CROSSOVER", "U_T_MIN_FRACTION", "default_u_t_min", "highest_crossover"]

#: Release 0.1.0's fixed start (s) of the u window; kept for reference (the default is now
#: derived from the loop, :func:`default_u_t_min` of :mod:`fracapprox.loopfit._u_window`).
U_T_MIN = 0.01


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
        ``{"exact": step_info(y), "approx": step_info(y_a)}``: the keys and units of
        :func:`fracapprox.step_info`, which are python-control's (``Undershoot``,
        ``Overshoot`` in percent, ``SettlingTime``, ...), with final value 1, plus
        ``peak_u`` and ``peak_u_time`` (:func:`fracapprox.peak_effort` over
        ``t >= u_t_min``; names python-control does not use) in each.
    poles : ndarray
        Closed-loop poles of the approximated loop (with a dead time: its rightmost
        characteristic roots, :class:`~fracapprox.exact._delay_roots.DelayStability`).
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
    approx_error : dict
        Error estimates of the approximated responses ``{"y": max, "u": max}`` (``u``
        over ``t >= u_t_min``). Without a dead time NaN: the loop is stepped by
        python-control's matrix exponential (exact for a step up to rounding, not
        estimated). With one, the estimates of the series in ``exp(-s tau)`` and the
        root residues, plus ``"polynomial"``: the relative difference between the
        approximant's polynomial form used in that loop and its realisation over the band
        (:class:`~fracapprox.loopfit.DelayedApproximatedLoop`).
    delay : float
        Total dead time of the loop (s), 0 without.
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
    approx_error: dict = field(default_factory=dict)
    delay: float = 0.0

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


def comparison_step_info(t, y, u, t_min):
    from ..responses._characteristics import peak_effort, step_info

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
        Integer-order plant (e.g. ``fracapprox.plants.example1()``), possibly with a dead
        time ``G0 exp(-tau s)`` (kept exact on both sides: module docstring).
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

    Warns
    -----
    UnstableFitWarning
        The approximated loop is unstable (its poles, or with a dead time its
        characteristic roots, in the closed right half-plane).
    AccuracyWarning
        With a dead time, the approximant's polynomial form differs from it by more than
        :data:`fracapprox.loopfit._delay_sim.POLYNOMIAL_TOL` (``approx_error["polynomial"]``).

    References
    ----------
    R. Bellman and K. L. Cooke, *Differential-Difference Equations*, Academic Press, 1963
    (the delayed loops' exponential series).

    Examples
    --------
    A dead time stays exact on both sides (here the "approximant" of ``C1 = 1`` is exact,
    so the two loops agree to their error estimates):

    >>> import control, numpy as np
    >>> import fracapprox as fa
    >>> one = control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[1.0]])
    >>> c = fa.compare(fa.delay(1.0) / (fa.s + 1), 1 + 1 / fa.s, fa.frac(1.0), one,
    ...                np.linspace(0, 6, 13))
    >>> c.delay, c.max_abs_error["y"] <= c.approx_error["y"] + c.exact_error["y"]
    (1.0, True)
    """
    from .._shared.checks import check_times
    from ..exact._fractf import delay as dead_time
    from ..responses._loop import closed_loop

    G_, C2_, C1_ = frac(G), frac(C2), frac(C1)
    tau = G_.delay + C2_.delay + C1_.delay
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
    if tau:  # the dead time stays exact on both sides (module docstring)
        # C1's own delay acts on the approximated loop too: it joins C2's (series, SISO)
        c2 = C2_ * dead_time(C1_.delay) if C1_.delay else C2_
        loop = delayed_approximated_loop(G_, c2, approx, form=form)
    else:
        loop = approximated_loop(G, C2, approx, form=form)
    if exact is None:
        exact = closed_loop(G, C2_ * C1_).step(t)
    else:
        et = getattr(exact, "t", None)
        if et is None or np.shape(et) != t.shape or not np.allclose(et, t, rtol=1e-12, atol=0):
            raise ValueError(
                "exact: the precomputed exact response must be on the same times t "
                "(closed_loop(G, C2 * C1).step(t)); omit exact= to compute it"
            )
    sel = t >= u_t_min
    stable_a = loop.is_stable
    nan = float("nan")
    approx_err = {"y": nan, "u": nan}
    if stable_a and tau:
        ra = loop.step(t)
        y_a, u_a = np.asarray(ra.outputs["y"], float), np.asarray(ra.outputs["u"], float)
        approx_err = {"y": float(np.max(ra.error_y)),
                      "u": float(np.max(np.asarray(ra.error_u)[sel])) if sel.any() else nan,
                      "polynomial": loop.polynomial_error}
    elif stable_a:
        y_a = _step(loop.T, t)
        u_a = _step(loop.U, t)
    else:
        bad = loop.unstable_poles if tau else loop.poles[loop.poles.real >= 0]
        where = "characteristic roots" if tau else "pole(s)"
        eg = (f", e.g. {complex(bad[np.argmax(bad.real)]):.4g}" if bad.size else "")
        warnings.warn(
            f"the approximated closed loop is unstable ({bad.size} {where} with Re >= 0"
            f"{eg}) although the exact loop is stable: "
            f"y_approx and u_approx are NaN and max_abs_error is inf; raise the order of the "
            f"approximation or widen its band",
            UnstableFitWarning,
            stacklevel=2,
        )
        y_a = np.full(t.shape, np.nan)
        u_a = np.full(t.shape, np.nan)
    _, y_e, u_e = exact  # the 1-D output and control effort
    ey = float(np.max(np.abs(y_a - y_e))) if stable_a else float("inf")
    eu = float(np.max(np.abs(u_a[sel] - u_e[sel]))) if (stable_a and sel.any()) else float(
        "inf" if not stable_a else "nan")
    info = {"exact": comparison_step_info(t, y_e, u_e, u_t_min)}
    info["approx"] = comparison_step_info(t, y_a, u_a, u_t_min) if stable_a else {}
    order = int(approx.order) if hasattr(approx, "order") else approximant_ss(approx).nstates
    exact_err = {
        "y": float(np.max(getattr(exact, "error_y", np.zeros(1)))),
        "u": float(np.max(np.asarray(getattr(exact, "error_u", np.zeros(1)))[sel]))
        if sel.any() else float("nan"),
    }
    return Comparison(
        t=t, y_exact=np.asarray(y_e), u_exact=np.asarray(u_e), y_approx=y_a,
        u_approx=u_a, max_abs_error={"y": ey, "u": eu}, step_info=info, poles=loop.poles,
        stable={"exact": True, "approx": stable_a}, order=order, u_impulse=loop.u_impulse,
        u_t_min=float(u_t_min), exact_error=exact_err, approx_error=approx_err,
        delay=float(tau),
    )
