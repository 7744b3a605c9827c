"""Exact derivatives of the polish's sampled errors (fracapprox.loopfit._polish_jacobian).

Reference: Richardson-extrapolated central differences of python-control's own step
responses (``forced_response`` of the python-control loop of :func:`approximated_loop`,
independent of the modal formulas under test) and, for the canceller's frequency
response, of the approximant evaluated by its pole/residue sum.
"""

from __future__ import annotations

import numpy as np
import pytest

import fracapprox as fa
from fracapprox.loopfit._loop_fit import loop_weighted_fit
from fracapprox.loopfit._loop_sim import approximated_loop, step_on_grid
from fracapprox.loopfit._polish_jacobian import c1_derivatives, modal_jacobian
from fracapprox.loopfit._polish_problem import Params, Problem

s = fa.s

#: Richardson central differences with step h: truncation O(h^4), rounding about
#: eps_sim / h with eps_sim ~ 1e-13 of the response (python-control's expm stepping);
#: at h = 1e-3 (in x) both are below 1e-9 of a column's largest entry. The tolerance
#: leaves three decades for the eigen-decomposition's conditioning (cond(V) <= 1e8 is
#: allowed, these loops have cond(V) < 1e3).
FD_H, TOL = 1e-3, 1e-6


def _loops():
    yield ("G3, PID", (1 - s / 2) / (s + 1) ** 2, fa.pid(0.5, ki=0.3, kd=0.1), 4, 4, 20.0)
    yield ("Example 1, PD", fa.plants.example1(), fa.pid(0.1, kd=0.5), 20, 6, 40.0)
    yield ("Example 2, PD", fa.plants.example2(), fa.pid(5, kd=2), 5, 5, 6.0)


@pytest.fixture(scope="module", params=list(_loops()), ids=lambda c: c[0])
def case(request):
    _, G, C2, v, n, horizon = request.param
    C1 = fa.partial_cancel(G, v)[0]
    a = loop_weighted_fit(C1, n, (G, C2), outputs=("y", "u"), horizon=horizon, polish=False)
    prob = Problem(G, C2, C1, ("y", "u"), horizon, a.info["u_t_min"])
    return G, C2, a, prob


def _coarse_rows(prob, stride=40):
    """Rows mask: every ``stride``-th sample of the coarse grid's y and u blocks only."""
    coarse, fine = prob.grids
    n_y, n_u = coarse.size, int(np.count_nonzero(prob.sel[0]))
    mask = np.zeros(n_y + n_u + fine.size + int(np.count_nonzero(prob.sel[1])), dtype=bool)
    mask[:n_y:stride] = True
    mask[n_y:n_y + n_u:stride] = True
    t_y = coarse[::stride]
    t_u = coarse[prob.sel[0]][::stride]
    return mask, t_y, t_u


def _pc_responses(G, C2, model, t_grid, t_y, t_u):
    loop = approximated_loop(G, C2, model)
    y = np.interp(t_y, t_grid, step_on_grid(loop.T, t_grid))
    u = np.interp(t_u, t_grid, step_on_grid(loop.U, t_grid))
    return np.concatenate([y, u])


def _jacobian(case):
    """The case's parameters, its coarse rows and the modal Jacobian on them."""
    _, _, a, prob = case
    params = Params(a, a.direct != 0.0)
    x = params.pack(a)
    rows, t_y, t_u = _coarse_rows(prob)
    return params, x, (rows, t_y, t_u), modal_jacobian(prob, params, x, rows)


def test_modal_jacobian_matches_python_control_differences(case):
    G, C2, a, prob = case
    params, x, (rows, t_y, t_u), J = _jacobian(case)
    assert J is not None and J.shape == (int(rows.sum()), x.size)
    t_grid = prob.grids[0]  # the samples are grid points: interpolation is exact

    def fd(k, h):
        xp, xm = x.copy(), x.copy()
        xp[k] += h
        xm[k] -= h
        return (_pc_responses(G, C2, params.model(xp), t_grid, t_y, t_u)
                - _pc_responses(G, C2, params.model(xm), t_grid, t_y, t_u)) / (2 * h)

    for k in range(x.size):
        h = FD_H * max(1.0, abs(x[k]))
        ref = (4 * fd(k, h / 2) - fd(k, h)) / 3
        scale = float(np.max(np.abs(ref)))
        assert np.max(np.abs(J[:, k] - ref)) <= TOL * scale, (k, scale)


def test_modal_jacobian_can_fail(case):
    # the comparison above must be able to fail: a residue's column swapped with a pole's
    params, _, _, J = _jacobian(case)
    k_res = params.residue_slice().start
    assert np.max(np.abs(J[:, 0] - J[:, k_res])) > TOL * np.max(np.abs(J[:, 0]))


def test_c1_derivatives_match_differences(case):
    _, _, a, _ = case
    params = Params(a, a.direct != 0.0)
    x = params.pack(a)
    jw = 1j * np.geomspace(1e-3, 1e3, 61) * float(np.median(np.abs(a.poles)))
    D = c1_derivatives(params, x, jw)
    for k in range(x.size):
        h = 1e-4 * max(1.0, abs(x[k]))

        def fd(h, k=k):
            xp, xm = x.copy(), x.copy()
            xp[k] += h
            xm[k] -= h
            return (params.model(xp)(jw) - params.model(xm)(jw)) / (2 * h)

        ref = (4 * fd(h / 2) - fd(h)) / 3
        # Richardson: truncation O(h^4), rounding eps |C1a| / h ~ 1e-12
        assert np.max(np.abs(D[:, k] - ref)) <= 1e-7 * np.max(np.abs(ref)), k


def test_modal_jacobian_declines_without_a_modal_form(case, monkeypatch):
    # a near-defective loop (no well-conditioned eigenvectors): None, the polish then
    # takes central differences
    from fracapprox.loopfit import _polish_jacobian as polish_jacobian

    _, _, a, prob = case
    params = Params(a, a.direct != 0.0)
    monkeypatch.setattr(polish_jacobian, "MODAL_COND", 1.0)
    assert modal_jacobian(prob, params, params.pack(a)) is None
