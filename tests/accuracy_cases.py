"""Random stable fractional systems and their mpmath step responses (accuracy suite).

Shared by ``tests/test_accuracy_bounds.py`` (a fast subset) and
``benchmarks/bench_accuracy.py`` (the whole suite). The reference is independent of
fracapprox's algorithms: the transfer function is evaluated in mpmath from its float
coefficients and exponents (principal branch ``exp(a log s)``) and inverted by
``mpmath.invertlaplace`` (fixed Talbot) at two degrees; points where the two disagree by
more than ``AGREE`` of ``max(1, |y|)`` are discarded. Time scales: a system is built at
unit scale, where the reference is computed, and fracapprox is run on ``T(s/k)`` at
``t/k`` (``y_k(t/k) = y(t)`` exactly), ``k`` in ``1e-6 .. 1e6``.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import mpmath as mp
import numpy as np

import fracapprox as fa

#: The two Talbot degrees must agree to this (relative to max(1, |y|)) for a point to count.
AGREE = 1e-17
KINDS = ("damped", "two_pairs", "near_cut", "near_double", "rel_degree")


@dataclass(frozen=True)
class Case:
    kind: str
    T: fa.FracTF  # unit-scale system
    k: float  # time scale of the system fracapprox inverts, T(s/k)
    t: np.ndarray  # unit-scale times
    wmax: float  # largest |Im p| (for the Talbot degree)


def scaled(T: fa.FracTF, k: float) -> fa.FracTF:
    """``T(s / k)``."""
    return fa.FracTF(T.num.scale_variable(1.0 / k), T.den.scale_variable(1.0 / k))


def _pair(w: float, z: float) -> fa.FracTF:
    return fa.FracTF(w * w, [1.0, 2 * z * w, w * w])


def _frac1(a: Fraction, tau: float) -> fa.FracTF:
    return fa.FracTF(1.0, {a: tau, 0: 1.0})


def make_case(rng: np.random.Generator, kind: str) -> Case:
    """One random stable system of the given kind (see the module docstring)."""
    a = Fraction(int(rng.integers(1, 8)), 8)
    tau = float(rng.uniform(0.3, 3.0))
    if kind == "damped":  # lightly damped pair, damping 1e-4 .. 1e-2
        w = float(rng.uniform(0.5, 4.0))
        z = 10 ** rng.uniform(-4, -2)
        T, wmax, tmax = _pair(w, z) * _frac1(a, tau), w, 25.0 / w
    elif kind == "two_pairs":  # q = 1/8, two pairs of damping ~1e-3, 1e-3 .. 0.3 apart
        w1 = float(rng.uniform(0.5, 2.0))
        w2 = w1 * (1 + 10 ** rng.uniform(-3, -0.5))
        z1, z2 = 10 ** rng.uniform(-3.3, -2.7), 10 ** rng.uniform(-3.3, -2.7)
        T = _pair(w1, z1) * _pair(w2, z2) * _frac1(Fraction(1, 8), tau)
        wmax, tmax = w2, 16.0
    elif kind == "near_cut":  # pole at angle pi/alpha, close to the cut
        alpha = Fraction(int(rng.choice([9, 17, 33])), int(rng.choice([8, 16, 32])))
        alpha = alpha if alpha > 1 else Fraction(9, 8)
        c = float(rng.uniform(0.3, 3.0))
        T = fa.FracTF(c, {alpha: 1.0, 0: c}) * fa.FracTF(1.0, [1.0, 1.0])
        wmax, tmax = c ** float(1 / alpha), 20.0
    elif kind == "near_double":  # two pairs 1e-6 .. 1e-3 apart (relative)
        w = float(rng.uniform(0.5, 4.0))
        z = 10 ** rng.uniform(-3.5, -0.5)
        d = 10 ** rng.uniform(-6, -3)
        T = _pair(w, z) * _pair(w * (1 + d), z) * _frac1(Fraction(1, 2), tau)
        wmax, tmax = w, 15.0 / w
    else:  # relative degree 0.3 .. 3
        rho = Fraction(int(rng.integers(3, 31)), 10)
        c1 = float(rng.uniform(0.2, 2.0))
        T = fa.FracTF(1.0, {rho: 1.0, rho / 2: c1, 0: 1.0})
        wmax, tmax = 2.0, 20.0
    k = float(10 ** rng.uniform(-6, 6))
    t = np.geomspace(0.05, tmax, 5)
    return Case(kind, T, k, t, float(wmax))


def cases(n: int, seed: int = 11) -> list[Case]:
    """``n`` stable cases, kinds in turn."""
    rng = np.random.default_rng(seed)
    out: list[Case] = []
    i = 0
    while len(out) < n:
        c = make_case(rng, KINDS[i % len(KINDS)])
        i += 1
        if fa.stability(c.T).stable:
            out.append(c)
    return out


def _mp_poly(P: fa.FracPoly):
    terms = [(mp.mpf(float(c)), mp.mpf(e.numerator) / e.denominator) for c, e in P.terms()]

    def ev(s):
        ls = mp.log(s)
        return mp.fsum(c * mp.exp(a * ls) for c, a in terms)

    return ev


def reference(case: Case, dps: int = 40) -> tuple[np.ndarray, np.ndarray]:
    """Step response of ``case.T`` at ``case.t`` by Talbot at two degrees; (y, agreed mask)."""
    num, den = _mp_poly(case.T.num), _mp_poly(case.T.den)
    y = np.empty(case.t.shape)
    ok = np.zeros(case.t.shape, dtype=bool)
    with mp.workdps(dps):
        for i, tt in enumerate(case.t):
            d1 = int(1.7 * case.wmax * tt + 50)
            vals = []
            for d in (d1, d1 + 24):
                vals.append(mp.invertlaplace(lambda s: num(s) / (s * den(s)), mp.mpf(float(tt)),
                                             method="talbot", degree=d))
            y[i] = float(vals[1])
            ok[i] = abs(vals[1] - vals[0]) <= AGREE * max(1.0, abs(y[i]))
    return y, ok


def fracapprox_step(case: Case):
    """fracapprox's step of ``T(s/k)`` at ``t/k`` (values and estimates on the unit scale)."""
    r = fa.step(scaled(case.T, case.k), case.t / case.k)
    return r.outputs, r.error_estimate


