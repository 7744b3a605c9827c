"""Tests of fracapprox.realize: state-space forms, reduction, controller realisation.

References: the pole-residue sum evaluated directly (independent of any
state-space matrix), python-control's own frequency response of an
integer-order transfer function built from numpy polynomial products, and
the balanced-truncation error bound 2 * sum(dropped HSV) (Glover 1984).
"""

from __future__ import annotations

import warnings

import control
import numpy as np
import pytest

from fracapprox.approx._statespace import (
    ConditioningWarning,
    pole_residue_response,
    ss_from_pole_residue,
)
from fracapprox.exceptions import UnstableFitWarning
from fracapprox.realize._reduction import reduce

W = np.logspace(-4, 5, 600)


def _freq(sys, w=W):
    return np.asarray(sys(1j * w)).ravel()


def _six_decade_set():
    """Real poles over 8 decades, two lightly damped pairs, mixed-sign residues."""
    rng = np.random.default_rng(3)
    real = -np.logspace(-3, 5, 9)
    pairs = np.array([-0.2 + 11.8j, -50 + 2e3j])
    p = np.concatenate([real, pairs, pairs.conj()])
    rr = rng.normal(size=real.size) * np.abs(real) ** 0.7
    rc = np.array([0.3 - 2j, 40 + 7j])
    r = np.concatenate([rr, rc, rc.conj()])
    return p, r, 0.4


def _ls_canceller_fit(n):
    """Least-squares fit of C1 (Example 1, v = 20) on fixed log-spaced poles (test data only)."""
    import fracapprox as fa

    C1 = fa.canceller(8.2057, 20)
    w = np.logspace(-3, 4, 400)
    p = -np.logspace(-3.5, 4.5, n)
    M = np.hstack([1 / (1j * w[:, None] - p[None, :]), np.ones((w.size, 1))])
    h = C1(1j * w)
    Mw = M / np.abs(h)[:, None]
    X = np.vstack([Mw.real, Mw.imag])
    y = np.concatenate([(h / np.abs(h)).real, (h / np.abs(h)).imag])
    c = np.linalg.lstsq(X, y, rcond=None)[0]
    return p, c[:-1], c[-1]


def _balancing(modal) -> tuple[float, np.ndarray]:
    """cond(T) of the modal-to-balanced similarity and the Hankel singular values (scipy).

    Square-root formulas: ``Wc = S S^T``, ``Wo = R^T R``, ``R S = U Sigma V^T``,
    ``T = Sigma^-1/2 U^T R``; ``Sigma`` holds the Hankel singular values.
    """
    import scipy.linalg

    A, B, C = modal.A, modal.B, modal.C
    S = scipy.linalg.cholesky(scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T), lower=True)
    R = scipy.linalg.cholesky(scipy.linalg.solve_continuous_lyapunov(A.T, -C.T @ C))
    U, sig, _ = np.linalg.svd(R @ S)
    return float(np.linalg.cond(np.diag(sig ** -0.5) @ U.T @ R)), sig


