"""Time-domain polish of loop-weighted fits (fracapprox.loopfit._time_polish).

References are independent of the code under test: python-control's own step
responses (``forced_response`` of the python-control loop built by ``fa.compare``)
for the approximated loop, and the exact fractional loop (numerical inverse Laplace
transform with its own error estimate) on grids finer than the polish's samples.
"""

from __future__ import annotations

import warnings

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fracapprox as fa
from fracapprox.loopfit._loop_fit import loop_weighted_fit
from fracapprox.loopfit._loop_sim import approximated_loop, modal_step, step_on_grid
from fracapprox.loopfit._polish_problem import FastLoop
from fracapprox.validation._comparison import default_u_t_min

s = fa.s


@pytest.fixture(scope="module")
def g3_loop():
    """A loop not in the paper: one RHP zero, a double pole, a PID."""
    G = (1 - s / 2) / (s + 1) ** 2
    C1 = fa.partial_cancel(G, 4)[0]
    C2 = fa.pid(0.5, ki=0.3, kd=0.1)
    return G, C2, C1


def _random_stable_ss(rng):
    """A random stable SISO model drawn from ``rng`` alone (control.rss draws from numpy's
    global state, so its systems changed from run to run): real poles and lightly to well
    damped pairs over two decades, in a random basis."""
    n_real, n_pair = int(rng.integers(0, 4)), int(rng.integers(0, 3))
    blocks = [np.array([[-10 ** rng.uniform(-1, 1)]]) for _ in range(n_real)]
    for _ in range(n_pair):
        w, z = 10 ** rng.uniform(-1, 1), rng.uniform(0.02, 0.9)
        blocks.append(np.array([[-z * w, w * np.sqrt(1 - z**2)],
                                [-w * np.sqrt(1 - z**2), -z * w]]))
    if not blocks:
        blocks = [np.array([[-1.0]])]
    A = np.zeros((sum(b.shape[0] for b in blocks),) * 2)
    i = 0
    for b in blocks:
        A[i:i + b.shape[0], i:i + b.shape[0]] = b
        i += b.shape[0]
    n = A.shape[0]
    V = rng.normal(size=(n, n)) + 3 * np.eye(n)
    A = V @ A @ np.linalg.inv(V)
    D = [[rng.normal()]] if rng.random() < 0.5 else [[0.0]]
    return control.ss(A, rng.normal(size=(n, 1)), rng.normal(size=(1, n)), D)


def test_modal_step_against_python_control():
    rng = np.random.default_rng(7)
    for _ in range(20):
        sys = _random_stable_ss(rng)
        t = np.linspace(0, 30 / np.min(np.abs(sys.poles())), 2001)
        ref = control.forced_response(sys, T=t, U=np.ones_like(t)).outputs
        got = modal_step(sys, t)
        if got is None:  # near-defective A: the caller falls back to forced_response
            continue
        assert np.max(np.abs(got - ref)) <= 1e-9 * max(1.0, np.max(np.abs(ref)))


def test_modal_step_refuses_a_defective_matrix():
    jordan = control.ss([[-1.0, 1.0], [0.0, -1.0]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]])
    assert modal_step(jordan, np.linspace(0, 5, 11)) is None


def test_fast_loop_matches_python_control_loop(g3_loop):
    G, C2, C1 = g3_loop
    fast = FastLoop(G, C2)
    t = np.linspace(0, 20, 2001)
    for n in (4, 7):
        a = fa.approximate(C1, order=n, band=(1e-2, 1e3))
        ref = approximated_loop(G, C2, a)
        T, U = fast.systems(a)
        for mine, theirs in ((T, ref.T), (U, ref.U)):
            y_ref = step_on_grid(theirs, t)
            y = modal_step(mine, t)
            assert np.max(np.abs(y - y_ref)) <= 1e-10 * np.max(np.abs(y_ref))


def _errors(G, C2, C1, a, t, u_t_min):
    c = fa.compare(G, C2, C1, a, t, u_t_min=u_t_min)
    return c, c.max_abs_error["y"], c.max_abs_error["u"]


