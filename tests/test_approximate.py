"""Tests of fracapprox.approximate: convex fits, relocation, constraints, term-wise baseline.

References: the exact ``(jw)^alpha = w^alpha exp(j alpha pi/2)``; the paper's
canceller ``C1 = 1/sum_k (s/z)^((k-1)/v)`` (eq. 4) evaluated here from its
definition with numpy (independent of FracTF), cross-checked against mpmath;
targets built exactly in the span of the fixed poles (the fit must recover
them); python-control's zeros and frequency responses of the realisations.
The accuracy thresholds are those of ``shared/notes/rational-fitting.md``.
"""

from __future__ import annotations

import warnings
from fractions import Fraction

import control
import mpmath as mp
import numpy as np
import pytest

from fracapprox import Approximation, approximate, canceller, plants, s
from fracapprox.exact._cancellation import partial_cancel
from fracapprox.exceptions import UnstableFitWarning

pytestmark = pytest.mark.numeric  # numerically sensitive: rerun under a second BLAS kernel

W_ERR = np.geomspace(1e-3, 1e3, 1201)
Z1, V1 = 8.2057, 20


def ex2_zeros():
    """Real RHP zeros of the paper's Example 2 numerator (eq. 12), mpmath at 40 digits."""
    import mpref

    mp.mp.dps = mpref.DPS
    zs = mpref.positive_real_zeros(mpref.mpf_list(mpref.EX2_NUM))
    np.testing.assert_allclose([float(z) for z in zs], [400.0282, 45.0015, 19.9982],
                               atol=1e-4)  # as printed in the paper
    return [float(z) for z in zs]


def canceller_ref(jw, zs, v):
    """1 / prod_i sum_{k=1..v} (s/z_i)^((k-1)/v), principal branch, plain numpy."""
    out = np.ones_like(jw)
    for z in zs:
        out = out / sum(np.exp((k / v) * np.log(jw / z)) for k in range(v))
    return out


def pr_response(A, s_):
    """Pole/residue sum from the public attributes (not A's own evaluation)."""
    return A.direct + np.sum(A.residues[:, None] / (s_[None, :] - A.poles[:, None]), axis=0)


def rel_errors(approx_vals, exact_vals):
    q = approx_vals / exact_vals
    return (np.max(np.abs(20 * np.log10(np.abs(q)))), np.max(np.abs(np.degrees(np.angle(q)))),
            np.max(np.abs(q - 1)))


def test_canceller_reference_against_mpmath():
    mp.mp.dps = 30
    for w in (1e-2, 1.0, 8.2057, 1e3):
        ref = 1 / mp.fsum((mp.mpc(0, w) / mp.mpf(Z1)) ** (mp.mpf(k) / V1) for k in range(V1))
        np.testing.assert_allclose(canceller_ref(np.array([1j * w]), [Z1], V1)[0],
                                   complex(ref), rtol=1e-13)


@pytest.mark.parametrize(("alpha", "max_deg", "max_db"), [(0.5, 0.30, 0.045), (0.05, 0.046, 0.007)])
def test_optimal_reaches_near_best(alpha, max_deg, max_db):
    # notes: 11 optimised poles on [1e-3, 1e3] reach 0.25 deg / 0.038 dB (alpha = 0.5)
    # and 0.038 deg / 0.0058 dB (alpha = 0.05); the issue asks <= 0.30 and <= 0.046 deg
    A = approximate(s ** Fraction(alpha), method="optimal", order=11, band=(1e-3, 1e3))
    assert A.order == 11 and A.is_stable
    e_db, e_deg, e_rel = rel_errors(pr_response(A, 1j * W_ERR), W_ERR**alpha *
                                    np.exp(1j * np.pi / 2 * alpha))
    assert e_deg <= max_deg and e_db <= max_db
    np.testing.assert_allclose([A.error.max_db, A.error.max_deg, A.error.max_rel],
                               [e_db, e_deg, e_rel], rtol=1e-8)


def test_negative_exponent_and_method_ordering():
    a = -0.5
    H = s ** Fraction(a)
    exact = W_ERR**a * np.exp(1j * np.pi / 2 * a)
    res = {}
    for m in ("lsq", "minimax", "optimal"):
        A = approximate(H, method=m, order=9, band=(1e-3, 1e3), omega=W_ERR)
        assert A.is_stable and A.order == 9
        res[m] = rel_errors(pr_response(A, 1j * W_ERR), exact)[2]
    # on its own grid minimax is the best fixed-pole fit; relocation beats fixed poles 2x+
    assert res["minimax"] <= res["lsq"] * (1 + 1e-6)
    assert res["optimal"] <= 0.5 * res["minimax"]


