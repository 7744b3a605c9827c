"""The time-domain polish's problem: parameters of the approximant and sampled loop errors.

:class:`Params` packs an approximant into the polish's variables (log pole positions,
residues, direct term) and back; :class:`Problem` holds the exact loop's step responses
on the polish's samples (:func:`polish_grid`) and returns the approximated loop's errors
on them, with the loop built in numpy (:class:`FastLoop`, the same transfer functions as
:func:`._loop_sim.approximated_loop`) and stepped by its eigen-decomposition
(:func:`._loop_sim.modal_step`). The solver is :mod:`._time_polish`.
"""

from __future__ import annotations

from types import SimpleNamespace

import control
import numpy as np

from ..approx._improper_factors import plant_ss, split_c2, times_polynomial
from ..approx._result import Approximation
from ..approx._statespace import modal_realisation
from ..exact._fractf import FracTF, frac
from ..responses._loop import closed_loop
from ._loop_sim import approximated_loop, modal_form, modal_step, step_on_grid

__all__ = ["Params", "Problem", "FastLoop", "polish_grid", "COARSE_POINTS", "FINE_DIVISIONS"]

#: Uniform samples on [0, horizon]; step of the fine segment as a fraction of the horizon.
COARSE_POINTS, FINE_DIVISIONS = 4001, 40000


def polish_grid(horizon: float, u_t_min: float) -> tuple[np.ndarray, np.ndarray]:
    """Sample times of the polish: ``COARSE_POINTS`` uniform times on ``[0, horizon]`` and a
    fine segment, step ``min(horizon / FINE_DIVISIONS, u_t_min / 10)``, on
    ``[0, max(horizon / 80, 50 u_t_min)]``."""
    coarse = np.linspace(0.0, horizon, COARSE_POINTS)
    dt = min(horizon / FINE_DIVISIONS, u_t_min / 10.0)
    end = min(max(horizon / 80.0, 50.0 * u_t_min), horizon)
    fine = np.linspace(0.0, end, int(np.ceil(end / dt)) + 1)
    return coarse, fine


class Params:
    """Pack/unpack of the approximant's parameters (module docstring)."""

    def __init__(self, a: Approximation, biproper: bool):
        p = a.poles
        self.real = np.abs(p.imag) == 0
        self.upper = p.imag > 0
        self.biproper = biproper
        self.band = a.band
        self.nr, self.nc = int(np.count_nonzero(self.real)), int(np.count_nonzero(self.upper))

    def pack(self, a: Approximation) -> np.ndarray:
        p, r = a.poles, a.residues
        pr, rr = p[self.real].real, r[self.real].real
        pc, rc = p[self.upper], r[self.upper]
        x = [np.log(-pr), np.log(-pc.real), np.log(pc.imag), rr, rc.real, rc.imag]
        if self.biproper:
            x.append([a.direct])
        return np.concatenate(x)

    def split(self, x: np.ndarray):
        nr, nc = self.nr, self.nc
        k = np.cumsum([0, nr, nc, nc, nr, nc, nc])
        pr = -np.exp(x[k[0]:k[1]])
        pc = -np.exp(x[k[1]:k[2]]) + 1j * np.exp(x[k[2]:k[3]])
        rr = x[k[3]:k[4]]
        rc = x[k[4]:k[5]] + 1j * x[k[5]:k[6]]
        d = float(x[k[6]]) if self.biproper else 0.0
        return pr, pc, rr, rc, d

    def residue_slice(self) -> slice:
        return slice(self.nr + 2 * self.nc, 2 * self.nr + 4 * self.nc)

    def typical(self, x: np.ndarray) -> np.ndarray:
        """Natural size of each variable (the forward-difference step's unit): 1 for a log
        pole position, the largest residue for a residue, ``|d|`` (else the largest residue
        over the largest pole) for the direct term -- so that the steps scale with the loop
        (``s -> s/k`` multiplies residues and poles by ``k``)."""
        out = np.ones(x.size)
        res = x[self.residue_slice()]
        rmax = float(np.max(np.abs(res))) if res.size else 1.0
        out[self.residue_slice()] = rmax if rmax > 0 else 1.0
        if self.biproper:
            pmax = float(np.max(np.exp(x[:self.nr + self.nc]))) if self.nr + self.nc else 1.0
            out[-1] = abs(x[-1]) if x[-1] != 0 else (rmax / pmax if rmax > 0 else 1.0)
        return out

    def lead_row(self) -> np.ndarray:
        """Row ``g`` with ``g @ x`` = the s^(n-1) numerator coefficient (sum of residues)."""
        g = np.zeros(self.size)
        k = self.nr + 2 * self.nc
        g[k:k + self.nr] = 1.0
        g[k + self.nr:k + self.nr + self.nc] = 2.0  # r + conj(r) = 2 Re r
        return g

    @property
    def size(self) -> int:
        return 2 * self.nr + 4 * self.nc + (1 if self.biproper else 0)

    def model(self, x: np.ndarray) -> Approximation:
        pr, pc, rr, rc, d = self.split(x)
        p = np.concatenate([pr, pc, np.conj(pc)])
        r = np.concatenate([rr, rc, np.conj(rc)])
        return Approximation.from_pole_residue(p, r, d, band=self.band, method="loop",
                                               warn=False)


def _series(first, second):
    """``second * first`` (input into ``first``) of ``(A, B, C, D)`` tuples, in numpy."""
    A1, B1, C1, D1 = first
    A2, B2, C2, D2 = second
    n1, n2 = A1.shape[0], A2.shape[0]
    A = np.block([[A1, np.zeros((n1, n2))], [B2 @ C1, A2]])
    return A, np.vstack([B1, B2 @ D1]), np.hstack([D2 @ C1, C2]), D2 @ D1