def test_polish_lowers_the_simulated_error(g3_loop):
    G, C2, C1 = g3_loop
    t_fine = np.linspace(0, 20, 40001)  # 0.5 ms: 10x finer than the polish's own samples
    u_t_min = default_u_t_min(G, C2, C1, t_fine)
    kw = dict(outputs=("y", "u"), horizon=20.0, u_t_min=u_t_min)
    a0 = loop_weighted_fit(C1, 4, (G, C2), polish=False, **kw)
    a1 = loop_weighted_fit(C1, 4, (G, C2), polish_iterations=20, **kw)
    assert a0.info["polish"] is None
    rec = a1.info["polish"]
    assert rec["kept"] and rec["error"] < rec["start"]
    assert a1.order == a0.order == 4 and a1.is_stable and a1.is_minimum_phase
    _, y0, u0 = _errors(G, C2, C1, a0, t_fine, u_t_min)
    c1, y1, u1 = _errors(G, C2, C1, a1, t_fine, u_t_min)
    assert max(y1, u1) < 0.9 * max(y0, u0)
    # the polished model keeps a certified bound: never below the simulated error
    slack = 2 * float(np.max(c1.exact_error["y"])) + 1e-12
    assert y1 <= a1.error.bound_y + slack
    assert u1 <= a1.error.bound_u + 2 * float(c1.exact_error["u"]) + 1e-12
    # the recorded unpolished bounds are those of the frequency-domain fit
    assert rec["bound_y_unpolished"] == pytest.approx(a0.error.bound_y, rel=1e-9)


def _random_loop(rng):
    z = 10 ** rng.uniform(-0.5, 1.0)
    p1, p2 = 10 ** rng.uniform(-1, 1, 2)
    G = fa.FracTF(np.array([-1 / z, 1.0]) * p1 * p2, np.polymul([1, p1], [1, p2]))
    C1 = fa.partial_cancel(G, int(rng.integers(2, 6)))[0]
    k = 10 ** rng.uniform(-1.5, 0)
    return G, fa.pid(k, ki=k * rng.uniform(0.05, 1)), C1


def test_polished_bound_not_below_simulation_random_loops():
    rng = np.random.default_rng(2026)
    checked = 0
    while checked < 3:
        G, C2, C1 = _random_loop(rng)
        if not fa.closed_loop(G, fa.frac(C2) * C1).stability.stable:
            continue
        wc = fa.loopfit.LoopData(G, C2, C1).wc
        t = np.linspace(0, 40 / wc, 8001)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            a = loop_weighted_fit(C1, 3, (G, C2), outputs=("y",), horizon=float(t[-1]),
                                  polish_iterations=10)
        c = fa.compare(G, C2, C1, a, t)
        assert a.is_stable and a.is_minimum_phase
        slack = 2 * float(np.max(c.exact_error["y"])) + 1e-12
        assert c.max_abs_error["y"] <= a.error.bound_y + slack, (G, C2, a.info["polish"])
        checked += 1


def test_polish_bad_input(g3_loop):
    G, C2, C1 = g3_loop
    with pytest.raises(ValueError, match="polish"):
        fa.approximate(C1, order=4, loop=(G, C2), loop_polish="yes")
    with pytest.raises(ValueError, match="integer-order"):
        fa.approximate(C1, order=4, loop=(G, fa.fopid(0.5, 0.3, 0.1, 0.5, 0.5)),
                       loop_polish=True)


def test_choose_order_with_polished_fits(g3_loop):
    # the polished fits are judged by their own certified bounds: never more states than
    # the frequency-domain fits, and the chosen loop meets tol in python-control
    G, C2, C1 = g3_loop
    t = np.linspace(0, 20, 2001)
    kw = dict(orders=(4, 5, 6), outputs=("y",))
    plain = fa.choose_order(G, C2, C1, t, 2.4e-3, **kw)
    polished = fa.choose_order(G, C2, C1, t, 2.4e-3, loop_polish=True, **kw)
    assert plain.met and polished.met
    assert polished.order <= plain.order  # measured: 4 against 5
    assert polished.approximation.info["polish"] is not None
    assert polished.comparison.max_abs_error["y"] <= polished.table[-1]["bound_y"] <= 2.4e-3


def _scaled(T, k: float) -> fa.FracTF:
    """``T(s / k)``."""
    T = fa.frac(T)
    return fa.FracTF(T.num.scale_variable(1.0 / k), T.den.scale_variable(1.0 / k))


@pytest.fixture(scope="module")
def g3_polished(g3_loop):
    G, C2, C1 = g3_loop
    a = loop_weighted_fit(C1, 4, (G, C2), outputs=("y",), horizon=20.0, polish_iterations=8)
    return a, a.info["polish"]


