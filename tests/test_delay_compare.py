"""compare, choose_order and save with a dead time, against independent references.

* closed forms of ``exp(-s)/(s + 1)`` under ``1 + 1/s`` (``y = sum_{k <= t} (-1)^(k+1)
  (t - k)^k / k!``) and under ``1 + 0.5 s`` (neutral: jumps ``(-1)^(k+1) 0.5^k`` at ``t =
  k``), with an approximant equal to ``C1``;
* the method of steps with matrix exponentials (:func:`method_of_steps`): the rational
  delayed loop's state on each dead-time interval is the solution of a linear ODE whose
  input is the previous interval's output, stepped by ``scipy.linalg.expm`` of one block
  matrix: exact up to rounding, independent of the series in ``exp(-s tau)``;
* mpmath's de Hoog inversion at 30 digits of the exact fractional loop (away from the kinks
  ``t = k tau``, where it is accurate to about 1e-8).
"""

from __future__ import annotations

import json
import warnings

import control as ct
import mpmath as mpm
import numpy as np
import pytest
import scipy.io
import scipy.linalg
from delay_ref import pi_u as _pi_u
from delay_ref import pi_y as _pi_y
from hypothesis import given, settings
from hypothesis import strategies as st

import fracapprox as fa
from fracapprox.approx._improper_factors import approximant_ss

s = fa.s
STATIC_ONE = ct.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[1.0]])


def _pd_y(t, c=0.5):
    """exp(-s)/(s+1) under 1 + c s: L0 = c + (1 - c)/(s + 1), L0^k/s by the binomial theorem."""
    t = mpm.mpf(t)
    y = mpm.mpf(0)
    for k in range(1, int(mpm.floor(t)) + 1):
        tk = t - k
        y += (-1) ** (k + 1) * sum(
            mpm.binomial(k, i) * mpm.mpf(c) ** (k - i) * (1 - mpm.mpf(c)) ** i
            * (mpm.gammainc(i, 0, tk, regularized=True) if i else 1) for i in range(k + 1))
    return y


def method_of_steps(Cc, G0c, tau, t):
    """Step ``y`` and ``u`` of ``r -> C -> G0 -> exp(-tau s) -> y`` (unity feedback), ``C G0``
    strictly proper, by the method of steps: ``X_j(x) = state(j tau + x)``, ``0 <= x <= tau``,
    obeys ``X_j' = A X_j + B (1 - C X_{j-1})``; on interval ``k`` the stacked ``X_0 .. X_k``
    (and the constant input) solve one linear ODE, stepped by ``expm`` from ``X_j(0) =
    X_{j-1}(tau)``."""
    c, g = ct.ss(Cc), ct.ss(G0c)
    Ac, Bc, Cc_, Dc = (np.asarray(m, float) for m in (c.A, c.B, c.C, c.D))
    Ag, Bg, Cg, Dg = (np.asarray(m, float) for m in (g.A, g.B, g.C, g.D))
    assert not np.any(Dg @ Dc)
    nc, ng = Ac.shape[0], Ag.shape[0]
    n = nc + ng
    A = np.block([[Ac, np.zeros((nc, ng))], [Bg @ Cc_, Ag]])
    B = np.vstack([Bc, Bg @ Dc])
    C = np.hstack([Dg @ Cc_, Cg])
    Cu = np.hstack([Cc_, np.zeros((1, ng))])
    y, u = np.zeros(t.shape), np.zeros(t.shape)
    ends: list = []
    for k in range(int(np.floor(t[-1] / tau)) + 1):
        m = k + 1
        M = np.zeros((m * n + 1, m * n + 1))
        for j in range(m):
            M[j * n:(j + 1) * n, j * n:(j + 1) * n] = A
            M[j * n:(j + 1) * n, -1:] = B
            if j:
                M[j * n:(j + 1) * n, (j - 1) * n:j * n] = -B @ C
        z0 = np.zeros(m * n + 1)
        z0[-1] = 1.0
        for j in range(1, m):
            z0[j * n:(j + 1) * n] = ends[j - 1]
        for i in np.nonzero((t >= k * tau) & (t <= (k + 1) * tau))[0]:
            z = scipy.linalg.expm(M * (t[i] - k * tau)) @ z0
            yd = (C @ z[(k - 1) * n:k * n]).item() if k else 0.0
            y[i] = yd
            u[i] = (Cu @ z[k * n:(k + 1) * n]).item() + Dc.item() * (1.0 - yd)
        zt = scipy.linalg.expm(M * tau) @ z0
        ends = [zt[j * n:(j + 1) * n] for j in range(m)]
    return y, u