@pytest.mark.parametrize("kind", ["lsq", "minimax"])
def test_fixed_pole_fit_recovers_exact_target(kind):
    band, n = (1e-2, 1e2), 6
    poles = -np.geomspace(band[0] / 3, band[1] * 3, n)  # documented default (widen = 3)
    rng = np.random.default_rng(1)
    r = rng.uniform(0.5, 2.0, n) * np.abs(poles)
    d = 0.7

    def H(s_):
        return d + np.sum(r[:, None] / (s_[None, :] - poles[:, None]), axis=0)

    A = approximate(H, method=kind, order=n, band=band)
    assert A.is_stable
    np.testing.assert_allclose(np.sort(A.poles.real), np.sort(poles), rtol=1e-12)
    order = np.argsort(A.poles.real)
    np.testing.assert_allclose(A.residues.real[order], r[np.argsort(poles)], rtol=1e-5)
    assert A.error.max_rel < 1e-6


def test_example1_canceller_optimal_beats_termwise_oustaloup():
    C1 = canceller(Z1, V1)
    band = (1e-2, 1e3)
    w = np.geomspace(*band, 1201)
    exact = canceller_ref(1j * w, [Z1], V1)
    A = approximate(C1, method="optimal", order=10, band=band)
    assert A.is_stable
    e_opt = rel_errors(pr_response(A, 1j * w), exact)
    # notes: a direct fit with 11 poles gave 0.068 dB / 0.45 deg on a wide band
    assert e_opt[0] < 0.05 and e_opt[1] < 0.3
    # term-wise Oustaloup on the band, and designed a decade wider each side (its best
    # magnitude in the README table is at N = 7, its best phase at N = 4)
    for N, design in ((2, band), (4, band), (8, band), (4, (1e-3, 1e4)), (7, (1e-3, 1e4))):
        T = approximate(C1, method="oustaloup", order=N, band=band, design_band=design)
        assert T.order >= 19 * (2 * N + 1) and T.is_stable
        e_t = rel_errors(T(1j * w), exact)
        assert e_opt[0] < e_t[0] and e_opt[1] < e_t[1]


@pytest.mark.slow
def test_example2_canceller():
    C1, _ = partial_cancel(plants.example2(), 5)
    band = (1e-1, 1e4)
    w = np.geomspace(*band, 1201)
    exact = canceller_ref(1j * w, ex2_zeros(), 5)
    A = approximate(C1, method="optimal", order=10, band=band)  # the order 10
    assert A.is_stable and A.order == 10
    e = rel_errors(pr_response(A, 1j * w), exact)
    assert e[0] < 0.05 and e[1] < 0.3
    np.testing.assert_allclose(A.error.max_deg, e[1], rtol=1e-6)
    # beats term-wise (refined) Oustaloup on the band and designed a decade wider
    for method, N, design in (("oustaloup", 5, band), ("refined-oustaloup", 5, band),
                              ("oustaloup", 3, (1e-2, 1e5)), ("oustaloup", 4, (1e-2, 1e5)),
                              ("oustaloup", 8, (1e-2, 1e5))):
        T = approximate(C1, method=method, order=N, band=band, design_band=design)
        assert T.is_stable
        e_t = rel_errors(T(1j * w), exact)
        assert e[0] < e_t[0] and e[1] < e_t[1], (method, N, design)
    # term-wise model designed a decade wider: its zero/pole/gain form (hundreds of
    # factors, accumulated in logs) reproduces its term-by-term response, and it is stable
    W = approximate(C1, method="oustaloup", order=4, band=band, design_band=(1e-2, 1e5))
    z, p, k = W.zpk()
    jw = 1j * w[::10]
    zpk_val = k * np.exp(np.sum(np.log(jw[:, None] - z), axis=1)
                         - np.sum(np.log(jw[:, None] - p), axis=1))
    np.testing.assert_allclose(zpk_val, W(jw), rtol=1e-9)
    assert W.order == 4 * 9 + 2 and W.is_stable  # 4 fractional parts, s^2 s^0.4 on top