@settings(max_examples=4, deadline=None)
@given(lk=st.floats(min_value=-4.0, max_value=4.0, allow_nan=False))
def test_polish_is_scale_invariant(g3_loop, g3_polished, lk):
    # s -> s/k with times t/k: y_k(t/k) = y(t), so the polish (samples, phase grid,
    # forward-difference steps, trust region) must take the same steps and reach the same
    # sampled error; the poles move to k p
    k = 10.0**lk
    G, C2, C1 = g3_loop
    ref, rec = g3_polished
    a = loop_weighted_fit(_scaled(C1, k), 4, (_scaled(G, k), _scaled(C2, k)), outputs=("y",),
                          horizon=20.0 / k, polish_iterations=8)
    got = a.info["polish"]
    assert got["start"] == pytest.approx(rec["start"], rel=1e-6)
    assert got["error"] == pytest.approx(rec["error"], rel=1e-5)
    np.testing.assert_allclose(np.sort(a.poles.real), k * np.sort(ref.poles.real), rtol=1e-4)


def test_fractional_controller_skips_the_polish_and_says_so(g3_loop):
    G, _, C1 = g3_loop
    C2 = fa.fopid(0.5, 0.3, 0.1, 0.5, 0.5)
    a = fa.approximate(C1, order=4, loop=(G, C2), outputs=("y",), horizon=20.0)
    assert a.info["polish"]["kept"] is False
    assert "fractional" in a.info["polish"]["skipped"]
    assert a.is_stable and a.is_minimum_phase


def test_polish_reports_each_output_in_any_order(g3_loop):
    # outputs given u first: the per-output errors still belong to their outputs
    G, C2, C1 = g3_loop
    a = loop_weighted_fit(C1, 4, (G, C2), outputs=("u", "y"), horizon=20.0,
                          polish_iterations=3)
    c = fa.compare(G, C2, C1, a, np.linspace(0, 20, 40001))
    per = a.info["polish"]["errors"]
    for o in ("y", "u"):
        assert per[o] == pytest.approx(c.max_abs_error[o], rel=1e-2), (o, per, c.max_abs_error)


# ------------------------------------------------------- non-finite values, rounding noise
def _polish_start(g3_loop, outputs=("y", "u")):
    """A frequency-domain loop fit of the G3 loop (order 4) and the polish's arguments."""
    G, C2, C1 = g3_loop
    a = loop_weighted_fit(C1, 4, (G, C2), outputs=outputs, horizon=20.0, polish=False)
    kw = dict(outputs=outputs, horizon=20.0, u_t_min=a.info["u_t_min"], wc=a.info["loop_wc"])
    return a, kw


@pytest.fixture(scope="module")
def g3_start(g3_loop):
    return _polish_start(g3_loop)


def test_polish_survives_non_finite_values(g3_loop, g3_start, monkeypatch):
    # inf and NaN injected into the sampled errors of every third simulation and into the
    # phase of every fifth model: the polish must neither raise nor keep such a model
    from fracapprox.loopfit import _polish_problem as polish_problem
    from fracapprox.loopfit import _time_polish as time_polish

    G, C2, C1 = g3_loop
    a, kw = g3_start
    calls = {"e": 0, "q": 0}
    errors, phase = polish_problem.Problem.errors, time_polish._phase

    def bad_errors(self, model, rows=None):
        e = errors(self, model, rows)
        calls["e"] += 1
        if e is not None and calls["e"] > 1 and calls["e"] % 3 == 0:
            e = e.copy()
            e[calls["e"] % e.size] = np.inf if calls["e"] % 2 else np.nan
        return e

    def bad_phase(model, jw, c1):
        q = phase(model, jw, c1)
        calls["q"] += 1
        if calls["q"] % 5 == 0:
            q = q.copy()
            q[::7] = np.nan
        return q

    monkeypatch.setattr(polish_problem.Problem, "errors", bad_errors)
    monkeypatch.setattr(time_polish, "_phase", bad_phase)
    b, rec = time_polish.polish_in_time(a, C1, G, C2, iterations=6, **kw)
    assert rec["frozen"] + rec["rejected"] > 0, rec
    assert np.isfinite(rec["error"]) and rec["error"] <= rec["start"]
    assert b.is_stable and b.is_minimum_phase
    assert np.all(np.isfinite(b.poles)) and np.all(np.isfinite(b.residues))


def test_polish_numerical_failure_keeps_the_best_model(g3_loop, g3_start, monkeypatch):
    # a QP that fails outright (here: LinAlgError from the third call on) ends the polish
    # with the best model so far and says why
    from fracapprox.loopfit import _time_polish as time_polish

    G, C2, C1 = g3_loop
    a, kw = g3_start
    qp, calls = time_polish._qp, {"n": 0}

    def failing_qp(*args):
        calls["n"] += 1
        if calls["n"] >= 3:
            raise np.linalg.LinAlgError("injected")
        return qp(*args)

    monkeypatch.setattr(time_polish, "_qp", failing_qp)
    b, rec = time_polish.polish_in_time(a, C1, G, C2, iterations=10, **kw)
    assert "numerical failure" in rec["stopped"] and "injected" in rec["stopped"]
    assert rec["error"] <= rec["start"] and b.is_stable and b.is_minimum_phase


