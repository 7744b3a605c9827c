"""margins(L) against python-control's stability_margins and closed forms."""

from __future__ import annotations

import importlib
import math
from fractions import Fraction

import control
import mpmath as mp
import mpref
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fracapprox import AccuracyWarning, FracTF, frac, margins, partial_cancel, pid, plants, s

# Integer-order loops; the reference is python-control's polynomial method.
INTEGER_LOOPS = {
    # k/(s (s+1)^2): one crossing of each kind
    "k_s_s1sq": control.tf([0.5], [1, 2, 1, 0]),
    # lightly damped resonance (Example 1 plant with PD, damping 0.015): several crossings
    "example1_pd": control.tf([-4.906, -0.5884, 335.17], [1, 0.55437, 139.6, 27.91, 0])
    * control.tf([0.05, 0.05], [1]),
    "example1_pd_unstable": control.tf([-4.906, -0.5884, 335.17], [1, 0.55437, 139.6, 27.91, 0])
    * control.tf([0.5, 0.1], [1]),
    # Example 2 plant (coefficients to 1e15) with C2 = 5 + 2 s, several phase crossings
    "example2_pd": control.tf(
        [-14340.4953, 0.4446e7, 0.5697e9, -0.1908e11, -0.9354e12, 0.6919e13, 0.2839e15],
        [1.0, 486.7, 69317.7, 0.1616e8, 0.1062e10, 0.6167e11, 0.2624e13, 0.3595e14,
         0.142e15, 0.0]) * control.tf([2, 5], [1]),
    # resonant loop with 3 gain crossings
    "resonant": control.tf([100], [1, 0.2, 100]) * control.tf([1], [1, 1]) * 2,
    "third_order": control.tf([10], [1, 3, 3, 1]),
}


@pytest.mark.parametrize("name", sorted(INTEGER_LOOPS))
def test_against_python_control(name):
    L = INTEGER_LOOPS[name]
    gm, pm, _, wpc, wgc, _ = control.stability_margins(L, method="poly")
    m = margins(frac(L))
    gm_db = 20 * np.log10(gm) if np.isfinite(gm) else math.inf
    assert m.gm_db == pytest.approx(gm_db, rel=1e-7, abs=1e-7)
    assert m.pm_deg == pytest.approx(pm, rel=1e-7, abs=1e-7)
    if np.isfinite(wpc):
        assert m.w_pc == pytest.approx(wpc, rel=1e-8)
    if np.isfinite(wgc):
        assert m.w_gc == pytest.approx(wgc, rel=1e-8)
    # every crossing: compare with returnall
    GM, PM, _, W180, WC, _ = control.stability_margins(L, returnall=True, method="poly")
    mine_p = sorted(c.omega for c in m.crossings if c.kind == "phase")
    mine_g = sorted(c.omega for c in m.crossings if c.kind == "gain")
    np.testing.assert_allclose(mine_p, np.sort(W180[W180 > 0]), rtol=1e-8)
    np.testing.assert_allclose(mine_g, np.sort(WC), rtol=1e-8)
    for c in m.crossings:
        assert c.residual < 1e-10


def test_accepts_control_tf_and_ss_directly():
    # python-control objects passed as they are; reference: python-control's own margins
    L = INTEGER_LOOPS["third_order"]
    gm, pm, _, wpc, wgc, _ = control.stability_margins(L, method="poly")
    for sys in (L, control.tf2ss(L)):
        m = margins(sys)
        assert m.pm_deg == pytest.approx(pm, rel=1e-9)
        assert m.gm_db == pytest.approx(20 * math.log10(gm), rel=1e-9)
        assert (m.w_pc, m.w_gc) == pytest.approx((wpc, wgc), rel=1e-9)


