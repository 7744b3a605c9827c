"""Loop-weighted canceller fits and the certified step-error bound (issue 13).

References are independent of the code under test: closed forms and mpmath for the
quadrature, python-control step responses for the rational part, and for the loop
the python-control simulation of ``.ss()`` (``fa.compare``) against the exact
fractional step response (numerical inverse Laplace transform with its own error).
"""

from __future__ import annotations

import warnings

import control
import mpmath
import numpy as np
import pytest

import fracapprox as fa
from fracapprox.loopfit._log_quadrature import log_integral
from fracapprox.loopfit._step_split import step_sup
from fracapprox.validation._comparison import default_u_t_min

T1 = np.linspace(0, 40, 4001)
T2 = np.linspace(0, 6, 6001)


def _paper_loop(G, C2, v, t):
    """``(G, C2, C1, exact closed-loop step on t)`` of a paper loop with canceller degree v."""
    C1 = fa.partial_cancel(G, v)[0]
    return G, C2, C1, fa.closed_loop(G, fa.frac(C2) * C1).step(t)


@pytest.fixture(scope="module")
def ex1():
    return _paper_loop(fa.plants.example1(), fa.pid(0.1, kd=0.5), 20, T1)


@pytest.fixture(scope="module")
def ex2():
    return _paper_loop(fa.plants.example2(), fa.pid(5, kd=2), 5, T2)


def _fit(loop, n, t, outputs=("y",), polish="auto", target=None):
    # u judged after fa.compare's default window (derived from the loop's crossover);
    # with a target the fit stops once it meets it (as choose_order's fits do)
    G, C2, C1, exact = loop
    u_t_min = default_u_t_min(G, C2, C1, t)
    a = fa.approximate(C1, order=n, loop=(G, C2), outputs=outputs, horizon=float(t[-1]),
                       u_t_min=u_t_min, loop_polish=polish, loop_target=target)
    c = fa.compare(G, C2, C1, a, t, exact=exact, u_t_min=u_t_min)
    return a, c


def _u_certified(a, c):
    """The u bound (t >= u_t_min, split into an exact rational part and a remainder) is
    above the simulated u error, up to the exact response's own error."""
    assert c.u_t_min == a.error.bound.u_t_min
    assert c.max_abs_error["u"] <= a.error.bound_u + 2 * c.exact_error["u"] + 1e-12


# ------------------------------------------------------------------ quadrature
def test_log_integral_closed_forms():
    # int_0^inf w/(1+w^2) d(ln w) = pi/2 and int w^2/(1+w^2)^2 d(ln w) = 1/2
    r = log_integral(lambda w: np.vstack([w / (1 + w**2), (w / (1 + w**2)) ** 2]), 1e-3, 1e3,
                     rtol=1e-8)
    assert r.settled
    ref = np.array([np.pi / 2, 0.5])
    assert np.all(r.upper >= ref)
    assert np.all(r.upper <= ref * (1 + 5e-3))  # tails 2x a 1e-3 piece: a bound, not equality


def test_log_integral_resonance_against_mpmath():
    z = 0.015  # Example 1's damping ratio
    r = log_integral(lambda w: np.vstack([np.abs(w / (1 - w**2 + 2j * z * w))]), 1e-4, 1e4,
                     rtol=1e-6)
    ref = float(mpmath.quad(lambda w: abs(1 / (1 - w**2 + 2j * z * w)),
                            [0, 0.9, 1, 1.1, mpmath.inf]))
    assert ref <= r.upper[0] <= ref * (1 + 1e-3)


def test_step_sup_against_python_control():
    # lightly damped pair and a real pole: sup |step| from a dense python-control response
    p = np.array([-0.2 + 3j, -0.2 - 3j, -1.5])
    r = np.array([0.4 - 0.1j, 0.4 + 0.1j, -0.7])
    num = np.real(np.poly(p[[1, 2]]) * r[0] + np.poly(p[[0, 2]]) * r[1]
                  + np.poly(p[[0, 1]]) * r[2])
    sys = control.tf(num, np.real(np.poly(p)))
    t = np.linspace(0, 60, 600001)
    ref = np.max(np.abs(control.step_response(sys, t).outputs))
    got = step_sup(p, r, tol=1e-6)
    assert ref <= got <= ref + 3e-6


