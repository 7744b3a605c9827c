"""The result of an integer-order approximation: :class:`Approximation`.

An approximation is held in pole/residue form
``H~(s) = d + sum_k r_k / (s - p_k)`` (fits) or in zero/pole/gain form
``k prod(s - z_i) / prod(s - p_k)`` (Oustaloup filters, term-wise models);
the other form is derived on demand. Never in polynomial coefficients, which
are hopelessly ill-conditioned across several decades (Gautschi, "How (un)stable are
Vandermonde systems?", Asymptotic and Computational Analysis, 1990).
"""

from __future__ import annotations

import types
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import scipy.linalg

from .._shared.checks import check_frequencies
from ..exact._fractf import FrequencyResponse
from ..exceptions import ImproperSystemError, UnstableFitWarning
from ._grid import ERROR_POINTS, log_grid

if TYPE_CHECKING:  # pragma: no cover
    import control

__all__ = ["Approximation", "ApproximationError", "LoopFitError", "ZPK", "approximation_error"]


class ZPK(NamedTuple):
    """Zeros, poles and gain: ``gain * prod(s - zeros) / prod(s - poles)``."""

    zeros: np.ndarray
    poles: np.ndarray
    gain: float


@dataclass(frozen=True)
class ApproximationError:
    """Error of an approximation ``A`` against its exact target ``H`` over a band.

    With ``q(w) = A(jw) / H(jw)``: ``max_db = max |20 log10 |q||``,
    ``max_deg = max |angle q|`` (degrees, principal value: no unwrapping),
    ``max_rel = max |q - 1|``, each with the frequency where it occurs, over the
    ``omega`` grid (by default :data:`~fracapprox.approx._grid.ERROR_POINTS`
    log-spaced points of the band, ends included).
    """

    max_db: float
    w_db: float
    max_deg: float
    w_deg: float
    max_rel: float
    w_rel: float
    omega: np.ndarray = field(repr=False)

    def __iter__(self):
        return iter((self.max_db, self.max_deg, self.max_rel))


@dataclass(frozen=True)
class LoopFitError(ApproximationError):
    """:class:`~fracapprox.ApproximationError` on the band plus the closed-loop bounds.

    Attributes
    ----------
    bound_y, bound_u : float
        Certified bound on ``sup_t |y_a - y|`` and the bound on ``sup_{t >= u_t_min}
        |u_a - u|`` (:func:`fracapprox.step_error_bound`).
    bound : fracapprox.LoopErrorBound
        The full bound (integrand, DC error, small-gain figure). The loop-fit layer
        (:mod:`fracapprox.loopfit`) builds it; it is defined here, with the other fit
        errors, so that files of every layer can hold it.
    """

    bound_y: float = float("nan")
    bound_u: float = float("nan")
    bound: object | None = field(default=None, repr=False)  # a LoopErrorBound


def _paired_product(s: np.ndarray, zs: np.ndarray, ps: np.ndarray, k) -> np.ndarray:
    """``k prod (s - z) / prod (s - p)`` with zeros and poles sorted by modulus and paired:
    a product of ratios stays in range even for hundreds of states (a product of all zeros
    would overflow)."""
    out = np.full(s.shape, k, dtype=complex)
    m = min(zs.size, ps.size)
    for zi, pi in zip(zs[:m], ps[:m]):
        out = out * ((s - zi) / (s - pi))
    for zi in zs[m:]:
        out = out * (s - zi)
    for pi in ps[m:]:
        out = out / (s - pi)
    return out


def approximation_error(approx_values: np.ndarray, exact_values: np.ndarray,
                        omega: np.ndarray) -> ApproximationError:
    """Build an :class:`ApproximationError` from both responses on ``omega``."""
    q = np.asarray(approx_values, dtype=complex) / np.asarray(exact_values, dtype=complex)
    with np.errstate(divide="ignore", invalid="ignore"):
        e_db = np.abs(20.0 * np.log10(np.abs(q)))
    e_deg = np.abs(np.degrees(np.angle(q)))
    e_rel = np.abs(q - 1.0)
    i, j, k = (int(np.nanargmax(e)) if np.all(np.isfinite(e)) else int(np.argmax(~np.isfinite(e)))
               for e in (e_db, e_deg, e_rel))
    return ApproximationError(float(e_db[i]), float(omega[i]), float(e_deg[j]), float(omega[j]),
                              float(e_rel[k]), float(omega[k]), np.asarray(omega))


