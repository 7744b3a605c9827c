"""State-space realisation of pole-residue approximants.

An integer-order approximant is kept in pole-residue form

    H(s) = d + sum_k r_k / (s - p_k)

(real ``d``; poles real or in complex-conjugate pairs with conjugate
residues). Polynomial coefficients across six decades of poles are hopelessly
ill-conditioned (Gautschi, "How (un)stable are Vandermonde systems?", 1990), so every realisation
here starts from the *modal* form, built block by block from ``(p_k, r_k)``:

* a real pole ``p`` with residue ``r``: ``A = [p]``, ``B = [sqrt|r|]``,
  ``C = [sign(r) sqrt|r|]``;
* a pair ``p = a + jb`` (``b > 0``), ``r = c + jd`` and their conjugates: with the
  complex state ``z' = p z + u`` and ``y = 2 Re(r z)``, ``z = x1 + j x2`` gives
  ``A = [[a, -b], [b, a]]``, ``B = [1, 0]^T``, ``C = [2c, -2d]``, then the block
  is rescaled by ``sqrt(2 |r|)`` between ``B`` and ``C``.

``form="balanced"`` applies square-root balancing (SLICOT ``AB09AD``, job
``'B'``, through slycot, at full order) to the modal form; ``"controllable"`` is
the companion form from the monic characteristic polynomial (warned: badly
conditioned). Balanced truncation lives in :mod:`fracapprox.realize._reduction`.

References: Moore (1981), Tombs and Postlethwaite (1987) for square-root
balancing; SLICOT AB09AD documentation.
"""

from __future__ import annotations

import warnings

import control
import numpy as np

from ..exceptions import UnstableFitWarning

__all__ = [
    "FORMS",
    "ss_from_pole_residue",
    "pole_residue_response",
    "pole_residue_step",
    "ConditioningWarning",
]

#: Realisation forms accepted by :func:`ss_from_pole_residue`.
FORMS = ("balanced", "modal", "controllable")
#: Two poles are taken as a conjugate pair when ``|p_i - conj(p_j)| <= PAIR_TOL * max(1, |p_i|)``.
PAIR_TOL = 1e-8
#: A pole with ``|Im p| <= REAL_TOL * max(1, |p|)`` is real (its residue must then be real too).
REAL_TOL = 1e-12
#: SLICOT equilibration flag for AB09AD ("N": none; "S" scaling gave no gain on the tests).
EQUIL = "N"


class ConditioningWarning(UserWarning):
    """A realisation known to be numerically ill-conditioned (companion form)."""


def _as_arrays(poles, residues, direct):
    try:
        p = np.atleast_1d(np.asarray(poles, dtype=complex)).ravel()
        r = np.atleast_1d(np.asarray(residues, dtype=complex)).ravel()
    except (TypeError, ValueError):
        raise TypeError("poles, residues: expected sequences of (complex) numbers") from None
    if p.shape != r.shape:
        raise ValueError(
            f"poles and residues must have the same length, got {p.size} poles and "
            f"{r.size} residues"
        )
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(r))):
        raise ValueError("poles, residues: every value must be finite")
    try:
        d = complex(direct)
    except (TypeError, ValueError):
        raise TypeError(f"direct must be a finite real number, got {direct!r}") from None
    if d.imag != 0 or not np.isfinite(d.real):
        raise ValueError(f"direct must be a finite real number, got {direct!r}")
    return p, r, d.real


