"""Tests of fracapprox.design / objectives / robustness (issue 7).

References are independent of the code under test: the paper's designs
(v = 20 with 0.1 + 0.5 s; v = 5 with 5 + 2 s, Merrikh-Bayat & Bayat Section III)
re-built here from the core API (partial_cancel / canceller, pid, closed_loop,
step_info, peak_effort) and scored on a finer grid with our own quadrature;
closed forms for the metrics; python-control for integer-order loops.
"""

from __future__ import annotations

import math
import warnings

import control
import numpy as np
import pytest

import fracapprox as fa
from fracapprox.responses._characteristics import step_fractions
from fracapprox.tuning._objectives import step_metrics, time_grid

H1, H2 = 60.0, 10.0  # the documented horizons of Example 1 and 2


def _ref_metrics(G, C, horizon):
    """Exact step metrics from the core API on a grid 4x finer than design's (own quadrature)."""
    t = np.union1d(np.linspace(0, horizon, 4801), np.geomspace(0.01, 1.0, 400))
    cl = fa.closed_loop(G, C)
    assert cl.stability.stable
    r = cl.step(t)
    e = np.abs(1 - r.outputs["y"])
    # the design metrics' definitions (fractions, interpolated crossings), not fa.step_info's
    info = step_fractions(t, r.outputs["y"], final_value=1.0)
    return {
        "itae": float(np.trapezoid(t * e, t)),
        "iae": float(np.trapezoid(e, t)),
        "undershoot": info["undershoot"],
        "overshoot": info["overshoot"],
        "settling_time": info["settling_time"],
        "peak_u": fa.peak_effort(t, r.outputs["u"])[0],
    }


def _pd_from_params(d):
    """C2 rebuilt from the formula kp + kd s, compared with d.C2 at test points."""
    s = np.array([0.3j, 2.0 + 1j, 40j, 1e3j])
    kp, kd = d.params["kp"], d.params["kd"]
    np.testing.assert_allclose(d.C2(s), kp + kd * s, rtol=1e-13)
    return fa.pid(kp, kd=kd)


@pytest.fixture(scope="module")
def paper1():
    G = fa.plants.example1()
    C1, _ = fa.partial_cancel(G, 20)
    return G, _ref_metrics(G, fa.pid(0.1, kd=0.5) * C1, H1)


@pytest.fixture(scope="module")
def paper2():
    G = fa.plants.example2()
    C1, _ = fa.partial_cancel(G, 5)
    return G, _ref_metrics(G, fa.pid(5.0, kd=2.0) * C1, H2)


# --- must show: the search beats the paper -----------------------------------------------------

def _check_beats(d, G, ref, horizon):
    assert d.feasible
    assert len(d.v) == len(fa.nmp_zeros(G))
    C1 = fa.canceller(fa.nmp_zeros(G), d.v)  # independent canceller from the zeros
    got = _ref_metrics(G, _pd_from_params(d) * C1, horizon)
    # the improvement, on the independent evaluation
    assert got["itae"] < 0.98 * ref["itae"]
    assert got["settling_time"] < ref["settling_time"]
    assert got["undershoot"] <= 0.01
    assert got["peak_u"] <= ref["peak_u"]
    # the design's own metrics agree with the independent evaluation
    for k in ("itae", "iae"):
        assert d.metrics[k] == pytest.approx(got[k], rel=2e-3)
    for k in ("undershoot", "overshoot", "peak_u"):
        assert d.metrics[k] == pytest.approx(got[k], rel=2e-3, abs=2e-5)
    assert d.metrics["settling_time"] == pytest.approx(got["settling_time"], rel=2e-3)
    return got


def test_example1_search_beats_paper(paper1):
    G, ref = paper1
    # reference figures of the paper's loop (exact, horizon 60 s): ITAE ~ 40.6, settling ~ 30.4 s
    assert ref["undershoot"] < 0.01 and 29 < ref["settling_time"] < 32
    d = fa.design(G, "pd", v_values=(10, 20), objective="itae",
                  constraints={"undershoot": 0.009, "peak_u": 0.99 * ref["peak_u"]},
                  maxfev=25, polish_maxfev=30)
    assert d.horizon == H1
    _check_beats(d, G, ref, H1)