def _pair_sort(p: np.ndarray) -> np.ndarray:
    """Sort by |p| then imaginary part, making conjugates adjacent (negative imag first)."""
    p = np.asarray(p, dtype=complex)
    return np.lexsort((p.imag, np.round(np.abs(p), 12), np.round(-p.real, 12)))


def _zeros_from_pole_residue(p, r, d) -> np.ndarray:
    """Finite zeros: generalised eigenvalues of the Rosenbrock pencil of the diagonal model."""
    n = p.size
    if n == 0:
        return np.zeros(0, dtype=complex)
    M = np.zeros((n + 1, n + 1), dtype=complex)
    # balanced input/output gains sqrt|r| (instead of 1 and r) keep the pencil well scaled
    g = np.sqrt(np.abs(r))
    g[g == 0] = 1.0
    M[:n, :n] = np.diag(p)
    M[:n, n] = g
    M[n, :n] = r / g
    M[n, n] = d
    E = np.zeros_like(M)
    E[:n, :n] = np.eye(n)
    ev = scipy.linalg.eigvals(M, E)
    z = ev[np.isfinite(ev)]
    if d == 0:
        # n - 1 finite zeros; QZ may return the infinite one as a huge finite value
        z = z[np.abs(z) < 1e8 * max(np.max(np.abs(p)), 1.0)]
    # d != 0: n finite zeros, however large (a tiny direct term puts one far out, and
    # it counts for is_minimum_phase and .tf() as it does in .ss())
    return _symmetrise(_newton_refine_zeros(z, p, r, d))


def _newton_refine_zeros(z, p, r, d, iters: int = 6):
    """Newton steps on ``d + sum r/(z - p)``, each kept only if it reduces ``|f|``.

    A step is also limited to ``1e-3 |z|`` and to half the distance to the nearest
    pole: this only refines the pencil's zeros. Unlimited steps jumped from a zero
    cancelling a pole of negligible residue (fit of a constant target: ``f`` there is
    rounding noise) to a spurious one at ``+3.6e8`` or 3e-4 relative away, breaking
    ``.zpk()`` / ``.tf()`` by up to 100 %.
    """
    z = np.asarray(z, dtype=complex).copy()
    if z.size == 0:
        return z
    for _ in range(iters):
        # a zero on a pole of zero residue (a sign-clipped residue) gives 0/0: not moved
        with np.errstate(all="ignore"):
            dz = z[:, None] - p[None, :]
            f = d + np.sum(r / dz, axis=1)
            fp = -np.sum(r / dz**2, axis=1)
            cand = z - f / fp
            fc = d + np.sum(r / (cand[:, None] - p[None, :]), axis=1)
        ok = (np.isfinite(cand) & np.isfinite(fc) & (np.abs(fc) < np.abs(f))
              & (np.abs(cand - z) <= np.minimum(1e-3 * np.abs(z),
                                                0.5 * np.min(np.abs(dz), axis=1))))
        z = np.where(ok, cand, z)
    return z


def _symmetrise(z: np.ndarray, tol: float = 1e-8) -> np.ndarray:
    """Make a set of roots of a real function exactly conjugate-symmetric (same count).

    Roots with ``|Im| <= tol |z|`` become real; the others are matched upper with
    lower half-plane by a minimum-distance assignment and each pair is replaced by
    its mean and the mean's conjugate; a root left without a partner (rounding put a
    real root just off the axis) becomes real. Never duplicates or drops a root.
    """
    from scipy.optimize import linear_sum_assignment

    z = np.asarray(z, dtype=complex).ravel()
    small = np.abs(z.imag) <= tol * np.maximum(np.abs(z), 1e-300)
    real = [z[small].real]
    up = z[~small & (z.imag > 0)]
    lo = z[~small & (z.imag < 0)]
    pairs = np.zeros(0, dtype=complex)
    if up.size and lo.size:
        i, j = linear_sum_assignment(np.abs(up[:, None] - lo.conj()[None, :]))
        pairs = 0.5 * (up[i] + lo[j].conj())
        up, lo = np.delete(up, i), np.delete(lo, j)
    real += [up.real, lo.real]
    return np.concatenate([np.concatenate(real).astype(complex), pairs, pairs.conj()])


