"""Margins.sm / Margins.w_sm: min |1 + L(jw)| on the exact loop (python-control's names)."""

import control as ct
import numpy as np
import pytest

import fracapprox as fa


def _example1_loop(w):
    """L(jw) = C2 C1 G for Example 1, v = 20, by closed forms (numpy only)."""
    s = 1j * w
    num, den = [-4.906, -0.5884, 335.17], [1.0, 0.55437, 139.6, 27.91, 0.0]
    z = max(r.real for r in np.roots(num) if r.real > 0)  # the RHP zero, 8.2057
    v = 20
    q = sum((s / z) ** ((k - 1) / v) for k in range(1, v + 1))  # C1 = 1 / Q (principal powers)
    return (0.1 + 0.5 * s) * np.polyval(num, s) / np.polyval(den, s) / q


def test_example1_sm_matches_dense_grid():
    G = fa.plants.example1()
    _, P = fa.partial_cancel(G, 20)
    m = fa.margins(fa.pid(0.1, kd=0.5) * P)
    w = np.geomspace(1e-3, 1e3, 1_000_001)
    d = np.abs(1 + _example1_loop(w))
    k = int(np.argmin(d))
    w2 = np.linspace(w[k - 2], w[k + 2], 200_001)  # zoom on the minimum
    d2 = np.abs(1 + _example1_loop(w2))
    j = int(np.argmin(d2))
    assert m.sm == pytest.approx(d2[j], abs=1e-6)
    assert m.w_sm == pytest.approx(w2[j], rel=1e-4)
    assert m.sm <= d2[j] + 1e-12  # a minimum, never above the sampled one


@pytest.mark.parametrize("L", [ct.tf([2], [1, 1, 1]), ct.tf([4, 1], [1, 2, 3, 0]),
                               ct.tf([1], [1, 3, 3, 1]) * 3])
def test_integer_loops_match_python_control(L):
    gm, pm, sm, wpc, wgc, wms = ct.stability_margins(L)
    m = fa.margins(L)
    # python-control refines sm on its own grid; ours is at least as small
    assert m.sm == pytest.approx(sm, rel=1e-6)
    assert m.w_sm == pytest.approx(wms, rel=1e-4)


def test_modulus_margin_false_skips_only_sm(monkeypatch):
    """margins(L, modulus_margin=False): the same crossings and margins, sm and w_sm nan; the
    callers that need only the crossings (u window, loop weight, design's phase-margin
    constraint) do not pay for the refinement of |1 + L| (the costly part on the paper's loops)."""
    import fracapprox.exact._loop_margins as lm
    from fracapprox.loopfit import highest_crossover as crossover_frequency
    from fracapprox.loopfit._u_window import default_u_t_min

    # a fractional loop with crossings of both kinds, whose sm is quick to refine
    G1 = fa.plants.example1()
    L1 = fa.pid(0.05, kd=0.05) * fa.partial_cancel(G1, 2)[1]
    full, lean = fa.margins(L1), fa.margins(L1, modulus_margin=False)
    assert {c.kind for c in full.crossings} == {"gain", "phase"}
    assert lean.crossings == full.crossings and tuple(lean) == tuple(full)
    assert lean.grid_points == full.grid_points and np.isfinite(full.sm)
    assert np.isnan(lean.sm) and np.isnan(lean.w_sm)
    assert np.isnan(fa.margins(fa.frac(0), modulus_margin=False).sm)
    # Example 2's loop, where sm is the costly part of margins (2 s of the 2.1 s)
    G = fa.plants.example2()
    C1, _ = fa.partial_cancel(G, 5)
    C2 = fa.pid(5.0, kd=2.0)
    L = C2 * C1 * G
    wc = max(c.omega for c in fa.margins(L, modulus_margin=False).crossings
             if c.kind == "gain")

    def refuse(*args):
        raise AssertionError("stability_margin computed but not used")

    monkeypatch.setattr(lm, "stability_margin", refuse)
    assert crossover_frequency(L) == wc
    assert default_u_t_min(G, C2, C1) == pytest.approx(2.17e-3 / wc, rel=1e-15)
    d = fa.design(G1, "pd", v=20, constraints={"phase_margin": 60.0},
                  maxfev=0, polish_maxfev=0)
    assert np.isfinite(d.metrics["phase_margin"])
