"""The errors a discrete realisation adds, measured and reported: the sampling
(``discretize(...).discretization_error``) and the header's precision
(``export_c(..., precision="float").precision_error``).

References computed independently: python-control's ``sample_system`` / scipy's
``cont2discrete`` for the Tustin model, ``control.step_response`` of the continuous one,
``control.frequency_response`` of both; the float header compiled with gcc and run.
"""

from __future__ import annotations

import shutil
import subprocess
import warnings

import control
import numpy as np
import pytest
import scipy.signal

import fracapprox as fa

pytestmark = pytest.mark.numeric

DT = 1e-3
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Wconversion", "-pedantic", "-Werror"]


@pytest.fixture(scope="module")
def approx():
    G = fa.plants.example1()
    C1 = fa.partial_cancel(G, 20)[0]
    return fa.approximate(C1, order=7)  # band fit: max_rel 4.9e-3


@pytest.fixture(scope="module")
def sys_d(approx):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fa.SamplingWarning)
        return fa.discretize(approx, DT)


def test_discretize_reports_its_error_and_warns_above_the_fit_error(approx):
    with pytest.warns(fa.SamplingWarning, match="more than the fit's own error") as rec:
        sd = fa.discretize(approx, DT)
    assert "use dt <=" in str(rec[0].message)
    e = sd.discretization_error
    assert isinstance(e, fa.DiscretizationError) and e.method == "tustin" and e.dt == DT
    assert e.fit_error == pytest.approx(approx.error.max_rel)
    css = approx.ss("balanced")
    # the discrete model, independently (scipy's bilinear map of the same realisation)
    Ad, Bd, Cd, Dd, _ = scipy.signal.cont2discrete((css.A, css.B, css.C, css.D), DT,
                                                   method="bilinear")
    ref_d = control.ss(Ad, Bd, Cd, Dd, DT)
    t = np.arange(int(round(e.t_end / DT)) + 1) * DT
    yc = control.step_response(css, T=t).outputs
    yd = control.step_response(ref_d, T=t).outputs
    err = np.abs(yd - yc)
    assert e.step_max_abs == pytest.approx(err.max(), rel=1e-6)
    assert e.step_rel == pytest.approx(err.max() / np.abs(yc).max(), rel=1e-6)
    # the numbers: 1.1e-3 at t = 0 (H(2/dt) against H(inf)), 4.6e-4 at 10 ms
    assert err[0] == pytest.approx(1.13e-3, rel=0.02) and err[0] == err.max()
    assert err[10] == pytest.approx(4.56e-4, rel=0.02)
    w = np.geomspace(*e.band, 400)
    hc = control.frequency_response(css, w).complex.ravel()
    hd = control.frequency_response(ref_d, w).complex.ravel()
    q = np.abs(hd / hc - 1)
    assert e.freq_max_rel == pytest.approx(q.max(), rel=1e-6)
    assert e.band == pytest.approx(approx.band) and e.max_rel > e.fit_error


def test_discretize_within_the_fit_error_does_not_warn(approx):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sd = fa.discretize(approx, 1e-4)  # the dt the 1 ms warning suggests is 3.3e-4
    e = sd.discretization_error
    assert e.max_rel < approx.error.max_rel and e.step_max_abs < 2e-4


def test_discretize_plain_model_reports_without_a_fit_error():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sd = fa.discretize(control.ss(control.tf([1.0], [1.0, 1.0])), 0.01)
    e = sd.discretization_error
    assert e.fit_error is None
    # Tustin of 1/(s+1): y_d[0] = H(2/dt) = 1/201 against y_c(0) = 0
    assert e.step_max_abs == pytest.approx(1 / 201, rel=1e-3)


@pytest.mark.skipif(shutil.which("gcc") is None,
                    reason="gcc not found: the float header is not compiled")