@pytest.mark.parametrize("k", [0.3, 1.0, 7.5])
@pytest.mark.parametrize("alpha", [Fraction(1, 2), Fraction(3, 4), Fraction(3, 2), Fraction(7, 5)])
def test_fractional_integrator_closed_form(k, alpha):
    # L = k / s^alpha: |L(jw)| = k w^-alpha -> w_gc = k^(1/alpha); arg = -90 alpha deg,
    # pm = 180 - 90 alpha exactly; phase never reaches -180 for alpha < 2 -> gm = inf.
    m = margins(k / s**alpha)
    assert m.w_gc == pytest.approx(k ** (1 / float(alpha)), rel=1e-12)
    assert m.pm_deg == pytest.approx(180 - 90 * float(alpha), abs=1e-9)
    assert m.gm_db == math.inf and math.isnan(m.w_pc)


@pytest.mark.parametrize("k", [0.5, 1.0, 1.9])
def test_k_over_s_s_plus_1_squared_closed_form(k):
    # L = k/(s (s+1)^2): arg = -90 - 2 atan w = -180 at w = 1, |L(j1)| = k/2 -> gm = 2/k.
    m = margins(k / (s * (s + 1) ** 2))
    assert m.w_pc == pytest.approx(1.0, rel=1e-12)
    assert m.gm_db == pytest.approx(20 * math.log10(2 / k), rel=1e-10, abs=1e-12)
    # gain crossover: k = w (1 + w^2)
    wgc = m.w_gc
    assert k == pytest.approx(wgc * (1 + wgc**2), rel=1e-12)
    assert m.pm_deg == pytest.approx(90 - 2 * math.degrees(math.atan(wgc)), abs=1e-9)


def test_fractional_loop_with_phase_crossover_closed_form():
    # L = k / (s^(1/2) (s + 1)^2): phase -45 - 2 atan w = -180 at w = tan(67.5 deg)
    k = 0.8
    m = margins(k / (s ** Fraction(1, 2) * (s + 1) ** 2))
    w180 = math.tan(math.radians(67.5))
    assert m.w_pc == pytest.approx(w180, rel=1e-11)
    mag = k / (math.sqrt(w180) * (1 + w180**2))
    assert m.gm_db == pytest.approx(-20 * math.log10(mag), rel=1e-10)


def test_zero_loop_and_constant_loops():
    for L in (FracTF(0.0), FracTF(2.0), FracTF(-2.0)):
        m = margins(L)
        assert m.gm_db == math.inf and m.pm_deg == math.inf and m.crossings == ()


def test_undamped_pole_pair_like_python_control():
    # 2/(s (s^2 + 1)): the phase jumps through -180 at the pole w = 1 (|L| infinite there):
    # python-control reports no phase crossover (gm = inf); the gain crossover solves
    # 2 = w |1 - w^2|, pm = -90 deg exactly
    m = margins(2 / (s * (s**2 + 1)))
    gm, pm, _, _, wgc, _ = control.stability_margins(control.tf([2], [1, 0, 1, 0]))
    assert m.gm_db == math.inf and gm == math.inf
    assert m.pm_deg == pytest.approx(-90.0, abs=1e-9)
    assert m.w_gc == pytest.approx(wgc, rel=1e-12)
    assert m.w_gc * (m.w_gc**2 - 1) == pytest.approx(2.0, rel=1e-12)


def test_no_crossing_gives_inf():
    m = margins(FracTF(0.5, [1, 1]))  # |L| < 1 everywhere, phase > -90
    assert m.gm_db == math.inf and m.pm_deg == math.inf
    assert math.isnan(m.w_pc) and math.isnan(m.w_gc)
    assert m.crossings == ()
    gm_db, pm_deg, w_pc, w_gc = m  # unpacks
    assert gm_db == math.inf


