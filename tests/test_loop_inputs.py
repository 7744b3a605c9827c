"""All inputs of the Fig. 1 loop (r, d, n), the gang of four and internal stability.

References: the step of each closed-loop transfer computed on its own (``fa.step``), the
paper's printed coefficients evaluated in mpmath (``mpref``) for the disturbance response
of Example 1, identities of the gang of four at test points, python-control for an
integer-order loop.
"""

from __future__ import annotations

import control
import mpmath as mp
import numpy as np
import pytest
from mpref import EX1_DEN, EX1_NUM, mpf_list, polyval, positive_real_zeros, q_factor

import fracapprox as fa
from fracapprox.exceptions import ImproperSystemError, UnstableSystemError

Z = np.array([0.3 + 1j, 2 - 5j, 10j, 0.01 + 0.2j, -3 + 0.5j, 40 - 1j, -0.5 - 3j])


@pytest.fixture(scope="module")
def ex1():
    G = fa.plants.example1()
    C1, _ = fa.partial_cancel(G, 20)
    C = fa.pid(0.1, kd=0.5) * C1
    return G, C, fa.closed_loop(G, C)


def test_gang_of_four_identities(ex1):
    G, C, loop = ex1
    S, PS, CS, T = loop.gang_of_four()
    assert all(isinstance(H, fa.FracTF) for H in (S, PS, CS, T))
    one = np.ones(Z.shape)
    np.testing.assert_allclose(S(Z) + T(Z), one, rtol=1e-13, atol=0)
    np.testing.assert_allclose(PS(Z), G(Z) * S(Z), rtol=1e-13, atol=0)
    np.testing.assert_allclose(CS(Z), C(Z) * S(Z), rtol=1e-13, atol=0)
    np.testing.assert_allclose(T(Z), G(Z) * C(Z) / (1 + G(Z) * C(Z)), rtol=1e-12, atol=0)
    # the standalone function and the method build the same transfers
    for a, b in zip(fa.gang_of_four(G, C), (S, PS, CS, T)):
        np.testing.assert_allclose(a(Z), b(Z), rtol=1e-14, atol=0)


def test_gang_of_four_matches_python_control():
    # python-control's gangof4_response: the 2x2 matrix [[T, PS], [CS, S]]
    P = control.tf([1.0, 2.0], [1.0, 3.0, 1.0])
    Cc = control.tf([2.0, 1.0], [1.0, 0.0])
    w = np.geomspace(1e-2, 1e2, 9)
    ref = control.gangof4_response(P, Cc, omega=w)
    data = np.asarray(ref.frdata if hasattr(ref, "frdata") else ref.fresp)
    S, PS, CS, T = fa.closed_loop(P, Cc).gang_of_four()
    for H, (i, j) in ((S, (1, 1)), (PS, (0, 1)), (CS, (1, 0)), (T, (0, 0))):
        np.testing.assert_allclose(H(1j * w), data[i, j], rtol=1e-12, atol=0)


def test_reference_step_equals_step_of_T_and_U(ex1):
    _, _, loop = ex1
    t = np.linspace(0.0, 8.0, 401)
    st = loop.step(t)
    rr = loop.response(t, r=np.ones_like(t))
    np.testing.assert_allclose(rr.outputs["y"], st.outputs["y"], rtol=0, atol=1e-14)
    np.testing.assert_allclose(rr.outputs["u"][1:], st.outputs["u"][1:], rtol=1e-14, atol=1e-14)
    # e = r - y (n = 0), through S rather than T: equal within the two error estimates
    assert np.all(np.abs(rr.outputs["e"] - (1.0 - st.outputs["y"])) <= rr.error_e + st.error_y)
    assert np.max(rr.error_e) < 1e-10
    t_, y_, u_, e_ = rr
    assert y_ is rr[1] and rr.d_at == "input"
    np.testing.assert_array_equal(e_, rr.outputs["e"])


def _mp_disturbance(t: float) -> float:
    """Example 1 (v = 20, C2 = 0.1 + 0.5 s): L^-1[G / (1 + G C) / s] from the paper's numbers."""
    with mp.workdps(30):
        N, D = mpf_list(EX1_NUM), mpf_list(EX1_DEN)
        z = positive_real_zeros(N)[0]

        def F(s):
            q = q_factor(s, z, 20)
            return polyval(N, s) * q / (polyval(D, s) * q + (0.1 + 0.5 * s) * polyval(N, s)) / s

        a, b = (mp.invertlaplace(F, mp.mpf(t), method="talbot", degree=d) for d in (60, 90))
        assert abs(a - b) < 1e-15
        return float(b)