def test_example2_dissimilar_degrees_default_band():
    # one canceller factor per zero, v = (3, 2, 4) (descending zeros 400, 45, 20)
    C1, _ = partial_cancel(plants.example2(), (3, 2, 4))
    A = approximate(C1, method="optimal", order=12)
    zs = ex2_zeros()
    lo, hi = A.band
    assert lo <= min(zs) / 50 and hi >= max(zs) * 50  # covers all three zeros amply
    w = np.geomspace(lo, hi, 1201)
    jw = 1j * w
    exact = np.ones_like(jw)
    for z, v in zip(zs, (3, 2, 4)):
        exact = exact * canceller_ref(jw, [z], v)
    e = rel_errors(pr_response(A, jw), exact)
    assert A.is_stable and A.order == 12 and e[0] < 0.05 and e[1] < 0.3
    np.testing.assert_allclose([A.error.max_db, A.error.max_deg], e[:2], rtol=1e-6)


def test_dc_gain_constraint():
    H = 1 / (1 + s ** Fraction(1, 2))  # H(0) = 1
    A = approximate(H, method="optimal", order=8, band=(1e-4, 1e2), dc_gain=True)
    assert A.is_stable
    np.testing.assert_allclose(pr_response(A, np.array([0j]))[0].real, 1.0, atol=1e-7)
    A2 = approximate(H, method="minimax", order=8, band=(1e-4, 1e2), dc_gain=0.5)
    assert A2.is_stable
    np.testing.assert_allclose(pr_response(A2, np.array([0j]))[0].real, 0.5, atol=1e-7)
    with pytest.raises(ValueError, match="H\\(0\\)"):
        approximate(s ** Fraction(-1, 2), order=5, band=(1e-2, 1e2), dc_gain=True)


@pytest.mark.parametrize(
    "H", [canceller(Z1, V1), s ** Fraction(1, 2), s ** Fraction(-3, 10)],
    ids=["C1", "s^0.5", "s^-0.3"],
)
@pytest.mark.parametrize("method", ["minimax", "optimal"])
def test_minimum_phase_option(H, method):
    A = approximate(H, method=method, order=9, band=(1e-2, 1e3), minimum_phase=True)
    assert A.is_stable and A.is_minimum_phase
    # independent check: zeros of the realisation computed by python-control
    zeros = control.zeros(A.ss(form="modal"))
    assert np.all(zeros.real < 0)
    inv = control.ss(A.ss(form="modal"))
    assert np.all(np.real(control.poles(1 / control.ss2tf(inv))) < 0)


def test_minimum_phase_fit_is_optimal_when_free_fit_is_feasible():
    # regression: with column scaling only, Clarabel returned "optimal" at 0.44 relative
    # error (26 deg) while the free minimax fit (0.028) satisfies every sign constraint
    H, band = s ** Fraction(1, 2), (1e-4, 1e4)
    w = np.geomspace(*band, 1201)  # the default fit grid of this band
    exact = w**0.5 * np.exp(1j * np.pi / 4)
    B = approximate(H, method="minimax", order=11, band=band)
    A = approximate(H, method="minimax", order=11, band=band, minimum_phase=True)
    assert A.is_stable and A.is_minimum_phase and B.is_stable
    # B is feasible for A's constraints (negative residues, d >= 0, B(0) > 1e-4 |H(j wb)|)
    assert np.all(B.residues.real < 0) and B.direct >= 0
    assert pr_response(B, np.array([0j]))[0].real > 1e-4 * band[0] ** 0.5
    e_a = rel_errors(pr_response(A, 1j * w), exact)[2]
    e_b = rel_errors(pr_response(B, 1j * w), exact)[2]
    assert e_b < 0.05 and e_a <= e_b * (1 + 1e-3)


def test_hf_bound_and_weight():
    H = s ** Fraction(1, 2)
    A = approximate(H, method="minimax", order=7, band=(1e-2, 1e2), hf_bound=5.0)
    assert A.is_stable and abs(A.direct) <= 5.0 * (1 + 1e-6)
    w0 = 1.0

    def weight(w):
        return 1 + 50 * np.exp(-np.log10(w / w0) ** 2 / 0.01)

    B = approximate(H, method="minimax", order=7, band=(1e-2, 1e2))
    Bw = approximate(H, method="minimax", order=7, band=(1e-2, 1e2), weight=weight)
    near = np.geomspace(0.95, 1.05, 21)
    ex = near**0.5 * np.exp(1j * np.pi / 4)
    assert B.is_stable and Bw.is_stable
    assert rel_errors(Bw(1j * near), ex)[2] < rel_errors(B(1j * near), ex)[2]