def _rounding_bounds(sys, p, r, d, w, form) -> tuple[np.ndarray, np.ndarray]:
    """First-order bounds, from rounding alone, on ``|H_sys(jw) - (d + sum_k r_k/(jw - p_k))|``
    per frequency and on the error of each pole (in the order of ``np.sort_complex(p)``).

    Every step is backward stable with a backward error of about n eps of what it works on
    (``gamma = 4 n eps`` covers their sum): the reference sum of n + 1 terms; python-control's
    evaluation (slycot TB05AD: orthogonal Hessenberg reduction of ``A``, a solve with
    ``jw I - A``); LAPACK's eigenvalues; and for ``"balanced"`` SLICOT AB09AD's square-root
    balancing ``T A T^-1, T B, C T^-1`` (backward error ``cond(T)`` times larger).

    * modal: ``A`` is block diagonal (already Hessenberg; nothing mixes the blocks), so each
      term and each pole is computed to a few eps of itself:
      ``gamma * (|d| + sum_k |r_k/(jw - p_k)|)`` and ``gamma |p_k|``.
    * balanced: ``A`` is dense and its rounding ``dA`` normwise, ``eps ||A||`` with
      ``||A|| ~ max |p|``, which the slow poles feel relative to their own size (this, not
      cond(T), 1 to 2.3 here, is why the balanced form is 1e-10 off at low frequency where
      the modal form is 1e-15 off). With ``x_c = (jw I - A)^-1 B``, ``x_o = C (jw I - A)^-1``
      and ``dH = x_o dA x_c + x_o dB + dC x_c``: ``gamma * ((cond(T) ||A|| + w) |x_o| |x_c| +
      cond(T) (||B|| |x_o| + ||C|| |x_c|))`` plus the reference's rounding. A pole moves by
      its eigenvalue condition ``1/|y^H x|`` times ``cond(T) ||dA||``, and by a relative
      ``eps sigma_1/sigma_n`` more: AB09AD's ``T`` and ``T^-1`` are inverse only up to the
      error of the SVD of ``R S`` divided by ``sigma_i`` (``T T^-1 = I + F``, which moves
      every eigenvalue relatively by ``|F|``).

    A wrong realisation fails: moving any one entry of the balanced A, B or C by 1e-6 takes
    fit10 and fit16 past the response bound (by 2.3x, fit16's fastest state, to 1e7x), and
    93% of the entries of "mixed" (the rest change H by 3e-10 relative, under the rounding
    this bound allows for a dense A with ||A|| = 1e5).
    """
    import scipy.linalg

    eps = np.finfo(float).eps
    n = sys.nstates
    gamma = 4 * n * eps
    s = 1j * np.asarray(w, dtype=float)
    p_sorted = np.sort_complex(p)
    terms = abs(d) + np.sum(np.abs(r[None, :] / (s[:, None] - p[None, :])), axis=1)
    if form == "modal":
        return gamma * terms, gamma * np.abs(p_sorted)
    kappa, hsv = _balancing(ss_from_pole_residue(p, r, d, form="modal"))
    A, B, C = sys.A, sys.B, sys.C
    nA, nB, nC = np.linalg.norm(A, 2), np.linalg.norm(B), np.linalg.norm(C)
    out = np.empty(s.size)
    for i, sk in enumerate(s):
        M = sk * np.eye(n) - A
        xc = np.linalg.norm(np.linalg.solve(M, B))
        xo = np.linalg.norm(np.linalg.solve(M.T, C.T))
        out[i] = (kappa * nA + abs(sk)) * xo * xc + kappa * (nB * xo + nC * xc)
    _, yl, xr = scipy.linalg.eig(A, left=True, right=True)
    cond_eig = np.max(1.0 / np.abs(np.sum(yl.conj() * xr, axis=0)))
    poles = gamma * cond_eig * (kappa * nA + np.abs(p_sorted) * hsv[0] / hsv[-1])
    return gamma * (out + terms), poles


@pytest.mark.parametrize("form", ["modal", "balanced"])
@pytest.mark.parametrize("case", ["mixed", "fit10", "fit16"])
def test_forms_reproduce_pole_residue_sum(form, case):
    p, r, d = _six_decade_set() if case == "mixed" else _ls_canceller_fit(int(case[3:]))
    sys = ss_from_pole_residue(p, r, d, form=form)
    assert sys.nstates == p.size
    ref = pole_residue_response(p, r, d, 1j * W)
    err = np.abs(_freq(sys) - ref)
    # tolerances from the rounding analysis of each form (_rounding_bounds); measured at most
    # 0.31 of the response bound (balanced, fit10, OpenBLAS Nehalem kernel; the fixed 1e-10
    # used before was 1.01e-10 on Haswell, 2.9e-10 on SandyBridge)
    bound, pole_bound = _rounding_bounds(sys, p, r, d, W, form)
    assert np.all(err <= bound), np.max(err / bound)
    pole_err = np.abs(np.sort_complex(sys.poles()) - np.sort_complex(p))
    assert np.all(pole_err <= pole_bound), np.max(pole_err / pole_bound)


def test_pole_residue_reference_matches_python_control_tf():
    # independent reference: the same function built as a rational polynomial ratio
    p = np.array([-1.0, -3.0 + 4.0j, -3.0 - 4.0j])
    r = np.array([2.0, 1.0 - 0.5j, 1.0 + 0.5j])
    d = 0.5
    den = np.real(np.poly(p))
    num = d * den
    for k in range(p.size):
        num = num + np.concatenate([[0.0], np.real(r[k] * np.poly(np.delete(p, k)))])
    tf = control.tf(num, den)
    ref = np.asarray(tf(1j * W)).ravel()
    np.testing.assert_allclose(pole_residue_response(p, r, d, 1j * W), ref, rtol=1e-12)
    sys = ss_from_pole_residue(p, r, d, form="modal")
    np.testing.assert_allclose(_freq(sys), ref, rtol=1e-12)


