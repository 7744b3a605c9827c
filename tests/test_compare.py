"""Exact fractional loop versus the python-control loop with the realised approximant.

References: the exact step responses of ``fracapprox.closed_loop`` (issue 3:
pole subtraction + contour, error estimate ~1e-12), spot-checked here with
mpmath.invertlaplace at 30 digits on the paper's formula (eq. 7-10) written
out independently; and, for integer-order "cancellers", python-control's own
``feedback`` / ``step_response`` on transfer functions.

The must-show accuracies of issue 5 (Example 1: v = 20, C2 = 0.1 + 0.5 s;
Example 2: v = 5, C2 = 5 + 2 s) are asserted with the automatic band.
"""

from __future__ import annotations

import warnings

import control
import numpy as np
import pytest

import fracapprox as fa
from fracapprox.validation._comparison import approximated_loop
from fracapprox.validation._order import loop_band

pytestmark = pytest.mark.numeric  # numerically sensitive: rerun under a second BLAS kernel

T1 = np.linspace(0.0, 40.0, 4001)
T2 = np.linspace(0.0, 6.0, 6001)


@pytest.fixture(scope="module")
def ex1():
    G = fa.plants.example1()
    C1, _ = fa.partial_cancel(G, 20)
    C2 = fa.pid(0.1, kd=0.5)
    exact = fa.closed_loop(G, C2 * C1).step(T1)
    return G, C1, C2, exact, loop_band(G, C2, C1, T1)


@pytest.fixture(scope="module")
def ex2():
    G = fa.plants.example2()
    C1, _ = fa.partial_cancel(G, 5)
    C2 = fa.pid(5, kd=2)
    exact = fa.closed_loop(G, C2 * C1).step(T2)
    return G, C1, C2, exact, loop_band(G, C2, C1, T2)


def _fit(C1, n, band):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return fa.approximate(C1, order=n, band=band)


@pytest.fixture(scope="module")
def ex1_order10(ex1):
    G, C1, C2, exact, band = ex1
    a = _fit(C1, 10, band)
    return a, fa.compare(G, C2, C1, a, T1, exact=exact)


@pytest.fixture(scope="module")
def ex1_order14(ex1):
    G, C1, C2, exact, band = ex1
    a = _fit(C1, 14, band)
    return a, fa.compare(G, C2, C1, a, T1, exact=exact)


def test_ex1_order_10_within_1e3(ex1_order10):
    a, c = ex1_order10
    assert a.order <= 10
    assert c.stable == {"exact": True, "approx": True}
    assert c.max_abs_error["y"] <= 1e-3
    sel = c.t >= 0.01
    assert np.max(np.abs(c.u_approx[sel] - c.u_exact[sel])) <= 1e-2  # u after t = 0.01 s
    # the dict is what it says: max over t of |y_a - y|
    assert c.max_abs_error["y"] == pytest.approx(np.max(np.abs(c.y_approx - c.y_exact)), rel=0)


def test_ex1_order_14_within_1e4_and_u_within_1e2(ex1_order14):
    a, c = ex1_order14
    assert a.order <= 14
    assert c.max_abs_error["y"] <= 1e-4
    sel = c.t >= 0.01
    assert np.max(np.abs(c.u_approx[sel] - c.u_exact[sel])) <= 1e-2
    assert c.max_abs_error["u"] <= 1e-2


def test_ex2_order_16_within_1e3(ex2):
    G, C1, C2, exact, band = ex2
    a = _fit(C1, 16, band)
    c = fa.compare(G, C2, C1, a, T2, exact=exact)
    assert a.order <= 16
    assert c.stable["approx"]
    assert c.max_abs_error["y"] <= 1e-3