def test_callable_target_and_recompile_cache():
    def H(s_):
        return 1 / np.sqrt(s_ + 1.0)  # irrational, principal branch

    A = approximate(H, method="optimal", order=8, band=(1e-2, 1e3))
    w = np.geomspace(1e-2, 1e3, 1201)
    e = rel_errors(pr_response(A, 1j * w), 1 / np.sqrt(1j * w + 1))
    assert A.is_stable and e[1] < 0.2
    # a second target of the same shape reuses the compiled cvxpy problem
    B = approximate(lambda s_: 2 / np.sqrt(s_ + 2.0), method="optimal", order=8,
                    band=(1e-2, 1e3))
    assert "compiled" not in B.info and B.is_stable


def test_realisations_match():
    A = approximate(canceller(Z1, V1), method="optimal", order=10, band=(1e-2, 1e3))
    assert A.is_stable
    w = np.geomspace(1e-3, 1e4, 80)
    ref = pr_response(A, 1j * w)
    for form in ("balanced", "modal"):
        sys = A.ss(form=form)
        np.testing.assert_allclose(np.asarray(sys(1j * w)).ravel(), ref, rtol=1e-8)
    np.testing.assert_allclose(np.asarray(A.tf()(1j * w)).ravel(), ref, rtol=1e-6)
    z, p, k = A.zpk()
    np.testing.assert_allclose(k * np.prod(1j * w[:, None] - z, axis=1) /
                               np.prod(1j * w[:, None] - p, axis=1), ref, rtol=1e-8)
    fr = A.frequency_response(w)
    np.testing.assert_allclose(fr.response, ref, rtol=1e-12)


def test_error_against_independent_target():
    A = approximate(s ** Fraction(1, 2), method="minimax", order=6, band=(1e-2, 1e2))
    w = np.geomspace(1e-1, 1e1, 101)
    e = A.error_against(lambda s_: np.sqrt(s_), omega=w)  # numpy principal sqrt
    ref = rel_errors(pr_response(A, 1j * w), np.sqrt(1j * w))
    np.testing.assert_allclose([e.max_db, e.max_deg, e.max_rel], ref, rtol=1e-10)
    # regression: a target that vanishes gave a silent 45 deg "error" (inf / inf)
    with pytest.raises(ValueError, match="not finite and non-zero"):
        A.error_against(lambda s_: 0 * s_)
    with pytest.raises(ValueError, match="omega"):
        A.error_against(np.sqrt, omega=[0.0, 1.0])


def test_zeros_count_and_tf_for_a_near_real_zero():
    # regression: the zero nearest the origin (-1.6e-5, rounding left Im ~ 1e-13) was
    # taken as complex and its conjugate added: 26 zeros for 25 poles, .tf() wrong by 100%
    A = approximate(s ** Fraction(19, 20), method="optimal", order=25, band=(1e-3, 1e3))
    assert A.is_stable
    z_ctl = control.zeros(A.ss(form="modal"))  # python-control's own zeros
    assert A.zeros.size == z_ctl.size == 25
    w = np.geomspace(1e-3, 1e3, 200)
    np.testing.assert_allclose(np.asarray(A.tf()(1j * w)).ravel(), pr_response(A, 1j * w),
                               rtol=1e-6)
    z, p, k = A.zpk()
    np.testing.assert_allclose(k * np.prod(1j * w[:, None] - z, axis=1) /
                               np.prod(1j * w[:, None] - p, axis=1), pr_response(A, 1j * w),
                               rtol=1e-8)


def test_relocation_iterates_stay_stable_for_an_unstable_target():
    # VF would place a pole at +1 (the target's); every iterate is reflected into the LHP
    from fracapprox.approx._relocate import initial_poles, vf_step

    w = np.geomspace(1e-2, 1e2, 400)
    jw = 1j * w
    h = 1 / (jw - 1) + 1 / (jw + 3)
    p = initial_poles((1e-2, 1e2), 4, 3.0)
    for _ in range(4):
        p = vf_step(p, jw, h, 1 / np.abs(h))
        assert np.all(p.real < 0)
    assert np.min(np.abs(p - (-1.0))) < 1e-6 and np.min(np.abs(p - (-3.0))) < 1e-6
    A = approximate(lambda s_: 1 / (s_ - 1) + 1 / (s_ + 3), order=4, band=(1e-2, 1e2))
    assert A.is_stable and A.error.max_db > 3  # a stable model cannot match it: said so