# ------------------------------------------------------------ compare: closed forms
def test_compare_pi_loop_with_an_exact_approximant_is_the_closed_form():
    t = np.linspace(0, 8, 33)
    c = fa.compare(fa.delay(1.0) / (s + 1), 1 + 1 / s, fa.frac(1.0), STATIC_ONE, t)
    ref_y = np.array([float(_pi_y(x)) for x in t])
    ref_u = np.array([float(_pi_u(x)) for x in t])
    sel = t >= c.u_t_min
    print(f"\nPI loop, approximated side vs closed form: y "
          f"{np.max(np.abs(c.y_approx - ref_y)):.2g}, u {np.max(np.abs(c.u_approx - ref_u)):.2g}"
          f"; estimates y {c.approx_error['y']:.2g}, u {c.approx_error['u']:.2g}")
    assert np.max(np.abs(c.y_approx - ref_y)) <= c.approx_error["y"]
    assert np.max(np.abs(c.u_approx - ref_u)[sel]) <= c.approx_error["u"]
    assert np.max(np.abs(c.y_exact - ref_y)) <= c.exact_error["y"]
    assert c.max_abs_error["y"] <= c.approx_error["y"] + c.exact_error["y"]
    assert c.max_abs_error["u"] <= c.approx_error["u"] + c.exact_error["u"]
    assert c.delay == 1.0 and c.stable == {"exact": True, "approx": True}
    # the delayed loop's roots: L0 = 1/s, s + exp(-s) = 0, s = W_k(-1) (Lambert W)
    w0 = complex(mpm.lambertw(-1, 0))
    assert np.min(np.abs(c.poles - w0)) < 1e-10 * abs(w0)


def test_compare_rational_c1_approximant_equal_to_rounding():
    G = fa.delay(0.7) * (1 - s / 2) / ((s + 1) * (0.5 * s + 1))
    C1 = (s + 2) / (s + 5)
    c = fa.compare(G, fa.pid(0.3, ki=0.2), C1, ct.ss(C1.to_control()), np.linspace(0, 10, 41))
    assert c.approx_error["polynomial"] < 1e-13
    assert c.max_abs_error["y"] <= c.approx_error["y"] + c.exact_error["y"]
    assert c.max_abs_error["u"] <= c.approx_error["u"] + c.exact_error["u"]


def test_compare_neutral_loop_jumps_and_impulse():
    # 1 + 0.5 s on exp(-s)/(s + 1): neutral, c = 0.5; y jumps by (-1)^(k+1) 0.5^k at t = k
    t = np.linspace(0, 6, 25)  # holds t = k: both sides take the same side of each jump
    c = fa.compare(fa.delay(1.0) / (s + 1), 1 + 0.5 * s, fa.frac(1.0), STATIC_ONE, t)
    ref = np.array([float(_pd_y(x)) for x in t])
    assert np.max(np.abs(c.y_approx - ref)) <= c.approx_error["y"]
    assert c.u_impulse == 0.5  # kd: the derivative of the step
    assert np.isfinite(c.max_abs_error["u"])


def test_delay_in_the_controller_or_in_c1_acts_like_one_in_the_plant():
    t = np.linspace(0, 6, 25)
    ref = np.array([float(_pi_y(x)) for x in t])
    for G, C2, C1 in ((1 / (s + 1), fa.delay(1.0) * (1 + 1 / s), fa.frac(1.0)),
                      (1 / (s + 1), 1 + 1 / s, fa.delay(1.0))):
        c = fa.compare(G, C2, C1, STATIC_ONE, t)
        assert c.delay == 1.0
        assert np.max(np.abs(c.y_approx - ref)) <= c.approx_error["y"]


# -------------------------------------------- compare: a canceller, the method of steps
@pytest.fixture(scope="module")
def nmp_case():
    G0 = (1 - s / 2) / ((s + 1) * (0.5 * s + 1))
    C1 = fa.canceller(2, 2)
    C2 = fa.pid(0.3, ki=0.2)
    a = fa.approximate(C1, order=6, band=(1e-2, 1e3))
    t = np.linspace(0, 12, 49)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fa.AccuracyWarning)  # the exact side: see below
        c = fa.compare(fa.delay(1.0) * G0, C2, C1, a, t)
    y, u = method_of_steps(ct.series(approximant_ss(a), C2.to_control()), G0.to_control(),
                           1.0, t)
    return c, y, u, t


def test_approximated_side_of_a_canceller_loop_against_the_method_of_steps(nmp_case):
    c, y_ref, u_ref, t = nmp_case
    # rounding of the expm reference: a few eps times the size of the stacked states
    tol = 1e-12
    ey = np.max(np.abs(c.y_approx - y_ref))
    eu = np.max(np.abs(c.u_approx - u_ref)[t >= c.u_t_min])
    print(f"\ncanceller loop, approximated side vs method of steps: y {ey:.2g}, u {eu:.2g}; "
          f"estimates y {c.approx_error['y']:.2g}, u {c.approx_error['u']:.2g}")
    assert ey <= c.approx_error["y"] + tol and eu <= c.approx_error["u"] + tol
    assert ey < 1e-10 and eu < 1e-10
    assert c.stable["approx"] and c.poles.size > 0
    assert np.all(c.poles.real < 0)


