"""The loop with the approximated canceller, in python-control state space.

``r -> C2 -> C1a -> G -> y`` with unity negative feedback: the approximant realised
from its poles and residues (``approximant_ss``), the plant as a cascade of first- and
second-order sections (``plant_ss``) and the ideal PD folded into the realisation exactly
(``times_polynomial``), all three of :mod:`fracapprox.approx._improper_factors`.
Step responses come from python-control's ``forced_response`` (matrix exponential, exact
for a step), never from a numerical inverse Laplace transform. Used by
:func:`fracapprox.compare` and by the time-domain polish of loop fits
(:mod:`._time_polish`).

References
----------
C. Moler, C. Van Loan, "Nineteen dubious ways to compute the exponential of a matrix,
twenty-five years later", SIAM Review 45(1):3-49, 2003 (modal stepping and its
conditioning).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from .._shared.blas import single_thread_blas
from ..approx._improper_factors import approximant_ss, plant_ss, split_c2, times_polynomial
from ..approx._statespace import pole_residue_step
from ..exact._fractf import FracTF, frac
from ..exceptions import ImproperSystemError, NotIntegerOrderError

__all__ = ["ApproximatedLoop", "approximated_loop", "step_on_grid", "modal_form", "modal_step"]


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

    Raises
    ------
    ValueError
        ``G`` or ``C2`` has a dead time (python-control has none): use
        :func:`fracapprox.loopfit.delayed_approximated_loop`, which keeps it exact.
    """
    for name, H in (("G", G), ("C2", C2)):
        if frac(H).delay:
            raise ValueError(
                f"{name}: has the dead time exp(-{frac(H).delay!r} s), which a python-control "
                f"state-space loop cannot hold; use delayed_approximated_loop(G, C2, approx) "
                f"(fracapprox.loopfit), which keeps it exact")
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


def step_on_grid(sys: control.StateSpace, t: np.ndarray) -> np.ndarray:
    """Unit step response on a uniform grid (python-control ``forced_response``)."""
    dt = t[1] - t[0]
    if not np.allclose(np.diff(t), dt, rtol=1e-9, atol=0):
        raise ValueError(
            "t: the approximated loop is simulated by python-control, which needs equally "
            "spaced times, e.g. numpy.linspace(0, 40, 4001)"
        )
    x0 = 0.0
    # forced_response steps through t with small products: one BLAS thread (_shared/blas.py)
    with single_thread_blas():
        if t[0] > 0:
            # state at t[0] after a unit step applied at 0 (exact: constant input, expm)
            r0 = control.forced_response(sys, T=[0.0, t[0]], U=[1.0, 1.0], return_x=True)
            x0 = r0.states[:, -1]
        r = control.forced_response(sys, T=t, U=np.ones_like(t), X0=x0)
    return np.asarray(r.outputs, dtype=float).ravel()


#: Largest condition number of the eigenvector matrix for :func:`modal_form`.
MODAL_COND = 1e8


def modal_form(sys) -> tuple[np.ndarray, np.ndarray, float] | None:
    """Eigenvalues ``l``, step weights ``g = (C V) * (V^-1 B)`` and ``D`` of a SISO model.

    ``A = V diag(l) V^-1``; None when ``A`` has non-finite eigenvalues or
    ``cond(V) > MODAL_COND`` (near-defective ``A``). Computed once per model, it gives the
    model's stability (``l``) and its step response at any times (:func:`modal_step`).
    """
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    if A.size == 0:
        return np.zeros(0, dtype=complex), np.zeros(0, dtype=complex), float(D[0, 0])
    lam, V = np.linalg.eig(A)
    if not np.all(np.isfinite(lam)) or np.linalg.cond(V) > MODAL_COND:
        return None
    g = (C[0] @ V) * np.linalg.solve(V, B[:, 0].astype(complex))
    return lam, g, float(D[0, 0])


def modal_step(sys, t: np.ndarray, form=None) -> np.ndarray | None:
    """Unit step response from the eigen-decomposition, or None if it is ill-conditioned.

    ``y(t) = D + sum_i g_i (exp(l_i t) - 1) / l_i`` (:func:`modal_form`;
    :func:`fracapprox.approx._statespace.pole_residue_step`: exact for distinct eigenvalues,
    ``t`` for ``l_i = 0``), vectorised over ``t``: the loop fit's time-domain polish
    simulates the loop hundreds of times. ``form``: :func:`modal_form` of ``sys`` if already
    computed. Returns None when the decomposition is ill-conditioned or the response
    overflows; then use :func:`step_on_grid`.
    """
    form = modal_form(sys) if form is None else form
    if form is None:
        return None
    y = _paired_step(*form, np.asarray(t, dtype=float))
    return y if np.all(np.isfinite(y)) else None


def _paired_step(lam, g, d, t):
    """:func:`~fracapprox.approx.statespace.pole_residue_step` of a real system's modal
    form, by halves: real eigenvalues in real arithmetic, each conjugate pair once
    (``2 Re(g phi)`` of its upper member: a real model's eigenvalues come in exact
    conjugate pairs, its weights in conjugate pairs to rounding), about 3x cheaper; the
    full complex sum where the eigenvalues are not so paired."""
    real = lam.imag == 0
    up, lo = lam[lam.imag > 0], lam[lam.imag < 0]
    if up.size != lo.size or not np.array_equal(np.sort_complex(up), np.sort_complex(lo.conj())):
        return pole_residue_step(lam, g, d, t)
    lr, gr = lam[real].real, g[real].real
    zero = lr == 0
    lr_safe = np.where(zero, 1.0, lr)
    with np.errstate(over="ignore", invalid="ignore"):
        Er = np.expm1(np.outer(t, lr_safe)) / lr_safe
        Er[:, zero] = t[:, None]
        Ec = np.expm1(np.outer(t, up)) / up
    return float(d) + Er @ gr + 2.0 * np.real(Ec @ g[lam.imag > 0])