def test_far_zero_of_a_tiny_direct_term_is_kept():
    # regression: with d ~ 2e-10 the model has a zero near -1.5e11; it was discarded as
    # "infinite", so .zpk()/.tf() had 8 zeros (wrong above ~1e10 rad/s) and
    # is_minimum_phase ignored it
    A = approximate(s ** Fraction(-1, 2), method="minimax", order=9, band=(1e-2, 1e2))
    assert A.is_stable and 0 < abs(A.direct) < 1e-6
    z_ctl = control.zeros(A.ss(form="modal"))
    assert A.zeros.size == z_ctl.size == 9
    np.testing.assert_allclose(np.max(np.abs(A.zeros)), np.max(np.abs(z_ctl)), rtol=1e-4)
    w = np.geomspace(1e-2, 1e14, 100)
    z, p, k = A.zpk()
    np.testing.assert_allclose(k * np.prod(1j * w[:, None] - z, axis=1) /
                               np.prod(1j * w[:, None] - p, axis=1), pr_response(A, 1j * w),
                               rtol=1e-8)


def test_zpk_of_near_cancelled_poles_and_zeros():
    # regression: a fit of a constant target (residues ~1e-15, d = 1) has zeros within
    # rounding of its poles; Newton polish jumped to spurious zeros (+3.6e8, or 3e-4
    # relative away): .zpk() wrong by up to 100 % in half of these random cases
    p = np.array([-14.67, -7.064, -4.673, -3.1875, -0.6214 - 2.779j, -0.6214 + 2.779j,
                  -0.1221 - 0.0628j, -0.1221 + 0.0628j, -0.01122 - 0.00532j,
                  -0.01122 + 0.00532j])
    rng = np.random.default_rng(0)
    jw = 1j * np.geomspace(1e-2, 3e2, 100)
    for _ in range(40):
        x = rng.normal(size=10) * 1e-15
        r = x.astype(complex)
        for i in (4, 6, 8):
            r[i], r[i + 1] = x[i] + 1j * x[i + 1], x[i] - 1j * x[i + 1]
        A = Approximation.from_pole_residue(p, r, 1.0, band=(1e-2, 3e2), method="user")
        z, pp, k = A.zpk()
        np.testing.assert_allclose(k * np.prod(jw[:, None] - z, axis=1) /
                                   np.prod(jw[:, None] - pp, axis=1), 1.0, rtol=1e-9)
    H = (1 + s ** Fraction(-13, 20)) / (1 + s ** Fraction(-13, 20))  # exactly 1
    B = approximate(H, method="optimal", order=10, band=(0.0175, 276.0))
    assert B.is_stable and B.error.max_rel < 1e-12
    np.testing.assert_allclose(np.asarray(B.tf()(jw)).ravel(), 1.0, rtol=1e-9)