# ------------------------------------------------------------- must-show targets
def test_default_u_window_matches_compare(ex1):
    # a fit and its comparison judge u over the same window by default: the loop's own
    # 2.17e-3 / wc, wc = 0.217347 rad/s the gain crossover of Example 1's loop (mpmath
    # findroot of |L(jw)| = 1 gives 0.21734737...), i.e. 0.0099840 s
    G, C2, C1, _ = ex1
    a = fa.approximate(C1, order=4, loop=(G, C2), outputs=("y",), loop_polish=False)
    assert a.info["u_t_min"] == pytest.approx(2.17e-3 / 0.21734737, rel=1e-6)
    assert a.info["u_t_min"] == default_u_t_min(G, C2, C1, T1)


def test_default_u_window_without_a_gain_crossover_is_one_value():
    # |L| < 1 at every frequency: there is no crossover, and the loop's bandwidth (|T| at
    # half its peak) stands in for wc in the fits, the bounds and compare alike. Before,
    # the fits and bounds started the u window at 48 s (the largest |T S| sat at the bottom
    # of the scan range) and compare at 5e-4 t[-1] = 0.02 s. Reference: the peak of |T| is
    # T(0) = 0.4/1.9 (L(0) = 0.4/1.5), checked on a dense grid of the test's own.
    s = fa.s
    G = (1 - s / 8) / ((s + 1) * (s + 1.5))
    C2 = fa.pid(0.4, kd=0.04)
    C1 = fa.partial_cancel(G, 2)[0]
    L = fa.frac(C2) * C1 * G
    w = np.geomspace(1e-9, 1e3, 20_000)
    mag = np.abs(L(1j * w) / (1 + L(1j * w)))
    assert np.max(np.abs(L(1j * w))) < 1  # no crossover indeed
    t = np.linspace(0, 40, 2001)
    u0 = default_u_t_min(G, C2, C1, t)
    wb = 2.17e-3 / u0
    Lb = complex(L(np.array([1j * wb]))[0])
    assert np.max(mag) <= 0.4 / 1.9 * (1 + 1e-12)
    assert abs(Lb / (1 + Lb)) == pytest.approx(0.5 * 0.4 / 1.9, rel=1e-9)
    assert wb > w[np.argmax(mag)]
    a = fa.approximate(C1, order=4, loop=(G, C2), outputs=("y",), loop_polish=False)
    assert a.info["u_t_min"] == u0
    b = fa.step_error_bound(G, C2, C1, a)
    assert b.u_t_min == u0
    # one window for a loop and the same loop at s/k (times / k)
    k = 1e3
    Gk, C2k, C1k = (fa.FracTF(fa.frac(H).num.scale_variable(1 / k),
                              fa.frac(H).den.scale_variable(1 / k)) for H in (G, C2, C1))
    assert default_u_t_min(Gk, C2k, C1k, t / k) == pytest.approx(u0 / k, rel=1e-9)


#: (example, states, outputs, tol): the targets, each met by the default (polished) fit
TARGETS = [(1, 4, ("y",), 1e-3), (1, 7, ("y",), 1e-4), (1, 7, ("y", "u"), 1e-3),
           (1, 10, ("y", "u"), 1e-4), (2, 5, ("y",), 1e-3), (2, 8, ("y",), 1e-4),
           (2, 7, ("y", "u"), 1e-3), (2, 10, ("y", "u"), 1e-4)]


