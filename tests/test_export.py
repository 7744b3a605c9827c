"""Discretisation, second-order sections, JSON/MAT round trips and the C header.

References: the closed-form Tustin map of 1/(s + a); python-control's own
evaluation of the discrete state space; scipy.signal.sosfilt /
python-control impulse responses; a C driver compiled with the system ``cc``
that runs the exported header; scipy.io.loadmat read back independently.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import warnings

import control
import numpy as np
import pytest
import scipy.io
import scipy.signal

import fracapprox as fa
from fracapprox.exceptions import FracApproxError
from fracapprox.realize._sampling import SamplingWarning

pytestmark = pytest.mark.numeric  # numerically sensitive: rerun under a second BLAS kernel

DT = 1e-3


@pytest.fixture(scope="module")
def approx():
    C1 = fa.canceller(8.2057, 20)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return fa.approximate(C1, order=10, band=(1e-2, 1e3))


@pytest.fixture(scope="module")
def sys_d(approx):
    return fa.discretize(approx, DT)


# ------------------------------------------------------------------- discretize
def test_tustin_closed_form():
    a, dt = 3.0, 0.05
    sd = fa.discretize(control.ss(control.tf([1.0], [1.0, a])), dt)
    z = np.exp(1j * np.linspace(0.01, 3.0, 50))
    # s = (2/dt)(z-1)/(z+1)  =>  H(z) = dt (z + 1) / ((2 + a dt) z - (2 - a dt))
    ref = dt * (z + 1) / ((2 + a * dt) * z - (2 - a * dt))
    np.testing.assert_allclose(np.asarray(sd(z)).ravel(), ref, rtol=1e-12)
    assert sd.dt == dt


def test_prewarp_matches_at_prewarp_frequency(approx):
    w0 = 200.0
    sd = fa.discretize(approx, DT, prewarp=w0)
    hd = complex(np.asarray(sd(np.exp(1j * w0 * DT))).ravel()[0])
    hc = complex(approx(np.array([1j * w0]))[0])
    assert abs(hd / hc - 1) <= 1e-9


def test_zoh_closed_form_and_pole_map(approx):
    # ZOH of a / (s + a): H(z) = (1 - e^(-a dt)) / (z - e^(-a dt))   (closed form)
    a, dt = 3.0, 0.05
    sd1 = fa.discretize(control.ss(control.tf([a], [1.0, a])), dt, method="zoh")
    z = np.exp(1j * np.linspace(0.01, 3.0, 50))
    e = np.exp(-a * dt)
    np.testing.assert_allclose(np.asarray(sd1(z)).ravel(), (1 - e) / (z - e), rtol=1e-12)
    # on the approximant: the discrete poles are exp(p dt) for the fit's poles, and the DC gain
    # is kept (ZOH is exact for constant inputs)
    sd = fa.discretize(approx, DT, method="zoh")
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(sd.A)),
                               np.sort_complex(np.exp(np.asarray(approx.poles) * DT)), rtol=1e-10)
    h1 = complex(np.asarray(sd(1.0)).ravel()[0])
    h0 = complex(approx(np.array([0.0 + 0.0j]))[0])
    assert abs(h1 / h0 - 1) <= 1e-9


@pytest.mark.parametrize("dt", [0.0, -1e-3, float("nan")])
def test_bad_dt(approx, dt):
    with pytest.raises(ValueError, match="dt"):
        fa.discretize(approx, dt)


def test_dt_too_large_warns_with_nyquist(approx):
    with pytest.warns(SamplingWarning, match=r"Nyquist frequency pi/dt = 314\.2 rad/s"):
        fa.discretize(approx, 0.01)  # band edge 1e3 rad/s > pi / 0.01


def test_unknown_method_and_bad_prewarp(approx):
    with pytest.raises(ValueError, match="method must be one of"):
        fa.discretize(approx, DT, method="matched")
    with pytest.raises(ValueError, match="Nyquist"):
        fa.discretize(approx, DT, prewarp=1e5)
    with pytest.raises(ValueError, match="prewarp applies"):
        fa.discretize(approx, DT, method="zoh", prewarp=10.0)


# ------------------------------------------------------------------------ SOS
def test_sos_reproduces_discrete_response(sys_d):
    sos = fa.to_sos(sys_d)
    assert sos.shape[1] == 6
    np.testing.assert_array_equal(sos[:, 3], 1.0)
    w = np.geomspace(1e-3, 0.99 * np.pi / DT, 300)
    _, h = scipy.signal.sosfreqz(sos, worN=w * DT)
    ref = np.asarray(sys_d(np.exp(1j * w * DT))).ravel()
    np.testing.assert_allclose(h, ref, rtol=1e-7)
    x = np.zeros(3000)
    x[0] = 1.0
    y = scipy.signal.sosfilt(sos, x)
    # python-control's discrete impulse response is the pulse response divided by dt
    yi = control.impulse_response(sys_d, T=np.arange(3000) * DT).outputs * DT
    np.testing.assert_allclose(y, yi, rtol=0, atol=1e-12 * np.max(np.abs(yi)))


def test_sos_strictly_proper_discrete_has_delays():
    c = control.ss(control.tf([1.0, 3.0], [1.0, 2.0, 10.0, 5.0]))
    sd = control.sample_system(c, 0.05, method="zoh")
    sos = fa.to_sos(sd)
    x = np.zeros(400)
    x[0] = 1.0
    y = scipy.signal.sosfilt(sos, x)
    yi = control.impulse_response(sd, T=np.arange(400) * 0.05).outputs * 0.05
    assert y[0] == 0.0  # strictly proper: no direct feed-through
    np.testing.assert_allclose(y, yi, rtol=0, atol=1e-13)


def test_to_sos_rejects_continuous(approx):
    with pytest.raises(ValueError, match="discrete"):
        fa.to_sos(approx.ss())


# ------------------------------------------------------------------ save / load
@pytest.mark.parametrize("suffix", [".json", ".mat"])
def test_approximation_round_trip(approx, tmp_path, suffix):
    path = fa.save(approx, tmp_path / f"c1{suffix}")
    back = fa.load(path)
    np.testing.assert_array_equal(back.poles, approx.poles)
    np.testing.assert_array_equal(back.residues, approx.residues)
    assert back.direct == approx.direct
    assert back.band == approx.band
    assert back.method == approx.method
    assert back.order == approx.order
    assert back.error.max_db == approx.error.max_db
    assert back.error.max_deg == approx.error.max_deg
    w = np.geomspace(1e-3, 1e4, 50)
    np.testing.assert_array_equal(back(1j * w), approx(1j * w))


def test_json_metadata(approx, tmp_path):
    path = fa.save(approx, tmp_path / "c1.json", target="C1 = 1/Q(8.2057, 20)")
    data = json.loads(path.read_text())
    assert data["target"] == "C1 = 1/Q(8.2057, 20)"
    assert data["band"] == list(approx.band)
    for key in ("target", "band", "method", "order", "error", "fracapprox_version"):
        assert key in data
    assert data["fracapprox_version"] == fa.__version__
    assert data["order"] == approx.order


def test_mat_loads_with_scipy_and_reproduces_response(approx, tmp_path):
    path = fa.save(approx, tmp_path / "c1.mat")
    m = scipy.io.loadmat(path)
    sys = control.ss(m["A"], m["B"], m["C"], m["D"])
    w = np.geomspace(1e-2, 1e3, 100)
    np.testing.assert_allclose(np.asarray(sys(1j * w)).ravel(), approx(1j * w), rtol=1e-9)


@pytest.mark.parametrize("suffix", [".json", ".mat"])
def test_statespace_round_trip(sys_d, tmp_path, suffix):
    back = fa.load(fa.save(sys_d, tmp_path / f"sd{suffix}"))
    for name in ("A", "B", "C", "D"):
        np.testing.assert_array_equal(getattr(back, name), getattr(sys_d, name))
    assert back.dt == sys_d.dt


def test_mat_has_sos_for_discrete(sys_d, tmp_path):
    m = scipy.io.loadmat(fa.save(sys_d, tmp_path / "sd.mat"))
    np.testing.assert_array_equal(m["sos"], fa.to_sos(sys_d))


def test_load_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such file"):
        fa.load(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(FracApproxError, match="not a readable"):
        fa.load(bad)
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"kind": "banana"}))
    with pytest.raises(FracApproxError, match="unknown kind"):
        fa.load(other)
    with pytest.raises(ValueError, match=r"\.json or \.mat"):
        fa.load(tmp_path / "x.txt")
    junk = tmp_path / "junk.mat"
    junk.write_bytes(b"\x00garbage" * 10)
    with pytest.raises(FracApproxError, match="not a readable"):
        fa.load(junk)


def test_save_errors(tmp_path, approx):
    with pytest.raises(ValueError, match=r"\.json or \.mat"):
        fa.save(approx, tmp_path / "c1.txt")
    with pytest.raises(TypeError, match="Approximation or a control.StateSpace"):
        fa.save([1, 2, 3], tmp_path / "c1.json")


# --------------------------------------------------------------------- C header
DRIVER = r"""
#include <stdio.h>
#include "canceller.h"
int main(void)
{
    canceller_state st;
    canceller_reset(&st);
    for (int k = 0; k < 3000; ++k) {
        double y = canceller_step(&st, k == 0 ? 1.0 : 0.0);
        printf("%.17g\n", y);
    }
    return 0;
}
"""


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
def test_c_header_compiles_and_filters(sys_d, tmp_path):
    header = fa.export_c(sys_d, tmp_path / "canceller.h", name="canceller")
    subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", "-c", "-x", "c", str(header), "-o",
                    str(tmp_path / "h.o")], check=True, capture_output=True)
    (tmp_path / "drv.c").write_text(DRIVER)
    exe = tmp_path / "drv"
    subprocess.run(["cc", "-std=c99", "-O2", "-I", str(tmp_path), str(tmp_path / "drv.c"), "-o",
                    str(exe)], check=True, capture_output=True)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    y_c = np.array([float(v) for v in out.split()])
    x = np.zeros(3000)
    x[0] = 1.0
    y_sos = scipy.signal.sosfilt(fa.to_sos(sys_d), x)
    np.testing.assert_allclose(y_c, y_sos, rtol=0, atol=1e-15 * np.max(np.abs(y_sos)) + 1e-300)
    # and the discrete state-space response (python-control), independently of the SOS
    yi = control.impulse_response(sys_d, T=np.arange(3000) * DT).outputs * DT
    np.testing.assert_allclose(y_c, yi, rtol=0, atol=1e-12 * np.max(np.abs(yi)))


def test_export_c_bad_name(sys_d, tmp_path):
    with pytest.raises(ValueError, match="C identifier"):
        fa.export_c(sys_d, tmp_path / "x.h", name="1bad-name")


def test_to_sos_rejects_mimo():
    sd = control.ss(np.diag([0.5, 0.2]), np.eye(2), np.eye(2), np.zeros((2, 2)), 0.1)
    with pytest.raises(ValueError, match="SISO"):
        fa.to_sos(sd)


def test_export_c_rejects_non_finite_or_unnormalised_sos(tmp_path):
    with pytest.raises(ValueError, match="finite"):
        fa.export_c(np.full((1, 6), np.nan), tmp_path / "x.h")
    with pytest.raises(ValueError, match="a0 = 1"):
        fa.export_c(np.array([[1.0, 0.0, 0.0, 2.0, 0.5, 0.0]]), tmp_path / "x.h")
    assert not (tmp_path / "x.h").exists()


@pytest.mark.parametrize("text", ["[1, 2]", "3.5", '"approximation"', "null"])
def test_load_json_that_is_not_an_object(tmp_path, text):
    f = tmp_path / "x.json"
    f.write_text(text)
    with pytest.raises(FracApproxError, match="not a readable"):
        fa.load(f)


def test_discretize_transfer_functions_and_bad_sys():
    # integer-order FracTF and python-control tf: same closed-form Tustin map as above
    a, dt = 3.0, 0.05
    z = np.exp(1j * np.linspace(0.01, 3.0, 50))
    ref = dt * (z + 1) / ((2 + a * dt) * z - (2 - a * dt))
    for sys in (fa.FracTF([1.0], [1.0, a]), control.tf([1.0], [1.0, a])):
        sd = fa.discretize(sys, dt)
        np.testing.assert_allclose(np.asarray(sd(z)).ravel(), ref, rtol=1e-12)
    with pytest.raises(fa.ImproperSystemError, match="tau"):
        fa.discretize(fa.pid(1.0, kd=2.0), dt)
    with pytest.raises(fa.NotIntegerOrderError, match="approximate"):
        fa.discretize(fa.canceller(8.2057, 20), dt)
    with pytest.raises(TypeError, match="sys: expected"):
        fa.discretize([1.0, 2.0], dt)
    with pytest.raises(TypeError, match="prewarp"):
        fa.discretize(control.tf([1.0], [1.0, a]), dt, prewarp="fast")


def test_to_sos_warns_when_sections_do_not_reproduce_the_model(sys_d, monkeypatch):
    import fracapprox.realize._sections as ex

    real = ex._sections_from_zpk

    def perturbed(z, p, k):
        sos = real(z, p, k)
        sos[-1, 4] *= 1 + 1e-4  # move one pole: the cascade no longer equals sys_d
        return sos

    monkeypatch.setattr(ex, "_sections_from_zpk", perturbed)
    with pytest.warns(fa.AccuracyWarning, match="deviate"):
        fa.to_sos(sys_d)
    monkeypatch.setattr(ex, "_sections_from_zpk", real)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fa.to_sos(sys_d)  # the real sections: no warning


@pytest.mark.parametrize("suffix", [".json", ".mat"])
def test_target_survives_load_and_save_again(approx, tmp_path, suffix):
    first = fa.save(approx, tmp_path / f"a{suffix}", target="C1 = 1/Q(8.2057, 20)")
    back = fa.load(first)
    assert back.info["target"] == "C1 = 1/Q(8.2057, 20)"
    again = fa.load(fa.save(back, tmp_path / f"b{suffix}"))
    assert again.info["target"] == "C1 = 1/Q(8.2057, 20)"
    np.testing.assert_array_equal(again.error.omega, approx.error.omega)
    for key, value in approx.info.items():  # the fitter's own info is kept as well
        assert str(again.info[key]) == str(value)


@pytest.mark.parametrize("suffix", [".json", ".mat"])
def test_save_rejects_mimo(tmp_path, suffix):
    # the .mat writer reshaped B and C to one column/row: a garbled file, or a ValueError from
    # numpy; the layout (A, B, C, D, sos) is SISO
    mimo = control.ss(-np.eye(2), np.eye(2), np.eye(2), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="SISO"):
        fa.save(mimo, tmp_path / f"m{suffix}")
    assert not (tmp_path / f"m{suffix}").exists()


@pytest.mark.parametrize("dt", [True, "1e-3", None])
def test_dt_not_a_number(approx, dt):
    with pytest.raises(TypeError, match="dt must be a positive number"):
        fa.discretize(approx, dt)
