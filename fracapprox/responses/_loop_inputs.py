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

import numpy as np
from control import TimeResponseData

from .._shared.checks import check_real, check_times
from ..exact._fractf import FracTF, frac
from ..exceptions import ImproperSystemError, UnstableSystemError
from ._response_data import SignalItems
from ._timeresp import TimeResponse

__all__ = ["LoopResponse", "gang_of_four", "loop_response", "D_AT"]

#: Accepted values of ``d_at``.
D_AT = ("input", "output")


class LoopResponse(SignalItems, TimeResponseData):
    """Forced response of the loop to ``r``, ``d`` and ``n`` (a ``control.TimeResponseData``).

    Stored as ``control.forced_response`` stores the response of the system
    ``(r, d, n) -> (y, u, e)``: three outputs labelled ``"y"``, ``"u"``, ``"e"``,
    three inputs ``"r"``, ``"d"``, ``"n"`` (an input not given is 0), no trace
    dimension (``.ntraces == 0``, ``trace_types == ["forced"]``). ``.y`` is the raw
    ``(3, n)`` array of the outputs and ``.u`` the ``(3, n)`` array of the inputs
    (python-control's names); the signals are ``.outputs["y"]``, ``.outputs["u"]``
    (controller output), ``.outputs["e"]`` (controller input ``e = r - y - n``) and
    ``.inputs["d"]`` etc., and unpacking gives ``t, y, u, e`` (1-D).

    Attributes
    ----------
    error_y, error_u, error_e : ndarray
        Estimated absolute errors per point (sums of the channels' estimates).
    method : str
        ``"contour"`` or ``"python-control"`` (as :class:`fracapprox.TimeResponse`).
    d_at : str
        ``"input"`` or ``"output"``.

    Examples
    --------
    >>> import numpy as np, control as ct, fracapprox as fa
    >>> t = np.linspace(0, 10, 101)
    >>> lr = fa.closed_loop(ct.tf([1], [1, 1]), fa.pid(2.0, ki=1.0)).response(t, d=1.0)
    >>> lr.ntraces, lr.y.shape, lr.output_labels, lr.input_labels
    (0, (3, 101), ['y', 'u', 'e'], ['r', 'd', 'n'])
    >>> t, y, u, e = lr
    >>> bool(np.all(lr.outputs["e"] == e))
    True
    """

    ITEMS = ("t", "y", "u", "e")
    WHAT = "a loop response"

    def __init__(self, t, y, u, e, error_y, error_u, error_e, method: str, d_at: str, *,
                 r=None, d=None, n=None, title: str | None = None):
        t = np.asarray(t, dtype=float)
        outs = np.vstack([np.asarray(x, dtype=float).reshape(-1) for x in (y, u, e)])
        ins = np.vstack([np.zeros(t.shape) if x is None else np.broadcast_to(
            np.asarray(x, dtype=float), t.shape) for x in (r, d, n)])
        super().__init__(t, outs, inputs=ins, output_labels=["y", "u", "e"],
                         input_labels=["r", "d", "n"], issiso=False,
                         title=title or "Closed-loop forced response",
                         trace_types=["forced"])
        self._signals = tuple(self.y)  # views: t, y, u, e = lr
        self.error_y = np.asarray(error_y, dtype=float)
        self.error_u = np.asarray(error_u, dtype=float)
        self.error_e = np.asarray(error_e, dtype=float)
        self.method = str(method)
        self.d_at = str(d_at)

    def __repr__(self) -> str:
        return (f"LoopResponse(n={self.t.size}, t=[{self.t[0]:g}, {self.t[-1]:g}], "
                f"method={self.method!r}, d_at={self.d_at!r})")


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
            y += res.outputs
            e += res.error_estimate
            methods.add(res.method)
        out[name], err[name] = y, e
    m = "contour" if "contour" in methods else "python-control"
    return LoopResponse(t, out["y"], out["u"], out["e"], err["y"], err["u"], err["e"], m, d_at,
                        r=sig["r"], d=sig["d"], n=sig["n"])