def _mp_step_ex1(times):
    """Exact y(t) of Example 1 (v = 20, C2 = 0.1 + 0.5 s) by mpmath at 30 digits (paper eq. 7-10).

    ``z`` is the positive root of the printed numerator (8.205743...; the paper rounds it
    to 8.2057, which changes the loop by ~1e-6 relative).
    """
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = 30
    v = 20
    z = max(mp.polyroots([mp.mpf("335.17"), mp.mpf("-0.5884"), mp.mpf("-4.906")], asc=True))

    def F(s):
        Q = sum((s / z) ** (mp.mpf(k) / v) for k in range(v))
        C = (mp.mpf("0.1") + mp.mpf("0.5") * s) / Q
        G = (mp.mpf("-4.906") * s**2 - mp.mpf("0.5884") * s + mp.mpf("335.17")) / (
            s * (s**3 + mp.mpf("0.55437") * s**2 + mp.mpf("139.6") * s + mp.mpf("27.91")))
        L = C * G
        return L / (1 + L) / s

    return np.array([float(mp.invertlaplace(F, mp.mpf(str(t)), method="talbot"))
                     for t in times])


@pytest.mark.slow
def test_ex1_against_mpmath_at_small_times(ex1_order14):
    # t <= 2 s: mpmath's Talbot contour still resolves the lightly damped poles there
    _, c = ex1_order14
    idx = np.searchsorted(c.t, [0.01, 0.5, 1.0, 2.0])
    ref = _mp_step_ex1(c.t[idx])
    np.testing.assert_allclose(c.y_exact[idx], ref, rtol=0, atol=1e-9)
    np.testing.assert_allclose(c.y_approx[idx], ref, rtol=0, atol=1e-4)


def test_step_info_and_poles(ex1_order10):
    a, c = ex1_order10
    # python-control's keys and units (as fa.step_info), plus the effort peak; nothing else
    keys = set(control.step_info(control.tf([1], [1, 1]))) | {"peak_u", "peak_u_time"}
    assert set(c.step_info["exact"]) == set(c.step_info["approx"]) == keys
    # undershoot of the exact loop (percent), computed directly from y (final value 1)
    assert c.step_info["exact"]["Undershoot"] == pytest.approx(-100 * c.y_exact.min(), rel=1e-12)
    # loop poles: plant (4) + approximant (10) states, all stable
    assert c.poles.size == 4 + a.order
    assert np.all(c.poles.real < 0)


def test_plot_returns_figure(ex1_order10):
    import matplotlib

    matplotlib.use("Agg")
    _, c = ex1_order10
    fig = c.plot()
    assert len(fig.axes) == 3
    import matplotlib.pyplot as plt

    plt.close(fig)


# ------------------------------------------------------------- integer-order references
def _tf_of_ss(sys):
    return control.ss2tf(sys)


@pytest.mark.parametrize("c1", [control.tf([3.0], [1.0, 3.0]), control.tf([0.1, 1.0], [2.0, 1.0])])
def test_integer_canceller_matches_python_control(c1):
    # a "canceller" that is already integer order: the approximated loop must equal the
    # python-control loop built from transfer functions (ideal PD kept as a polynomial)
    G = fa.plants.example1()
    C2 = fa.pid(0.1, kd=0.5)
    t = np.linspace(0, 20, 2001)
    Gtf = G.to_control()
    Ltf = control.tf([0.5, 0.1], [1.0]) * c1 * Gtf
    y_ref = control.step_response(control.feedback(Ltf, 1), T=t).outputs
    c = fa.compare(G, C2, fa.frac(c1), control.ss(c1), t)
    np.testing.assert_allclose(c.y_approx, y_ref, rtol=0, atol=1e-9)
    np.testing.assert_allclose(c.y_exact, y_ref, rtol=0, atol=1e-8)
    d1 = float(np.asarray(control.ss(c1).D).ravel()[0])
    # U = C2 C1 / (1 + L): impulse weight kd * C1(inf) (L(inf) = 0), regular part after it
    assert c.u_impulse == pytest.approx(0.5 * d1, rel=1e-12, abs=1e-15)
    if d1 == 0:
        u_ref = control.step_response(control.feedback(control.tf([0.5, 0.1], [1.0]) * c1,
                                                       Gtf), T=t).outputs
        np.testing.assert_allclose(c.u_approx, u_ref, rtol=0, atol=1e-9)