def test_loop_fit_with_a_failing_polish_still_returns_a_certified_fit(g3_loop, monkeypatch):
    from fracapprox.loopfit import _time_polish as time_polish

    G, C2, C1 = g3_loop

    def nan_qp(*args):
        return None  # the solver never solves: every step rejected

    monkeypatch.setattr(time_polish, "_qp", nan_qp)
    a = loop_weighted_fit(C1, 4, (G, C2), outputs=("y",), horizon=20.0, polish_iterations=5)
    rec = a.info["polish"]
    assert rec["kept"] is False and "trust region" in rec["stopped"]
    assert a.is_stable and a.is_minimum_phase and np.isfinite(a.error.bound_y)


def test_polish_does_not_follow_rounding(g3_loop, g3_start):
    # the start perturbed at the level of rounding (1e-13 relative, about what another
    # BLAS kernel changes): the polish must end at the same error, far within 1e-4; a
    # polish whose decisions sit at the noise level (an LP vertex, accept on any decrease,
    # a step budget in mid-creep) ended 1-2 % apart from such starts
    from fracapprox.approx._result import Approximation
    from fracapprox.loopfit._time_polish import polish_in_time

    G, C2, C1 = g3_loop
    a, kw = g3_start
    rng = np.random.default_rng(11)
    jig = Approximation.from_pole_residue(
        a.poles * (1 + 1e-13 * rng.standard_normal()), a.residues * (1 + 1e-13),
        a.direct, band=a.band, method="loop", warn=False,
        info={"relative_degree": a.info["relative_degree"]})
    # 40 steps: the budget stops both mid-way, where a polish that follows rounding drifts
    _, r0 = polish_in_time(a, C1, G, C2, iterations=40, **kw)
    _, r1 = polish_in_time(jig, C1, G, C2, iterations=40, **kw)
    assert r0["error"] < 0.9 * r0["start"]
    for o in ("y", "u"):
        assert r1["errors"][o] == pytest.approx(r0["errors"][o], rel=1e-4), (r0, r1)