def test_modal_is_block_diagonal():
    p, r, d = _six_decade_set()
    A = ss_from_pole_residue(p, r, d, form="modal").A
    off = A.copy()
    i = 0
    n = A.shape[0]
    while i < n:
        size = 2 if i + 1 < n and A[i, i + 1] != 0 else 1
        off[i:i + size, i:i + size] = 0
        i += size
    assert np.all(off == 0)


def test_balanced_gramians_equal_and_diagonal():
    p, r, d = _ls_canceller_fit(10)
    sys = ss_from_pole_residue(p, r, d, form="balanced")
    Wc = control.gram(sys, "c")
    Wo = control.gram(sys, "o")
    # the Lyapunov solves (SLICOT through control.gram) leave a residual of about
    # n eps ||A|| ||W||, which the inverse of W -> A W + W A^T amplifies by 1/sep =
    # 1/(2 min|Re p|): relative error n eps ||A|| / (2 min|Re p|) (1.1e-7 here, measured
    # 2e-10 and 1e-9 used before); an unbalanced realisation (the modal form) is off by 0.6
    tol = sys.nstates * np.finfo(float).eps * np.linalg.norm(sys.A, 2) / (2 * np.min(-p.real))
    np.testing.assert_allclose(Wc, Wo, atol=tol * np.max(np.abs(Wc)))
    np.testing.assert_allclose(Wc, np.diag(np.diag(Wc)), atol=tol * np.max(np.abs(Wc)))


def test_controllable_warns_and_matches_on_small_system():
    p = np.array([-1.0, -10.0, -2.0 + 3.0j, -2.0 - 3.0j])
    r = np.array([1.0, -4.0, 0.5j, -0.5j])
    with pytest.warns(ConditioningWarning, match="badly"):
        sys = ss_from_pole_residue(p, r, 1.0, form="controllable")
    ref = pole_residue_response(p, r, 1.0, 1j * W)
    np.testing.assert_allclose(_freq(sys), ref, rtol=1e-9)
    # companion structure: ones on the subdiagonal
    np.testing.assert_array_equal(np.diag(sys.A, -1), np.ones(3))


def test_unstable_pole_warns():
    with pytest.warns(UnstableFitWarning, match="right half-plane"):
        sys = ss_from_pole_residue([-1.0, 0.5], [1.0, 1.0], 0.0, form="balanced")
    assert np.max(sys.poles().real) == pytest.approx(0.5)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"poles": [-1.0], "residues": [1.0], "form": "jordan"}, "form must be one of"),
        ({"poles": [-1.0 + 1j], "residues": [1.0]}, "conjugate pairs"),
        ({"poles": [-1 + 1j, -1 - 1j], "residues": [1 + 1j, 2 - 1j]}, "must be conjugate"),
        ({"poles": [-1.0, -2.0], "residues": [1.0]}, "same length"),
        ({"poles": [-1.0], "residues": [1j]}, "real residue"),
    ],
)
def test_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ss_from_pole_residue(**kwargs)


def test_reduce_reports_dropped_hsv_and_respects_bound():
    p, r, d = _ls_canceller_fit(16)
    sys = ss_from_pole_residue(p, r, d, form="modal")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        red = reduce(sys, 8)
    rsys, dropped = red
    assert rsys.nstates == 8
    assert dropped.size == 8
    # independent reference: gramians from scipy's Lyapunov solver, hsv = sqrt(eig(Wc Wo))
    import scipy.linalg

    A, B, C = sys.A, sys.B, sys.C
    Wc = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)
    Wo = scipy.linalg.solve_continuous_lyapunov(A.T, -C.T @ C)
    hsv = np.sqrt(np.sort(np.abs(np.linalg.eigvals(Wc @ Wo)))[::-1])
    np.testing.assert_allclose(red.hsv, hsv, rtol=1e-8)
    np.testing.assert_allclose(dropped, hsv[8:], rtol=1e-8)
    err = np.max(np.abs(_freq(rsys) - _freq(sys)))
    # Glover: sigma_{r+1} <= ||H - H_r||_inf <= 2 sum(dropped)
    assert dropped[0] <= err <= red.error_bound * (1 + 1e-6)
    np.testing.assert_allclose(red.error_bound, 2 * hsv[8:].sum(), rtol=1e-8)