def test_paper_loop_margins_match_high_precision_response():
    # Example 1, v = 20, C2 = 0.1 + 0.5 s: at the reported crossings the loop
    # C2 * C1 * G, evaluated independently with mpmath (z from mpmath.polyroots),
    # satisfies |L| = 1 and arg L = -180 deg.
    mp.mp.dps = mpref.DPS
    _, P = partial_cancel(plants.example1(), 20)
    m = margins(pid(0.1, kd=0.5) * P)
    bn, an = mpref.mpf_list(mpref.EX1_NUM), mpref.mpf_list(mpref.EX1_DEN)
    z = mpref.positive_real_zeros(bn)[0]

    def L(w):
        x = mp.mpc(0, w)
        q = mpref.q_factor(x, z, 20)
        return (mp.mpf("0.1") + mp.mpf("0.5") * x) / q * mpref.polyval(bn, x) / mpref.polyval(an, x)

    assert float(abs(L(m.w_gc))) == pytest.approx(1.0, rel=1e-10)
    assert float(mp.re(L(m.w_pc))) < 0
    assert abs(float(mp.im(L(m.w_pc)) / abs(L(m.w_pc)))) < 1e-10
    assert m.gm_db == pytest.approx(-20 * float(mp.log10(abs(L(m.w_pc)))), abs=1e-9)
    assert m.pm_deg == pytest.approx(float(mp.degrees(mp.arg(L(m.w_gc)))) + 180, abs=1e-8)


def test_partial_cancellation_margin_reports_every_crossing():
    _, P = partial_cancel(plants.example2(), (3, 2, 4))
    m = margins(pid(5, kd=2) * P)
    kinds = {c.kind for c in m.crossings}
    assert kinds == {"gain", "phase"}
    assert m.gm_db == min((c.margin for c in m.crossings if c.kind == "phase"), key=abs)
    # each crossing's margin from an independent naive evaluation of C2 C1 G at its frequency
    zs = [float(z) for z in mpref.positive_real_zeros(mpref.mpf_list(mpref.EX2_NUM))]
    num = np.array([float(c) for c in mpref.EX2_NUM])
    den = np.array([float(c) for c in mpref.EX2_DEN])
    direct = _direct_loop(5.0, 2.0, num, den, zs, [3, 2, 4])
    for c in m.crossings:
        h = complex(direct(np.array([c.omega]))[0])
        if c.kind == "gain":
            assert abs(h) == pytest.approx(1.0, rel=1e-9)
            assert c.margin == pytest.approx(np.degrees(np.angle(h)) % 360 - 180, abs=1e-7)
        else:
            assert h.real < 0 and abs(h.imag / h.real) < 1e-9
            assert c.margin == pytest.approx(-20 * math.log10(abs(h)), abs=1e-7)


@pytest.mark.parametrize("bad", [(0, 10), (10, 1), (1, math.inf), (math.nan, 1)])
def test_bad_omega_range(bad):
    with pytest.raises(ValueError, match="omega_range"):
        margins(1 / s, omega_range=bad)


def test_bad_omega_range_type():
    with pytest.raises(TypeError, match="omega_range"):
        margins(1 / s, omega_range=5)


def test_bad_points_per_decade():
    with pytest.raises(ValueError, match="points_per_decade"):
        margins(1 / s, points_per_decade=1)


def test_bad_system():
    with pytest.raises(TypeError, match="sys"):
        margins("not a system")


@settings(max_examples=40, deadline=None)
@given(st.floats(min_value=1e-3, max_value=1e3), st.integers(1, 19), st.integers(2, 12),
       st.floats(min_value=0.05, max_value=20.0))
def test_property_fractional_lead_lag_closed_form(k, n, d, a):
    # L = k / (s^alpha (s/a + 1)) with alpha = n/d < 1: the phase -90 alpha - atan(w/a)
    # never reaches -180 (gm = inf); at the gain crossover k = w^alpha sqrt(1 + (w/a)^2)
    # and pm = 180 - 90 alpha - atan(w/a) (closed forms, evaluated at the reported w_gc)
    alpha = Fraction(n % d or 1, d)
    m = margins(k / (s**alpha * (s / a + 1)))
    assert m.gm_db == math.inf
    w = m.w_gc
    assert w ** float(alpha) * math.sqrt(1 + (w / a) ** 2) == pytest.approx(k, rel=1e-10)
    expected = 180 - 90 * float(alpha) - math.degrees(math.atan(w / a))
    assert m.pm_deg == pytest.approx(expected, abs=1e-8)
    assert [c.kind for c in m.crossings] == ["gain"]