def test_float_header_compiles_strictly_and_runs_within_its_reported_error(sys_d, tmp_path):
    h = fa.export_c(sys_d, tmp_path / "c1f.h", name="c1f", precision="float")
    e = h.precision_error
    assert isinstance(e, fa.PrecisionError) and e.precision == "float"
    assert h.read_text().count("double") == 1  # "against the double model" in the comment
    n = int(round(e.t_end / DT)) + 1
    (tmp_path / "drv.c").write_text(f"""#include <stdio.h>
#include "c1f.h"
int main(void)
{{
    c1f_state st;
    c1f_reset(&st);
    for (int k = 0; k < {n}; ++k) {{
        printf("%.9g\\n", (double)c1f_step(&st, 1.0f));
    }}
    return 0;
}}
""")
    exe = tmp_path / "drv"
    subprocess.run(["gcc", *STRICT, "-O2", "-I", str(tmp_path), str(tmp_path / "drv.c"), "-o",
                    str(exe)], check=True, capture_output=True, text=True)
    y_c = np.array(subprocess.run([str(exe)], check=True, capture_output=True,
                                  text=True).stdout.split(), dtype=float)
    # the float32 simulation the error is measured with: the same arithmetic
    sos32 = fa.to_sos(sys_d).astype(np.float32)
    y32 = scipy.signal.sosfilt(sos32, np.ones(n, dtype=np.float32))
    np.testing.assert_allclose(y_c, y32, rtol=0, atol=4 * np.finfo(np.float32).eps
                               * np.max(np.abs(y32)))
    # against the double model, independently (python-control's discrete step response)
    y = control.step_response(sys_d, T=np.arange(n) * DT).outputs
    assert np.max(np.abs(y_c - y)) <= e.step_max_abs * (1 + 1e-3)
    assert 1e-7 < e.step_max_abs < 1e-3  # float: the 2e-6 .. 4.6e-4
    # the frequency check, independently: float coefficients against the double model
    w = np.geomspace(*e.band, 400)
    _, h32 = scipy.signal.sosfreqz(sos32.astype(float), worN=w * DT)
    hd = control.frequency_response(sys_d, w).complex.ravel()
    assert e.freq_max_rel == pytest.approx(np.max(np.abs(h32 / hd - 1)), rel=1e-6)


@pytest.mark.skipif(shutil.which("gcc") is None,
                    reason="gcc not found: the double header is not compiled")
def test_double_header_compiles_strictly_and_is_at_roundoff(sys_d, tmp_path):
    h = fa.export_c(sys_d, tmp_path / "c1.h", name="c1")
    subprocess.run(["gcc", *STRICT, "-c", "-x", "c", str(h), "-o", str(tmp_path / "h.o")],
                   check=True, capture_output=True, text=True)
    assert h.precision_error.precision == "double" and h.precision_error.max_rel < 1e-9
    assert "within" in h.read_text().split("*/")[0]


def test_float_warns_when_its_error_exceeds_the_fit_error(sys_d, tmp_path):
    e = fa.export_c(sys_d, tmp_path / "q.h", precision="float").precision_error
    # the fit's own error, recorded by discretize, is above the float error: no warning
    assert e.fit_error == pytest.approx(sys_d.discretization_error.fit_error)
    assert e.max_rel < e.fit_error
    with pytest.warns(fa.AccuracyWarning, match="more than the fit's own error 1e-05"):
        fa.export_c(sys_d, tmp_path / "q.h", precision="float", fit_error=1e-5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fa.export_c(sys_d, tmp_path / "q.h", precision="float", fit_error=1e-2)


def test_bad_precision_and_fit_error(sys_d, tmp_path):
    with pytest.raises(ValueError, match="precision must be one of"):
        fa.export_c(sys_d, tmp_path / "x.h", precision="half")
    with pytest.raises(ValueError, match="fit_error must be"):
        fa.export_c(sys_d, tmp_path / "x.h", fit_error=-1.0)
    with pytest.raises(ValueError, match="beyond the range of float"):
        fa.export_c(np.array([[1e39, 0.0, 0.0, 1.0, 0.5, 0.0]]), tmp_path / "x.h",
                    precision="float")


def test_precision_error_of_a_model_with_a_negative_real_pole(tmp_path):
    # a real pole at z < 0 (Tustin of a fast real pole): its log is complex, not nan
    # (a RuntimeWarning of the log stopped `fracapprox demo`)
    sys_d = control.ss(control.tf([1.0, 0.2], [1.0, 0.5], 1e-3))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        e = fa.export_c(sys_d, tmp_path / "n.h").precision_error
    assert np.isfinite(e.freq_max_rel) and e.max_rel < 1e-12
