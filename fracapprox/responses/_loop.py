"""The unity-feedback loop of the paper (Fig. 1/2) and its exact responses.

For a plant ``G = N_G / D_G`` and a controller ``C = N_C / D_C`` (``C`` may be
the product ``C2 * C1`` of the PID and the canceller), with the
characteristic pseudo-polynomial ``D = D_C D_G + N_C N_G``:

* ``T = N_C N_G / D``: reference ``r`` to output ``y``;
* ``U = N_C D_G / D = C / (1 + C G)``: reference to the controller output
  ``u`` (the control effort);
* ``S = D_C D_G / D = 1 / (1 + C G)``: sensitivity (reference to error).

All three share ``D``, so their poles (from :func:`fracapprox.stability`) are
computed once for a step, and ``y`` and ``u`` come from one decomposition: ``T/s``
and ``U/s`` over one ``s D``, evaluated once per parabola node and inverted in one
matrix product per block (:mod:`fracapprox.responses._shared_contours`).
With an ideal PD (the paper's ``C2``) and no canceller, ``U`` is improper and
``U/s`` tends to a constant ``k``: ``u`` then contains ``k delta(t)``, reported as
``impulse_u`` with the regular part in ``u``; with the canceller ``U ~ s**(1/v)``
and ``u(t) ~ t**(-1/v)`` (``u(0) = inf``), see :func:`fracapprox.peak_effort`.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from .._shared.checks import check_times
from ..exact._fracpoly import FracPoly
from ..exact._fractf import FracTF, frac
from ..exceptions import ImproperSystemError
from ._common_den import invert_over_den
from ._dc import dc_gain
from ._integer_order import simulate
from ._response_data import ClosedLoopResponse
from ._timeresp import (
    _check_method,
    _initial_value,
    _raise_unstable,
    invert_fractf,
    principal_poles,
)

__all__ = ["ClosedLoop", "ClosedLoopResponse", "closed_loop"]


def _split_direct(F: FracTF) -> tuple[float, FracTF]:
    """``F = k + R`` with ``R`` strictly proper, for a biproper ``F`` (relative degree 0)."""
    if F.num.is_zero or F.relative_degree > 0:
        return 0.0, F
    if F.relative_degree < 0:
        raise ImproperSystemError(
            "C: U(s)/s is improper (the controller has more derivative action than the loop "
            "can absorb), so u(t) would contain derivatives of impulses; filter the derivative"
        )
    k = F.num.leading_coefficient / F.den.leading_coefficient
    rest = (F.num - F.den * k).as_dict()
    rest.pop(F.den.degree, None)  # cancelled exactly
    return float(k), FracTF(FracPoly(rest), F.den)


def _invert_pair(FY: FracTF, FU: FracTF, t: np.ndarray, poles: np.ndarray, cut: bool):
    """``y`` and ``u`` (values, error estimates) of the step over the shared ``s D``: the
    same poles, ``s D`` evaluated once per node, one matrix product per block
    (:func:`fracapprox.responses._shared_contours.invert_over_den`)."""
    out = []
    zero = t == 0
    live = [F for F in (FY, FU) if not F.num.is_zero]
    for F in (FY, FU):
        y = np.zeros(t.shape)
        if not F.num.is_zero and np.any(zero):
            y[zero] = _initial_value(F)
        out.append((y, np.zeros(t.shape)))
    if live and np.any(~zero):
        invs = invert_over_den([F.num for F in live], FY.den, t[~zero], poles, cut)
        for F, inv in zip(live, invs):
            y, e = out[0] if F is FY else out[1]
            y[~zero], e[~zero] = inv.y, inv.error_estimate
    return out


class ClosedLoop:
    """Unity negative-feedback loop of plant ``G`` and controller ``C``.

    Attributes
    ----------
    G, C : FracTF
    T, U, S : FracTF
        Reference to output, to control effort, and sensitivity (module docstring).
    """

    def __init__(self, G, C):
        self.G = frac(G)
        self.C = frac(C)
        self.delay_loop = None
        if self.G.delay or self.C.delay:  # L0 exp(-tau s): kept by its parts, not as FracTF
            from ..exact._delay import delay_loop

            self.delay_loop = delay_loop(self.G, self.C, check_neutral=False)
            return
        nc, dc, ng, dg = self.C.num, self.C.den, self.G.num, self.G.den
        D = dc * dg + nc * ng
        self.T = FracTF(nc * ng, D)
        self.U = FracTF(nc * dg, D)
        self.S = FracTF(dc * dg, D)

    def __getattr__(self, name):
        if name in ("T", "U", "S") and self.__dict__.get("delay_loop") is not None:
            raise AttributeError(
                f"{name}: this loop has the dead time exp(-{self.delay_loop.tau!r} s), and its "
                f"closed-loop transfers (e.g. T = L0 exp(-tau s)/(1 + L0 exp(-tau s))) are not "
                f"FracTFs; use .step, .response, .stability and gang_of_four's responses, or "
                f".delay_loop (L0 and tau)")
        raise AttributeError(f"'ClosedLoop' object has no attribute {name!r}")

    @property
    def delay(self) -> float:
        """Total dead time of the loop, ``G.delay + C.delay`` (0 without)."""
        return self.delay_loop.tau if self.delay_loop is not None else 0.0

    @cached_property
    def stability(self):
        """:func:`fracapprox.stability` of the loop (poles of ``T``, ``U``, ``S``).

        With a dead time: :func:`fracapprox.exact._delay_roots.delay_stability` (the
        argument principle on the principal sheet and the rightmost characteristic roots).
        """
        if self.delay_loop is not None:
            from ._delay_loop import loop_stability

            return loop_stability(self)
        from ..exact._matignon import stability

        return stability(self.T)

    @property
    def is_integer_order(self) -> bool:
        if self.delay_loop is not None:
            return False
        return self.T.is_integer_order and self.U.is_integer_order

    def step(self, t, *, method: str = "auto", allow_unstable: bool = False
             ) -> ClosedLoopResponse:
        """Exact unit step responses ``y`` (of ``T``) and ``u`` (of ``U``).

        Parameters
        ----------
        t : array_like
            Times (1-D, finite, ``>= 0``, strictly increasing).
        method : {"auto", "contour", "python-control", "dehoog", "talbot"}
            As in :func:`fracapprox.step` (python-control for integer-order loops).
        allow_unstable : bool
            Compute growing responses instead of raising
            :class:`~fracapprox.UnstableSystemError`.
        """
        _check_method(method)
        t = check_times(t)
        if self.delay_loop is not None:
            from ._delay_loop import delayed_step

            return delayed_step(self, t, method, allow_unstable)
        FY, FU = self._step_transforms
        k, FU = _split_direct(FU)
        if self.T.den.is_integer_order:
            poles, cut = principal_poles(self.T.den)
        else:  # the same zeros of D, already computed (and cached) by .stability
            poles, cut = np.asarray(self.stability.poles, dtype=complex), True
        _raise_unstable(poles, "the closed loop", allow_unstable, True)
        yf = dc_gain(self.T)  # exact: the lowest-order terms of T
        integer = self.is_integer_order
        if method == "python-control" and not integer:
            raise ValueError("method='python-control' needs an integer-order loop")
        if integer and method in ("auto", "python-control"):
            Tc, FUc = self.T.to_control(), FU.to_control()
            y, ey = simulate(Tc, t, "step")
            u, eu = simulate(FUc, t, "impulse")
            return ClosedLoopResponse(t, y, u, k, ey, eu, "python-control", final_value=yf)
        m = "contour" if method == "auto" else method
        if m == "contour":  # y and u from one decomposition (module docstring)
            (y, ey), (u, eu) = _invert_pair(FY, FU, t, poles, cut)
            return ClosedLoopResponse(t, y, u, k, ey, eu, m, final_value=yf)
        ry = invert_fractf(FY, t, method=m, poles=poles, cut=cut)
        ru = invert_fractf(FU, t, method=m, poles=poles, cut=cut)
        return ClosedLoopResponse(t, ry.outputs, ru.outputs, k, ry.error_estimate,
                                  ru.error_estimate, m, final_value=yf)

    @cached_property
    def _step_transforms(self) -> tuple[FracTF, FracTF]:
        """``T/s`` and ``U/s`` over one shared ``s D`` (built once per loop)."""
        den = self.T.den.shift(1)
        return FracTF._make(self.T.num, den), FracTF._make(self.U.num, den)

    def gang_of_four(self) -> tuple[FracTF, FracTF, FracTF, FracTF]:
        """``(S, PS, CS, T)`` as exact ``FracTF`` (python-control's ``gangof4`` order).

        ``S = 1/(1 + G C)``, ``PS = G/(1 + G C)``, ``CS = C/(1 + G C)``,
        ``T = G C/(1 + G C)``, all over the same characteristic pseudo-polynomial
        ``D = D_C D_G + N_C N_G`` (nothing cancelled); see :mod:`fracapprox.responses._loop_inputs`.
        """
        if self.delay_loop is not None:
            from ._loop_inputs import gang_of_four

            return gang_of_four(self.G, self.C)
        PS = FracTF(self.C.den * self.G.num, self.T.den)  # the same D object as S, U, T
        return self.S, PS, self.U, self.T

    @property
    def internally_stable(self) -> bool:
        """True when all four transfers of :meth:`gang_of_four` are stable (internal stability).

        Each transfer's poles are the principal-sheet zeros of its denominator
        (:func:`fracapprox.stability`); the four share ``D``, which is tested once.
        An unstable pole of ``G`` cancelled by a zero of ``C`` (or the reverse)
        remains a zero of ``D``, so such a loop is reported unstable even when a
        simplified ``T`` would look stable.
        """
        from ..exact._matignon import stability

        if self.delay_loop is not None:  # D0 + N0 exp(-tau s) keeps every cancelled factor
            return bool(self.stability.stable)
        verdicts: dict[int, bool] = {}  # one test per distinct denominator object
        for H in self.gang_of_four():
            if id(H.den) not in verdicts:
                verdicts[id(H.den)] = (self.stability.stable if H.den is self.T.den
                                       else stability(H).stable)
        return all(verdicts.values())

    def response(self, t, r=None, d=None, n=None, d_at: str = "input", *,
                 method: str = "auto"):
        """Exact forced response of ``y``, ``u`` and ``e`` to command, disturbance and noise.

        Parameters
        ----------
        t : array_like
            Times (1-D, ``>= 0``, strictly increasing; uniform for the FFT path).
        r, d, n : array_like or float, optional
            Samples of the command, the disturbance and the measurement noise
            (first-order hold between samples, zero before ``t[0]``, see
            :func:`fracapprox.forced_response`); a number is a constant (a step
            at ``t[0]``). At least one is needed.
        d_at : {"input", "output"}
            Where ``d`` enters: at the plant input (load disturbance,
            ``y = G (u + d)``) or at the plant output (``y = G u + d``).
        method : {"auto", "contour", "python-control"}
            As in :func:`fracapprox.forced_response`.

        Returns
        -------
        LoopResponse
            Outputs ``.outputs["y"]``, ``.outputs["u"]`` (controller output),
            ``.outputs["e"]`` (``e = r - y - n``, controller input), inputs
            ``.inputs["r"]``, ``["d"]``, ``["n"]`` (python-control's layout of a forced
            response), their error estimates; unpacks as ``t, y, u, e``. Each channel
            is the sum of exact forced responses of the gang-of-four transfers
            (table in :mod:`fracapprox.responses._loop_inputs`).

        Raises
        ------
        UnstableSystemError
            The loop has a pole with ``Re s > 0``.
        ImproperSystemError
            A transfer used has relative degree ``<= -1`` (ideal PD without the
            canceller: ``CS``), named in the message.
        """
        from ._loop_inputs import loop_response

        return loop_response(self, t, r, d, n, d_at, method=method)

    def __repr__(self) -> str:
        return f"ClosedLoop(G={self.G!r}, C={self.C!r})"


def closed_loop(G, C) -> ClosedLoop:
    """The unity negative-feedback loop ``r -> C -> G -> y`` (paper Fig. 1 with ``C = C2 C1``).

    Parameters
    ----------
    G : FracTF or control.TransferFunction
        Plant.
    C : FracTF or control.TransferFunction
        Controller (e.g. ``pid(0.1, kd=0.5) * C1``).

    Returns
    -------
    ClosedLoop
        With ``.T``, ``.U``, ``.S`` and ``.step(t)``.
    """
    return ClosedLoop(G, C)