def rational_step(num_desc, den_desc, t, dps: int = 40) -> np.ndarray:
    """Step response of an integer-order ``N/D`` (simple poles, ``D(0) != 0``) in mpmath.

    ``y(t) = N(0)/D(0) + sum_k N(p_k) e^(p_k t) / (p_k D'(p_k))`` with the poles from
    ``mpmath.polyroots`` at ``dps`` digits.
    """
    with mp.workdps(dps):
        nd = [mp.mpf(float(c)) for c in num_desc]
        dd = [mp.mpf(float(c)) for c in den_desc]
        roots = mp.polyroots(dd[::-1], maxsteps=400, extraprec=300, asc=True)
        ddp = [c * (len(dd) - 1 - i) for i, c in enumerate(dd[:-1])]
        # mpmath >= 1.4 deprecates descending coefficients: pass them ascending, asc=True
        na, da, dpa = nd[::-1], dd[::-1], ddp[::-1]
        y = []
        for tt in t:
            acc = mp.polyval(na, 0, asc=True) / mp.polyval(da, 0, asc=True)
            for p in roots:
                acc += (mp.polyval(na, p, asc=True) * mp.exp(p * mp.mpf(float(tt)))
                        / (p * mp.polyval(dpa, p, asc=True)))
            y.append(float(mp.re(acc)))
    return np.array(y)


def integer_case(rng):
    """A random stable integer-order step case: three lightly damped pairs (damping 1e-4..1e-1,
    natural frequencies 0.5..20 rad/s, unit DC gain) at 25 sorted random times in [0.01, 60].

    Returns ``(T, t, y_ref)`` with ``y_ref`` the exact step response by partial fractions.
    """
    w, z = rng.uniform(0.5, 20, 3), 10 ** rng.uniform(-4, -1, 3)
    T = fa.FracTF(1.0, 1.0)
    for wi, zi in zip(w, z):
        T = T * _pair(wi, zi)
    t = np.sort(rng.uniform(0.01, 60, 25))
    return T, t, rational_step(T.num.descending(), T.den.descending(), t)