def _direct_loop(kp, kd, G_num, G_den, zs, vs):
    """Naive term-by-term evaluation of C2 C1 G on j omega (independent of FracPoly)."""

    def L(w):
        x = 1j * w
        q = np.ones_like(x)
        for z, v in zip(zs, vs):
            q = q * sum(np.exp((k / v) * np.log(x / z)) for k in range(v))
        return (kp + kd * x) / q * np.polyval(G_num, x) / np.polyval(G_den, x)

    return L


@pytest.mark.parametrize(
    "example, v, gains",
    [(1, 20, (0.1, 0.5)), (1, 1, (0.1, 0.5)), (1, 2, (0.05, 0.05)), (2, (3, 2, 4), (5.0, 2.0)),
     (2, 1, (5.0, 2.0)), (2, 5, (5.0, 2.0))],
)
def test_no_crossing_missed_on_brute_force_grid(example, v, gains):
    # every sign change of |L|-1 and of Im L (with Re L < 0) on a 45000-per-decade grid of
    # a naive evaluation is one reported crossing, at the same frequency
    G = plants.example1() if example == 1 else plants.example2()
    num = np.array([float(c) for c in (mpref.EX1_NUM if example == 1 else mpref.EX2_NUM)])
    den = np.array([float(c) for c in (mpref.EX1_DEN if example == 1 else mpref.EX2_DEN)])
    zs = [float(z) for z in mpref.positive_real_zeros(mpref.mpf_list(
        mpref.EX1_NUM if example == 1 else mpref.EX2_NUM))]
    vs = [v] * len(zs) if isinstance(v, int) else list(v)
    _, P = partial_cancel(G, v)
    m = margins(pid(gains[0], kd=gains[1]) * P)
    w = np.logspace(-4, 5, 9 * 45000)
    h = _direct_loop(gains[0], gains[1], num, den, zs, vs)(w)
    g = np.log(np.abs(h))
    gain_w = w[:-1][g[:-1] * g[1:] < 0]
    sn = h.imag
    phase_w = w[:-1][(sn[:-1] * sn[1:] < 0) & (h.real[:-1] < 0)]
    mine_g = [c.omega for c in m.crossings if c.kind == "gain"]
    mine_p = [c.omega for c in m.crossings if c.kind == "phase"]
    assert len(mine_g) == len(gain_w) and len(mine_p) == len(phase_w)
    # grid spacing is 5e-5 relative
    np.testing.assert_allclose(mine_g, gain_w, rtol=1e-4)
    np.testing.assert_allclose(mine_p, phase_w, rtol=1e-4)


def test_unresolved_grid_is_reported(monkeypatch):
    # with a single refinement pass the lightly damped resonance of Example 1 is not
    # resolved: margins says so (AccuracyWarning, resolved=False) instead of staying silent
    mod = importlib.import_module("fracapprox.exact._loop_margins")
    L = pid(0.1, kd=0.5) * plants.example1()
    assert margins(L).resolved
    monkeypatch.setattr(mod, "MAX_PASSES", 1)
    with pytest.warns(AccuracyWarning, match="not fully resolved"):
        m = margins(L)
    assert not m.resolved and m.grid_points > 0


@pytest.mark.parametrize(
    "num,den",
    [([-0.5], [1, 1]),                                  # L(0) = -0.5: gm = +6.02 dB at w = 0
     ([15.7897, -38.9194], [1.0, 27.6139, 4985.8314, 122703.1639]),
     ([674.8037, -870.5281, -1478.4367], [1.0, 2.3979, 0.0246, 0.0452]),  # w = 0 wins
     ([-1.1002, -7.9851, -7.9998], [1.0, 0.076, 0.0379, 0.0014])],
)
def test_negative_dc_gain_is_a_phase_crossover_at_zero(num, den):
    # regression: python-control reports a phase crossover at w = 0 when L(0) < 0 (the
    # Nyquist curve crosses the negative real axis there); margins() reported gm = inf or
    # the larger margin of another crossing
    L = control.tf(num, den)
    gm, pm, _, wpc, wgc, _ = control.stability_margins(L, method="poly")
    m = margins(L)
    assert m.gm_db == pytest.approx(20 * math.log10(gm), rel=1e-9, abs=1e-9)
    assert m.w_pc == pytest.approx(wpc, abs=1e-12)
    assert m.pm_deg == pytest.approx(pm, rel=1e-9, abs=1e-9)
    assert m.crossings[0].kind == "phase" and m.crossings[0].omega == 0.0