class FastLoop:
    """T and the proper part of U of the approximated loop, built in numpy.

    The same transfer functions as :func:`._loop_sim.approximated_loop` (another
    realisation: ``L = P C1a`` with ``P = N2 (1/D2) G`` folded once), about 10x cheaper to
    build; None from :meth:`systems` when ``P`` is improper (then the python-control loop
    is used).
    """

    def __init__(self, G, C2):
        g = plant_ss(G)
        self.n2, inv_d2 = split_c2(C2)
        P, rem = times_polynomial(control.series(g, inv_d2), self.n2)
        self.proper = not np.any(rem)
        self.P = tuple(np.asarray(m, dtype=float) for m in (P.A, P.B, P.C, P.D))
        self.d2 = tuple(np.asarray(m, dtype=float) for m in (inv_d2.A, inv_d2.B, inv_d2.C,
                                                             inv_d2.D))

    def systems(self, a: Approximation, with_u: bool = True):
        """``(T, U)`` (``U`` None without ``with_u``), or None if ``P`` is improper."""
        if not self.proper:
            return None
        c1 = tuple(np.asarray(m, dtype=float)
                   for m in modal_realisation(a.poles, a.residues, a.direct))
        A, B, C, D = _series(c1, self.P)
        k = 1.0 / (1.0 + D[0, 0])
        At = A - k * B @ C
        T = SimpleNamespace(A=At, B=k * B, C=k * C, D=k * D)
        if not with_u:
            return T, None
        S = (At, k * B, -k * C, np.array([[k]]))
        chain = _series(_series(S, c1), self.d2)
        U, _ = times_polynomial(SimpleNamespace(A=chain[0], B=chain[1], C=chain[2],
                                                D=chain[3]), self.n2)
        return T, U


class Problem:
    """Sampled errors of the approximated loop against the exact one."""

    def __init__(self, G, C2, C1: FracTF, outputs, horizon: float, u_t_min: float):
        self.G, self.C2, self.outputs = G, C2, outputs
        self.fast = FastLoop(G, C2)
        self.grids = polish_grid(horizon, u_t_min)
        exact = closed_loop(G, frac(C2) * C1)
        self.ref, self.sel = [], []
        for t in self.grids:
            _, ey, eu = exact.step(t)  # the 1-D output and control effort
            self.ref.append((np.asarray(ey, dtype=float), np.asarray(eu, dtype=float)))
            self.sel.append(t >= u_t_min)

    def blocks(self, rows: np.ndarray | None = None):
        """The stacked samples block by block, in :meth:`errors`' order (y, then u after
        the window, per grid): ``(output, t, keep, reference)`` with ``keep`` the mask of
        ``t`` in the block (only the samples of the stacked mask ``rows`` if given; blocks
        without rows are skipped) and ``reference`` the exact response on ``t``."""
        k0 = 0
        for t, ref, sel in zip(self.grids, self.ref, self.sel):
            for o, r in zip(("y", "u"), ref):
                if o not in self.outputs:
                    continue
                keep = np.ones(t.size, dtype=bool) if o == "y" else sel.copy()
                if rows is not None:
                    n = int(np.count_nonzero(keep))
                    keep[keep] = rows[k0:k0 + n]
                    k0 += n
                    if not np.any(keep):
                        continue
                yield o, t, keep, r

    def block_ends(self) -> np.ndarray:
        """Boundaries of the stacked blocks of :meth:`errors` (each uniform in t)."""
        return np.cumsum([0] + [int(np.count_nonzero(keep)) for _, _, keep, _ in
                                self.blocks()])

    def errors(self, a: Approximation, rows: np.ndarray | None = None) -> np.ndarray | None:
        """Stacked sampled errors (y, then u after the window, per grid), or None if the
        model or its loop is unstable; ``rows`` (a boolean mask of the stacked samples):
        only those (the Jacobian's rows), simulated at those times only."""
        if not a.is_stable:
            return None
        with_u = "u" in self.outputs
        pair = self.fast.systems(a, with_u)
        if pair is None:
            loop = approximated_loop(self.G, self.C2, a)
            pair = (loop.T, loop.U if with_u else None)
        # one eigen-decomposition per model gives its stability and its steps; T (the
        # loop) must be stable whatever the outputs, U may keep a PID's cancelled integrator
        systems = {}
        for o, sys, ok in (("y", pair[0], _stable), ("u", pair[1], _no_growth)):
            if sys is None:
                continue
            form = modal_form(sys)
            if not ok(form[0] if form is not None else np.linalg.eigvals(sys.A)):
                return None
            systems[o] = (sys, form)
        parts = []
        for o, t, keep, r in self.blocks(rows):
            sys, form = systems[o]
            y = modal_step(sys, t[keep], form) if form is not None else None
            if y is None:  # ill-conditioned eigenvectors: python-control on the grid
                y = step_on_grid(sys, t)[keep]
            parts.append(y - r[keep])
        e = np.concatenate(parts)
        return e if np.all(np.isfinite(e)) else None


def _stable(lam: np.ndarray) -> bool:
    """All eigenvalues of T's realisation in the open left half-plane."""
    return bool(np.all(lam.real < 0))


def _no_growth(lam: np.ndarray) -> bool:
    """No growing mode in U's realisation (the integrator of a PID, cancelled by S, sits
    at 0 up to rounding and is allowed)."""
    return bool(lam.size == 0 or np.all(lam.real <= 1e-9 * max(1.0, float(np.max(np.abs(lam))))))
