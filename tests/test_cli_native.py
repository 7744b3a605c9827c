"""Command line: the loop compare runs, --ki, --t-end, fit --out x.h --dt, design --out,
--version, messages in CLI terms (all missing settings at once), no 'ts=infs', and a warning
when a loaded canceller approximates another loop's C1."""

from __future__ import annotations

import json
import types

import numpy as np
import pytest

import fracapprox as fa
from fracapprox.cli import main
from fracapprox.cli._cmd_design import _fmt
from fracapprox.cli._common import cli_message


@pytest.fixture(scope="module")
def ex1_json(tmp_path_factory):
    p = tmp_path_factory.mktemp("cli") / "ex1.json"
    assert main(["--quiet", "fit", "--plant", "-4.906", "-0.5884", "335.17", "/", "1", "0.55437",
                 "139.6", "27.91", "0", "--v", "20", "--order", "10", "--out", str(p)]) == 0
    return p


def test_version(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    assert capsys.readouterr().out.strip() == f"fracapprox {fa.__version__}"


def test_compare_plant_names_every_missing_setting(capsys):
    assert main(["compare", "--plant", "1", "/", "1", "3", "2", "--kp", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    for flag in ("--v", "--kd", "--t-end"):
        assert flag in err
    assert "--kp" not in err.split("needs")[1]


def test_compare_prints_the_loop_with_pid_and_t_end(ex1_json, capsys):
    rc = main(["--quiet", "compare", "--example", "1", "--ki", "0.01", "--t-end", "10",
               "--dt", "0.05", "--approx", str(ex1_json)])
    assert rc == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("loop: Example 1 plant")
    assert "v = 20" in out[0] and "C2 = 0.1 + 0.01/s + 0.5 s" in out[0]
    assert "t in [0, 10] s, dt = 0.05 s" in out[0]


def test_compare_plant_runs_with_all_settings(tmp_path, capsys):
    plant = ["-0.5", "1", "/", "1", "2", "1"]  # (1 - s/2) / (s + 1)^2, not in the paper
    a = tmp_path / "c.json"
    assert main(["--quiet", "fit", "--plant", *plant, "--v", "4", "--order", "8",
                 "--out", str(a)]) == 0
    rc = main(["--quiet", "compare", "--plant", *plant, "--v", "4", "--kp", "0.5", "--ki", "0.3",
               "--kd", "0.1", "--t-end", "20", "--approx", str(a)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    assert cap.out.splitlines()[1].startswith("loop: plant (")
    assert "zeros [2.0]" in cap.out and "C2 = 0.5 + 0.3/s + 0.1 s" in cap.out
    assert "warning" not in cap.err


def test_compare_warns_when_the_canceller_is_for_another_loop(ex1_json, capsys):
    rc = main(["--quiet", "compare", "--example", "2", "--approx", str(ex1_json), "--t-end", "2",
               "--dt", "0.01"])
    err = capsys.readouterr().err
    assert rc == 0
    assert "warning: --approx" in err and "records target" in err and "C1" in err


def test_fit_c_header_needs_dt(tmp_path, capsys):
    h = tmp_path / "c1.h"
    base = ["--quiet", "fit", "--zero", "8.2057", "--v", "20", "--order", "8", "--out", str(h)]
    assert main(base) == 2
    assert "--dt" in capsys.readouterr().err
    assert main(base + ["--dt", "0.001"]) == 0
    text = h.read_text()
    assert "c1_step(" in text and "c1_sos" in text
    mat = tmp_path / "c1d.mat"
    assert main(base[:-1] + [str(mat), "--dt", "0.001"]) == 0
    assert fa.load(mat).dt == 0.001


def test_design_out_and_missing_settings(tmp_path, capsys):
    assert main(["design", "--plant", "-1", "2", "/", "1", "3", "2", "0"]) == 2
    err = capsys.readouterr().err
    assert "--start KP KD and --horizon SECONDS" in err and err.count("\n") == 1
    out = tmp_path / "d.json"
    rc = main(["--quiet", "design", "--example", "1", "--v", "20", "--maxfev", "1",
               "--polish-maxfev", "1", "--out", str(out)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    assert "ts=inf" not in cap.out
    d = json.loads(out.read_text())
    assert d["kind"] == "design" and d["v"] == [20]
    assert any(e == "19/20" for _, e in d["C1"]["den"])


def test_design_line_never_prints_ts_inf():
    d = types.SimpleNamespace(v=(5,), params={"kp": 1.0, "kd": 0.1}, horizon=10.0,
                              metrics={"itae": 1.0, "iae": 1.0, "undershoot": 0.0,
                                       "overshoot": 0.0, "settling_time": float("inf"),
                                       "peak_u": 2.0})
    line = _fmt("found", d)
    assert "ts=inf" not in line and "ts>10s (not settled)" in line


def test_library_advice_in_cli_terms():
    G = fa.FracTF([1, -2, 5], [1, 3, 3, 1])  # complex RHP zeros 1 +- 2j
    with pytest.raises(ValueError) as e:
        fa.nmp_zeros(G)
    msg = cli_message(str(e.value))
    assert "complex_zeros" not in msg and "--zero" in msg
    with pytest.raises(ValueError) as e:
        fa.step(fa.FracTF([1], [1, -1]), np.linspace(0, 1, 5))
    msg = cli_message(str(e.value))
    assert "allow_unstable" not in msg and "--kp" in msg
    msg = cli_message("start: give starting controller parameters for this plant, e.g. "
                      "start={'kp': 1.0, 'kd': 0.1}")
    assert msg == ("--start: give starting controller parameters for this plant, e.g. "
                   "--start KP KD")


def test_compare_says_why_an_order_was_not_simulated_and_its_progress_ends(capsys):
    # choose_order simulates only the order whose certified bounds meet tol: the rows
    # before it printed "max|dy| nan, max|du| nan", and the progress stopped at 2/28 (7%)
    rc = main(["compare", "--example", "1", "--dt", "0.05", "--tol", "1e-2"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    rows = [ln for ln in cap.out.splitlines() if ln.startswith("  order")]
    assert len(rows) >= 2 and "nan" not in cap.out
    assert "not simulated: certified bound on |dy|" in rows[0] and "> tol 0.01" in rows[0]
    assert "max|dy|" in rows[-1]
    last = [ln for ln in cap.err.splitlines() if ln.startswith("choose_order:")][-1]
    assert last.startswith("choose_order: 28/28 (100%)") and "not needed" in last
