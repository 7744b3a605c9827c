"""closed_loop: T, U, S definitions and responses against independent constructions."""

from __future__ import annotations

import control
import numpy as np
import pytest

import fracapprox as fa
from fracapprox.exceptions import UnstableSystemError


def test_integer_loop_against_control_feedback():
    G = control.tf([1.0], [1.0, 1.0, 0.0])
    C = control.tf([2.0, 1.0], [0.1, 1.0])  # filtered PD
    loop = fa.closed_loop(G, C)
    t = np.linspace(0, 15, 1501)
    r = loop.step(t)
    y_ref = control.step_response(control.feedback(C * G), T=t).outputs
    u_ref = control.step_response(control.feedback(C, G), T=t).outputs
    np.testing.assert_allclose(r.outputs["y"], y_ref, atol=1e-12)
    np.testing.assert_allclose(r.outputs["u"], u_ref, atol=1e-12)
    tt, y, u = r
    assert y is r[1] and u is r[2] and r.impulse_u == 0  # the same 1-D views each time
    np.testing.assert_array_equal(y, r.outputs["y"])
    np.testing.assert_array_equal(u, r.outputs["u"])
    w = np.logspace(-2, 2, 7)
    S_ref = 1 / (1 + C(1j * w) * G(1j * w))
    np.testing.assert_allclose(loop.S(1j * w), S_ref, rtol=1e-12)


def test_paper_loop_U_and_T_consistent():
    G = fa.plants.example1()
    C1, P = fa.partial_cancel(G, 20)
    C = fa.pid(0.1, kd=0.5) * C1
    loop = fa.closed_loop(G, C)
    s = np.array([0.3 + 2j, 5 - 1j, 40j])
    np.testing.assert_allclose(loop.T(s), C(s) * G(s) / (1 + C(s) * G(s)), rtol=1e-11)
    np.testing.assert_allclose(loop.U(s), C(s) / (1 + C(s) * G(s)), rtol=1e-11)
    t = np.linspace(0, 40, 801)
    r = loop.step(t)
    # y = G * u in the time domain: check through T = G U at the transform level by
    # comparing y with fracapprox.step of feedback(C2 P) (a different construction)
    ref = fa.step(fa.feedback(fa.pid(0.1, kd=0.5) * P), t).outputs
    np.testing.assert_allclose(r.outputs["y"], ref, atol=1e-11)
    assert r.outputs["u"][0] == np.inf and np.all(np.isfinite(r.outputs["u"][1:]))
    assert abs(r.outputs["u"][-1]) < 1e-2  # plant integrator: u -> 0


def test_ideal_pd_impulse_split_and_unstable():
    G = control.tf([1.0], [1.0, 3.0, 2.0])
    loop = fa.closed_loop(G, fa.pid(1.0, kd=0.5))
    r = loop.step(np.linspace(0, 5, 501))
    assert r.impulse_u == pytest.approx(0.5)
    # regular part by hand: U/s = (0.5s^3+2.5s^2+4s+2)/(s(s^2+3.5s+3)) = 0.5 + rest,
    # rest = (0.75s^2+2.5s+2)/(s(s^2+3.5s+3))
    rest = control.tf([0.75, 2.5, 2.0], [1.0, 3.5, 3.0, 0.0])
    ref = control.impulse_response(rest, T=r.t).outputs
    np.testing.assert_allclose(r.outputs["u"], ref, atol=1e-12)
    with pytest.raises(UnstableSystemError):
        fa.closed_loop(fa.plants.example1(), fa.pid(0.1, kd=0.5)).step([0, 1])


def test_paper_claims():
    """Paper: Ex. 1 (v = 15, 20, 25; v = 2) no sensible undershoot; Ex. 2 stable, faster and
    with larger undershoot as v decreases. 'Sensible' is read as >= 2% of the final value.
    Stability is also read off the response (settled in the 2% band of 1 by the end), and the
    README's effort finding is pinned: with C2 fixed, peak |u| (t >= 0.01 s) falls as v grows."""
    G1 = fa.plants.example1()
    t1 = np.linspace(0, 60, 3001)
    peaks1 = []
    for v, (kp, kd) in [(15, (0.1, 0.5)), (20, (0.1, 0.5)), (25, (0.1, 0.5)), (2, (0.05, 0.05))]:
        loop = fa.closed_loop(G1, fa.pid(kp, kd=kd) * fa.canceller(fa.nmp_zeros(G1), v))
        assert loop.stability.stable
        r = loop.step(t1)
        info = fa.step_info(r, final_value=1.0)
        assert info["Undershoot"] < 2.0  # percent
        assert np.isfinite(info["SettlingTime"]) and info["SettlingTime"] < 50
        peaks1.append(fa.peak_effort(r)[0])
    assert peaks1[0] > peaks1[1] > peaks1[2]
    G2 = fa.plants.example2()
    t2 = np.linspace(0, 10, 4001)
    infos, peaks2 = [], []
    for v in (4, 5, 6):
        loop = fa.closed_loop(G2, fa.pid(5, kd=2) * fa.canceller(fa.nmp_zeros(G2), v))
        assert loop.stability.stable
        r = loop.step(t2)
        infos.append(fa.step_info(r.t, r.outputs["y"], final_value=1.0))
        peaks2.append(fa.peak_effort(r)[0])
    rise = [i["RiseTime"] for i in infos]
    under = [i["Undershoot"] for i in infos]
    settle = [i["SettlingTime"] for i in infos]
    assert rise[0] < rise[1] < rise[2]
    assert settle[0] < settle[1] < settle[2] < 8
    assert under[0] > under[1] > under[2]
    assert peaks2[0] > peaks2[1] > peaks2[2]