def split_pairs(p: np.ndarray, r: np.ndarray):
    """Split into real poles and upper-half-plane representatives of conjugate pairs."""
    scale = np.maximum(1.0, np.abs(p))
    is_real = np.abs(p.imag) <= REAL_TOL * scale
    real_p, real_r = p[is_real].real, r[is_real]
    bad = np.abs(real_r.imag) > 1e-8 * np.maximum(1.0, np.abs(real_r))
    if np.any(bad):
        raise ValueError(
            f"residues: a real pole must have a real residue; poles "
            f"{real_p[bad].tolist()} have residues {real_r[bad].tolist()}"
        )
    cp, cr = p[~is_real], r[~is_real]
    upper = cp.imag > 0
    up, ur = cp[upper], cr[upper]
    lo, lr = cp[~upper], cr[~upper]
    if up.size != lo.size:
        raise ValueError(
            "poles: complex poles must come in conjugate pairs (a real system); got "
            f"{up.size} poles in the upper and {lo.size} in the lower half-plane"
        )
    used = np.zeros(lo.size, dtype=bool)
    pairs_p, pairs_r = [], []
    for pk, rk in zip(up, ur):
        dist = np.abs(lo - np.conj(pk))
        dist[used] = np.inf
        j = int(np.argmin(dist))
        if dist[j] > PAIR_TOL * max(1.0, abs(pk)):
            raise ValueError(f"poles: {pk} has no conjugate partner; give both p and conj(p)")
        if abs(lr[j] - np.conj(rk)) > 1e-8 * max(1.0, abs(rk)):
            raise ValueError(
                f"residues: the residues of the conjugate poles {pk} and {lo[j]} must be "
                f"conjugate, got {rk} and {lr[j]}"
            )
        used[j] = True
        pairs_p.append(pk)
        pairs_r.append(0.5 * (rk + np.conj(lr[j])))
    return real_p, real_r.real, np.array(pairs_p, dtype=complex), np.array(pairs_r, dtype=complex)


def modal_realisation(p: np.ndarray, r: np.ndarray, d: float):
    real_p, real_r, cp, cr = split_pairs(p, r)
    n = real_p.size + 2 * cp.size
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    C = np.zeros((1, n))
    order = np.argsort(-np.abs(np.concatenate([real_p, np.abs(cp)]))) if n else []
    # blocks sorted by decreasing |pole| so that the state order is reproducible
    blocks = [("r", k) for k in range(real_p.size)] + [("c", k) for k in range(cp.size)]
    blocks = [blocks[i] for i in order]
    i = 0
    for kind, k in blocks:
        if kind == "r":
            g = np.sqrt(abs(real_r[k]))
            A[i, i] = real_p[k]
            B[i, 0] = g
            C[0, i] = np.sign(real_r[k]) * g if g > 0 else 0.0
            i += 1
        else:
            a, b = cp[k].real, cp[k].imag
            c, e = cr[k].real, cr[k].imag
            g = np.sqrt(2.0 * abs(cr[k]))
            A[i:i + 2, i:i + 2] = [[a, -b], [b, a]]
            if g > 0:
                B[i, 0] = g
                C[0, i:i + 2] = [2 * c / g, -2 * e / g]
            else:
                B[i, 0] = 1.0
            i += 2
    return A, B, C, np.array([[d]])


def pole_residue_response(poles, residues, direct, s) -> np.ndarray:
    """Evaluate ``d + sum_k r_k / (s - p_k)`` at the complex points ``s`` (reference formula)."""
    p, r, d = _as_arrays(poles, residues, direct)
    s = np.asarray(s, dtype=complex)
    out = np.full(s.shape, d, dtype=complex)
    for pk, rk in zip(p, r):
        out = out + rk / (s - pk)
    return out


def pole_residue_step(poles, residues, direct, t) -> np.ndarray:
    """Unit step response ``d + sum_k r_k (exp(p_k t) - 1) / p_k`` at the times ``t``.

    ``expm1`` keeps the small-``p t`` terms accurate; a pole at 0 contributes ``r t``.
    Vectorised over ``t`` (one ``exp`` per pole and time); conjugate pairs must come with
    conjugate residues for a real result (the real part is returned).
    """
    p = np.asarray(poles, dtype=complex).ravel()
    r = np.asarray(residues, dtype=complex).ravel()
    t = np.asarray(t, dtype=float)
    zero = np.abs(p) <= 1e-300
    p_safe = np.where(zero, 1.0, p)
    with np.errstate(over="ignore", invalid="ignore"):
        E = np.expm1(np.outer(t, p_safe)) / p_safe
        E[:, zero] = t[:, None]
        return float(direct) + np.real(E @ r)