@pytest.mark.parametrize("example, n, outputs, tol", TARGETS)
def test_paper_targets(ex1, ex2, example, n, outputs, tol):
    loop, t = (ex1, T1) if example == 1 else (ex2, T2)
    a, c = _fit(loop, n, t, outputs, target=tol)
    assert a.order == n and a.is_stable and a.is_minimum_phase
    assert np.all(a.zeros.real < 0)
    for o in outputs:  # y, and u after fa.compare's window, within tol
        assert c.max_abs_error[o] <= tol, (o, c.max_abs_error, a.info["polish"])
    # the certified bound is above the simulated error and within 4x of it
    assert c.max_abs_error["y"] <= a.error.bound_y <= 4 * c.max_abs_error["y"]
    _u_certified(a, c)
    if "u" in outputs:
        assert a.error.bound_u <= 4 * c.max_abs_error["u"]


def test_frequency_fit_alone_example1(ex1):
    # without the time-domain polish the loop-weighted fit meets 1e-3 with 4 states too
    a, c = _fit(ex1, 4, T1, polish=False)
    assert a.info["polish"] is None and a.is_minimum_phase
    assert c.max_abs_error["y"] <= 1e-3
    assert c.max_abs_error["y"] <= a.error.bound_y <= 4 * c.max_abs_error["y"]


def test_band_fit_bound_on_paper_loop(ex1):
    # today's band fits: the bound for all t >= 0 is above the [0, 40] s error, within 4x
    G, C2, C1, exact = ex1
    a = fa.approximate(C1, order=7, band=(7.2e-3, 1e3))
    b = fa.step_error_bound(G, C2, C1, a)
    e = fa.compare(G, C2, C1, a, T1, exact=exact).max_abs_error["y"]
    assert e <= float(b) <= 4 * e
    w, f = b.integrand
    assert w.size == f.size and np.all(f >= 0) and b.dc == 0.0


# ---------------------------------------------------------- bound never below truth
def _random_loop(rng):
    """A stable loop with a fractional canceller: plant with one RHP zero, PI or PD."""
    z = 10 ** rng.uniform(-0.5, 1.0)
    p1, p2 = 10 ** rng.uniform(-1, 1, 2)
    integ = rng.random() < 0.5
    den = np.polymul([1, p1], [1, p2])
    G = fa.FracTF(np.polymul([-1 / z, 1], [1.0]) * p1 * p2,
                  np.polymul(den, [1, 0]) if integ else den)
    v = int(rng.integers(2, 7))
    C1 = fa.partial_cancel(G, v)[0]
    k = 10 ** rng.uniform(-1.5, 0)
    C2 = fa.pid(k, kd=k * rng.uniform(0, 1)) if integ else fa.pid(k, ki=k * rng.uniform(0.05, 1))
    return G, C2, C1


def _check_random_loops(count, seed):
    rng = np.random.default_rng(seed)
    checked = 0
    while checked < count:
        G, C2, C1 = _random_loop(rng)
        cl = fa.closed_loop(G, fa.frac(C2) * C1)
        if not cl.stability.stable:
            continue
        a = fa.approximate(C1, method="lsq", order=int(rng.integers(3, 9)))
        wc = fa.loopfit.LoopData(G, C2, C1).wc
        t = np.linspace(0, 60 / wc, 3001)
        u_t_min = default_u_t_min(G, C2, C1, t)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", fa.UnstableFitWarning)
            b = fa.step_error_bound(G, C2, C1, a, u_t_min=u_t_min)
            if not np.isfinite(b.y):
                continue
            c = fa.compare(G, C2, C1, a, t, u_t_min=u_t_min)
        err = c.max_abs_error["y"]
        slack = 2 * float(np.max(c.exact_error["y"])) + 1e-9  # exact response's own error
        assert err <= b.y + slack, (G, C2, C1, a, err, b.y)
        slack_u = 2 * float(c.exact_error["u"]) + 1e-9
        assert c.max_abs_error["u"] <= b.u + slack_u, (G, C2, C1, a, c.max_abs_error, b.u)
        checked += 1


def test_bound_not_below_simulation_random_loops():
    _check_random_loops(8, seed=13)


@pytest.mark.slow
def test_bound_not_below_simulation_50_random_loops():
    _check_random_loops(50, seed=1313)