def test_approximated_loop_rejects_improper_loop():
    # plant of relative degree 1 with C2 = kp + kd s^2 ... via a double derivative
    G = fa.FracTF([1.0], [1.0, 1.0])
    C2 = fa.FracTF([1.0, 0.0, 1.0], [1.0])
    with pytest.raises(fa.ImproperSystemError, match="improper"):
        approximated_loop(G, C2, control.ss([], [], [], [[1.0]]))


def test_fractional_c2_rejected_with_hint(ex1):
    G, C1, _, _, _ = ex1
    with pytest.raises(fa.NotIntegerOrderError, match="FOPID"):
        approximated_loop(G, fa.fopid(1, 0.5, 0.5, 0.2, 0.5), control.ss([], [], [], [[1.0]]))


def test_non_uniform_times_rejected(ex1):
    G, C1, C2, _, _ = ex1
    with pytest.raises(ValueError, match="equally"):
        fa.compare(G, C2, fa.FracTF([3.0], [1.0, 3.0]), control.ss(control.tf([3], [1, 3])),
                   np.array([0.0, 0.1, 0.3, 0.4]))


@pytest.mark.slow
def test_choose_order_ex1(ex1):
    G, C1, C2, _, _ = ex1
    r = fa.choose_order(G, C2, C1, T1, 1e-3, orders=(8, 10, 12))
    assert r.met and r.order <= 10
    assert r.comparison.max_abs_error["y"] <= 1e-3
    # every smaller order tried missed the tolerance (it is the smallest)
    assert all(row["err_y"] > 1e-3 for row in r.table[:-1])
    assert r.table[-1]["order"] == r.order
    # the chosen approximation closes the loop in python-control
    sys = r.approximation.ss()
    assert sys.nstates == r.order


def test_choose_order_warns_when_unmet(ex1):
    G, C1, C2, _, _ = ex1
    with pytest.warns(fa.AccuracyWarning, match="no order"):
        r = fa.choose_order(G, C2, C1, T1, 1e-9, orders=[3, 4])
    assert not r.met and r.order in (3, 4)


@pytest.mark.parametrize("tol", [0, -1.0, float("nan"), True, "1e-3"])
def test_choose_order_bad_tol(ex1, tol):
    G, C1, C2, _, _ = ex1
    with pytest.raises(ValueError, match="tol"):
        fa.choose_order(G, C2, C1, T1, tol)


def test_times_not_starting_at_zero_match_full_grid():
    G = fa.plants.example1()
    C2 = fa.pid(0.1, kd=0.5)
    c1 = control.tf([0.05, 1.0], [1.0, 1.0])
    t = np.linspace(0, 10, 1001)
    full = fa.compare(G, C2, fa.frac(c1), control.ss(c1), t)
    # the exact response on the sub-grid is the full one sliced (closed_loop(...).step on a grid
    # not starting at 0 takes ~20 s; the approximated loop is what this test is about)
    ex = fa.closed_loop(G, C2 * fa.frac(c1)).step(t)
    sl = fa.ClosedLoopResponse(ex.t[300:], ex.outputs["y"][300:], ex.outputs["u"][300:], 0.0,
                               ex.error_y[300:], ex.error_u[300:], ex.method)
    part = fa.compare(G, C2, fa.frac(c1), control.ss(c1), t[300:], exact=sl)
    np.testing.assert_allclose(part.y_exact, full.y_exact[300:], rtol=0, atol=0)
    np.testing.assert_allclose(part.y_approx, full.y_approx[300:], rtol=0, atol=1e-12)
    np.testing.assert_allclose(part.u_approx, full.u_approx[300:], rtol=0, atol=1e-12)