def test_negative_dc_gain_fractional_closed_form():
    # L = -0.5 / (s^(1/2) + 1): L(0) = -0.5, |L(jw)| < 1 everywhere, Im L(jw) != 0 for w > 0
    m = margins(-0.5 / (s ** Fraction(1, 2) + 1))
    assert m.w_pc == 0.0 and m.gm_db == pytest.approx(20 * math.log10(2), rel=1e-14)
    assert math.isinf(m.pm_deg) and len(m.crossings) == 1


def test_negative_dc_gain_not_added_outside_an_explicit_range():
    m = margins(control.tf([-0.5], [1, 1]), omega_range=(1e-3, 1e3))
    assert math.isinf(m.gm_db) and m.crossings == ()


def _random_integer_loops(n: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        nz = int(rng.integers(0, 3))
        npo = int(rng.integers(nz + 1, 5))
        poles: list[complex] = []
        while len(poles) < npo:
            if rng.random() < 0.4 and npo - len(poles) >= 2:
                wn, zeta = 10 ** rng.uniform(-1, 2), 10 ** rng.uniform(-2.5, 0)
                wd = wn * math.sqrt(1 - zeta**2)
                poles += [complex(-zeta * wn, wd), complex(-zeta * wn, -wd)]
            else:
                poles.append(-(10 ** rng.uniform(-1.5, 2)) * (1 if rng.random() < 0.9 else -1))
        k = 10 ** rng.uniform(-1, 3) * rng.choice([1, 1, 1, -1])
        yield control.tf(k * np.real(np.poly(rng.normal(size=nz) * 3)), np.real(np.poly(poles)))


@pytest.mark.parametrize("L", list(_random_integer_loops(40, seed=1)))
def test_random_integer_loops_match_python_control(L):
    # stable and unstable, minimum- and non-minimum-phase, lightly damped, negative gains
    gm, pm, _, _, _, _ = control.stability_margins(L, method="poly")
    m = margins(L)
    gm_db = 20 * math.log10(gm) if np.isfinite(gm) and gm > 0 else math.inf
    assert m.gm_db == pytest.approx(gm_db, rel=1e-6, abs=1e-6)
    assert m.pm_deg == pytest.approx(pm, rel=1e-6, abs=1e-6)


def test_points_per_decade_accepts_numpy_integers():
    # np.int64 (e.g. from an array of settings) was rejected as 'not an integer'
    L = INTEGER_LOOPS["third_order"]
    gm, pm, _, _, _, _ = control.stability_margins(L, method="poly")
    assert margins(L, points_per_decade=np.int64(20)).pm_deg == pytest.approx(pm, rel=1e-9)


def test_tiny_derivative_gain_does_not_hide_the_phase_crossover():
    # found by hypothesis: kd = 1e-300 puts a corner at 4e299 rad/s; the scan window was
    # centred on the mean of the corners' logarithms and missed the phase crossover at
    # 2.7 rad/s, which the loop without the negligible kd s term has
    G = FracTF([0.5], {Fraction(5, 2): 0.179, 2: 0.1657, Fraction(3, 2): 0.04397,
                          1: 0.04071, Fraction(1, 2): 1.08, 0: 1.0})
    with_kd = margins(G * FracTF({0: 0.4341, 1: 1e-300}, 1.0))
    without = margins(G * 0.4341)
    assert np.isfinite(without.w_pc)
    assert with_kd.w_pc == pytest.approx(without.w_pc, rel=1e-9)
    assert with_kd.gm_db == pytest.approx(without.gm_db, rel=1e-9)