def test_unstable_model_is_loud():
    with pytest.warns(UnstableFitWarning):
        U = Approximation.from_pole_residue([1.0, -2.0], [1.0, 1.0], 0.0, band=(1e-1, 1e1),
                                            method="user")
    assert not U.is_stable
    with pytest.warns(UnstableFitWarning):
        U.ss(form="modal")


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"order": 0}, ValueError, "order"),
        ({"order": -3}, ValueError, "order"),
        ({"order": 2.5}, ValueError, "order"),
        ({"band": (1e2, 1e-2)}, ValueError, "band"),
        ({"band": (1e-2, 1e-2)}, ValueError, "band"),
        ({"band": (0, 1e2)}, ValueError, "band"),
        ({"band": (-1e-2, 1e2)}, ValueError, "band"),
        ({"omega": np.geomspace(1e-1, 1e2, 300)}, ValueError, "does not cover"),
        ({"omega": np.geomspace(1e2, 1e4, 300)}, ValueError, "does not cover"),
        ({"omega": [1e-2, 1e2]}, ValueError, "grid points"),
        ({"omega": [1e-2, np.nan, 1e2]}, ValueError, "omega"),
        ({"method": "pade"}, ValueError, "method"),
        ({"weight": np.ones(3)}, ValueError, "weight"),
        ({"widen": 0.5}, ValueError, "widen"),
        ({"widen": "3"}, ValueError, "widen"),
        ({"hf_bound": -1.0}, ValueError, "hf_bound"),
        ({"hf_bound": float("nan")}, ValueError, "hf_bound"),
        ({"hf_bound": "5"}, ValueError, "hf_bound"),
        ({"dc_gain": "1"}, ValueError, "dc_gain"),
        ({"method": "optimal", "vf_iterations": -1}, ValueError, "vf_iterations"),
        ({"method": "optimal", "vf_iterations": 2.5}, ValueError, "vf_iterations"),
        ({"method": "optimal", "lawson_iterations": "a"}, TypeError, "lawson_iterations"),
        ({"band": (1e-300, 1e300)}, ValueError, "band"),
        # options the method would ignore are refused, not silently dropped
        ({"design_band": (1e-3, 1e3)}, ValueError, "design_band"),
        ({"method": "oustaloup", "minimum_phase": True}, ValueError, "minimum_phase"),
        ({"method": "oustaloup", "omega": W_ERR}, ValueError, "omega"),
        ({"method": "refined-oustaloup", "dc_gain": 1.0}, ValueError, "dc_gain"),
        ({"method": "oustaloup", "weight": np.ones(3)}, ValueError, "weight"),
        ({"method": "oustaloup", "hf_bound": 1.0}, ValueError, "hf_bound"),
    ],
)
def test_bad_input(kwargs, exc, match):
    args = {"method": "minimax", "order": 5, "band": (1e-2, 1e2)} | kwargs
    with pytest.raises(exc, match=match):
        approximate(s ** Fraction(1, 2), **args)


def test_bad_target():
    with pytest.raises(ValueError, match="not finite"):
        approximate(lambda s_: np.log(s_.imag - 1.0), order=4, band=(1e-1, 1e1))
    with pytest.raises(ValueError, match="not finite"):
        approximate(1 / (s**2 + 1), order=4, band=(1e-1, 1e1), omega=np.geomspace(0.1, 10, 201))
    with pytest.raises(TypeError, match="band"):
        approximate(lambda s_: s_**0.5, order=4)
    with pytest.raises(TypeError, match="FracTF"):
        approximate(lambda s_: s_**0.5, method="oustaloup", order=4, band=(1e-1, 1e1))
    with pytest.raises(TypeError, match="callable"):
        approximate(3.0, order=4, band=(1e-1, 1e1))


def test_dc_gain_numpy_bool_means_true():
    # regression: np.True_ was taken as the number 1.0 (a silent wrong DC gain)
    H = 2 / (1 + s ** Fraction(1, 2))  # H(0) = 2
    A = approximate(H, method="minimax", order=6, band=(1e-4, 1e2), dc_gain=np.True_)
    assert A.is_stable
    np.testing.assert_allclose(pr_response(A, np.array([0j]))[0].real, 2.0, atol=1e-7)
    B = approximate(H, method="minimax", order=6, band=(1e-4, 1e2), dc_gain=np.False_)
    assert abs(pr_response(B, np.array([0j]))[0].real - 2.0) > 1e-4


def test_python_control_targets():
    # a control.TransferFunction is a FracTF target: default band, term-wise methods
    G = control.tf([1.0, 3.0], [1.0, 0.5, 4.0])  # lightly damped, resonance at 2 rad/s
    w = np.geomspace(1e-2, 1e2, 400)
    ref = np.asarray(G(1j * w)).ravel()  # python-control's own evaluation
    A = approximate(G, method="optimal", order=2)
    assert A.is_stable and A.order == 2 and A.band[0] <= 2e-2 and A.band[1] >= 2e2
    np.testing.assert_allclose(pr_response(A, 1j * w), ref, rtol=1e-8)
    T = approximate(G, method="oustaloup", order=3)  # nothing fractional: exact
    np.testing.assert_allclose(T(1j * w), ref, rtol=1e-10)
    S = approximate(control.ss(G), method="optimal", order=2, band=(1e-2, 1e2))
    assert S.is_stable
    np.testing.assert_allclose(pr_response(S, 1j * w), ref, rtol=1e-6)
    with pytest.raises(ValueError, match="SISO"):
        approximate(control.tf([[[1.0], [2.0]]], [[[1.0, 1.0], [1.0, 2.0]]]), order=2,
                    band=(1e-2, 1e2))
    with pytest.raises(ValueError, match="SISO"):
        approximate(control.ss(-np.eye(2), np.eye(2), np.eye(2), 0), order=2, band=(1e-2, 1e2))