def test_bad_u_t_min_and_mismatched_exact(ex1):
    G, C1, C2, exact, _ = ex1
    c1 = control.ss(control.tf([3.0], [1.0, 3.0]))
    t = np.linspace(0, 5, 51)
    with pytest.raises(TypeError, match="u_t_min"):
        fa.compare(G, C2, C1, c1, t, u_t_min="late")
    with pytest.raises(ValueError, match="u_t_min"):
        fa.compare(G, C2, C1, c1, t, u_t_min=10.0)  # beyond t[-1]: no u window at all
    with pytest.raises(ValueError, match="u_t_min"):
        fa.compare(G, C2, C1, c1, t, u_t_min=-0.1)
    with pytest.raises(ValueError, match="same times"):
        fa.compare(G, C2, C1, c1, t, exact=exact)  # exact is on T1, not on t


def _mp_loop_step(a, times, dps=40):
    """y(t), u(t) (t > 0) of the loop (0.1 + 0.5 s) C1a(s) G1(s), unity feedback, by residues.

    Independent of every state-space matrix: C1a = d + sum r_k/(s - p_k) is written as one
    polynomial ratio in mpmath at ``dps`` digits from the fit's poles and residues, the plant
    is the paper's eq. 7, the closed-loop poles are the roots of D + N (mpmath.polyroots), and
    y(t) = T(0) + sum_p Res, u likewise (its impulse at t = 0 is not part of u(t > 0)).
    """
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = dps

    def mul(a_, b_):  # descending coefficient lists
        out = [mp.mpc(0)] * (len(a_) + len(b_) - 1)
        for i, x in enumerate(a_):
            for j, y in enumerate(b_):
                out[i + j] += x * y
        return out

    def add(a_, b_):
        n = max(len(a_), len(b_))
        a_ = [mp.mpc(0)] * (n - len(a_)) + list(a_)
        b_ = [mp.mpc(0)] * (n - len(b_)) + list(b_)
        return [x + y for x, y in zip(a_, b_)]

    def poly_from_roots(rts):
        out = [mp.mpc(1)]
        for r in rts:
            out = mul(out, [mp.mpc(1), -r])
        return out

    p = [mp.mpc(complex(x)) for x in a.poles]
    r = [mp.mpc(complex(x)) for x in a.residues]
    den_c = poly_from_roots(p)
    num_c = [mp.mpf(float(a.direct)) * c for c in den_c]
    for k in range(len(p)):
        num_c = add(num_c, [r[k] * c for c in poly_from_roots(p[:k] + p[k + 1:])])
    pd = [mp.mpf("0.5"), mp.mpf("0.1")]
    num_g = [mp.mpf("-4.906"), mp.mpf("-0.5884"), mp.mpf("335.17")]
    den_g = [mp.mpf(1), mp.mpf("0.55437"), mp.mpf("139.6"), mp.mpf("27.91"), mp.mpf(0)]
    n_l = mul(mul(pd, num_c), num_g)
    d_l = mul(den_c, den_g)
    char = add(d_l, n_l)
    n_u = mul(mul(pd, num_c), den_g)  # U = C2 C1a / (1 + L) = pd num_c den_g / char
    poles = mp.polyroots(char[::-1], maxsteps=200, extraprec=200, asc=True)
    dchar = [c * (len(char) - 1 - i) for i, c in enumerate(char[:-1])]

    def ev(c, x):  # Horner, descending coefficients
        acc = mp.mpc(0)
        for ck in c:
            acc = acc * x + ck
        return acc

    y, u = [], []
    for tk in times:
        tk = mp.mpf(float(tk))
        yk = ev(n_l, 0) / ev(char, 0)
        uk = ev(n_u, 0) / ev(char, 0)
        for q in poles:
            e = mp.exp(q * tk) / (q * ev(dchar, q))
            yk += ev(n_l, q) * e
            uk += ev(n_u, q) * e
        y.append(float(mp.re(yk)))
        u.append(float(mp.re(uk)))
    return np.array(y), np.array(u)