@pytest.mark.parametrize(("order", "exc"), [(0, ValueError), (99, ValueError), (2.5, TypeError)])
def test_reduce_bad_order(order, exc):
    sys = ss_from_pole_residue([-1.0, -2.0, -3.0], [1.0, 1.0, 1.0])
    with pytest.raises(exc, match="order"):
        reduce(sys, order)


# ------------------------------------------------------------ improper controllers
class _PR:
    """A minimal pole-residue approximant (the attributes realize_controller reads)."""

    def __init__(self, p, r, d, band=(1e-3, 1e4)):
        self.poles, self.residues, self.direct, self.band = p, r, d, band
        self.order, self.method = len(p), "lsq"


def _fold_bound(res_sys, C2, p, r, d, w) -> np.ndarray:
    """Rounding bound on ``|realize_controller(C2, C1a)(jw) - C2(jw) C1a(jw)|``, per frequency.

    Three sources, each first order (``gamma = 4 n eps``, as in :func:`_rounding_bounds`):

    * the balanced C1a itself, ``_rounding_bounds``, multiplied by ``|C2(jw)|``;
    * the fold ``q(s) H(s) = (A, B, sum_k q_k C A^k, ...)`` of C2's numerator ``q`` into
      ``C1a / D2``: the products ``C A^k`` are rounded componentwise,
      ``|dCn| <= gamma sum_k |q_k| |C| |A|^k``, which meets ``x_c = (jw I - A)^-1 B``
      (and the Markov parameters in the direct term: ``gamma sum_k |q_k| |C||A|^(k-1)|B|``);
    * the evaluation of the folded ``(A, B, Cn, Dn)`` (TB05AD, normwise):
      ``gamma ((||A|| + w) |x_o| |x_c| + |Dn|)`` with ``x_o = Cn (jw I - A)^-1``.
    """
    import fracapprox as fa
    from fracapprox.approx._improper_factors import split_c2

    eps = np.finfo(float).eps
    s = 1j * np.asarray(w, dtype=float)
    c1 = ss_from_pole_residue(p, r, d, form="balanced")
    b1, _ = _rounding_bounds(c1, p, r, d, w, "balanced")
    q, inv_d2 = split_c2(fa.frac(C2))
    base = control.series(c1, inv_d2)
    Ab, Bb, Cb = np.abs(base.A), np.abs(base.B), np.abs(base.C)
    qa = np.abs(q[::-1])  # ascending: qa[k] multiplies s^k
    pows = [Cb]
    for _ in range(1, qa.size):
        pows.append(pows[-1] @ Ab)
    dC = sum(qa[k] * pows[k] for k in range(qa.size))
    dD = sum(qa[k] * float((pows[k - 1] @ Bb)[0, 0]) for k in range(1, qa.size))
    A, B, C, D = res_sys.A, res_sys.B, res_sys.C, res_sys.D
    n = A.shape[0]
    gamma = 4 * n * eps
    nA, ndC = np.linalg.norm(A, 2), np.linalg.norm(dC)
    out = np.empty(s.size)
    for i, sk in enumerate(s):
        xcb = np.linalg.norm(np.linalg.solve(sk * np.eye(base.nstates) - base.A, base.B))
        M = sk * np.eye(n) - A
        xc = np.linalg.norm(np.linalg.solve(M, B))
        xo = np.linalg.norm(np.linalg.solve(M.T, C.T))
        out[i] = ndC * xcb + dD + (nA + abs(sk)) * xo * xc + abs(D[0, 0])
    return np.abs(fa.frac(C2)(s)) * b1 + gamma * out


