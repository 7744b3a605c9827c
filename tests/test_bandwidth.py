"""One bandwidth for every layer (responses/_bandwidth.py), against closed forms.

For ``T = w0^2 / (s^2 + 2 zeta w0 s + w0^2)``: ``|T(jw)|^2 = w0^4 / ((w0^2 - w^2)^2 + (2
zeta w0 w)^2)``, so the frequency where ``|T|`` is half its peak ``P`` solves a quadratic
in ``w^2``; for ``1/(s + 1)``, ``|T| = 1/2`` at ``w = sqrt(3)``.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fracapprox as fa
from fracapprox.loopfit import highest_crossover
from fracapprox.loopfit._u_window import closed_loop_bandwidth
from fracapprox.responses._bandwidth import bandwidth

s = fa.s


def _second_order_half_peak(w0: float, zeta: float) -> float:
    # peak of |T|: 1 for zeta >= 1/sqrt(2), else 1 / (2 zeta sqrt(1 - zeta^2))
    peak = 1.0 if zeta >= 1 / math.sqrt(2) else 1.0 / (2 * zeta * math.sqrt(1 - zeta**2))
    h = peak / 2
    # w0^4 / h^2 = (w0^2 - x)^2 + 4 zeta^2 w0^2 x, x = w^2: x^2 + (4 zeta^2 - 2) w0^2 x
    # + w0^4 (1 - 1/h^2) = 0, the larger root is past the peak
    b = (4 * zeta**2 - 2) * w0**2
    c = w0**4 * (1 - 1 / h**2)
    x = (-b + math.sqrt(b * b - 4 * c)) / 2
    return math.sqrt(x)


def test_first_order():
    assert bandwidth(fa.frac(1 / (s + 1))) == pytest.approx(math.sqrt(3), rel=1e-12)


@pytest.mark.parametrize("zeta", [0.1, 0.3, 0.7, 1.5])
def test_second_order_closed_form(zeta):
    w0 = 2.0
    T = fa.frac(w0**2 / (s**2 + 2 * zeta * w0 * s + w0**2))
    assert bandwidth(T) == pytest.approx(_second_order_half_peak(w0, zeta), rel=1e-12)


@settings(max_examples=20, deadline=None)
@given(k=st.floats(1e-6, 1e6), zeta=st.floats(0.05, 2.0))
def test_scale_free(k, zeta):
    T = fa.frac(1 / (s**2 + 2 * zeta * s + 1))
    Tk = fa.frac(1 / ((s / k) ** 2 + 2 * zeta * (s / k) + 1))
    assert bandwidth(Tk) == pytest.approx(k * bandwidth(T), rel=1e-10)


def test_closed_loop_bandwidth_is_the_bandwidth_of_T():
    # the open-loop form (pointwise L / (1 + L)) and the closed loop built as a FracTF agree
    L = fa.frac(0.4 * (1 - s / 8) / ((s + 1) * (s + 1.5)))  # |L| < 1: no gain crossover
    assert highest_crossover(L) is None
    T = fa.feedback(L, 1)
    assert closed_loop_bandwidth(L) == pytest.approx(bandwidth(fa.frac(T)), rel=1e-12)


def test_crossover_frequency_is_a_deprecated_name_of_highest_crossover():
    from fracapprox.loopfit import crossover_frequency

    L = fa.frac(2 / (s * (s + 1)))
    with pytest.warns(DeprecationWarning, match="highest_crossover"):
        assert crossover_frequency(L) == highest_crossover(L)
    with warnings.catch_warnings(), pytest.raises(TypeError, match="omega_range"):
        warnings.simplefilter("ignore", DeprecationWarning)
        crossover_frequency(L, omega_range=(1e-3, 1e3))
    # |L(j wc)| = 1 for L = 2 / (s (s + 1)): wc^2 (wc^2 + 1) = 4
    assert highest_crossover(L) == pytest.approx(np.sqrt((-1 + np.sqrt(17)) / 2), rel=1e-12)