def test_example2_search_beats_paper(paper2):
    G, ref = paper2
    # the paper's Example 2 design has a visible undershoot (~4.7 %) and settles in ~3.6 s
    assert 0.03 < ref["undershoot"] < 0.06 and 3 < ref["settling_time"] < 4.5
    # 0.0099: 1 % of the bound as margin for the independent re-evaluation on a finer grid
    d = fa.design(G, "pd", v_values=(2, 3), dissimilar=False,
                  constraints={"undershoot": 0.0099, "peak_u": 0.99 * ref["peak_u"]},
                  maxfev=40, polish_maxfev=40)
    assert d.horizon == H2
    _check_beats(d, G, ref, H2)


def test_dissimilar_degrees_are_searched(paper2):
    """maxfev=0 (only the seed gains per tuple): the coordinate search visits dissimilar tuples
    and keeps the best; the paper's gains win among the seeds, so tuples compare at equal C2."""
    G, _ = paper2
    d = fa.design(G, "pd", v_values=(4, 5, 6), constraints={"undershoot": None},
                  maxfev=0, polish_maxfev=0)
    tuples = {c.v for c in d.history}
    assert any(len(set(v)) > 1 for v in tuples)
    assert d.feasible and d.params == {"kp": 5.0, "kd": 2.0}
    zs = fa.nmp_zeros(G)
    got = _ref_metrics(G, fa.pid(5.0, kd=2.0) * fa.canceller(zs, d.v), H2)
    for vu in (4, 5, 6):  # beats every uniform degree with the same gains, independently scored
        uni = _ref_metrics(G, fa.pid(5.0, kd=2.0) * fa.canceller(zs, vu), H2)
        assert got["itae"] <= uni["itae"] * (1 + 1e-3)


# --- stability first, constraints, controllers ------------------------------------------------

def test_unstable_candidates_are_rejected_not_simulated(monkeypatch):
    G = fa.plants.example1()
    C = fa.pid(0.3, kd=3.0) * fa.canceller(fa.nmp_zeros(G), 20)
    assert not fa.stability(fa.closed_loop(G, C).T).stable  # independent: this loop is unstable
    calls = []
    orig = fa.ClosedLoop.step

    def counting(self, t, *a, **k):
        calls.append((len(t), fa.stability(self.T).stable))  # independent stability test
        return orig(self, t, *a, **k)

    from fracapprox.tuning import _evaluator as evaluator

    coarse_calls = []
    orig_y = evaluator._StepY.__call__

    def counting_y(self, t):  # the screening step (y only, coarse grid)
        coarse_calls.append((len(t), fa.stability(self.cl.T).stable))
        return orig_y(self, t)

    monkeypatch.setattr(fa.ClosedLoop, "step", counting)
    monkeypatch.setattr(evaluator._StepY, "__call__", counting_y)
    d = fa.design(G, "pd", v=20, start={"kp": 0.3, "kd": 3.0}, maxfev=0, polish_maxfev=0,
                  constraints={"undershoot": None})
    status = [c.status for c in d.history]
    assert "unstable" in status and "ok" in status
    # one exact simulation per stable candidate on its grid (plus one short call refining
    # its extrema), none for the unstable ones (the start, evaluated first to scale the penalty,
    # is unstable here, so it adds no simulation either)
    assert all(stable for _, stable in calls + coarse_calls)
    fine = [c.status for c in d.history if c.grid == "fine"]
    coarse = [c.status for c in d.history if c.grid == "coarse"]
    assert sum(n > 1000 for n, _ in calls) == fine.count("ok")
    assert sum(n > 200 for n, _ in coarse_calls) == coarse.count("ok")
    C1 = fa.canceller(fa.nmp_zeros(G), 20)
    for c in d.history:
        st = fa.stability(fa.closed_loop(G, fa.pid(c.params["kp"], kd=c.params["kd"]) * C1).T)
        assert st.stable == (c.status == "ok")
        assert (c.metrics is None) == (c.status == "unstable")