def test_times_polynomial_matches_direct_product():
    from fracapprox.approx._improper_factors import times_polynomial

    p = np.array([-1.0, -20.0, -3.0 + 4.0j, -3.0 - 4.0j])
    r = np.array([1.0, -2.0, 0.5 + 1.0j, 0.5 - 1.0j])
    sys = ss_from_pole_residue(p, r, 0.7, form="modal")
    q = [0.3, -1.0, 2.0]  # 0.3 s^2 - s + 2
    proper, rem = times_polynomial(sys, q)
    s = 1j * W
    ref = np.polyval(q, s) * pole_residue_response(p, r, 0.7, s)
    got = _freq(proper) + np.polyval(rem, s)
    np.testing.assert_allclose(got, ref, rtol=1e-10)
    # remainder: 0.3 * 0.7 s^2 + (-0.7 + 0.3 * sum(r)) s   (Markov parameter C B = sum r_k)
    np.testing.assert_allclose(rem, [0.21, -0.7 + 0.3 * np.sum(r).real, 0.0], atol=1e-12)


def test_realize_controller_exact_fold_for_strictly_proper_approximant():
    import fracapprox as fa

    p, r, _ = _ls_canceller_fit(12)
    a = _PR(p, r, 0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no filter warning: the fold is exact
        res = fa.realize_controller(fa.pid(0.1, kd=0.5), a)
    assert res.exact and res.tau is None
    ref = (0.1 + 0.5j * W) * pole_residue_response(p, r, 0.0, 1j * W)
    err = np.abs(_freq(res.sys) - ref)
    bound = _fold_bound(res.sys, fa.pid(0.1, kd=0.5), p, r, 0.0, W)
    assert np.all(err <= bound), np.max(err / bound)
    assert res.sys.nstates == 12


def test_realize_controller_filters_only_the_direct_remainder():
    import fracapprox as fa
    from fracapprox.realize._controller import DerivativeFilterWarning

    p, r, d = _ls_canceller_fit(12)
    a = _PR(p, r, d, band=(1e-3, 1e4))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the documented default (a fit band is known): silent
        res = fa.realize_controller(fa.pid(0.1, kd=0.5), a)
    assert not res.exact and res.tau == pytest.approx(1e-5)  # 1 / (10 wh)
    # without a band the default tau is a guess from the poles: the user is told to choose it
    with pytest.warns(DerivativeFilterWarning, match="no fit band"):
        fa.realize_controller(fa.pid(0.1, kd=0.5), _PR(p, r, d, band=None))
    s = 1j * W
    # closed form of the result: exact product minus kd d s + kd d s / (tau s + 1)
    c1 = pole_residue_response(p, r, d, s)
    ref = (0.1 + 0.5 * s) * c1 - 0.5 * d * s + 0.5 * d * s / (res.tau * s + 1)
    err = np.abs(_freq(res.sys) - ref)
    bound = _fold_bound(res.sys, fa.pid(0.1, kd=0.5), p, r, d, W)
    assert np.all(err <= bound), np.max(err / bound)
    np.testing.assert_allclose(res.remainder, [0.5 * d, 0.0], rtol=1e-12)
    assert "tau" in res.note
    # an explicit tau: no warning, used as given
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res2 = fa.realize_controller(fa.pid(0.1, kd=0.5), a, tau=1e-3)
    assert res2.tau == 1e-3


def test_realize_controller_pid_with_integrator():
    import fracapprox as fa

    p, r, _ = _ls_canceller_fit(10)
    a = _PR(p, r, 0.0)
    res = fa.realize_controller(fa.pid(1.0, ki=0.2, kd=0.5), a)
    s = 1j * W
    ref = (1.0 + 0.2 / s + 0.5 * s) * pole_residue_response(p, r, 0.0, s)
    # the balanced C1a's slow poles, seen through the integrator at w = 1e-4: 1.4e-9 to
    # 3e-8 relative by BLAS kernel (the fixed rtol=1e-8 failed on SandyBridge); the bound is
    # the rounding analysis of C1a and of the fold (_fold_bound)
    err = np.abs(_freq(res.sys) - ref)
    bound = _fold_bound(res.sys, fa.pid(1.0, ki=0.2, kd=0.5), p, r, 0.0, W)
    assert np.all(err <= bound), np.max(err / bound)
    assert res.exact


def test_realize_controller_fopid_through_approximate():
    import fracapprox as fa

    C1 = fa.canceller(8.2057, 20)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        a = fa.approximate(C1, order=10, band=(1e-2, 1e3))
        C2 = fa.fopid(0.5, 0.2, 0.5, 0.3, 0.5)
        res = fa.realize_controller(C2, a)
    assert res.c2_approximation is not None
    assert not res.exact  # C2 was replaced by a fit
    assert res.c2_approximation.order == a.order  # default: the order of C1's fit
    w = np.geomspace(1e-2, 1e3, 200)
    exact = C2(1j * w) * C1(1j * w)
    rel = np.abs(_freq(res.sys, w) / exact - 1)
    # the product of two fits: within the sum of their band errors (plus rounding)
    bound = a.error.max_rel + res.c2_approximation.error.max_rel
    assert np.max(rel) <= 1.01 * bound + 1e-9
    assert bound < 0.05


def test_to_ss_improper_without_tau_raises():
    import fracapprox as fa
    from fracapprox.realize._controller import to_ss

    with pytest.raises(fa.ImproperSystemError, match="tau"):
        to_ss(fa.pid(1.0, kd=2.0))
    sys = to_ss(fa.pid(1.0, kd=2.0), tau=0.01)
    s = 1j * W
    np.testing.assert_allclose(_freq(sys), 1.0 + 2.0 * s / (0.01 * s + 1), rtol=1e-10)
    with pytest.raises(ValueError, match="tau"):
        to_ss(fa.pid(1.0, kd=2.0), tau=-1.0)


def test_plant_cascade_matches_exact_example_plants():
    import fracapprox as fa
    from fracapprox.approx._improper_factors import plant_ss

    for G, rtol in ((fa.plants.example1(), 1e-11), (fa.plants.example2(), 1e-8)):
        sys = plant_ss(G)
        ref = G(1j * W)
        np.testing.assert_allclose(_freq(sys), ref, rtol=rtol)


@pytest.mark.parametrize("form", ["balanced", "modal"])
def test_approximation_ss_delegates(form):
    import fracapprox as fa

    C1 = fa.canceller(8.2057, 20)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        a = fa.approximate(C1, order=8, band=(1e-2, 1e3))
    sys = a.ss(form=form)
    assert sys.nstates == a.order
    np.testing.assert_allclose(_freq(sys), a(1j * W), rtol=1e-10)
    with pytest.raises(ValueError, match="form must be one of"):
        a.ss(form="observable")


def test_balanced_drops_redundant_states_with_short_warning():
    # a pole repeated 30 times, each with residue 1, is one state: 30 / (s + 1) (closed form)
    with pytest.warns(UserWarning, match="29 of 30 states") as rec:
        sys = ss_from_pole_residue([-1.0] * 30, [1.0] * 30, 0.0, form="balanced")
    # the warning states a count and a bound, not the list of every dropped value
    assert all(len(str(w.message)) < 300 for w in rec if "states" in str(w.message))
    assert sys.nstates == 1
    s = 1j * W
    np.testing.assert_allclose(_freq(sys), 30.0 / (s + 1.0), rtol=1e-12)


@pytest.mark.parametrize("direct", ["x", None, [1.0, 2.0]])
def test_bad_direct_names_argument(direct):
    with pytest.raises(TypeError, match="direct must be a finite real number"):
        ss_from_pole_residue([-1.0], [1.0], direct)


@pytest.mark.parametrize("c2_order", [0, -3, 2.5, True])
def test_realize_controller_bad_c2_order(c2_order):
    import fracapprox as fa

    p, r, _ = _ls_canceller_fit(6)
    with pytest.raises(ValueError, match="c2_order"):
        fa.realize_controller(fa.fopid(0.5, 0.2, 0.5, 0.3, 0.5), _PR(p, r, 0.0), c2_order=c2_order)


@pytest.mark.parametrize("n", [10, 16])
def test_balanced_and_modal_well_conditioned_over_eight_decades(n):
    # poles over 8 decades: cond(A) cannot be below the spread max|p|/min|p| = 1e8; the modal
    # and balanced forms stay at it (near-normal A, eigenvector condition ~1), the companion
    # form does not (the reason for its ConditioningWarning)
    p, r, d = _ls_canceller_fit(n)
    spread = np.abs(p).max() / np.abs(p).min()
    for form in ("modal", "balanced"):
        A = ss_from_pole_residue(p, r, d, form=form).A
        assert np.linalg.cond(A) <= 10 * spread
        assert np.linalg.cond(np.linalg.eig(A)[1]) <= 10
    with pytest.warns(ConditioningWarning):
        Ac = ss_from_pole_residue(p, r, d, form="controllable").A
    assert np.linalg.cond(Ac) >= 1e6 * spread


def test_discrete_or_mimo_approximant_rejected():
    # a discrete approximant would have its "s" multiplied in the z domain: silently wrong
    import fracapprox as fa

    c1 = control.ss(control.tf([3.0], [1.0, 3.0]))
    c1d = control.sample_system(c1, 0.1)
    mimo = control.ss(-np.eye(2), np.eye(2), np.eye(2), np.zeros((2, 2)))
    G, C2 = fa.plants.example1(), fa.pid(0.1, kd=0.5)
    t = np.linspace(0, 1, 11)
    for bad, match in ((c1d, "continuous-time"), (control.tf(c1d), "continuous-time"),
                       (mimo, "SISO")):
        with pytest.raises(ValueError, match=f"approx: .*{match}"):
            fa.realize_controller(C2, bad)
        with pytest.raises(ValueError, match=f"approx: .*{match}"):
            fa.compare(G, C2, fa.FracTF([3.0], [1.0, 3.0]), bad, t)
    with pytest.raises(ValueError, match="sys: .*continuous-time"):
        fa.discretize(c1d, 0.01)


def test_reduce_accepts_an_approximation():
    import fracapprox as fa

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        a = fa.approximate(fa.canceller(8.2057, 20), order=12, band=(1e-2, 1e3))
        red = reduce(a, 6)
    assert red.sys.nstates == 6 and red.dropped.size == 6
    err = np.max(np.abs(_freq(red.sys) - a(1j * W)))  # against the fit's own pole-residue sum
    assert red.dropped[0] <= err <= red.error_bound * (1 + 1e-6)


@pytest.mark.parametrize(
    ("num", "den"),
    [
        ([1.0, 3.0, 2.0], [1.0, 1.0, 1.0]),  # two real zeros over a complex pole pair
        ([1.0, 1.0, 1.0], [1.0, 3.0, 2.0]),  # a complex zero pair over two real poles
        ([1.0, 6.0, 11.0, 6.0], [1.0, 1.0, 1.0, 1.0]),
        ([1.0, 1.0, 1.0, 0.0], [1.0, 3.0, 3.0, 1.0]),  # triple pole: roots only to eps^(1/3)
        ([-4.0, 1.0], [1.0, 0.0, 0.0]),  # double integrator
    ],
)
def test_plant_ss_biproper_and_repeated_poles(num, den):
    # these proper plants raised "could not pair numerator factors (improper plant)", or were
    # realised with a 7e-6 error (triple pole); reference: numpy polyval of the coefficients
    import fracapprox as fa
    from fracapprox.approx._improper_factors import plant_ss

    sys = plant_ss(fa.FracTF(num, den))
    assert sys.nstates == len(den) - 1
    s = 1j * np.geomspace(1e-2, 1e2, 200)
    np.testing.assert_allclose(_freq(sys, s.imag), np.polyval(num, s) / np.polyval(den, s),
                               rtol=1e-12)


def test_non_finite_state_space_rejected_naming_the_argument(tmp_path):
    import fracapprox as fa

    nan_ss = control.ss([[np.nan]], [[1.0]], [[1.0]], [[0.0]])
    G, C2 = fa.plants.example1(), fa.pid(0.1, kd=0.5)
    cases = [
        (lambda: fa.realize_controller(C2, nan_ss), "approx: .*NaN or inf"),
        (lambda: fa.compare(G, C2, fa.FracTF([1.0], [1.0, 1.0]), nan_ss, np.linspace(0, 1, 11)),
         "approx: .*NaN or inf"),
        (lambda: fa.discretize(nan_ss, 1e-3), "sys: .*NaN or inf"),
        (lambda: fa.reduce(nan_ss, 1), "sys: .*NaN or inf"),
        (lambda: fa.save(nan_ss, tmp_path / "n.json"), "obj: .*NaN or inf"),
        (lambda: fa.to_sos(control.ss([[np.nan]], [[1.0]], [[1.0]], [[0.0]], 0.1)),
         "sys_d: .*NaN or inf"),
    ]
    for call, match in cases:
        with pytest.raises(ValueError, match=match):
            call()