class Approximation:
    """Integer-order approximation of a fractional (or irrational) transfer function.

    Build with :meth:`from_pole_residue` or :meth:`from_zpk` (the fitting
    functions do); users get one from :func:`~fracapprox.approximate`,
    :func:`~fracapprox.oustaloup` or :func:`~fracapprox.refined_oustaloup`.

    Attributes
    ----------
    poles, residues, direct
        Pole/residue form ``direct + sum residues / (s - poles)``.
    order : int
        Number of states (poles).
    band : (wb, wh)
        The band the approximation was designed for (rad/s).
    method : str
        How it was obtained.
    error : ApproximationError or None
        Max dB / deg / relative error against the exact target over ``band``
        (:class:`LoopFitError`, with the certified closed-loop bounds, for a loop fit).
    info : mapping (read-only)
        The method's record, copied when the approximation is built. Keys by method:

        - band fits of :func:`~fracapprox.approximate` (``"lsq"``, ``"minimax"``,
          ``"optimal"``): ``grid_points``, ``widen``, ``kind``, ``unknowns``,
          ``weighted_objective``, the convex solver's ``solver``, ``status`` and
          ``solve_time_s``, ``fit_time_s``; ``"optimal"`` also ``relocation`` (vector
          fitting's iterations and errors); ``minimum_phase_refit`` when the fit was
          replaced by its minimum-phase re-fit (the replaced zeros and errors);
        - :func:`~fracapprox.oustaloup` and :func:`~fracapprox.refined_oustaloup`:
          ``alpha``, ``N`` (and ``b``, ``d``), ``integer_part``, ``reference``;
        - term-wise Oustaloup (``approximate(..., method="oustaloup")``): ``N``,
          ``design_band``, ``terms_replaced``, ``evaluation``, ``fit_time_s``;
        - a loaded file: the saved record plus ``target``;
        - loop fits (:func:`~fracapprox.fit_in_loop`): ``outputs``, ``norm``,
          ``horizon``, ``u_t_min``, ``relative_degree``, ``loop_wc``, ``grid_points``,
          ``fit_range``, ``history`` (one entry per frequency-domain iterate, with its
          bounds), ``best_iteration``, ``best_round``, ``fit_time_s`` and ``polish``
          (the time-domain polish's record, or why it was skipped; ``kept`` says
          whether its model is the one returned).

    Notes
    -----
    An approximation is immutable: its attributes cannot be set and ``info`` cannot be
    changed (``TypeError``); :meth:`replace` returns a copy with a new ``band``,
    ``method``, ``error`` or ``info`` (the role of :func:`dataclasses.replace`).
    """

    def __init__(self, *, band, method: str, poles, residues=None, direct=None, zpk=None,
                 error: ApproximationError | None = None, info: dict | None = None,
                 response: Callable | None = None, warn: bool = True):
        set_ = object.__setattr__  # the instance is frozen (__setattr__); built here
        set_(self, "band", (float(band[0]), float(band[1])))
        set_(self, "method", method)
        set_(self, "error", error)
        set_(self, "info", types.MappingProxyType(dict(info or {})))
        self._poles = np.asarray(poles, dtype=complex).ravel()
        self._residues = None if residues is None else np.asarray(residues, dtype=complex).ravel()
        self._direct = None if direct is None else float(np.real(direct))
        self._zpk = zpk
        self._response = response
        # the form the model was built in is the one it is evaluated in
        self._native = "zpk" if residues is None else "pole-residue"
        if warn and not self.is_stable:
            bad = self._poles[self._poles.real >= 0]
            warnings.warn(
                f"{method} approximation is not stable: {bad.size} pole(s) in the closed "
                f"right half-plane, e.g. {bad[0]:.4g}", UnstableFitWarning, stacklevel=3)

    #: Private caches and forms, set while building or on first use (never public state).
    _PRIVATE = frozenset({"_poles", "_residues", "_direct", "_zpk", "_response", "_native"})

    def __setattr__(self, name, value):
        if name in self._PRIVATE:
            object.__setattr__(self, name, value)
            return
        raise AttributeError(f"Approximation is immutable: cannot set {name!r}; use "
                             f"a.replace({name}=...) for a copy with a new {name}")

    def __delattr__(self, name):
        raise AttributeError(f"Approximation is immutable: cannot delete {name!r}")

    def replace(self, **changes) -> Approximation:
        """A copy with new ``band``, ``method``, ``error`` or ``info`` (the same model).

        The role of :func:`dataclasses.replace` for this immutable class: the poles,
        residues, zeros and gain are shared with ``self`` (they are never changed), no
        warning is issued again.

        Parameters
        ----------
        **changes
            ``band`` (wb, wh), ``method`` (str), ``error`` (ApproximationError or None),
            ``info`` (mapping; pass ``{**a.info, "key": value}`` to add a key).

        Returns
        -------
        Approximation

        Examples
        --------
        >>> import fracapprox as fa
        >>> a = fa.oustaloup(0.5, (1e-2, 1e2), 3)
        >>> b = a.replace(info={**a.info, "note": "for the lab rig"})
        >>> b.info["note"], "note" in a.info, b.order == a.order
        ('for the lab rig', False, True)
        """
        bad = sorted(set(changes) - {"band", "method", "error", "info"})
        if bad:
            raise TypeError(f"replace: {', '.join(bad)} cannot be replaced (band, method, "
                            f"error and info can; the model itself is fixed)")
        new = object.__new__(type(self))
        for name in self._PRIVATE:
            object.__setattr__(new, name, getattr(self, name))
        band = changes.get("band", self.band)
        object.__setattr__(new, "band", (float(band[0]), float(band[1])))
        object.__setattr__(new, "method", changes.get("method", self.method))
        object.__setattr__(new, "error", changes.get("error", self.error))
        object.__setattr__(new, "info", types.MappingProxyType(dict(changes.get("info",
                                                                                self.info))))
        return new

    # --------------------------------------------------------------- builders
    @classmethod
    def from_pole_residue(cls, poles, residues, direct, **kw) -> Approximation:
        p = np.asarray(poles, dtype=complex).ravel()
        r = np.asarray(residues, dtype=complex).ravel()
        if p.shape != r.shape:
            raise ValueError("residues: need one residue per pole")
        idx = _pair_sort(p)
        return cls(poles=p[idx], residues=r[idx], direct=float(np.real(direct)), **kw)

    @classmethod
    def from_zpk(cls, zeros, poles, gain, **kw) -> Approximation:
        z = np.asarray(zeros, dtype=complex).ravel()
        p = np.asarray(poles, dtype=complex).ravel()
        p = p[_pair_sort(p)]
        return cls(poles=p, zpk=ZPK(z, p, float(gain)), **kw)

    # ------------------------------------------------------------- properties
    @property
    def poles(self) -> np.ndarray:
        return self._poles.copy()

    @property
    def order(self) -> int:
        """Number of states (poles) of the approximation."""
        return int(self._poles.size)

    def _pole_residue(self) -> tuple[np.ndarray, float]:
        if self._residues is None:
            z, p, k = self._zpk
            if z.size > p.size:
                raise ImproperSystemError(
                    f"this {self.method} approximation is improper ({z.size} zeros, "
                    f"{p.size} poles): it has no pole/residue form; use .zpk()")
            if np.unique(np.round(p, 12)).size < p.size:
                raise ValueError("poles: repeated poles have no simple pole/residue form; "
                                 "use .zpk()")
            r = np.empty(p.size, dtype=complex)
            zs = z[np.argsort(np.abs(z))]
            for i, pi in enumerate(p):
                others = np.delete(p, i)
                # ratios of zeros and poles paired by modulus (in range for hundreds of
                # states, as __call__ evaluates): 2 n eps relative error; the sum of
                # complex logs used before lost |log| eps per factor (1.6e-14 on
                # oustaloup(0.5), whose pole-residue form then differed from the zpk form
                # by 6.7e-12)
                r[i] = complex(_paired_product(np.asarray(pi, dtype=complex), zs,
                                               others[np.argsort(np.abs(others))], k))
            self._residues = r
            self._direct = float(k) if z.size == p.size else 0.0
        return self._residues, self._direct

    @property
    def residues(self) -> np.ndarray:
        return self._pole_residue()[0].copy()

    @property
    def direct(self) -> float:
        return self._pole_residue()[1]

    @property
    def is_stable(self) -> bool:
        """All poles in the open left half-plane."""
        return bool(np.all(self._poles.real < 0))

    @property
    def zeros(self) -> np.ndarray:
        return self.zpk().zeros

    @property
    def is_minimum_phase(self) -> bool:
        """All finite zeros in the open left half-plane."""
        return bool(np.all(self.zeros.real < 0))

    # ------------------------------------------------------------- evaluation
    def __call__(self, s):
        """Evaluate the approximation at complex ``s`` (array)."""
        s = np.asarray(s, dtype=complex)
        if self._response is not None:
            return self._response(s)
        if self._native == "zpk":
            z, p, k = self._zpk
            return _paired_product(s, z[np.argsort(np.abs(z))], p[np.argsort(np.abs(p))], k)
        r, d = self._residues, self._direct
        return d + np.sum(r[:, None] / (s.ravel()[None, :] - self._poles[:, None]),
                          axis=0).reshape(s.shape)

    def frequency_response(self, omega) -> FrequencyResponse:
        """``A(j omega)`` as a :class:`~fracapprox.FrequencyResponse`."""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        if w.ndim != 1 or not np.all(np.isfinite(w)) or np.any(w < 0):
            raise ValueError("omega: frequencies must be a 1-D array of finite values >= 0")
        return FrequencyResponse(omega=w, response=self(1j * w))

    def error_against(self, H, omega=None) -> ApproximationError:
        """Error against a target ``H`` (callable of complex s) on ``omega`` (default band grid).

        Raises
        ------
        ValueError
            ``omega`` not finite and positive, or ``H`` not finite and non-zero on it
            (the relative error would be meaningless).
        """
        from ._grid import evaluate_target

        if omega is None:
            w = log_grid(self.band, ERROR_POINTS)
        else:
            w = check_frequencies(omega)
        return approximation_error(self(1j * w), evaluate_target(H, w), w)

    # ------------------------------------------------------------ conversions
    def zpk(self) -> ZPK:
        """Zeros, poles and gain (zeros from the Rosenbrock pencil of the pole/residue form)."""
        if self._zpk is None:
            p, (r, d) = self._poles, self._pole_residue()
            z = _zeros_from_pole_residue(p, r, d)
            s0 = 1j * np.sqrt(self.band[0] * self.band[1])
            k = self(np.array([s0]))[0] * np.prod(s0 - p) / np.prod(s0 - z)
            self._zpk = ZPK(z, p.copy(), float(np.real(k)))
        z, p, k = self._zpk
        return ZPK(z.copy(), p.copy(), k)

    def tf(self) -> control.TransferFunction:
        """python-control ``TransferFunction`` (polynomial: ill-conditioned beyond ~15 states)."""
        import control
        import scipy.signal

        z, p, k = self.zpk()
        num, den = scipy.signal.zpk2tf(z, p, k)
        return control.tf(np.real(num), np.real(den))

    def ss(self, form: str = "balanced") -> control.StateSpace:
        """python-control ``StateSpace`` realisation.

        Delegates to :func:`fracapprox.ss_from_pole_residue` (forms
        ``"balanced"``, ``"modal"``, ``"controllable"``).

        Repeated exact integrators (poles at the origin, e.g. ``oustaloup(alpha <= -2)``)
        are realised as a chain of integrators in series with the rest (whose poles
        must be simple).

        Warns
        -----
        UnstableFitWarning
            If the approximation has poles in the closed right half-plane.

        Raises
        ------
        ImproperSystemError
            More zeros than poles (no state-space form).
        """
        import control

        from ._statespace import ss_from_pole_residue

        if not self.is_stable:
            warnings.warn(f"realising an unstable {self.method} approximation",
                          UnstableFitWarning, stacklevel=2)
        origin = self._poles == 0
        if self._native == "zpk" and np.count_nonzero(origin) > 1:
            z, p, k = self._zpk
            rest = Approximation.from_zpk(z, p[~origin], k, band=self.band,
                                          method=self.method, warn=False)
            if z.size > rest.order:
                raise ImproperSystemError(
                    f"this {self.method} approximation without its {origin.sum()} "
                    f"integrators is improper; it has no state-space form, use .zpk()")
            n0 = int(np.count_nonzero(origin))
            chain = control.ss(np.eye(n0, k=-1), np.eye(n0, 1), np.eye(1, n0, n0 - 1), 0.0)
            return control.series(chain, rest.ss(form=form))
        r, d = self._pole_residue()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UnstableFitWarning)
            return ss_from_pole_residue(self._poles, r, d, form=form)

    def __repr__(self) -> str:
        e = self.error
        err = "" if e is None else f", {e.max_db:.3g} dB / {e.max_deg:.3g} deg"
        return (f"Approximation(method={self.method!r}, order={self.order}, "
                f"band=({self.band[0]:.3g}, {self.band[1]:.3g}){err}, stable={self.is_stable})")