def test_max_abs_error_of_a_canceller_loop_against_independent_references(nmp_case):
    c, y_ref, _, t = nmp_case
    mpm.mp.dps = 30

    def F(z):
        L = 0.3 * (1 + 0.2 / 0.3 / z) * (1 - z / 2) / (
            (1 + mpm.sqrt(z / 2)) * (z + 1) * (0.5 * z + 1)) * mpm.exp(-z)
        return L / (1 + L) / z

    off = np.nonzero(np.abs(t - np.round(t)) > 0.2)[0]  # de Hoog: away from t = k
    exact = np.array([float(mpm.invertlaplace(F, t[i], method="dehoog")) for i in off])
    assert np.max(np.abs(c.y_exact[off] - exact)) < 1e-6
    ref_err = np.max(np.abs(y_ref[off] - exact))
    assert abs(np.max(np.abs(c.y_approx - c.y_exact)[off]) - ref_err) < 1e-6


# ---------------------------------------------------------------- time scaling
@settings(max_examples=3, deadline=None)
@given(st.floats(min_value=-2, max_value=2))
def test_compare_time_scaling(logk):
    """G(s/k), C2(s/k), C1(s/k) with the delay tau/k and times t/k: the same errors."""
    def case(k):
        sk = s / k
        G = fa.delay(1.0 / k) * (1 - sk / 2) / ((sk + 1) * (0.5 * sk + 1))
        C2 = 0.3 + 0.2 / sk
        C1 = (sk + 2) / (sk + 5)
        approx = ct.ss(ct.tf([1 / k, 2.2], [1 / k, 5.0]))  # a 10 % error in the zero
        return fa.compare(G, C2, C1, approx, np.linspace(0, 10, 21) / k)

    k = 10.0**logk
    c1, ck = case(1.0), case(k)
    tol_y = sum(c.approx_error["y"] + c.exact_error["y"] for c in (c1, ck))
    tol_u = sum(c.approx_error["u"] + c.exact_error["u"] for c in (c1, ck))
    assert c1.max_abs_error["y"] > 1e-3  # the test can see a difference
    assert abs(ck.max_abs_error["y"] - c1.max_abs_error["y"]) <= tol_y
    # u = C S: C2(s/k) keeps its gain, so u keeps its scale
    assert abs(ck.max_abs_error["u"] - c1.max_abs_error["u"]) <= tol_u
    assert ck.u_t_min == pytest.approx(c1.u_t_min / k, rel=1e-9)


# ---------------------------------------------------------------- choose_order
def test_choose_order_on_a_delayed_loop_by_simulation():
    G0 = (1 - s / 2) / ((s + 1) * (0.5 * s + 1))
    C1 = (s + 2) / (s + 5)  # a rational "canceller": order 1 fits it exactly
    C2 = fa.pid(0.3, ki=0.2)
    t = np.linspace(0, 8, 33)
    r = fa.choose_order(fa.delay(1.0) * G0, C2, C1, t, 1e-6, objective="simulation",
                        orders=(1, 2), band=(1e-2, 1e2))
    assert r.met and r.order == 1
    y, _ = method_of_steps(ct.series(approximant_ss(r.approximation), C2.to_control()),
                           G0.to_control(), 1.0, t)
    assert np.max(np.abs(r.comparison.y_approx - y)) <= r.comparison.approx_error["y"] + 1e-12


def test_choose_order_on_a_delayed_loop_by_the_certified_bound():
    G = fa.delay(1.0) * (1 - s / 2) / ((s + 1) * (0.5 * s + 1))
    C1, _ = fa.partial_cancel(G, 2)
    C2 = fa.pid(0.3, ki=0.2)
    t = np.linspace(0, 20, 81)
    r = fa.choose_order(G, C2, C1, t, 2e-3, outputs=("y",), orders=(2, 3, 4, 5))
    assert r.met
    row = next(x for x in r.table if x["order"] == r.order)
    c = r.comparison  # simulated with the delay exact on both sides
    assert c.delay == 1.0
    # the certified bound holds against the simulated error (less both estimates)
    assert c.max_abs_error["y"] - c.approx_error["y"] - c.exact_error["y"] <= row["bound_y"]
    assert row["bound_y"] <= 2e-3
    with pytest.raises(ValueError, match="C1: the canceller has the dead time"):
        fa.choose_order(G, C2, fa.frac(C1, delay=0.5), t, 2e-3)


