"""Design and partial cancellation of plants with a dead time.

References are independent of the code under test: the method of steps written out term by
term with mpmath's Talbot inversion (each term ``L0**(k+1)/s`` is delay-free and smooth),
a DDE integrated by scipy's solve_ivp (integer-order loops), the zeros of the Pade numerator
in closed form (control.pade), and the time-scaling law of the loop.
"""

from __future__ import annotations

import math
import warnings

import control
import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fracapprox as fa

s = fa.s
TAU = 1.0


def _g0():
    return (1 - s / 2) / ((s + 1) * (0.5 * s + 1))


def _mp_eval(poly, p):
    return mp.fsum(mp.mpf(c) * mp.power(p, mp.mpf(e.numerator) / e.denominator)
                   for c, e in poly.terms())


def _steps_reference(L0, tau, t, dps=30):
    """y(t) = sum_k (-1)**k f_k(t - (k + 1) tau), f_k the inverse of L0**(k+1)/s (mpmath)."""
    with mp.workdps(dps):
        def term(k, x):
            if x <= 0:
                return mp.mpf(0)
            return mp.invertlaplace(
                lambda p: (_mp_eval(L0.num, p) / _mp_eval(L0.den, p)) ** (k + 1) / p, x,
                method="talbot")
        return np.array([float(mp.fsum((-1) ** k * term(k, ti - (k + 1) * tau)
                                       for k in range(int(ti // tau) + 1))) for ti in t])


def test_fractional_delayed_loop_with_real_open_loop_poles_is_exact():
    """The canceller's s**(1/3) makes the poles -1, -2 of G0 points of the branch cut: they
    must not be subtracted as principal-sheet poles (the series gave 0.25 for -0.044)."""
    G = fa.delay(TAU) * _g0()
    C1, _ = fa.partial_cancel(G, 3)
    C = fa.pid(0.3, kd=0.3) * C1
    cl = fa.closed_loop(G, C)
    t = np.array([1.2, 1.9, 2.5, 3.5])
    r = cl.step(t)
    ref = _steps_reference(cl.delay_loop.L0, TAU, t)
    err = np.abs(r.outputs["y"] - ref)
    assert np.all(err <= r.error_y + 4 * np.finfo(float).eps), (err, r.error_y)


# --- an independent reference: the DDE of the PI loop, integrated by the method of steps ----

def _dde_pi(kp, ki, tau, t_end, rtol=1e-12, atol=1e-14):
    """The loop r = 1 -> PI -> exp(-tau s)(2 - s)/(s**2 + 3 s + 2) -> y as a DDE.

    States: x (controllable canonical form of G0, y = 2 x1 - x2), z = int e, and the
    quadratures q1 = int |e|, q2 = int t |e|. On [k tau, (k+1) tau] the delayed input
    u(t - tau) = kp (1 - y) + ki z is read from the previous interval's dense output
    (u = 0 before t = 0), so every kink (t = k tau) is a breakpoint. Returns a callable
    ``sol(t) -> (y, u, iae, itae)``.
    """
    from scipy.integrate import solve_ivp

    pieces = []

    def u_of(k, tt):
        """u(tt) on the previous interval (tt in [(k-1) tau, k tau]); 0 on the first."""
        if k == 0:
            return 0.0
        x1, x2, z = pieces[k - 1][2](tt)[:3]
        return kp * (1.0 - (2 * x1 - x2)) + ki * z

    state = np.zeros(5)
    k = 0
    while k * tau < t_end:
        a, b = k * tau, min((k + 1) * tau, t_end)

        def rhs(tt, w, k=k):
            x1, x2 = w[0], w[1]
            e = 1.0 - (2 * x1 - x2)
            return [x2, -2 * x1 - 3 * x2 + u_of(k, tt - tau), e, abs(e), tt * abs(e)]

        r = solve_ivp(rhs, (a, b), state, method="DOP853", rtol=rtol, atol=atol,
                      dense_output=True)
        assert r.success
        pieces.append((a, b, r.sol))
        state = r.y[:, -1]
        k += 1

    def sol(tt):
        out = []
        for x in np.atleast_1d(tt):
            for a, b, sl in pieces:
                if a <= x <= b:
                    w = sl(x)
                    y = 2 * w[0] - w[1]
                    out.append((y, kp * (1 - y) + ki * w[2], w[3], w[4]))
                    break
        return np.array(out)

    return sol


def _plant(tau=TAU):
    return fa.frac(_g0(), delay=tau)


@pytest.fixture(scope="module")
def pi_design():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fa.AccuracyWarning)
        return fa.design(_plant(), "pi", v=1, start={"kp": 0.3, "ki": 0.1}, maxfev=12,
                         polish_maxfev=0, progress=False)


def test_pi_design_on_a_delayed_plant_agrees_with_the_dde(pi_design):
    d = pi_design
    assert d.feasible and d.G.delay == TAU and d.controller == "pi"
    assert d.loop().stability.stable
    kp, ki = d.params["kp"], d.params["ki"]
    H = d.horizon
    ref = _dde_pi(kp, ki, TAU, H)
    m = d.metrics
    tol = 1e-9  # the integrator's tolerance, carried through (rtol 1e-12 on O(1)..O(H^2))
    # ITAE / IAE: the trapezoid rule's Richardson estimate, the response's error bound
    # times the window, plus the integrator's
    iae, itae = ref(H)[0, 2:]
    assert abs(m["iae"] - iae) <= m["iae_error"] + m["response_error"] * H + tol
    assert abs(m["itae"] - itae) <= m["itae_error"] + m["response_error"] * H**2 / 2 + tol * H
    # extrema: the reference's on a grid 100x finer than the design's, refined
    tf = np.linspace(0, H, 120_001)
    y = ref(tf)[:, 0]
    h = H / 1200  # the design grid's step; its local grids are h / 16
    ypp = np.max(np.abs(np.diff(y, 2))) / (tf[1] - tf[0]) ** 2
    ext = ypp * (2 * h / 32) ** 2 / 8 + (tf[1] - tf[0]) ** 2 * ypp / 8
    assert abs(m["undershoot"] - max(0.0, -y.min())) <= ext + m["response_error"] + tol
    assert abs(m["overshoot"] - max(0.0, y.max() - 1)) <= ext + m["response_error"] + tol
    out = np.nonzero(np.abs(y - 1) > 0.02)[0]
    assert abs(m["settling_time"] - tf[out[-1] + 1]) <= h
    # the horizon rule: three times the start's settling time, and at least 3 dead times
    assert H >= 3 * TAU


def test_pi_design_default_horizon_is_three_start_settling_times():
    kp, ki = 0.3, 0.1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fa.AccuracyWarning)
        d = fa.evaluate_design(_plant(), 1, {"kp": kp, "ki": ki}, "pi")
    ref = _dde_pi(kp, ki, TAU, d.horizon)
    tf = np.linspace(0, d.horizon, 60_001)
    y = ref(tf)[:, 0]
    yf = 1.0  # integral action
    out = np.nonzero(np.abs(y - yf) > 0.02)[0]
    ts = tf[out[-1] + 1]
    # the rule's settling time is interpolated on the coarse grid (240 intervals) of the
    # first trial window W = 4 T_est 2**k with ts <= W / 2: within one step W / 240 of it.
    # T_est = tau + ln(50) / |sigma| from the loop's rightmost root (the rule's input;
    # the roots themselves are checked against Lambert W in test_delay_stability.py)
    sigma = np.max(fa.closed_loop(_plant(), fa.pid(kp, ki)).stability.poles.real)
    W = 4 * (TAU + math.log(50) / -sigma)
    while ts > W / 2:
        W *= 2
    assert abs(d.horizon - 3 * ts) <= 3 * W / 240


# --- a fractional design (v = 3): its extrema against the mpmath reference -----------------

def test_pi_design_with_the_canceller_on_a_delayed_plant():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fa.AccuracyWarning)
        d = fa.design(_plant(), "pi", v=3, start={"kp": 0.3, "ki": 0.1}, maxfev=6,
                      polish_maxfev=0, progress=False)
    assert d.v == (3,) and d.feasible and d.loop().stability.stable
    assert d.metrics["spectral_abscissa"] < 0 and "stability_margin" not in d.metrics
    cl = d.loop()
    # y at the undershoot's time and at the end of the window, against the method of steps
    t = np.array([1.6, d.horizon / 2])
    r = cl.step(t)
    ref = _steps_reference(cl.delay_loop.L0, TAU, t[:1])
    assert abs(r.outputs["y"][0] - ref[0]) <= r.error_y[0] + 4 * np.finfo(float).eps
    # the undershoot: the canceller keeps it within the 1 % bound (default constraint)
    assert 0 < d.metrics["undershoot"] <= 0.01


def test_delay_zero_gives_the_undelayed_design():
    kw = dict(v=3, start={"kp": 0.3, "ki": 0.1}, horizon=40.0, maxfev=5, polish_maxfev=0,
              progress=False)
    a = fa.design(_g0(), "pi", **kw)
    b = fa.design(fa.frac(_g0(), delay=0.0), "pi", **kw)
    assert [(c.v, c.params, c.status, c.value) for c in a.history] == \
        [(c.v, c.params, c.status, c.value) for c in b.history]
    assert a.metrics == b.metrics and a.params == b.params


def test_neutral_pd_candidates_are_rejected_with_the_reason():
    """Ideal PD, v = 1, on G0 of relative degree 1: L0(inf) = kd (-1/2)/(1/2) = -kd, so
    |L0(inf)| >= 1 exactly when kd >= 1: unstable for every delay (Bonnet-Partington)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fa.AccuracyWarning)
        d = fa.design(_plant(), "pd", v=1, start={"kp": 0.2, "kd": 3.0}, horizon=40.0,
                      maxfev=6, polish_maxfev=0, progress=False,
                      constraints={"undershoot": None})
    neutral = [c for c in d.history if c.status == "neutral"]
    assert neutral and all(c.params["kd"] >= 1 for c in neutral)
    assert all(c.params["kd"] < 1 for c in d.history if c.status == "ok")
    assert d.params["kd"] < 1
    with pytest.raises(fa.UnstableSystemError, match="neutral"):
        fa.evaluate_design(_plant(), 1, {"kp": 0.2, "kd": 3.0}, "pd", horizon=40.0)


def test_delay_margin_constraint():
    """The delay margin reported is that of fa.margins; the bound is a lower bound."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fa.AccuracyWarning)
        d = fa.design(_plant(), "pi", v=1, start={"kp": 0.3, "ki": 0.1}, horizon=60.0,
                      maxfev=6, polish_maxfev=0, progress=False,
                      constraints={"delay_margin": 1.5, "phase_margin": 30.0})
    m = fa.margins(d.C * d.G)
    assert d.metrics["delay_margin"] == pytest.approx(m.dm, rel=1e-12)
    assert d.feasible == (d.metrics["delay_margin"] >= 1.5 and d.metrics["phase_margin"] >= 30
                          and d.metrics["undershoot"] <= 0.01)
    # the delay margin is where the loop loses stability (an independent check, 2 % either side)
    ok = fa.closed_loop(fa.frac(_g0(), delay=TAU + 0.98 * m.dm), d.C).stability.stable
    bad = fa.closed_loop(fa.frac(_g0(), delay=TAU + 1.02 * m.dm), d.C).stability.stable
    assert ok and not bad


# --- time scaling: G0(k s) exp(-k tau s) is the same design with times k times longer -------

@pytest.fixture(scope="module")
def base_design():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fa.AccuracyWarning)
        return fa.design(_plant(), "pi", v=1, start={"kp": 0.3, "ki": 0.1}, maxfev=4,
                         polish_maxfev=0, progress=False)


@settings(max_examples=2, deadline=None)
@given(k=st.sampled_from([0.25, 0.5, 2.0, 4.0]))  # powers of 2: the scaled data are exact
def test_design_scales_with_time(base_design, k):
    d0 = base_design
    Gk = fa.frac((1 - k * s / 2) / ((k * s + 1) * (0.5 * k * s + 1)), delay=k * TAU)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fa.AccuracyWarning)
        d = fa.design(Gk, "pi", v=1, start={"kp": 0.3, "ki": 0.1 / k}, maxfev=4,
                      polish_maxfev=0, progress=False)
    # the same search path on the scaled loop: kp unchanged, ki / k, times x k
    assert d.horizon == pytest.approx(k * d0.horizon, rel=1e-9)
    assert d.params["kp"] == pytest.approx(d0.params["kp"], rel=1e-6)
    assert d.params["ki"] == pytest.approx(d0.params["ki"] / k, rel=1e-6)
    m, m0 = d.metrics, d0.metrics
    assert m["settling_time"] == pytest.approx(k * m0["settling_time"], rel=1e-6)
    assert m["iae"] == pytest.approx(k * m0["iae"], rel=1e-6)
    assert m["itae"] == pytest.approx(k**2 * m0["itae"], rel=1e-6)
    for key in ("undershoot", "overshoot"):
        assert m[key] == pytest.approx(m0[key], rel=1e-6, abs=1e-12)


# --- right-half-plane zeros: the plant's own, never a Pade model's ----------------------------

def _pade_numerator(tau, n):
    """Coefficients (descending) of the [n/n] Pade numerator of exp(-tau s), closed form:
    sum_k (2n - k)! n! / ((2n)! k! (n - k)!) (-tau s)**k."""
    c = [math.factorial(2 * n - k) * math.factorial(n)
         / (math.factorial(2 * n) * math.factorial(k) * math.factorial(n - k)) * (-tau) ** k
         for k in range(n + 1)]
    return np.array(c[::-1])


@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_nmp_zeros_of_a_delayed_plant_are_the_rational_parts(n):
    tau = 0.7
    G = fa.frac(_g0(), delay=tau)
    np.testing.assert_allclose(fa.nmp_zeros(G), [2.0], rtol=1e-14)
    # the Pade model of the same plant has the n right-half-plane zeros of its numerator
    num, den = control.pade(tau, n)
    pz = np.roots(_pade_numerator(tau, n))
    assert np.sum(pz.real > 0) == n  # all n in the right half-plane (closed form)
    Gp = fa.frac(control.tf(num, den)) * _g0()
    real_rhp = np.sort(pz[(np.abs(pz.imag) <= 1e-9 * np.abs(pz)) & (pz.real > 0)].real)
    got = np.sort(fa.nmp_zeros(Gp, complex_zeros="ignore"))
    np.testing.assert_allclose(got, np.sort(np.r_[real_rhp, 2.0]), rtol=1e-9)
    if n >= 2:  # complex right-half-plane zeros of the Pade numerator: refused for cancelling
        with pytest.raises(fa.UnsupportedZeroError):
            fa.nmp_zeros(Gp)


@pytest.mark.parametrize("v", [1, 3, (4,)])
def test_partial_cancel_keeps_the_delay_exactly(v):
    tau = 0.7
    G = fa.frac(_g0(), delay=tau)
    C1, P = fa.partial_cancel(G, v)
    assert P.delay == tau  # exactly
    vv = v[0] if isinstance(v, tuple) else v
    pts = np.array([0.3j, 2.0 + 1j, 7j, 40.0 - 3j])
    # C1 from the formula 1/Q_{2,v}, P = C1 G with exp(-tau s) (paper eq. 5)
    Q = sum((pts / 2.0) ** ((k - 1) / vv) for k in range(1, vv + 1))
    G_val = (1 - pts / 2) / ((pts + 1) * (0.5 * pts + 1)) * np.exp(-tau * pts)
    np.testing.assert_allclose(C1(pts), 1 / Q, rtol=1e-13)
    np.testing.assert_allclose(P(pts), G_val / Q, rtol=1e-12)
    # the loop through the canceller keeps the delay: its step is 0 before tau
    assert fa.closed_loop(G, fa.pid(0.3, 0.1) * C1).delay == tau


# --- the command line: --delay TAU -------------------------------------------------------------

def test_cli_design_with_a_dead_time(tmp_path, capsys):
    import json

    from fracapprox.cli import main

    out = tmp_path / "d.json"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fa.AccuracyWarning)
        rc = main(["--quiet", "design", "--plant", "-0.5", "1", "/", "0.5", "1.5", "1", "0",
                   "--delay", "1", "--v", "3", "--start", "0.1", "0.05", "--horizon", "60",
                   "--maxfev", "1", "--polish-maxfev", "0", "--out", str(out)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    d = json.loads(out.read_text())
    assert d["G_delay"] == 1.0 and d["v"] == [3]
    # the same design from the library, with the delay
    G = fa.frac(fa.FracTF([-0.5, 1], [0.5, 1.5, 1, 0]), delay=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fa.AccuracyWarning)
        ref = fa.design(G, "pd", 3, start={"kp": 0.1, "kd": 0.05}, horizon=60.0, maxfev=1,
                        polish_maxfev=0, progress=False)
    assert d["params"] == ref.params and d["metrics"]["itae"] == ref.metrics["itae"]
    assert main(["design", "--example", "1", "--delay", "1"]) == 2
    assert "--delay" in capsys.readouterr().err


def test_robustness_of_a_delayed_design(pi_design):
    d = pi_design
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fa.AccuracyWarning)
        rows = fa.robustness(d, {"tau x 1.05": fa.frac(_g0(), delay=1.05 * TAU),
                                 "tau x 50": fa.frac(_g0(), delay=50 * TAU)},
                             zero_errors=(0.05,))
    z, p1, p50 = rows
    assert z.kind == "zero" and z.stable and z.metrics["settling_time"] > TAU
    # a small delay error keeps it stable (delay margin > 0.05 s); 49 s more is past any
    # delay margin of this loop (its gain crossover is where |L0| = 1, pm < 180 deg)
    m = fa.margins(d.C * d.G)
    assert p1.stable == (0.05 * TAU < m.dm) and p1.stability_margin > 0
    assert not p50.stable and p50.metrics is None and p50.stability_margin <= 0
    # perturb_mode keeps the dead time
    Gc = fa.frac((1 - s / 2) / (s**2 + 0.4 * s + 1), delay=0.3)
    Gp = fa.perturb_mode(Gc, wn_scale=1.1)
    assert Gp.delay == 0.3
    np.testing.assert_allclose(Gp(0.5j) / np.exp(-0.15j),
                               (1.21 - 1.21 * 0.25j) / (-0.25 + 0.44 * 0.5j + 1.21), rtol=1e-12)


@pytest.mark.parametrize("jump", [0.0, 0.5])
def test_metrics_quadrature_with_dead_time_breakpoints(jump):
    """y = 0 before tau, 1 - (1 - jump) exp(-(t - tau)) after (a kink, or a jump as in a
    neutral loop): ITAE and IAE in closed form. With the breakpoints of the dead time the
    error is within the reported bound; without them it is not (the rule straddles tau)."""
    from fracapprox.tuning._evaluator import _delay_breaks
    from fracapprox.tuning._objectives import step_metrics, time_grid

    H, tau = 12.0, 0.9537
    a = 1.0 - jump

    def y_of(t):
        return np.where(t >= tau, 1.0 - a * np.exp(-(t - tau)), 0.0)

    iae = tau + a * (1 - math.exp(-(H - tau)))
    itae = tau**2 / 2 + a * ((tau + 1) - (H + 1) * math.exp(-(H - tau)))
    br = _delay_breaks(tau, H)
    t, uni = time_grid(H, breaks=br)
    assert np.nextafter(tau, 0.0) in t and tau in t  # both one-sided values are nodes
    m = step_metrics(t, y_of(t), np.zeros(t.shape), uni, breaks=br)
    assert abs(m["iae"] - iae) <= m["iae_error"] + 1e-14
    assert abs(m["itae"] - itae) <= m["itae_error"] + 1e-13
    t0, uni0 = time_grid(H)
    m0 = step_metrics(t0, y_of(t0), np.zeros(t0.shape), uni0)
    assert abs(m["itae"] - itae) < abs(m0["itae"] - itae) / 10  # the rule straddled tau