def _mp_effort(example, v, kp, kd, poles0, ts_cut, ts_talbot):
    """u(t) of the paper loop from the paper's printed coefficients, in mpmath (independent).

    ``U/s = C2 D_G / (s (Q D_G + C2 N_G))`` with ``Q = prod Q_{z,v}`` (``C1 = 1/Q``). Large
    t: residues at the poles (refined by ``mp.findroot``) plus the branch-cut integral;
    small t: ``mp.invertlaplace`` Talbot (the cut integral is hard to resolve there).
    """
    import mpmath as mp
    from mpref import (
        EX1_DEN,
        EX1_NUM,
        EX2_DEN,
        EX2_NUM,
        mpf_list,
        polyval,
        positive_real_zeros,
        q_factor,
    )

    num, den = (EX1_NUM, EX1_DEN) if example == 1 else (EX2_NUM, EX2_DEN)
    N, D = mpf_list(num), mpf_list(den)
    zs = positive_real_zeros(N)

    def char(s):
        q = mp.mpf(1)
        for z in zs:
            q *= q_factor(s, z, v)
        return q * polyval(D, s) + (mp.mpf(kp) + mp.mpf(kd) * s) * polyval(N, s)

    def Fu(s):
        return (mp.mpf(kp) + mp.mpf(kd) * s) * polyval(D, s) / char(s) / s

    poles = [mp.findroot(char, mp.mpc(complex(p)), verify=False) for p in poles0]
    res = [(mp.mpf(kp) + mp.mpf(kd) * p) * polyval(D, p)
           / (p * mp.diff(char, p)) for p in poles]
    pts = {mp.mpf(0), mp.mpf(1), mp.mpf(10), mp.mpf(100), mp.mpf(1000), mp.inf}
    for p in poles:
        if p.real < 0:
            for k in (-10, -1, 0, 1, 10):
                if -p.real + k * abs(p.imag) > 0:
                    pts.add(-p.real + k * abs(p.imag))
    pts = sorted(pts)
    out = {}
    for t in ts_cut:  # D_G(0) = 0: no residue at s = 0 (u -> 0)
        tt = mp.mpf(t)
        y = sum((r * mp.exp(p * tt)).real for r, p in zip(res, poles))
        out[t] = float(y - mp.quad(lambda x, tt=tt: mp.exp(-x * tt) * Fu(mp.mpc(-x, 0)).imag, pts)
                       / mp.pi)
    for t in ts_talbot:
        out[t] = float(mp.invertlaplace(Fu, t, method="talbot", degree=80))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("example, v, kp, kd, ts_cut, ts_talbot", [
    (1, 20, 0.1, 0.5, [2.0, 40.0], [0.01]),
    (2, 5, 5.0, 2.0, [0.5, 6.0], [0.01]),
])
def test_control_effort_against_mpmath(example, v, kp, kd, ts_cut, ts_talbot):
    """The effort column of the README table: u of the paper's loops vs an mpmath reference."""
    import mpmath as mp

    mp.mp.dps = 20
    G = fa.plants.example1() if example == 1 else fa.plants.example2()
    loop = fa.closed_loop(G, fa.pid(kp, kd=kd) * fa.canceller(fa.nmp_zeros(G), v))
    ref = _mp_effort(example, v, kp, kd, loop.stability.poles, ts_cut, ts_talbot)
    t = np.array(sorted(ref))
    r = loop.step(t)
    u_ref = np.array([ref[x] for x in t])
    np.testing.assert_allclose(r.outputs["u"], u_ref, rtol=0, atol=1e-11)
    assert np.all(np.abs(r.outputs["u"] - u_ref) <= r.error_u)
    assert r.impulse_u == 0.0 and r.method == "contour"


@pytest.mark.parametrize("example, kp, kd", [(1, 0.1, 0.5), (1, 0.05, 0.05), (2, 5.0, 2.0)])
def test_without_canceller_loops_are_unstable(example, kp, kd):
    """The README's v = 1 contrast rows: each PD loop without the canceller is unstable.

    Reference: roots of D_G + C2 N_G from the paper's printed coefficients (mpmath, 40 digits).
    """
    import mpmath as mp
    from mpref import EX1_DEN, EX1_NUM, EX2_DEN, EX2_NUM, mpf_list, polyroots

    num, den = (EX1_NUM, EX1_DEN) if example == 1 else (EX2_NUM, EX2_DEN)
    mp.mp.dps = 40
    N, D = mpf_list(num), mpf_list(den)
    CN = [mp.mpf(0)] * (len(N) + 1)
    for i, c in enumerate(N):  # (kd s + kp) N(s), descending
        CN[i] += mp.mpf(kd) * c
        CN[i + 1] += mp.mpf(kp) * c
    char = list(D)
    for i in range(1, len(CN) + 1):
        char[-i] += CN[-i]
    ref = np.array([complex(r) for r in polyroots(char)])
    ref_rhp = np.sort_complex(ref[ref.real > 0])
    assert ref_rhp.size > 0
    G = fa.plants.example1() if example == 1 else fa.plants.example2()
    loop = fa.closed_loop(G, fa.pid(kp, kd=kd) * fa.canceller(fa.nmp_zeros(G), 1))
    assert not loop.stability.stable
    with pytest.raises(UnstableSystemError) as exc:
        loop.step([0.0, 1.0])
    np.testing.assert_allclose(np.sort_complex(exc.value.poles), ref_rhp, rtol=1e-6)