# ---------------------------------------------------------------- save / load
def test_save_load_keeps_the_delay(tmp_path):
    G = fa.delay(1.25) * (1 - s / 2) / ((s + 1) * (0.5 * s + 1))
    F = fa.frac(1 / (s**0.5 + 1), delay=0.3)
    for T in (G, F):
        p = fa.save(T, tmp_path / "t.json")
        raw = json.loads(p.read_text())
        assert raw["delay"] == T.delay and raw["format_version"] == 2
        back = fa.load(p)
        assert back.delay == T.delay
        assert back.num.as_dict() == T.num.as_dict() and back.den.as_dict() == T.den.as_dict()
    raw = json.loads(fa.save(1 / (s + 1), tmp_path / "n.json").read_text())
    assert "delay" not in raw and raw["format_version"] == 1  # older releases read it


def test_mat_file_holds_matlab_tf_with_input_delay(tmp_path):
    G = fa.delay(1.25) * (1 - s / 2) / ((s + 1) * (0.5 * s + 1))
    p = fa.save(G, tmp_path / "g.mat")
    m = scipy.io.loadmat(p)
    assert float(m["InputDelay"].item()) == 1.25
    # tf(num, den) in descending powers: (1 - s/2) / (0.5 s^2 + 1.5 s + 1)
    np.testing.assert_array_equal(m["num"].ravel(), [0.0, -0.5, 1.0])
    np.testing.assert_array_equal(m["den"].ravel(), [0.5, 1.5, 1.0])
    back = fa.load(p)
    assert back.delay == 1.25 and back.den.as_dict() == G.den.as_dict()
    # an edited InputDelay disagrees with the metadata: refused, never silently overridden
    m["InputDelay"] = np.array([[2.0]])
    scipy.io.savemat(tmp_path / "bad.mat", {k: v for k, v in m.items()
                                            if not k.startswith("__")})
    with pytest.raises(fa.FracApproxError, match="InputDelay"):
        fa.load(tmp_path / "bad.mat")
    with pytest.raises(ValueError, match=r"\.json"):  # fractional exponents: .json only
        fa.save(fa.frac(1 / (s**0.5 + 1), delay=0.3), tmp_path / "f.mat")


@pytest.mark.parametrize("bad", [-1.0, "1", True, None])
def test_bad_delay_field_is_refused(tmp_path, bad):
    p = fa.save(fa.delay(1.0) / (s + 1), tmp_path / "g.json")
    raw = json.loads(p.read_text())
    raw["delay"] = bad
    p.write_text(json.dumps(raw))
    with pytest.raises(fa.FracApproxError, match="delay"):
        fa.load(p)


# ---------------------------------------------------------------- stability, rounding
def test_unstable_approximated_delayed_loop_warns_with_its_lambert_w_roots():
    # exp(-s)/s: K exp(-s)/s closes stably iff K < pi/2; the exact C1 = 1 (K = 1) is stable,
    # an "approximant" 3 is not: its roots are W_k(-3) (Lambert W)
    three = ct.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[3.0]])
    with pytest.warns(fa.UnstableFitWarning, match="characteristic roots"):
        c = fa.compare(fa.delay(1.0) / s, 1.0, fa.frac(1.0), three, np.linspace(0, 5, 11))
    assert c.stable == {"exact": True, "approx": False}
    assert c.max_abs_error == {"y": float("inf"), "u": float("inf")}
    assert np.all(np.isnan(c.y_approx))
    w0 = complex(mpm.lambertw(-3, 0))
    assert w0.real > 0 and np.min(np.abs(c.poles - w0)) < 1e-10 * abs(w0)


def test_polynomial_form_error_is_reported_and_warned(monkeypatch):
    from fracapprox.loopfit import _delay_sim, delayed_approximated_loop

    a = fa.approximate(fa.canceller(2, 2), order=12, band=(1e-4, 1e5))
    G = fa.delay(1.0) / (s + 1)
    loop = delayed_approximated_loop(G, 1.0, a)
    # against the fit's pole-residue sum, summed here term by term (no polynomial)
    w = np.geomspace(1e-5, 1e6, 400)
    jw = 1j * w[:, None]
    ref = np.sum(a.residues / (jw - a.poles), axis=1) + a.direct
    rel = np.max(np.abs(loop.C1a(1j * w) - ref) / np.abs(ref))
    assert rel == pytest.approx(loop.polynomial_error, rel=1e-6, abs=1e-15)
    assert loop.polynomial_error > 10 * np.finfo(float).eps  # the conversion rounds
    monkeypatch.setattr(_delay_sim, "POLYNOMIAL_TOL", loop.polynomial_error / 2)
    with pytest.warns(fa.AccuracyWarning, match="polynomial form"):
        delayed_approximated_loop(G, 1.0, a)