@pytest.mark.slow
def test_input_disturbance_step_on_example1(ex1):
    G, C, loop = ex1
    t = np.linspace(0.0, 10.0, 501)
    rd = loop.response(t, d=1.0)
    ref = fa.step(fa.feedback(G, C), t)  # G / (1 + G C), built independently of the loop
    np.testing.assert_allclose(rd.outputs["y"], ref.outputs, rtol=0, atol=1e-13)
    for tk in (0.4, 1.0):
        k = int(round(tk / 0.02))
        assert abs(rd.outputs["y"][k] - _mp_disturbance(tk)) <= 1e-11
    # u = -T d: the controller cancels the disturbance at steady state
    np.testing.assert_allclose(rd.outputs["u"], -fa.step(loop.T, t).outputs, rtol=0, atol=1e-13)


def test_noise_channel_is_minus_T_and_output_disturbance_is_S(ex1):
    _, _, loop = ex1
    t = np.linspace(0.0, 6.0, 301)
    st = fa.step(loop.T, t)
    rn = loop.response(t, n=1.0)
    np.testing.assert_allclose(rn.outputs["y"], -st.outputs, rtol=0, atol=1e-15)
    ro = loop.response(t, d=1.0, d_at="output")
    # S = 1 - T
    assert np.all(np.abs(ro.outputs["y"] - (1.0 - st.outputs)) <= ro.error_y + st.error_estimate)
    np.testing.assert_allclose(ro.outputs["e"], -ro.outputs["y"], rtol=0, atol=1e-15)


def test_superposition_of_inputs(ex1):
    _, _, loop = ex1
    t = np.linspace(0.0, 5.0, 251)
    r, d, n = np.minimum(t, 1.0), 0.5 * (t > 2), 0.01 * np.sin(20 * t)
    tot = loop.response(t, r=r, d=d, n=n)
    parts = [loop.response(t, r=r), loop.response(t, d=d), loop.response(t, n=n)]
    for name in ("y", "u", "e"):
        np.testing.assert_allclose(tot.outputs[name], sum(p.outputs[name] for p in parts),
                                   rtol=0, atol=1e-12)
    np.testing.assert_array_equal(tot.u, sum(p.u for p in parts))  # the inputs r, d, n
    assert np.all(tot.error_y < 1e-8)


def test_integer_order_loop_against_python_control():
    P = control.tf([1.0], [1.0, 1.0, 0.0])
    Cc = control.tf([3.0, 1.0], [0.1, 1.0])
    t = np.linspace(0.0, 10.0, 501)
    d = np.sin(t)
    res = fa.closed_loop(P, Cc).response(t, d=d)
    S = control.feedback(1, P * Cc)  # python-control's gang-of-four definitions
    PS, T = P * S, P * Cc * S
    np.testing.assert_allclose(res.outputs["y"], control.forced_response(PS, T=t, U=d).outputs,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.outputs["u"], -control.forced_response(T, T=t, U=d).outputs,
                               rtol=0, atol=1e-12)
    assert res.method == "python-control"


def test_internal_stability_sees_an_unstable_cancellation():
    # C cancels the unstable pole of G: the simplified T = 2/(s^2 + s + 2) is stable, but
    # PS = s/((s - 1)(s^2 + s + 2)) is not: the loop is internally unstable
    s = fa.s
    G = 1 / (s - 1)
    C = 2 * (s - 1) / (s * (s + 1))
    loop = fa.closed_loop(G, C)
    Tmin = control.minreal(control.feedback(control.tf([2.0], [1.0, 1.0, 0.0]), 1), verbose=False)
    assert np.all(np.real(Tmin.poles()) < 0)  # what a simplified T would say
    assert not loop.internally_stable
    assert all(not fa.stability(H).stable for H in loop.gang_of_four())


def test_unstable_plant_stabilised_is_internally_stable():
    G = fa.plants.unstable_nmp()
    assert fa.rhp_poles(G).tolist() == [1.0]
    loop = fa.closed_loop(G, fa.pid(-3.14, -2.37, -1.34, tau=0.02))
    assert loop.internally_stable
    assert all(fa.stability(H).stable for H in loop.gang_of_four())
    assert not fa.closed_loop(G, fa.pid(1.0, 0.5, tau=0.02)).internally_stable


def test_bad_arguments_are_named(ex1):
    _, _, loop = ex1
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(ValueError, match="d_at must be"):
        loop.response(t, d=1.0, d_at="plant")
    with pytest.raises(ValueError, match="give at least one input"):
        loop.response(t)
    with pytest.raises(ValueError, match="r: expected one sample per time"):
        loop.response(t, r=np.ones(3))
    # ideal PD: C S has relative degree -1 (y is fine, u is not)
    pd = fa.closed_loop(1 / (fa.s + 1) ** 2, fa.pid(1.0, kd=1.0))
    with pytest.raises(ImproperSystemError, match="u: the transfer from r to u"):
        pd.response(t, r=1.0)
    # Example 1 with the paper's PD but no canceller is unstable: said before anything else
    with pytest.raises(UnstableSystemError, match="not internally stable"):
        fa.closed_loop(fa.plants.example1(), fa.pid(0.1, kd=0.5)).response(t, r=1.0)