def test_degrees_past_the_canceller_limit_are_skipped_not_fatal():
    # Example 2 has three zeros: v = 25 each is 25**3 = 15625 products of terms, more than
    # partial_cancel accepts; the default v_values contain 25, so the search must skip it
    from fracapprox.exact._cancellation import MAX_CANCELLER_TERMS

    G = fa.plants.example2()
    assert 25 ** 3 > MAX_CANCELLER_TERMS
    with pytest.raises(ValueError, match="MAX_CANCELLER_TERMS"):
        fa.partial_cancel(G, 25)
    d = fa.design(G, "pd", v_values=(2, 25), maxfev=2, polish_maxfev=0, dissimilar=False)
    big = [c for c in d.history if c.v == (25, 25, 25)]
    assert big and all(c.status == "skipped" and c.metrics is None for c in big)
    assert d.v == (2, 2, 2)


def test_all_unstable_raises():
    G = fa.plants.example1()
    with pytest.raises(ValueError, match="unstable"):
        fa.design(G, "pd", v=20, start={"kp": 1e3, "kd": 1e3}, maxfev=0, polish_maxfev=0)


@pytest.mark.filterwarnings("ignore::fracapprox.AccuracyWarning")  # (tiny gains: unsettled)
def test_infeasible_constraints_warn():
    G = fa.plants.example1()
    with pytest.warns(fa.InfeasibleDesignWarning, match="constraints"):
        d = fa.design(G, "pd", v=20, constraints={"peak_u": 1e-6}, maxfev=4, polish_maxfev=0)
    assert not d.feasible and d.metrics["peak_u"] > 1e-6


def _phase_margin_ref(L):
    """Phase margin (deg) from the gain crossover found by brentq on |L(jw)| = 1 (one crossing)."""
    from scipy.optimize import brentq

    w = np.logspace(-4, 3, 4001)
    idx = np.nonzero(np.diff(np.sign(np.abs(L(1j * w)) - 1)))[0]
    assert idx.size == 1
    wc = brentq(lambda x: abs(L(1j * x)) - 1, w[idx[0]], w[idx[0] + 1], xtol=1e-14)
    return (180 + np.degrees(np.angle(L(1j * wc)))) % 360


def test_phase_margin_constraint_binds_and_is_exact():
    """The paper's loop has a ~70 deg phase margin, so a 75 deg bound makes the start infeasible:
    the result must meet it, checked from the crossover found independently."""
    G = fa.plants.example1()
    C1 = fa.canceller(fa.nmp_zeros(G), 20)
    assert _phase_margin_ref(fa.pid(0.1, kd=0.5) * C1 * G) < 75.0
    d = fa.design(G, "pd", v=20, constraints={"phase_margin": 75.0}, maxfev=6, polish_maxfev=0)
    pm = _phase_margin_ref(_pd_from_params(d) * C1 * G)
    assert d.feasible and pm >= 75.0
    assert d.metrics["phase_margin"] == pytest.approx(pm, rel=1e-9)
    for c in d.history:
        if c.status == "ok" and c.metrics["phase_margin"] < 75.0:
            assert not c.feasible


@pytest.mark.parametrize("objective", ["settling_time", "iae"])
def test_other_objectives_and_overshoot_bound(objective):
    """objective= selects the metric minimised among the feasible candidates; the overshoot
    bound (5 %, the paper's loop has 6.9 %) holds on an independent re-evaluation."""
    G = fa.plants.example1()
    d = fa.design(G, "pd", v=20, objective=objective, constraints={"overshoot": 0.05},
                  maxfev=12, polish_maxfev=0)
    assert d.feasible and d.objective == objective
    feasible = [c for c in d.history if c.feasible]
    assert d.metrics[objective] == min(c.metrics[objective] for c in feasible)
    assert any(not c.feasible for c in d.history)  # the start (overshoot 6.9 %) is not
    got = _ref_metrics(G, _pd_from_params(d) * fa.canceller(fa.nmp_zeros(G), 20), H1)
    assert got["overshoot"] <= 0.05 and got["undershoot"] <= 0.01
    assert d.metrics[objective] == pytest.approx(got[objective], rel=2e-3)