def test_termwise_matches_definition():
    # H = (1 + 2 s^0.5) / (1 + s^1.3): each s^a term replaced by s^n * Oustaloup(s^f)
    H = (1 + 2 * s ** Fraction(1, 2)) / (1 + s ** Fraction(13, 10))
    band = (1e-2, 1e2)
    T = approximate(H, method="oustaloup", order=3, band=band)
    oust = {}
    for f in (0.5, 0.3):
        k = np.arange(-3, 4)
        wz = 1e-2 * 1e4 ** ((k + 3 + 0.5 * (1 - f)) / 7)
        wp = 1e-2 * 1e4 ** ((k + 3 + 0.5 * (1 + f)) / 7)
        oust[f] = (wz, wp, 1e2**f)

    def filt(f, s_):
        wz, wp, K = oust[f]
        return K * np.prod((s_[:, None] + wz) / (s_[:, None] + wp), axis=1)

    w = np.geomspace(1e-3, 1e3, 50)
    jw = 1j * w
    ref = (1 + 2 * filt(0.5, jw)) / (1 + jw * filt(0.3, jw))
    np.testing.assert_allclose(T(jw), ref, rtol=1e-10)
    z, p, k = T.zpk()  # zero/pole/gain from the pencils agrees with the factored response
    np.testing.assert_allclose(k * np.prod(jw[:, None] - z, axis=1) /
                               np.prod(jw[:, None] - p, axis=1), ref, rtol=1e-7)
    assert T.order == 7 + 8 and T.is_stable  # den 1 + s O(s): 7 poles, one more zero
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        R = approximate(H, method="refined-oustaloup", order=3, band=band)
    # refined filters have 2N + 3 poles; s^1.3 = s * s^0.3 raises the denominator degree by 1
    assert R.order == (7 + 2) + (7 + 2 + 1)


def test_termwise_shared_filter_cancels_only_its_poles():
    # num and den both use the s^0.5 filter (7 poles for N = 3): they cancel, and the
    # result has the 7 zeros of 2 + O(s) as poles; an integer common factor is kept
    H = (1 + s ** Fraction(1, 2)) / (2 + s ** Fraction(1, 2))
    T = approximate(H, method="oustaloup", order=3, band=(1e-2, 1e2))
    assert T.order == 7 and T.is_stable
    k = np.arange(-3, 4)
    wz = 1e-2 * 1e4 ** ((k + 3 + 0.25) / 7)  # Oustaloup's formula, alpha = 0.5, N = 3
    wp = 1e-2 * 1e4 ** ((k + 3 + 0.75) / 7)
    jw = 1j * np.geomspace(1e-3, 1e3, 40)
    O = 1e2**0.5 * np.prod((jw[:, None] + wz) / (jw[:, None] + wp), axis=1)
    np.testing.assert_allclose(T(jw), (1 + O) / (2 + O), rtol=1e-10)
    z, p, g = T.zpk()
    np.testing.assert_allclose(g * np.prod(jw[:, None] - z, axis=1) /
                               np.prod(jw[:, None] - p, axis=1), (1 + O) / (2 + O), rtol=1e-8)
    G = approximate((s + 2) / ((s + 1) * (s + 2)), method="oustaloup", order=3,
                    band=(1e-2, 1e2))
    np.testing.assert_allclose(np.sort(G.poles.real), [-2.0, -1.0], rtol=1e-12)


def test_fit_does_not_depend_on_earlier_fits_of_the_same_shape():
    # Regression: re-solving the cached cvxpy problem with Clarabel's warm start after a
    # minimax fit of the same shape returned status 'optimal' with a fit 500x worse
    # (s^0.5, order 15: 8.4 deg instead of 0.016 deg). Fits must be history-independent.
    from fracapprox.approx import _convex as convex

    H = s ** Fraction(1, 2)
    convex._CACHE.clear()
    fresh = approximate(H, order=15, band=(1e-3, 1e3))
    convex._CACHE.clear()
    approximate(H, method="minimax", order=15, band=(1e-3, 1e3))
    again = approximate(H, order=15, band=(1e-3, 1e3))
    assert fresh.error.max_deg < 0.05
    assert again.error.max_deg == pytest.approx(fresh.error.max_deg, rel=1e-6)