def test_example1_order6_polish_does_not_raise():
    # the reported crash: Example 1 (v = 20, C2 = 0.1 + 0.5 s), y and u, order 6, horizon
    # 40 s raised "A_ub must not contain values inf, nan" from an infinite Jacobian entry
    G = fa.plants.example1()
    C1 = fa.partial_cancel(G, 20)[0]
    C2 = fa.pid(0.1, kd=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        a = loop_weighted_fit(C1, 6, (G, C2), horizon=40.0, polish_iterations=12)
    assert a.is_stable and a.is_minimum_phase and np.isfinite(a.error.bound_y)
    assert a.info["polish"]["error"] <= a.info["polish"]["start"]


def test_polish_that_grows_the_certified_bound_is_not_kept(g3_loop, monkeypatch):
    # the polish sees samples of [0, horizon]; the certificate covers every t: a polished
    # model whose recomputed bound is larger than the start's must not be returned (here
    # the polished model's bound is made 10x the true one)
    from dataclasses import replace

    from fracapprox.loopfit import _loop_fit as loop_fit

    G, C2, C1 = g3_loop
    real, calls = loop_fit.loop_error_bound, {"n": 0}

    a0 = loop_weighted_fit(C1, 4, (G, C2), outputs=("y",), horizon=20.0, polish=False)
    # the polished model is the one bound after the rounds: count the rounds' bounds first
    n_rounds = sum(1 for h in a0.info["history"] if "round" in h)
    calls["n"] = 0

    def polished_only(ld, a, **kw):
        b = real(ld, a, **kw)
        calls["n"] += 1
        return replace(b, y=10 * b.y, u=10 * b.u) if calls["n"] > n_rounds else b

    monkeypatch.setattr(loop_fit, "loop_error_bound", polished_only)
    a = loop_weighted_fit(C1, 4, (G, C2), outputs=("y",), horizon=20.0, polish_iterations=5)
    rec = a.info["polish"]
    assert rec["kept"] is False and "exceeds the unpolished" in rec["not_kept"]
    np.testing.assert_allclose(np.sort_complex(a.poles), np.sort_complex(a0.poles), rtol=1e-12)
    assert a.error.bound_y == pytest.approx(a0.error.bound_y, rel=1e-12)


def test_qp_without_unreachable_phase_rows_has_the_same_solution():
    # the phase rows that no step in the box can violate are left out of the QP: on
    # random QPs (rows near and far from their margin) the solution must not change
    from fracapprox.loopfit._time_polish import _qp, _reachable

    rng = np.random.default_rng(5)
    for _ in range(20):
        m, nr, nq = 6, 40, 120
        Js = rng.normal(size=(nr, m)) / m
        er = rng.normal(size=nr) * 0.3
        Qs = rng.normal(size=(nq, m)) * 0.05
        slack = rng.uniform(0.0, 1.0, nq) ** 3  # many rows far from their margin
        H = np.diag(rng.uniform(0.1, 1.0, m))
        lo, hi = -np.full(m, 2.0), np.full(m, 2.0)
        full = _qp(H, Js, er, Qs, slack, [], [], lo, hi)
        near = _reachable(Qs, slack, lo, hi)
        assert 0 < np.count_nonzero(near) < nq
        part = _qp(H, Js, er, Qs[near], slack[near], [], [], lo, hi)
        assert full is not None and part is not None
        np.testing.assert_allclose(part[0], full[0], atol=1e-6)
        # and the rows left out hold at the solution
        assert np.all(slack[~near] + Qs[~near] @ full[0] >= 0)


def test_peak_vertex_is_exact_for_a_parabola_and_smooth_for_a_moving_peak():
    # the refined peak of samples of a parabola is its vertex (closed form), and the
    # refined peak of a cosine bump sampled as it moves is continuous where the sampled
    # maximum has kinks: a step in the peak's position of a tenth of a sample changes the
    # sampled maximum by a kink-sized jump in slope, the vertex by O(h^4)
    from fracapprox.loopfit._time_polish import _peaks, _refine, _vertex

    rng = np.random.default_rng(3)
    for _ in range(50):
        t0, c, k = rng.uniform(-0.5, 0.5), rng.uniform(0.5, 2.0), rng.uniform(0.1, 3.0)
        sign = rng.choice([-1.0, 1.0])
        vals = sign * (c - k * (np.array([-1.0, 0.0, 1.0]) - t0) ** 2)
        P, W = _vertex(*vals)
        assert P == pytest.approx(sign * c, rel=1e-12)
        assert W.sum() == pytest.approx(1.0, rel=1e-12)  # a shift of all samples shifts P
    h = 0.01
    t = np.arange(-1.0, 1.0 + h / 2, h)
    ends = np.array([0, t.size])
    sampled, refined = [], []
    for s0 in np.linspace(0.0, 3 * h, 61):  # the peak passes three samples
        e = np.cos(3.0 * (t - s0)) * 1e-3
        pk = _peaks(e, ends)
        r, _ = _refine(e, pk)
        sampled.append(np.max(np.abs(e)))
        refined.append(np.max(np.abs(r)))
    sampled, refined = np.array(sampled), np.array(refined)
    # true peak height 1e-3: the vertex is within (3h)^4/... of it, the samples are not
    assert np.max(np.abs(refined - 1e-3)) <= 1e-3 * (3 * h) ** 4
    assert np.max(np.abs(sampled - 1e-3)) >= 1e-3 * (3 * h) ** 2 / 10


def test_refined_jacobian_matches_differences_of_the_refined_errors():
    # chain rule through the vertex against central differences of the refined peak
    from fracapprox.loopfit._time_polish import _peaks, _refine, _refined_jacobian

    t = np.linspace(0.0, 1.0, 101)
    ends = np.array([0, t.size])

    def errors(x):
        return x[0] * np.exp(-((t - x[1]) ** 2) / 0.01)

    x = np.array([1.3, 0.4321])
    e = errors(x)
    pk = _peaks(e, ends)
    J = np.column_stack([(errors(x + d) - errors(x - d)) / 2e-6
                         for d in (np.array([1e-6, 0.0]), np.array([0.0, 1e-6]))])
    rows = np.ones(t.size, dtype=bool)
    Jr = _refined_jacobian(J, rows, pk, _refine(e, pk)[1])
    for j, d in enumerate((np.array([1e-6, 0.0]), np.array([0.0, 1e-6]))):
        fd = (_refine(errors(x + d), pk)[0] - _refine(errors(x - d), pk)[0]) / 2e-6
        np.testing.assert_allclose(Jr[pk, j], fd[pk], rtol=1e-5, atol=1e-9)