# ------------------------------------------------------------------ choose_order
def test_choose_order_by_bound_example1(ex1):
    G, C2, C1, _ = ex1
    oc = fa.choose_order(G, C2, C1, T1, 1e-3)
    # the default holds u as well as y (fit_in_loop's outputs): both simulated errors meet
    # tol, under their certified bounds
    assert oc.met
    assert oc.comparison.max_abs_error["y"] <= 1e-3
    assert oc.comparison.max_abs_error["u"] <= 1e-3
    assert oc.approximation.is_minimum_phase
    assert oc.table[-1]["bound_y"] >= oc.comparison.max_abs_error["y"]
    assert oc.table[-1]["bound_u"] >= oc.comparison.max_abs_error["u"]
    # y alone needs fewer states (0.1's simulation search needs 9 for y)
    oy = fa.choose_order(G, C2, C1, T1, 1e-3, outputs=("y",))
    assert oy.met and oy.order <= 9 and oy.order <= oc.order
    assert oy.comparison.max_abs_error["y"] <= 1e-3 <= oy.comparison.max_abs_error["u"]


# ------------------------------------------------------------------- bad input
def test_loop_fit_bad_input(ex1):
    G, C2, C1, _ = ex1
    with pytest.raises(ValueError, match="outputs"):
        fa.approximate(C1, order=5, loop=(G, C2), outputs=("z",))
    with pytest.raises(ValueError, match="method='optimal'"):
        fa.approximate(C1, method="lsq", order=5, loop=(G, C2))
    with pytest.raises(ValueError, match="weight"):
        fa.approximate(C1, order=5, loop=(G, C2), weight=np.ones(3))
    with pytest.raises(TypeError, match="pair"):
        fa.approximate(C1, order=5, loop=G)
    with pytest.raises(ValueError, match="horizon"):
        fa.approximate(C1, order=5, loop=(G, C2), horizon=-1.0)
    with pytest.raises(ValueError, match="objective"):
        fa.choose_order(G, C2, C1, T1, 1e-3, objective="fast")
    with pytest.raises(ValueError, match="polish_iterations"):
        fa.approximate(C1, order=5, loop=(G, C2), polish_iterations=0)
    # options of loop fits without a loop are refused, not ignored
    for kw in ({"horizon": 40.0}, {"polish_iterations": 5}, {"loop_target": 1e-3},
               {"loop_norm": "l1"}, {"loop_polish": False}):
        with pytest.raises(ValueError, match=f"{next(iter(kw))}.*loop=\\(G, C2\\)"):
            fa.approximate(C1, order=5, band=(1e-2, 1e2), **kw)


def test_step_error_bound_unstable_exact_loop_raises(ex1):
    G, _, C1, _ = ex1
    a = fa.approximate(C1, order=5)
    with pytest.raises(fa.UnstableSystemError, match="exact loop"):
        fa.step_error_bound(G, fa.pid(50.0, kd=20.0), C1, a)


def test_step_error_bound_refuses_a_bad_u_window(ex1):
    # a negative, zero or non-finite u window gave a negative or NaN "bound"
    G, C2, C1, _ = ex1
    a = fa.approximate(C1, order=5, band=(1e-2, 1e3))
    for bad in (-1.0, 0.0, np.nan, np.inf):
        with pytest.raises(ValueError, match="u_t_min must be a positive time"):
            fa.step_error_bound(G, C2, C1, a, u_t_min=bad)
    with pytest.raises(TypeError, match="u_t_min"):
        fa.step_error_bound(G, C2, C1, a, u_t_min="soon")
    assert fa.step_error_bound(G, C2, C1, a, u_t_min=0.05).u >= 0