def _balanced(A, B, C, D):
    """Square-root balanced realisation of a stable (A, B, C) at full order (slycot AB09AD)."""
    from slycot import ab09ad

    n = A.shape[0]
    with warnings.catch_warnings():
        # slycot's multi-line "order greater than minimal" warning: restated below in one line
        warnings.filterwarnings("ignore", message=r"\s*The selected order")
        nr, Ar, Br, Cr, hsv = ab09ad("C", "B", EQUIL, n, 1, 1, A, B, C, nr=n, tol=0.0)
    if nr < n:
        # AB09AD keeps at most the minimal order: states whose Hankel singular value is below
        # n * eps * HSV_1 are not observable/controllable in double precision. Dropping them
        # changes |H(jw)| by at most 2 * sum(dropped hsv) (the balanced truncation bound).
        dropped = hsv[nr:]
        warnings.warn(
            f"balanced realisation: {n - nr} of {n} states have Hankel singular values "
            f"below n*eps*HSV_1 (largest {dropped.max(initial=0.0):.2e}) and were removed; the "
            f"frequency response changes by at most {2 * dropped.sum():.1e}",
            UserWarning,
            stacklevel=3,
        )
    return Ar[:nr, :nr], Br[:nr], Cr[:, :nr], D, hsv


def _companion(A, B, C, D):
    warnings.warn(
        "form='controllable': the companion form from polynomial coefficients is badly "
        "conditioned when poles span several decades; prefer form='balanced' or 'modal'",
        ConditioningWarning,
        stacklevel=3,
    )
    sys = control.ss(A, B, C, D)
    tf = control.ss2tf(sys)
    den = np.asarray(tf.den[0][0], dtype=float)
    num = np.asarray(tf.num[0][0], dtype=float)
    n = den.size - 1
    num = np.concatenate([np.zeros(n + 1 - num.size), num]) / den[0]
    den = den / den[0]
    dd = num[0]
    rest = num[1:] - dd * den[1:]  # strictly proper part, coefficients of s^(n-1) .. s^0
    Ac = np.zeros((n, n))
    Ac[0, :] = -den[1:]
    Ac[1:, :-1] = np.eye(n - 1)
    Bc = np.zeros((n, 1))
    Bc[0, 0] = 1.0
    Cc = rest.reshape(1, n)
    return Ac, Bc, Cc, np.array([[dd]])


def ss_from_pole_residue(poles, residues, direct=0.0, form: str = "balanced") -> control.StateSpace:
    """Real state-space realisation of ``H(s) = direct + sum_k r_k / (s - p_k)``.

    Parameters
    ----------
    poles : array_like of complex
        Poles, real or in complex-conjugate pairs.
    residues : array_like of complex
        Residues, one per pole; conjugate poles must have conjugate residues.
    direct : float
        Direct feed-through ``d = H(inf)``.
    form : {"balanced", "modal", "controllable"}
        ``"modal"``: real block-diagonal (1x1 blocks for real poles, 2x2 rotation
        blocks for pairs), input and output gains balanced per block;
        ``"balanced"`` (default): square-root balanced realisation (SLICOT AB09AD
        on the modal form, full order), the best conditioned for simulation and
        reduction; ``"controllable"``: companion (controllable canonical) form
        from polynomial coefficients, with a :class:`ConditioningWarning`.

    Returns
    -------
    control.StateSpace
        A SISO continuous-time model whose frequency response equals the
        pole-residue sum up to rounding: a few eps times the sum of the terms' sizes for
        ``"modal"`` (block diagonal, each term its own block; about 1e-15 relative), and
        for ``"balanced"`` (dense ``A``) about ``eps ||A|| ~ eps max|p|`` as seen by the
        slowest poles (1e-10 relative at low frequency for poles over eight decades; the
        error analysis is in ``tests/test_realize.py``).

    Raises
    ------
    ValueError
        Unknown form, unpaired complex poles, non-conjugate residues.

    Warns
    -----
    UnstableFitWarning
        If any pole has ``Re p >= 0``. Gramians do not exist for an unstable
        system, so ``"balanced"`` then returns the modal form (with the warning).
    """
    if form not in FORMS:
        raise ValueError(f"form must be one of {FORMS}, got {form!r}")
    p, r, d = _as_arrays(poles, residues, direct)
    A, B, C, D = modal_realisation(p, r, d)
    unstable = p[p.real >= 0]
    if unstable.size:
        warnings.warn(
            f"the approximant has {unstable.size} pole(s) in the closed right half-plane "
            f"({np.round(unstable, 6).tolist()}); it is not a stable realisation",
            UnstableFitWarning,
            stacklevel=2,
        )
    if A.shape[0] == 0:
        return control.ss([], [], [], D)
    if form == "balanced" and not unstable.size:
        A, B, C, D, _ = _balanced(A, B, C, D)
    elif form == "controllable":
        A, B, C, D = _companion(A, B, C, D)
    return control.ss(A, B, C, D)