def test_approximated_loop_against_mpmath_residues(ex1_order10):
    # the python-control loop (balanced C1a, plant cascade, folded PD, forced_response) against
    # the same rational loop inverted exactly by residues at 40 digits
    a, c = ex1_order10
    idx = np.arange(1, c.t.size, 160)
    y_ref, u_ref = _mp_loop_step(a, c.t[idx])
    np.testing.assert_allclose(c.y_approx[idx], y_ref, rtol=0, atol=1e-10)  # 1.3e-13 measured
    np.testing.assert_allclose(c.u_approx[idx], u_ref, rtol=0, atol=1e-10)
    # the impulse weight: U(s) ~ kd C1a(inf) s as s -> inf (L(inf) = 0)
    assert c.u_impulse == pytest.approx(0.5 * float(a.direct), rel=1e-12)


@pytest.mark.parametrize("orders", [[2.5], [0], ["six"], [True]])
def test_choose_order_bad_orders(ex1, orders):
    G, C1, C2, _, _ = ex1
    with pytest.raises((ValueError, TypeError), match="orders"):
        fa.choose_order(G, C2, C1, T1, 1e-3, orders=orders)


def test_choose_order_tries_smallest_first(ex1):
    # given in decreasing order, the smallest order meeting tol is still the one returned
    G, C1, C2, _, _ = ex1
    t = np.linspace(0, 40, 801)
    r = fa.choose_order(G, C2, C1, t, 1e-2, orders=(12, 6))
    assert r.met and r.order == 6
    assert [row["order"] for row in r.table] == [6]
    assert r.comparison.max_abs_error["y"] <= 1e-2


def test_unstable_approximated_loop_warns_and_reports(ex1):
    # a (deliberately wrong) static "approximant" of gain 50: the python-control loop is
    # unstable (Routh on 1 + 50 C2 G), while the exact loop with C1 is stable
    G, C1, C2, _, _ = ex1
    t = np.linspace(0, 2, 201)
    bad = control.ss([], [], [], [[50.0]])
    L = control.tf([0.5, 0.1], [1.0]) * 50 * G.to_control()
    assert np.max(control.feedback(L, 1).poles().real) > 0  # independent: python-control tf
    with pytest.warns(fa.UnstableFitWarning, match="approximated closed loop is unstable"):
        c = fa.compare(G, C2, C1, bad, t)
    assert c.stable == {"exact": True, "approx": False}
    assert np.all(np.isnan(c.y_approx)) and c.max_abs_error["y"] == float("inf")
    assert np.max(c.poles.real) > 0


def test_loop_band_rule_against_crossover_by_hand(ex1):
    # the rule wb = min(wc/30, 2 pi/(10 t_end)), wh = max(300 wc, 10/u_t_min), u_t_min =
    # 2.17e-3/wc (the documented default, from the loop's own scale), with the crossover
    # |L(j wc)| = 1 found here by scipy's brentq on the exact loop (independent of the
    # module's bisection)
    import scipy.optimize

    G, C1, C2, _, band = ex1
    L = fa.frac(C2) * fa.frac(C1) * fa.frac(G)
    w = np.geomspace(1e-3, 1e4, 3000)
    m = np.log(np.abs(L(1j * w)))
    i = np.nonzero(np.sign(m[:-1]) != np.sign(m[1:]))[0][-1]
    wc = scipy.optimize.brentq(lambda x: np.log(abs(L(np.array([1j * x]))[0])), w[i], w[i + 1],
                               xtol=1e-14, rtol=1e-14)
    np.testing.assert_allclose(band, (min(wc / 30, 2 * np.pi / 400),
                                      max(300 * wc, 10 * wc / 2.17e-3)), rtol=1e-9)


def test_choose_order_accepts_numpy_tol(ex1):
    G, C1, C2, _, _ = ex1
    t = np.linspace(0, 40, 801)
    r = fa.choose_order(G, C2, C1, t, np.float32(1e-2), orders=(6,))
    assert r.met and r.tol == pytest.approx(1e-2)