def test_fopid_orders_are_exact_and_commensurate():
    G = fa.plants.example1()
    d = fa.design(G, "fopid", v=20, maxfev=8, polish_maxfev=0)
    p = d.params
    for k in ("lam", "mu"):
        assert isinstance(p[k], type(fa.frac(1).exponents[0]))  # Fraction
        assert (p[k] * 20).denominator == 1  # multiples of 1/20 (lcm(v) = 20 >= 10)
    s = np.array([0.5j, 3 + 4j, 100j])
    ref = p["kp"] + p["ki"] * s ** (-float(p["lam"])) + p["kd"] * s ** float(p["mu"])
    np.testing.assert_allclose(d.C2(s), ref, rtol=1e-12)


def test_pid_design_integer_order_loop_against_python_control():
    """v = 1 (no cancellation) gives an integer-order loop: check metrics against python-control."""
    G = fa.plants.example1()
    d = fa.evaluate_design(G, 1, {"kp": 0.02, "ki": 0.0005, "kd": 0.02}, "pid")
    kp, ki, kd = 0.02, 0.0005, 0.02
    Gc = control.tf([-4.906, -0.5884, 335.17], [1.0, 0.55437, 139.6, 27.91, 0.0])
    Cc = control.tf([kd, kp, ki], [1.0, 0.0])
    T = control.feedback(Cc * Gc, 1)
    t = np.linspace(0, H1, 12001)
    y = control.step_response(T, T=t).outputs
    e = np.abs(1 - y)
    assert d.metrics["itae"] == pytest.approx(np.trapezoid(t * e, t), rel=1e-3)
    assert d.metrics["iae"] == pytest.approx(np.trapezoid(e, t), rel=1e-3)
    assert d.metrics["overshoot"] == pytest.approx(max(0.0, y.max() - 1), rel=1e-3, abs=1e-5)


# --- metrics against closed forms -----------------------------------------------------------

def test_step_metrics_closed_form():
    # y = 1 - exp(-t): ITAE = 1 - (1 + H) e^-H, IAE = 1 - e^-H, 2 % settling = ln 50
    H = 12.0
    t, uni = time_grid(H)
    y = 1 - np.exp(-t)
    u = 2 * np.exp(-3 * t)  # peak over t >= H/6000 = 0.002 s (the window start) is u(0.002)
    m = step_metrics(t, y, u, uni)
    assert m["itae"] == pytest.approx(1 - (1 + H) * math.exp(-H), rel=1e-4)
    assert m["iae"] == pytest.approx(1 - math.exp(-H), rel=1e-4)
    assert m["itae_error"] < 1e-4 and abs(m["itae"] - (1 - (1 + H) * math.exp(-H))) < 3 * (
        m["itae_error"] + 1e-12)
    assert m["settling_time"] == pytest.approx(math.log(50), rel=1e-4)
    assert m["undershoot"] == 0 and m["overshoot"] == 0
    assert m["peak_u"] == pytest.approx(2 * math.exp(-3 * 0.002), rel=1e-12)
    assert m["peak_u_time"] == pytest.approx(0.002, rel=1e-15)  # u decreases: window edge
    m3 = step_metrics(t, y, t * np.exp(-t), uni)  # t e^-t peaks at t = 1 (on the grid)
    assert m3["peak_u_time"] == pytest.approx(1.0, abs=1e-12)
    assert m3["peak_u"] == pytest.approx(math.exp(-1), rel=1e-12)
    # never settling inside the window: inf, not nan
    m2 = step_metrics(t, 1 - np.exp(-t / 10), u, uni)
    assert m2["settling_time"] == math.inf


# --- robustness ---------------------------------------------------------------------------------

def test_robustness_misknown_zero_matches_manual_loop():
    d = fa.paper_design(1)
    rows = fa.robustness(d, zero_errors=(0.0, -0.1, 0.1))
    assert [r.label for r in rows] == ["nominal", "z -10%", "z +10%"]
    assert rows[0].metrics["itae"] == pytest.approx(d.metrics["itae"], rel=1e-12)
    G = fa.plants.example1()
    z = fa.nmp_zeros(G)[0]
    for r, delta in zip(rows[1:], (-0.1, 0.1)):
        C = fa.pid(0.1, kd=0.5) * fa.canceller(z * (1 + delta), 20)  # plant keeps its true zero
        st = fa.stability(fa.closed_loop(G, C).T)
        assert r.stable == st.stable and r.stability_margin == pytest.approx(st.margin)
        ref = _ref_metrics(G, C, H1)
        assert r.metrics["undershoot"] == pytest.approx(ref["undershoot"], rel=2e-3)
        assert r.metrics["settling_time"] == pytest.approx(ref["settling_time"], rel=2e-3)


