"""The worked example of docs/unstable-poles.md: a plant with a right-half-plane pole and zero.

``G = fa.plants.unstable_nmp() = (1 - s/6) / ((1 - s)(1 + s/2))`` controlled by a PI in
series with the partial pole canceller ``Q_{1,6}`` (gains from
``benchmarks/unstable_poles_table.py``). References: mpmath (Talbot at two degrees) on the
transfer function written from its formula, python-control for the approximated loop.
"""

from __future__ import annotations

import control
import mpmath as mp
import numpy as np
import pytest
import scipy.signal

import fracapprox as fa

KP, KI, V = -0.347, -0.152, 6  # PI x Q_{1,6}: Ms = 2.0 (docs/unstable-poles.md)


@pytest.fixture(scope="module")
def example():
    G = fa.plants.unstable_nmp()
    Q = fa.pole_canceller(1.0, V)
    C2 = fa.pid(KP, KI)
    return G, Q, C2, fa.closed_loop(G, C2 * Q)


def test_loop_is_stable_by_all_four_transfers(example):
    G, Q, C2, loop = example
    assert fa.rhp_poles(G).tolist() == [1.0] and fa.nmp_zeros(G).tolist() == [6.0]
    assert loop.internally_stable
    for H in loop.gang_of_four():
        st = fa.stability(H)
        assert st.stable and st.margin > 1
    # the same PI without the canceller does not stabilise the plant
    assert not fa.closed_loop(G, C2).internally_stable
    # partial_cancel builds the same loop: P = Q G with the unstable factor 1 - s^(1/6)
    C1, P = fa.partial_cancel(G, 1, v_poles=V)
    z = np.array([0.5 + 2j, 3 - 1j, 20j])
    np.testing.assert_allclose(P(z), Q(z) * G(z), rtol=1e-13, atol=0)
    np.testing.assert_allclose(P(z), (1 - z / 6) / ((1 - z ** (1 / 6)) * (1 + z / 2)),
                               rtol=1e-13, atol=0)


def _mp_step(t: float) -> float:
    def F(s):
        Q = sum(s ** (mp.mpf(k) / V) for k in range(V))
        L = (mp.mpf(KP) + mp.mpf(KI) / s) * Q * (1 - s / 6) / ((1 - s) * (1 + s / 2))
        return L / (1 + L) / s

    with mp.workdps(30):
        a, b = (mp.invertlaplace(F, mp.mpf(t), method="talbot", degree=d) for d in (60, 90))
        assert abs(a - b) < 1e-16
        return float(b)


@pytest.mark.slow
def test_exact_step_against_mpmath(example):
    *_, loop = example
    t = np.array([0.0, 0.5, 2.0, 8.0, 20.0])
    st = loop.step(t)
    ref = np.array([0.0] + [_mp_step(x) for x in t[1:]])
    err = np.abs(st.outputs["y"] - ref)
    assert np.max(err) < 1e-10
    assert np.all(err <= st.error_y + 1e-16)
    # the same through the forced response of the loop
    lr = loop.response(t, r=1.0)
    np.testing.assert_allclose(lr.outputs["y"], st.outputs["y"], rtol=0, atol=1e-13)


def test_approximated_loop_in_python_control(example, tmp_path):
    G, Q, C2, loop = example
    t = np.linspace(0.0, 40.0, 2001)
    a = fa.approximate(Q, order=11, band=(1e-2, 1e2))
    assert a.is_stable and a.error.max_db < 0.01
    c = fa.compare(G, C2, Q, a, t)
    assert c.stable == {"exact": True, "approx": True}
    assert c.max_abs_error["y"] < 1e-3  # measured 1.8e-4
    late = t >= 1.0  # u(0+) is infinite in the exact loop (CS ~ s^(5/6)); the fit flattens
    assert np.max(np.abs(c.u_approx[late] - c.u_exact[late])) < 1e-3
    # the controller realised on its own (derivative-free PI: exact fold) gives the same loop
    real = fa.realize_controller(C2, a)
    assert real.exact
    T = control.feedback(control.series(real.sys, fa.to_ss(G)), 1)
    y = control.forced_response(T, T=t, U=np.ones_like(t)).outputs
    np.testing.assert_allclose(y, c.y_approx, rtol=0, atol=1e-9)
    # export: file round trip and second-order sections of the sampled controller
    b = fa.load(fa.save(a, tmp_path / "q.json"))
    w = np.geomspace(1e-2, 1e2, 50)
    np.testing.assert_allclose(b(1j * w), a(1j * w), rtol=1e-12, atol=0)
    dt = 1e-3
    cd = fa.discretize(real.sys, dt)
    sos = fa.to_sos(cd)
    wd = np.geomspace(1e-2, 1e2, 30) * dt
    _, h_sos = scipy.signal.sosfreqz(sos, worN=wd)
    h_ss = np.array([complex(cd(np.exp(1j * x))) for x in wd])
    np.testing.assert_allclose(h_sos, h_ss, rtol=1e-8, atol=0)