def test_bound_of_a_biproper_approximated_loop():
    # README's loop: C1 ~ s^-3/4, C2 G ~ const, so T -> 0 but T_a -> k2 d / (1 + k2 d) != 0:
    # dT -> d_inf and the L1 integral diverges (the bound was inf for every order); the
    # part d_inf s / (s + wc) is split off and |d_inf| added
    s = fa.s
    G = (1 - s / 2) / (s + 1) ** 2
    C1 = fa.partial_cancel(G, 4)[0]
    C2 = fa.pid(0.5, ki=0.3, kd=0.1)
    a = fa.approximate(C1, order=6, band=(1e-2, 1e3))
    t = np.linspace(0, 20, 2001)
    c = fa.compare(G, C2, C1, a, t)
    b = fa.step_error_bound(G, C2, C1, a, horizon=20.0)
    assert np.isfinite(b.y) and c.max_abs_error["y"] <= b.y <= 4 * c.max_abs_error["y"]
    # d_inf is the jump of dy at t = 0+ (python-control's y_a(0) = D of T_a, y(0) = 0)
    assert b.y_parts["hf"] == pytest.approx(c.y_approx[0] - c.y_exact[0], rel=1e-6, abs=1e-12)


def test_residue_socp_falls_back_when_clarabel_fails(ex1, monkeypatch):
    # Clarabel's defaults fail on some well-posed residue SOCPs (a KKT system too
    # ill-conditioned for its regularisation) that other settings solve: the fit must
    # try them, not drop the candidate. A first entry that cannot converge (one
    # interior-point iteration) stands in for such a failure.
    from fracapprox.loopfit import _loop_convex as loop_convex

    G, C2, C1, _ = ex1
    ref = fa.approximate(C1, order=4, loop=(G, C2), outputs=("y",), horizon=40.0,
                         loop_polish=False)
    monkeypatch.setattr(loop_convex, "SOLVER_SETTINGS",
                        ({"max_iter": 1},) + loop_convex.SOLVER_SETTINGS[1:])
    a = fa.approximate(C1, order=4, loop=(G, C2), outputs=("y",), horizon=40.0,
                       loop_polish=False)
    solved = [h for h in a.info["history"] if "objective" in h]
    assert solved and all(h["solver_settings"] == 1 for h in solved)
    # the second settings solve the same SOCPs: the same fit to the solver's accuracy
    # (its gap tolerance 1e-8 of the objective, amplified by the iteration's few steps)
    assert a.error.bound_y == pytest.approx(ref.error.bound_y, rel=1e-4)
    assert a.is_stable and a.is_minimum_phase
    # with no settings left the fit says which failed and how
    monkeypatch.setattr(loop_convex, "SOLVER_SETTINGS", ({"max_iter": 1},))
    with pytest.raises(ValueError, match="no stable minimum-phase iterate"):
        fa.approximate(C1, order=4, loop=(G, C2), outputs=("y",), horizon=40.0,
                       loop_polish=False)


@pytest.mark.slow
def test_polish_never_loosens_a_certified_bound_and_covers_the_settling():
    # An unstable, non-minimum-phase plant whose exact loop settles slowly (a fractional
    # tail: 2 % at about 257 s): the polish sampled only [0, 4 pi / wc] = [0, 7.8 s] and
    # returned a fit whose y error at t = 65 s was 10x the unpolished one (0.076 against
    # 0.0077), kept because the larger of the two bounds (u: infinite) had not grown.
    # References: the unpolished fit's certified bounds (the same frequency fit without the
    # polish) and the settling time of fa.step_info on its own fine grid.
    G = fa.plants.unstable_nmp()
    C2 = fa.pid(-3.17, ki=-2.33, kd=-1.32, tau=0.02)
    C1 = fa.partial_cancel(G, 2)[0]
    ts = fa.step_info(fa.closed_loop(G, fa.frac(C2) * C1).T)["SettlingTime"]
    kw = dict(order=5, loop=(G, C2), outputs=("y", "u"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a0 = fa.approximate(C1, loop_polish=False, **kw)
        a = fa.approximate(C1, polish_iterations=20, **kw)
    rec = a.info["polish"]
    assert rec["horizon"] >= 1.25 * ts * (1 - 1e-3)  # one coarse sample of 2000
    assert "settling time" in rec["window"]
    for o in ("y", "u"):
        assert getattr(a.error, f"bound_{o}") <= getattr(a0.error, f"bound_{o}")
    assert a.is_stable and a.is_minimum_phase