def test_robustness_reports_unstable_without_simulating():
    # the paper's loop has a ~9.4 dB gain margin: a plant gain x40 destabilises it
    G = fa.plants.example1()
    d = fa.evaluate_design(G, 20, {"kp": 0.1, "kd": 0.5})
    bad = {"gain x40": fa.FracTF(list(40 * np.array([-4.906, -0.5884, 335.17])),
                                 [1.0, 0.55437, 139.6, 27.91, 0.0])}
    (row,) = fa.robustness(d, bad)
    assert not fa.stability(fa.closed_loop(bad["gain x40"], d.C).T).stable
    assert row.kind == "plant" and not row.stable and row.metrics is None


def test_perturb_mode_moves_the_flexible_pair():
    G = fa.plants.example1()
    Gp = fa.perturb_mode(G, wn_scale=1.2, zeta_scale=0.8)
    den = np.array([1.0, 0.55437, 139.6, 27.91, 0.0])
    r = np.roots(den)
    p = r[np.argmax(r.imag)]
    wn, zeta = abs(p), -p.real / abs(p)
    rp = fa.poles(fa.FracTF(1.0, Gp.den))
    pp = rp[np.argmax(rp.imag)]
    assert abs(pp) == pytest.approx(1.2 * wn, rel=1e-9)
    assert -pp.real / abs(pp) == pytest.approx(0.8 * zeta, rel=1e-9)
    # low-frequency behaviour (lim s G(s)) unchanged
    s0 = 1e-7
    assert (s0 * Gp(s0)).real == pytest.approx((s0 * G(s0)).real, rel=1e-6)


