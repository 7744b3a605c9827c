"""The fast paths of the fits (issue 15): the minimax SOCP handed straight to Clarabel, and one
BLAS thread during a fit. References: an independent cvxpy model of the same minimax problem
(written here, not the package's), and threadpoolctl's own report of the thread counts."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from fracapprox._shared.blas import single_thread_blas
from fracapprox.approx._convex import PoleBasis, fit_residues
from fracapprox.approx._relocate import initial_poles

pytestmark = pytest.mark.numeric  # numerically sensitive: rerun under a second BLAS kernel


def _problem(n=7, band=(1e-2, 1e2), alpha=0.5):
    w = np.geomspace(band[0], band[1], 300)
    s = 1j * w
    h = s ** alpha
    return initial_poles(band, n, 3.0), s, h, 1.0 / np.abs(h)


def _cvxpy_minimax(poles, s, h, wt, *, dc=None, sign=None, hf=None):
    """min_x max_i |wt_i (H~(s_i) - h_i)| with the same optional constraints (generic cvxpy)."""
    cp = pytest.importorskip("cvxpy")
    basis = PoleBasis(poles)
    A = basis.matrix(s) * wt[:, None]
    y = h * wt
    x = cp.Variable(basis.ncol)
    r = cp.vstack([A.real @ x - y.real, A.imag @ x - y.imag])
    cons = []
    a0 = basis.matrix(np.zeros(1))[0].real
    if dc is not None:
        cons.append(a0 @ x == dc)
    if sign is not None:
        nr = basis.real.size
        cons += [sign * x[:nr] >= 0, x[-1] >= 0]
        if sign < 0:
            cons.append(a0 @ x >= 1e-4 * abs(h[0]))
    if hf is not None:
        cons.append(cp.abs(x[-1]) <= hf)
    prob = cp.Problem(cp.Minimize(cp.max(cp.norm(r, 2, axis=0))), cons)
    prob.solve(solver=cp.CLARABEL)
    return prob.value


@pytest.mark.parametrize("opts", [{}, {"dc_gain": 0.05}, {"hf_bound": 5.0},
                                  {"residue_sign": -1}])
def test_direct_clarabel_minimax_matches_an_independent_cvxpy_model(opts):
    poles, s, h, wt = _problem()
    fit = fit_residues(poles, s, h, wt, kind="minimax", **opts)
    ref = _cvxpy_minimax(poles, s, h, wt, dc=opts.get("dc_gain"), sign=opts.get("residue_sign"),
                         hf=opts.get("hf_bound"))
    assert fit.info["status"] == "optimal"
    assert fit.objective == pytest.approx(ref, rel=1e-5)
    # the constraints hold on the returned model
    H0 = fit.direct + np.sum(fit.residues / -fit.poles).real
    if "dc_gain" in opts:
        assert H0 == pytest.approx(0.05, rel=1e-6)
    if "hf_bound" in opts:
        assert abs(fit.direct) <= 5.0 * (1 + 1e-7)
    if "residue_sign" in opts:
        assert np.all(fit.residues.real <= 0) and fit.direct >= 0


def test_fits_of_new_orders_do_not_depend_on_a_compiled_problem():
    """Every order is a new shape: the minimax fit is the same whatever was solved before."""
    poles, s, h, wt = _problem(n=9, alpha=float(Fraction(1, 3)))
    first = fit_residues(poles, s, h, wt)
    fit_residues(*_problem(n=5)[:4])
    again = fit_residues(poles, s, h, wt)
    np.testing.assert_array_equal(first.residues, again.residues)


def test_single_thread_blas_limits_and_restores():
    threadpoolctl = pytest.importorskip("threadpoolctl")
    before = [d["num_threads"] for d in threadpoolctl.threadpool_info()
              if d["user_api"] == "blas"]
    with single_thread_blas():
        inside = [d["num_threads"] for d in threadpoolctl.threadpool_info()
                  if d["user_api"] == "blas"]
    after = [d["num_threads"] for d in threadpoolctl.threadpool_info()
             if d["user_api"] == "blas"]
    assert inside and all(n == 1 for n in inside)
    assert after == before


def test_design_progress_defaults_to_the_terminal(monkeypatch):
    import io
    import sys

    from fracapprox.tuning._search import _on_terminal

    class Tty(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.setattr(sys, "stderr", io.StringIO())
    assert _on_terminal() is False
    monkeypatch.setattr(sys, "stderr", Tty())
    assert _on_terminal() is True
