"""A delayed loop with a fractional canceller and plant poles on the branch cut.

The canceller ``C1 = 1 / (1 + (s/z)^(1/2))`` of ``G = (1 - s/z) exp(-s) / ((2s + 1)(s + 1))``
puts the plant's poles ``-1/2`` and ``-1`` on the cut ``(-inf, 0]`` of ``s^(1/2)``: the
loop transfer has no Laurent expansion there, so the series in ``exp(-s tau)`` must leave
them to the contour (which encloses the cut), as the delay-free inversion does. Subtracting
"principal parts" from a Taylor expansion of ``s^(1/2)`` across the cut gave ``y(1.5) = -0.091``
with an estimate of ``1e-14``; the answer is ``-0.0295``.

Reference: each term ``f_k = L^-1[L0^k / s]`` by mpmath's Talbot inversion at 40 digits,
``y(t) = sum_{1 <= k < t} (-1)^(k+1) f_k(t - k)`` (the method of steps).
"""

import mpmath as mpm
import numpy as np
import pytest

import fracapprox as fa

s = fa.s


def _reference(t: float) -> float:
    z = mpm.mpf("0.5")

    def L0(x):
        return ((mpm.mpf("0.3") + mpm.mpf("0.1") / x) / (1 + mpm.sqrt(x / z))
                * (1 - x / z) / ((2 * x + 1) * (x + 1)))

    with mpm.workdps(40):
        y = mpm.mpf(0)
        k = 1
        while k < t:
            y += (-1) ** (k + 1) * mpm.invertlaplace(lambda x, k=k: L0(x) ** k / x,
                                                     mpm.mpf(t) - k, method="talbot")
            k += 1
        return float(y)


@pytest.fixture(scope="module")
def loop():
    G = fa.delay(1.0) * (1 - s / 0.5) / ((2 * s + 1) * (s + 1))
    C1, _ = fa.partial_cancel(G, 2)
    return fa.closed_loop(G, fa.pid(0.3, 0.1) * C1)


def test_poles_on_the_cut_are_left_to_the_contour(loop):
    t = np.array([0.5, 1.25, 1.5, 2.2, 2.9, 3.7, 4.4, 5.6])
    r = loop.step(t)
    ref = np.array([_reference(x) for x in t])
    err = np.abs(r.outputs["y"] - ref)
    assert np.all(err <= r.error_y), (err, r.error_y)
    assert err.max() < 1e-10