# --- bad input ----------------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, exc, match", [
    ({"controller": "lqr"}, ValueError, "controller"),
    ({"objective": "ise"}, ValueError, "objective"),
    ({"constraints": {"bogus": 1}}, ValueError, "constraints"),
    ({"constraints": {"undershoot": -0.1}}, ValueError, "undershoot"),
    ({"constraints": [0.01]}, TypeError, "constraints"),
    ({"v": 0}, ValueError, "v"),
    ({"v": (2, 3)}, ValueError, "one degree per"),
    ({"v_values": ()}, ValueError, "v_values"),
    ({"maxfev": -1}, ValueError, "maxfev"),
    ({"start": {"kp": 1.0}}, ValueError, "start"),
    ({"start": {"kp": 1.0, "kd": 1.0, "ki": 1.0}}, ValueError, "start"),
    ({"start": {"kp": -1.0, "kd": 1.0}}, ValueError, "start"),
])
def test_design_bad_input(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        fa.design(fa.plants.example1(), **kwargs)


def test_design_other_plant_needs_start_and_horizon():
    G = fa.FracTF([-1.0, 2.0], [1.0, 3.0, 2.0, 0.0])  # zero at s = 2
    with pytest.raises(ValueError, match="start"):
        fa.design(G)
    # the default horizon scales with the start's settling time: an unstable start has none
    with pytest.raises(ValueError, match="horizon: the starting loop is unstable"):
        fa.design(G, start={"kp": 5.0, "kd": 0.1})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        d = fa.design(G, v=3, start={"kp": 0.3, "kd": 0.05}, horizon=30.0, maxfev=10,
                      polish_maxfev=0, constraints={"undershoot": None})
    assert d.v == (3,) and d.metrics["itae"] > 0


def test_robustness_bad_input():
    d = fa.paper_design(1)
    with pytest.raises(ValueError, match="zero_errors"):
        fa.robustness(d)
    with pytest.raises(ValueError, match="zero_errors"):
        fa.robustness(d, zero_errors=(-1.5,))
    with pytest.raises(ValueError, match="wn_scale"):
        fa.perturb_mode(d.G, wn_scale=0)


# --- CLI ------------------------------------------------------------------------------------

def test_cli_design_prints_paper_and_found(capsys):
    from fracapprox.cli import main

    rc = main(["--quiet", "design", "--example", "1", "--v", "20", "--maxfev", "4",
               "--polish-maxfev", "0"])
    out = capsys.readouterr().out
    assert rc == 0
    lines = out.splitlines()
    assert lines[1].startswith("paper") and "kp=0.1, kd=0.5" in lines[1]
    assert lines[2].startswith("found") and "v=(20,)" in lines[2]
    assert main(["--quiet", "design"]) == 2
    assert "exactly one of --example" in capsys.readouterr().err


def test_evaluate_design_keeps_exact_orders_and_checks_params():
    from fractions import Fraction

    G = fa.plants.example1()
    # v = 5: the search grid of the orders is 1/10; 1/4 is off it and must be kept exactly
    p = {"kp": 0.05, "ki": 0.001, "lam": Fraction(1, 4), "kd": 0.1, "mu": 0.9}
    d = fa.evaluate_design(G, 5, p, "fopid")
    assert d.params["lam"] == Fraction(1, 4) and d.params["mu"] == Fraction(9, 10)
    ref = _ref_metrics(G, fa.fopid(0.05, 0.001, Fraction(1, 4), 0.1, Fraction(9, 10))
                       * fa.canceller(fa.nmp_zeros(G), 5), H1)
    assert d.metrics["itae"] == pytest.approx(ref["itae"], rel=2e-3)
    assert d.metrics["undershoot"] == pytest.approx(ref["undershoot"], rel=2e-3)
    with pytest.raises(ValueError, match="C2params"):
        fa.evaluate_design(G, 20, {"kp": 0.1}, "pd")
    with pytest.raises(fa.UnstableSystemError):
        fa.evaluate_design(G, 20, {"kp": 0.3, "kd": 3.0})


def test_search_is_invariant_to_the_plant_gain():
    """Regression: the cache keyed parameters by 12 *decimals*, so for a plant with gain 1e12
    (gains ~1e-13) every candidate hit one entry and the search silently stopped at the start.
    k G with C2 / k is the same loop, so the search must find the same design up to the scale."""
    G = fa.FracTF([-1.0, 2.0], [1.0, 3.0, 2.0, 0.0])  # zero at s = 2
    k = 1e12
    kw = dict(v=3, horizon=30.0, maxfev=6, polish_maxfev=0, constraints={"undershoot": None})
    d0 = fa.design(G, start={"kp": 0.3, "kd": 0.05}, **kw)
    dk = fa.design(k * G, start={"kp": 0.3 / k, "kd": 0.05 / k}, **kw)
    assert len(dk.history) == len(d0.history) > 5
    assert dk.params["kp"] * k == pytest.approx(d0.params["kp"], rel=1e-9)
    assert dk.params["kd"] * k == pytest.approx(d0.params["kd"], rel=1e-9)
    assert dk.metrics["itae"] == pytest.approx(d0.metrics["itae"], rel=1e-9)


@pytest.mark.parametrize("call, exc, match", [
    (lambda G: fa.design(G, v=20, horizon="60"), TypeError, "horizon"),
    (lambda G: fa.design(G, v=20, horizon=True), TypeError, "horizon"),
    (lambda G: fa.design(G, v_values=5), TypeError, "v_values"),
    (lambda G: fa.design(G, v=20, start=[0.1, 0.5]), TypeError, "start"),
    (lambda G: fa.design(G, v=20, start={"kp": "0.1", "kd": 0.5}), TypeError, r"start\['kp'\]"),
    (lambda G: fa.design(fa.FracTF([-1.0, 2.0, 1.0, 1.0], [1.0, 3.0]), v=3, horizon=10.0,
                         start={"kp": 0.1, "kd": 0.01}), fa.ImproperSystemError, "proper"),
    (lambda G: fa.evaluate_design(G, 20, {"kp": "x", "kd": 0.5}), TypeError, "C2params"),
    (lambda G: fa.evaluate_design(G, 20, {"kp": 0.1, "ki": 0.01, "lam": math.nan, "kd": 0.5,
                                          "mu": 1}, "fopid"), ValueError, r"C2params\['lam'\]"),
    (lambda G: fa.evaluate_design(fa.FracTF([1.0, 2.0], [1.0, 3.0, 2.0]), 3,
                                  {"kp": 1.0, "kd": 0.1}, horizon=10.0), ValueError,
     "no real right-half-plane zeros"),
    (lambda G: fa.robustness(fa.paper_design(1), zero_errors=0.1), TypeError, "zero_errors"),
    (lambda G: fa.robustness(fa.paper_design(1), zero_errors=("a",)), TypeError, "zero_errors"),
    (lambda G: fa.robustness(fa.paper_design(1), [G]), TypeError, "G_perturbations"),
    (lambda G: fa.robustness(G, zero_errors=(0.1,)), TypeError, "design"),
    (lambda G: fa.robustness(fa.paper_design(1), zero_errors=(0.1,), horizon=-1.0), ValueError,
     "horizon"),
    (lambda G: fa.perturb_mode(G, wn_scale=True), ValueError, "wn_scale"),
    (lambda G: fa.sweep(abs, 3), TypeError, "items"),
])
def test_bad_input_names_the_argument(call, exc, match):
    """Regression: these gave bare tracebacks ('could not convert string to float', ''list'
    object has no attribute 'items'', ...), a misleading 'every candidate was unstable' for an
    improper plant, or were silently accepted (horizon=True as 1 s, wn_scale=True as 1)."""
    with pytest.raises(exc, match=match):
        call(fa.plants.example1())


def test_numpy_integers_are_accepted():
    """Regression: np.int64 bounds and maxfev were rejected as 'not a number'."""
    G = fa.plants.example1()
    d = fa.design(G, v=np.int64(20), constraints={"overshoot": np.int64(1)},
                  maxfev=np.int64(0), polish_maxfev=np.int64(0))
    assert d.v == (20,) and d.constraints["overshoot"] == 1.0


def test_impulsive_effort_is_infinite_peak():
    """Regression: with v = 1 the ideal PD is not softened by a canceller, U(s)/s -> kd at
    infinity and u contains kd delta(t); peak_u ignored the impulse (0.022, at t = 0.01 s) so
    such a loop could pass any peak-effort bound. Now peak_u = inf."""
    G = fa.plants.example1()
    d = fa.evaluate_design(G, 1, {"kp": 0.02, "kd": 0.02})
    assert d.loop().step([0.0, 1.0]).impulse_u == pytest.approx(0.02, rel=1e-12)  # = kd
    assert d.metrics["peak_u"] == math.inf
    assert math.isfinite(fa.paper_design(1).metrics["peak_u"])  # v = 20: u ~ t^(-1/20), no impulse


def test_fopid_with_improper_effort_is_rejected():
    """Regression: mu = 2 > 2 - 1/v makes U(s)/s improper; a stable such FOPID crashed the search
    (ImproperSystemError from inside the step response). Now it is rejected ('improper')."""
    G = fa.plants.example1()
    p = {"kp": 0.1, "ki": 0.001, "lam": 1, "kd": 1e-4, "mu": 2}
    C = fa.fopid(0.1, 0.001, 1, 1e-4, 2) * fa.canceller(fa.nmp_zeros(G), 20)
    assert fa.stability(fa.closed_loop(G, C).T).stable  # independent: stable, so it is simulated
    with pytest.raises(fa.ImproperSystemError, match="C2params"):
        fa.evaluate_design(G, 20, p, "fopid")
    with pytest.raises(ValueError, match="improper"):
        fa.design(G, "fopid", v=20, start=p, maxfev=0, polish_maxfev=0)


def test_refine_extrema_closed_form():
    """A sampled minimum underestimates the undershoot by ~|y''| h^2 / 8; the refinement must
    recover the closed-form value 0.02 (min of -0.02 exp(-((t - ts) / 0.05)^2) at ts, half-way
    between two grid points: sampled error ~2e-4, refined ~8e-7)."""
    from fracapprox.tuning._objectives import refine_extrema

    H = 12.0
    ts = 3.0 + 0.5 * H / 1200  # half-way between uniform samples (no log samples there)

    def resp(t):  # unpacks as t, y, u, as a ClosedLoopResponse
        t = np.asarray(t, dtype=float)
        return t, -0.02 * np.exp(-(((t - ts) / 0.05) ** 2)), 2 * np.exp(-3 * t)

    t, uni = time_grid(H)
    _, y, u = resp(t)
    m = step_metrics(t, y, u, uni)
    assert m["undershoot"] < 0.02 - 1e-4  # the sampled value misses the true minimum
    refine_extrema(resp, t, y, u, m)
    assert m["undershoot"] == pytest.approx(0.02, abs=2e-6)
    assert m["overshoot"] == 0 and m["peak_u"] == pytest.approx(2 * math.exp(-3 * 0.002),
                                                                 rel=1e-12)


def test_undershoot_bound_holds_between_samples():
    """Regression: Example 2's PD found by the search (README, 6 digits) has undershoot 1.0000 %
    on the grid but 1.0009 % at its true minimum (scipy minimize_scalar on the exact response),
    so the 1 % bound held only at the samples. The refined metric matches the true minimum."""
    from scipy.optimize import minimize_scalar

    G = fa.plants.example2()
    p = {"kp": 1.14506, "kd": 0.00295997}
    cl = fa.closed_loop(G, fa.pid(**p) * fa.canceller(fa.nmp_zeros(G), (2, 2, 2)))
    res = minimize_scalar(lambda x: float(cl.step([x]).outputs["y"][0]), bounds=(0.05, 0.15),
                          method="bounded", options={"xatol": 1e-9})
    d = fa.evaluate_design(G, (2, 2, 2), p)
    assert d.metrics["undershoot"] == pytest.approx(-res.fun, rel=2e-5)
    assert d.metrics["undershoot"] > 0.01  # these rounded gains are just outside the bound


def test_unsettled_design_warns():
    """The paper's Example 1 loop settles in ~30 s; on a 5 s window the metrics describe a
    truncated response, which must not pass silently."""
    G = fa.plants.example1()
    with pytest.warns(fa.AccuracyWarning, match="horizon"):
        d = fa.design(G, "pd", v=20, horizon=5.0, maxfev=0, polish_maxfev=0)
    assert d.metrics["settling_time"] == math.inf


def test_coarse_screening_agrees_with_the_fine_grid_and_the_result_is_fine(paper1):
    """Coarse-to-fine (issue 15): the returned design is a fine-grid evaluation, its metrics
    agree with the independent finer evaluation, and the coarse screening grid ranks as the
    fine one does (same candidates re-scored: ITAE within 1e-3, undershoot within 2e-5)."""
    G, _ = paper1
    d = fa.design(G, "pd", v=20, maxfev=6, polish_maxfev=6)
    grids = {c.grid for c in d.history}
    assert grids == {"coarse", "fine"}
    fine = {(c.v, tuple(c.params.values())): c for c in d.history
            if c.grid == "fine" and c.status == "ok"}
    best = min(fine.values(), key=lambda c: (not c.feasible, c.value))
    assert d.params == best.params and d.metrics == best.metrics
    got = _ref_metrics(G, _pd_from_params(d) * fa.canceller(fa.nmp_zeros(G), d.v), H1)
    assert d.metrics["itae"] == pytest.approx(got["itae"], rel=2e-3)
    assert d.metrics["undershoot"] == pytest.approx(got["undershoot"], abs=2e-5)
    both = [(c, fine[(c.v, tuple(c.params.values()))]) for c in d.history
            if c.grid == "coarse" and (c.v, tuple(c.params.values())) in fine]
    assert both  # the promoted candidates
    for c, f in both:
        assert c.metrics["itae"] == pytest.approx(f.metrics["itae"], rel=1e-3)
        assert c.metrics["undershoot"] == pytest.approx(f.metrics["undershoot"], abs=2e-5)
        assert c.metrics["settling_time"] == pytest.approx(f.metrics["settling_time"],
                                                           abs=0.5)
