"""fa.frd (python-control FrequencyResponseData of exact systems) and fa.bode_plot (Agg)."""

import control as ct
import matplotlib
import numpy as np
import pytest

import fracapprox as fa

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


@pytest.fixture(scope="module")
def c1():
    C1, _ = fa.partial_cancel(fa.plants.example1(), 20)
    return C1


def _q_closed_form(s, z=None, v=20):
    """Q_{z,v}(s) = (1 - s/z) / (1 - (s/z)^(1/v)) (paper eq. 4), independent of FracTF."""
    if z is None:
        z = max(r.real for r in np.roots([-4.906, -0.5884, 335.17]) if r.real > 0)
    x = s / z
    return (1 - x) / (1 - x ** (1 / v))


def test_frd_equals_exact_response(c1):
    w = np.geomspace(1e-2, 1e3, 400)
    F = fa.frd(c1, w)
    assert isinstance(F, ct.FrequencyResponseData)
    np.testing.assert_array_equal(F.omega, w)
    h = F.frdata[0, 0]
    np.testing.assert_allclose(h, c1(1j * w), rtol=1e-14, atol=0)
    ref = 1 / _q_closed_form(1j * w)
    np.testing.assert_allclose(h, ref, rtol=1e-12)  # against the closed form of C1
    cp = ct.bode_plot(F)
    assert cp.axes.shape == (2, 1) and len(cp.axes[0, 0].get_lines()) == 1
    plt.close("all")


def test_frd_of_approximation_and_control_system(c1):
    w = np.geomspace(1e-1, 1e2, 50)
    a = fa.approximate(c1, order=8)
    np.testing.assert_allclose(fa.frd(a, w).frdata[0, 0], a(1j * w), rtol=1e-14)
    G = ct.tf([1], [1, 2, 1])
    np.testing.assert_allclose(fa.frd(G, w).frdata[0, 0], 1 / (1j * w + 1) ** 2, rtol=1e-13)
    np.testing.assert_allclose(fa.frd(lambda s: 1 / (s + 3), w).frdata[0, 0],
                               1 / (1j * w + 3), rtol=1e-15)
    with pytest.raises(ValueError, match="increasing"):
        fa.frd(G, w[::-1])
    with pytest.raises(TypeError, match="callable"):
        fa.frd("C1", w)


def test_bode_plot_overlays_exact_and_approximations(c1):
    a10 = fa.approximate(c1, order=10)
    a6 = fa.approximate(c1, order=6)
    fig = fa.bode_plot(c1, a10, a6, a6.tf())
    mag, phase, err = fig.axes[:3]
    assert len(fig.axes) == 3
    assert len(mag.get_lines()) == 4 and len(phase.get_lines()) == 4
    assert len(err.get_lines()) == 3  # one error curve per non-reference system
    assert mag.get_xscale() == "log" and err.get_yscale() == "log"
    # the shaded band is the approximations' band
    spans = [p for p in mag.patches]
    assert spans, "fit band not shaded"
    x0, x1 = spans[0].get_x(), spans[0].get_x() + spans[0].get_width()
    assert (x0, x1) == pytest.approx(a10.band)
    # the error curve of the order-10 fit is its measured relative error inside the band
    w, rel = err.get_lines()[0].get_data()
    inside = (w >= a10.band[0]) & (w <= a10.band[1])
    expect = np.abs(a10(1j * w[inside]) / c1(1j * w[inside]) - 1)
    np.testing.assert_allclose(rel[inside], expect, rtol=1e-12)
    plt.close(fig)


def test_bode_plot_single_system_and_bad_input(c1):
    fig = fa.bode_plot(c1, omega=np.geomspace(1e-2, 1e2, 100))
    assert len(fig.axes) == 2
    plt.close(fig)
    with pytest.raises(TypeError, match="at least one"):
        fa.bode_plot()
    with pytest.raises(ValueError, match="band"):
        fa.bode_plot(c1, band=(10, 1))


def _legend(fig):
    return [t.get_text() for t in fig.axes[0].get_legend().get_texts()]


def test_bode_plot_labels_two_fits_of_one_order_apart(c1):
    """Two fits of the same order and method were both labelled "order 6 (...)"; the defaults
    are now distinct, and label= (python-control's bode_plot keyword) sets them."""
    a = fa.approximate(c1, order=6, band=(1e-2, 1e2))
    b = fa.approximate(c1, order=6, band=(1e-1, 1e1))
    fig = fa.bode_plot(c1, a, b, omega=np.geomspace(1e-2, 1e2, 100))
    names = _legend(fig)
    assert len(set(names)) == 3 and names[0] == "exact"
    assert names[1].startswith(f"order 6 ({a.method})") and names[1] != names[2]
    assert fig.axes[2].get_lines()[0].get_label() == names[1]  # the error panel agrees
    plt.close(fig)
    fig = fa.bode_plot(c1, a, b, omega=np.geomspace(1e-2, 1e2, 100),
                       label=["C1", "wide band", "narrow band"])
    assert _legend(fig) == ["C1", "wide band", "narrow band"]
    assert "wide band" in fig.axes[2].get_ylabel() or "C1" in fig.axes[2].get_ylabel()
    plt.close(fig)
    fig = fa.bode_plot(c1, label="C1")  # one system: one string, as control.bode_plot
    assert _legend(fig) == ["C1"]
    plt.close(fig)
    with pytest.raises(ValueError, match="one string per system"):
        fa.bode_plot(c1, a, label=["only one"])
