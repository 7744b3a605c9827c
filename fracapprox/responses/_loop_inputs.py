"""All inputs of the paper's Fig. 1 loop: command, disturbance, noise; the gang of four.

The loop is ``e = r - (y + n)``, ``u = C e`` and, for a load disturbance at the
plant input (``d_at="input"``), ``y = G (u + d)``; for a disturbance at the
plant output (``d_at="output"``), ``y = G u + d``. With the characteristic
pseudo-polynomial ``D = D_C D_G + N_C N_G`` (never cancelled) the gang of four
(the order and names of python-control's ``gangof4``) is

    S = D_C D_G / D,  PS = D_C N_G / D,  CS = N_C D_G / D,  T = N_C N_G / D,

and the channels are

* ``d_at="input"``:  ``y = T r + PS d - T n``, ``u = CS r - T d - CS n``,
  ``e = S r - PS d - S n``;
* ``d_at="output"``: ``y = T r + S d - T n``, ``u = CS r - CS d - CS n``,
  ``e = S r - S d - S n``.

Each term is the exact forced response (:func:`fracapprox.forced_response`,
first-order hold between the samples) of its transfer function; the four
share ``D``, whose principal-sheet zeros are computed once. Internal stability
(:attr:`fracapprox.ClosedLoop.internally_stable`): all four transfers stable.
Since nothing is cancelled, a pole of ``G`` cancelled by a zero of ``C`` (or
the reverse) stays a zero of ``D`` and is seen in all four.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._shared.checks import check_real, check_times
from ..exact._fractf import FracTF, frac
from ..exceptions import ImproperSystemError, UnstableSystemError
from ._timeresp import TimeResponse

__all__ = ["LoopResponse", "gang_of_four", "loop_response", "D_AT"]

#: Accepted values of ``d_at``.
D_AT = ("input", "output")


@dataclass(frozen=True)
class LoopResponse:
    """Forced response of the loop to ``r``, ``d`` and ``n``.

    Attributes
    ----------
    t : ndarray
        Times.
    y, u, e : ndarray
        Plant output, controller output and controller input ``e = r - y - n``.
    error_y, error_u, error_e : ndarray
        Estimated absolute errors per point (sums of the channels' estimates).
    method : str
        ``"contour"`` or ``"python-control"`` (as :class:`fracapprox.TimeResponse`).
    d_at : str
        ``"input"`` or ``"output"``.

    Unpacks as ``t, y, u, e``.
    """

    t: np.ndarray
    y: np.ndarray
    u: np.ndarray
    e: np.ndarray
    error_y: np.ndarray
    error_u: np.ndarray
    error_e: np.ndarray
    method: str
    d_at: str

    def __iter__(self):
        return iter((self.t, self.y, self.u, self.e))


def _system(x, name: str) -> FracTF:
    """``x`` as a FracTF (as :func:`fracapprox.closed_loop` accepts it), or a TypeError naming
    the argument."""
    if isinstance(x, FracTF):
        return x
    try:
        return frac(x)
    except TypeError:
        raise TypeError(f"{name}: expected a FracTF, a control.TransferFunction/StateSpace or "
                        f"a number, got {type(x).__name__} {x!r:.60}") from None


def gang_of_four(G, C) -> tuple[FracTF, FracTF, FracTF, FracTF]:
    """``(S, PS, CS, T)`` of the unity-feedback loop of ``G`` and ``C`` (exact, shared ``D``).

    Parameters
    ----------
    G, C : FracTF, control.TransferFunction, control.StateSpace or number
        Plant and controller (converted as in :func:`fracapprox.closed_loop`).

    Returns
    -------
    tuple of FracTF
        ``S, PS, CS, T`` over the common ``D = D_C D_G + N_C N_G``. With a dead time in
        ``G`` or ``C``: four :class:`~fracapprox.exact._delay.LoopTransfer` (exact to
        evaluate; accepted by ``step``, ``impulse``, ``forced_response``, ``frd``,
        ``stability``), since ``A exp(-a s)/(1 + L0 exp(-tau s))`` is not a FracTF.

    Raises
    ------
    TypeError
        ``G`` or ``C`` is not a system (named in the message).
    """
    G, C = _system(G, "G"), _system(C, "C")
    if G.delay or C.delay:  # a delayed loop: A exp(-a s) / (1 + L0 exp(-tau s)) each
        from ..exact._delay import LoopTransfer, delay_loop

        dl = delay_loop(G, C, check_neutral=False)
        G0, C0 = G.without_delay(), C.without_delay()
        return (LoopTransfer(FracTF(1.0), 0.0, dl, "S"), LoopTransfer(G0, G.delay, dl, "PS"),
                LoopTransfer(C0, C.delay, dl, "CS"), LoopTransfer(dl.L0, dl.tau, dl, "T"))
    nc, dc, ng, dg = C.num, C.den, G.num, G.den
    D = dc * dg + nc * ng
    return FracTF(dc * dg, D), FracTF(dc * ng, D), FracTF(nc * dg, D), FracTF(nc * ng, D)


def _signal(x, name: str, t: np.ndarray):
    if x is None:
        return None
    check_real(x, name)
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected an array of samples (one per time) or a number, "
                        f"got {type(x).__name__}") from None
    if arr.ndim == 0:
        arr = np.full(t.shape, float(arr))
    if arr.shape != t.shape:
        raise ValueError(f"{name}: expected one sample per time ({t.size}) or a scalar, "
                         f"got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: samples must be finite (found NaN or inf)")
    return None if not np.any(arr) else arr


def loop_response(loop, t, r=None, d=None, n=None, d_at: str = "input", *,
                  method: str = "auto") -> LoopResponse:
    """Implementation of :meth:`fracapprox.ClosedLoop.response` (see there)."""
    from ._forced import forced_with_poles

    if d_at not in D_AT:
        raise ValueError(f"d_at must be 'input' (load disturbance at the plant input) or "
                         f"'output' (at the plant output), got {d_at!r}")
    t = check_times(t)
    sig = {"r": _signal(r, "r", t), "d": _signal(d, "d", t), "n": _signal(n, "n", t)}
    if r is None and d is None and n is None:
        raise ValueError("r, d, n: give at least one input signal (e.g. r=numpy.ones_like(t))")
    S, PS, CS, T = loop.gang_of_four()
    dy, du, de = (PS, -T, -PS) if d_at == "input" else (S, -CS, -S)
    channels = {  # output -> [(transfer, input name)]
        "y": [(T, "r"), (dy, "d"), (-T, "n")],
        "u": [(CS, "r"), (du, "d"), (-CS, "n")],
        "e": [(S, "r"), (de, "d"), (-S, "n")],
    }
    stab = loop.stability
    poles = np.asarray(stab.poles, dtype=complex)
    if not loop.internally_stable:
        bad = np.asarray(stab.unstable_poles)
        raise UnstableSystemError(
            f"the closed loop is not internally stable: poles {np.round(bad, 6).tolist()} "
            f"have Re s >= 0 (shared by S, PS, CS and T); its responses grow or do not settle. "
            f"Retune C (check closed_loop(G, C).internally_stable first)", poles=bad)
    cut = True if loop.delay else not T.den.is_integer_order
    out, err = {}, {}
    methods = set()
    for name, terms in channels.items():
        y = np.zeros(t.shape)
        e = np.zeros(t.shape)
        for H, src in terms:
            x = sig[src]
            if x is None or H.num.is_zero:
                continue
            try:
                res: TimeResponse = forced_with_poles(H, t, x, method=method, poles=poles,
                                                      cut=cut)
            except ImproperSystemError as exc:
                raise ImproperSystemError(
                    f"{name}: the transfer from {src} to {name} has relative degree "
                    f"{H.relative_degree} <= -1 ({exc}); filter the derivative of C "
                    f"(pid(..., tau=...))") from None
            y += res.y
            e += res.error_estimate
            methods.add(res.method)
        out[name], err[name] = y, e
    m = "contour" if "contour" in methods else "python-control"
    return LoopResponse(t=t, y=out["y"], u=out["u"], e=out["e"], error_y=err["y"],
                        error_u=err["u"], error_e=err["e"], method=m, d_at=d_at)
