"""Everything ``save`` writes, ``load`` reads back bit-exact; damaged files are refused.

References are the objects saved (their poles, residues, direct term, band, error,
``A, B, C, D``, ``dt``, FracTF terms) compared bit for bit with what ``load`` returns,
and raw facts about the written files (``json`` / ``scipy.io.loadmat``), never values
computed by the loader. Refusals are ``FracApproxError`` messages naming the file and
the field.
"""

from __future__ import annotations

import json
import pickle
import re
import warnings
from fractions import Fraction

import control
import numpy as np
import pytest
import scipy.io

import fracapprox as fa
from fracapprox.cli import main
from fracapprox.exceptions import FracApproxError
from fracapprox.loopfit._loop_fit import LoopFitError


def _refused(path, field):
    """pytest.raises for a FracApproxError naming ``path`` and ``field``."""
    return pytest.raises(FracApproxError, match=re.escape(f"{str(path)!r}, field {field!r}"))


@pytest.fixture(scope="module")
def example1():
    G = fa.plants.example1()
    return G, fa.partial_cancel(G, 20)[0]


_FITS: dict = {}


def _fit(example1, name):
    """Fits of Example 1's canceller C1 (v = 20), made once per module."""
    if name not in _FITS:
        G, C1 = example1
        kw = {"oustaloup-1": dict(method="oustaloup", order=1),
              "oustaloup-2": dict(method="oustaloup", order=2),
              "oustaloup-3": dict(method="oustaloup", order=3),
              "oustaloup-5": dict(method="oustaloup", order=5),
              "refined-1": dict(method="refined-oustaloup", order=1),
              "refined-2": dict(method="refined-oustaloup", order=2),
              "refined-3": dict(method="refined-oustaloup", order=3),
              "refined-5": dict(method="refined-oustaloup", order=5),
              "optimal-8": dict(order=8, band=(1e-2, 1e3)),
              "optimal-40": dict(order=40, band=(1e-2, 1e3)),
              "optimal-60": dict(order=60, band=(1e-2, 1e3)),
              "minimax-6": dict(method="minimax", order=6, band=(1e-2, 1e3)),
              "lsq-6": dict(method="lsq", order=6, band=(1e-2, 1e3)),
              "loop-4": dict(order=4, loop=(G, fa.pid(0.1, kd=0.5)), outputs=("y",),
                             horizon=40.0, loop_polish=False)}[name]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            _FITS[name] = fa.approximate(C1, **kw)
    return _FITS[name]


def _assert_same_approximation(back, a, path):
    """``back`` (loaded) equals ``a`` (saved) bit for bit, field by field."""
    assert isinstance(back, type(a)), path
    np.testing.assert_array_equal(back.poles, a.poles, err_msg=str(path))
    np.testing.assert_array_equal(back.residues, a.residues, err_msg=str(path))
    assert back.direct == a.direct and back.band == a.band and back.method == a.method
    assert back.order == a.order
    assert type(back.error) is type(a.error), path
    for k in ("max_db", "w_db", "max_deg", "w_deg", "max_rel", "w_rel"):
        assert getattr(back.error, k) == getattr(a.error, k), (path, k)
    np.testing.assert_array_equal(back.error.omega, a.error.omega)
    stored = json.loads(json.dumps(dict(a.info), default=str))  # what a file can hold
    assert {k: v for k, v in back.info.items() if k != "target"} == \
        {k: v for k, v in stored.items() if k != "target"}


def _states_and_poles(path):
    """(rows of the stored A, number of stored poles), read from the raw file."""
    if path.suffix == ".json":
        raw = json.loads(path.read_text())
        return len(raw["ss"]["A"]), len(raw["poles"])
    m = scipy.io.loadmat(path)
    return m["A"].shape[0], m["poles"].size


# --------------------------------------------------- 6: balanced realisations dropped states
@pytest.mark.parametrize("suffix", [".json", ".mat"])
@pytest.mark.parametrize("name", ["oustaloup-1", "oustaloup-2", "oustaloup-3", "oustaloup-5",
                                  "refined-1", "refined-2", "refined-3", "refined-5",
                                  "optimal-40", "optimal-60"])
def test_fits_of_example1_canceller_load_back(example1, tmp_path, name, suffix):
    # 'ss.A': 29 states for 133 poles before (oustaloup-3): the balanced realisation
    # dropped states with negligible Hankel singular values
    a = _fit(example1, name)
    path = tmp_path / f"a{suffix}"
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)  # no "states were removed" warning
        fa.save(a, path)
    assert _states_and_poles(path) == (a.poles.size, a.poles.size)
    _assert_same_approximation(fa.load(path), a, path)


def test_edited_full_order_realisation_is_still_refused(example1, tmp_path):
    a = _fit(example1, "oustaloup-3")
    path = fa.save(a, tmp_path / "a.json")
    raw = json.loads(path.read_text())
    raw["ss"]["A"][0][0] *= 1.5
    (tmp_path / "edited.json").write_text(json.dumps(raw))
    with _refused(tmp_path / "edited.json", "ss.A"):
        fa.load(tmp_path / "edited.json")
    raw = json.loads(path.read_text())  # a truncated realisation: fewer states than poles
    raw["ss"] = {"A": [row[:-1] for row in raw["ss"]["A"][:-1]], "B": raw["ss"]["B"][:-1],
                 "C": [raw["ss"]["C"][0][:-1]], "D": raw["ss"]["D"], "dt": 0.0}
    (tmp_path / "short.json").write_text(json.dumps(raw))
    with pytest.raises(FracApproxError, match="one state per pole"):
        fa.load(tmp_path / "short.json")


def test_cli_fit_oustaloup_then_compare(tmp_path, capsys):
    f = tmp_path / "c1.json"
    assert main(["fit", "--zero", "8.205743818928291", "--v", "20", "--method", "oustaloup",
                 "--order", "2", "--out", str(f)]) == 0
    rows, poles = _states_and_poles(f)
    assert rows == poles
    capsys.readouterr()
    assert main(["compare", "--example", "1", "--approx", str(f), "--out", str(tmp_path)]) == 0
    assert "max|dy|" in capsys.readouterr().out


# -------------------------------------------------------- 7: a loop fit keeps its bounds
@pytest.mark.parametrize("suffix", [".json", ".mat"])
def test_loop_fit_error_keeps_its_bounds(example1, tmp_path, suffix):
    a = _fit(example1, "loop-4")
    assert isinstance(a.error, LoopFitError)
    back = fa.load(fa.save(a, tmp_path / f"loop{suffix}"))
    assert isinstance(back.error, LoopFitError)
    assert back.error.bound_y == a.error.bound_y and back.error.bound_u == a.error.bound_u
    assert back.error.bound is None  # documented: the bound object is not stored


def test_loop_fit_bounds_are_checked(example1, tmp_path):
    path = fa.save(_fit(example1, "loop-4"), tmp_path / "loop.json")
    for value in (-1.0, "0.1", float("nan")):
        raw = json.loads(path.read_text())
        raw["error"]["bound_y"] = value
        bad = tmp_path / "bad.json"
        bad.write_text(json.dumps(raw))
        with _refused(bad, "error.bound_y"):
            fa.load(bad)
    raw = json.loads(path.read_text())
    raw["error"]["bound_u"] = None  # a bound that was not computed: NaN
    bad.write_text(json.dumps(raw))
    assert np.isnan(fa.load(bad).error.bound_u)


# ------------------------------------------------- every kind of object save accepts
SYS_C = control.ss([[-1.0, 0.5], [-0.5, -2.0]], [[1.0], [0.0]], [[0.0, 3.0]], [[0.25]])
SYS_D = control.ss([[0.5, 0.1], [0.0, -0.2]], [[1.0], [0.5]], [[1.0, 2.0]], [[0.1]], 0.01)
TF = control.tf([2.0, 1.0], [1.0, 3.0, 2.0])

KINDS = ["optimal-8", "optimal-40", "minimax-6", "lsq-6", "oustaloup-3", "refined-3",
         "loop-4", "oustaloup-zpk", "refined-zpk", "ss", "ss-static", "ss-discrete",
         "ss-discretised-fit", "tf", "fractf"]


def _object(example1, kind):
    if not kind.endswith("zpk") and kind.split("-")[0] in (
            "optimal", "minimax", "lsq", "oustaloup", "refined", "loop"):
        return _fit(example1, kind)
    if kind == "oustaloup-zpk":
        return fa.oustaloup(0.5, (1e-2, 1e2), 4)
    if kind == "refined-zpk":
        return fa.refined_oustaloup(0.5, (1e-2, 1e2), 4)
    if kind == "ss":
        return SYS_C
    if kind == "ss-static":
        return control.ss([], [], [], [[2.5]])
    if kind == "ss-discrete":
        return SYS_D
    if kind == "ss-discretised-fit":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            return fa.discretize(_fit(example1, "optimal-8"), 0.01)
    if kind == "tf":
        return TF
    if kind == "fractf":
        return example1[1]
    raise AssertionError(kind)


@pytest.mark.parametrize("suffix", [".json", ".mat"])
@pytest.mark.parametrize("kind", KINDS)
def test_everything_save_writes_loads_back_bit_exact(example1, tmp_path, kind, suffix):
    obj = _object(example1, kind)
    path = tmp_path / f"obj{suffix}"
    if isinstance(obj, fa.FracTF):
        if suffix == ".mat":  # exact exponents: .json only, refused before writing
            with pytest.raises(ValueError, match=r"\.json"):
                fa.save(obj, path)
            assert not path.exists()
            return
        back = fa.load(fa.save(obj, path))
        assert isinstance(back, fa.FracTF)
        for mine, theirs in ((back.num, obj.num), (back.den, obj.den)):
            d, ref = mine.as_dict(), theirs.as_dict()
            assert d == ref and all(type(e) is Fraction for e in d)
            assert all(d[e].hex() == float(ref[e]).hex() for e in ref)
        return
    back = fa.load(fa.save(obj, path))
    if isinstance(obj, (control.StateSpace, control.TransferFunction)):
        ref = control.ss(obj) if isinstance(obj, control.TransferFunction) else obj
        assert isinstance(back, control.StateSpace)
        for m in "ABCD":
            np.testing.assert_array_equal(np.asarray(getattr(back, m)),
                                          np.asarray(getattr(ref, m)), err_msg=m)
        assert back.dt == ref.dt
        return
    _assert_same_approximation(back, obj, path)
    if isinstance(obj.error, LoopFitError):
        assert back.error.bound_y == obj.error.bound_y
        assert back.error.bound_u == obj.error.bound_u


# ------------------------------------------------------------- 8: damaged .mat files
def _matlab_model(path, **extra):
    m = {"A": [[-1.0]], "B": [[1.0]], "C": [[1.0]], "D": [[0.0]]}
    m.update(extra)
    scipy.io.savemat(path, m)
    return path


@pytest.mark.parametrize("content", [b"", b"12345", b"\0" * 1000,
                                     pickle.dumps({"A": np.eye(2)})],
                         ids=["empty", "5 bytes", "zeros", "pickle"])
def test_unreadable_mat_files_are_fracapprox_errors(tmp_path, content):
    # a bare MatReadError (empty, short, zeros) or IndexError (pickle) before
    path = tmp_path / "c1.mat"
    path.write_bytes(content)
    with pytest.raises(FracApproxError, match=re.escape(f"{str(path)!r}, field '(file)'")) as e:
        fa.load(path)
    assert "expected a .mat file written by fracapprox.save or by MATLAB" in str(e.value)


def test_matlab_model_with_complex_a_is_refused(tmp_path):
    # loaded with the imaginary part dropped before (a numpy ComplexWarning only)
    path = _matlab_model(tmp_path / "m.mat", A=np.array([[-1.0 + 2.0j]]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with _refused(path, "A") as e:
            fa.load(path)
    assert "real" in str(e.value)


@pytest.mark.parametrize("dt", ["x", [[0.1, 0.2]], -0.1, np.inf])
def test_matlab_model_with_bad_dt_names_file_and_field(tmp_path, dt):
    path = _matlab_model(tmp_path / "m.mat", dt=dt)  # 'x': a bare ValueError before
    with _refused(path, "dt"):
        fa.load(path)


def test_matlab_ts_without_dt_is_refused(tmp_path):
    # loaded as continuous time before
    path = _matlab_model(tmp_path / "m.mat", Ts=0.1)
    with _refused(path, "Ts") as e:
        fa.load(path)
    assert "'dt'" in str(e.value)
    both = _matlab_model(tmp_path / "both.mat", Ts=0.1, dt=0.1)
    assert fa.load(both).dt == 0.1


def _edit_meta(src, dst, key, value):
    """A copy of a saved file with one metadata field set to ``value``."""
    if src.suffix == ".json":
        raw = json.loads(src.read_text())
        raw[key] = value
        dst.write_text(json.dumps(raw))
        return dst
    m = {k: v for k, v in scipy.io.loadmat(src).items() if not k.startswith("__")}
    meta = json.loads(str(m["metadata"][0]))
    meta[key] = value
    m["metadata"], m["kind"] = json.dumps(meta), str(m["kind"][0])
    scipy.io.savemat(dst, m)
    return dst


@pytest.mark.parametrize("suffix", [".json", ".mat"])
@pytest.mark.parametrize("key, value", [("order", 6.0), ("order", "6"), ("order", True),
                                        ("format_version", -5), ("format_version", 0),
                                        ("format_version", 1.0), ("format_version", "1")])
def test_order_and_format_version_must_be_integers(tmp_path, suffix, key, value):
    a = fa.approximate(fa.canceller(8.2057, 20), order=6, band=(1e-2, 1e3))
    assert a.order == 6
    bad = _edit_meta(fa.save(a, tmp_path / f"a{suffix}"), tmp_path / f"bad{suffix}", key, value)
    field = key if suffix == ".json" else f"metadata.{key}"
    with _refused(bad, field) as e:  # order 6.0 and format_version -5 were accepted
        fa.load(bad)
    assert "expected an integer" in str(e.value)


# ------------------------------------------------------------------ 9: FracTF .json files
@pytest.fixture
def fractf_file(tmp_path):
    T = 1 / (fa.s ** 0.5 + 1)
    return fa.save(T, tmp_path / "t.json")


@pytest.mark.parametrize("index, value, what", [
    (0, float("nan"), "finite"), (0, float("inf"), "finite"), (0, "2", "JSON number"),
    (0, True, "JSON number"), (0, None, "JSON number"),
    (1, "1e1000", "p/q"), (1, "1/1000000007", "q <= 10000"), (1, "2001/2", "|p/q| <= 1000"),
    (1, "1e100000000", "p/q"), (1, 0.5, "p/q"), (1, "1/0", "p/q"), (1, "x", "p/q"),
], ids=["nan", "inf", "string", "true", "null", "1e1000", "huge denominator", "2001/2",
        "1e100000000", "float exponent", "1/0", "x"])
def test_bad_fractf_terms_are_refused_quickly(fractf_file, tmp_path, monkeypatch, index,
                                              value, what):
    raw = json.loads(fractf_file.read_text())
    assert raw["den"][1][1] == "1/2"  # terms sorted by exponent: [1, "0/1"], [1, "1/2"]
    raw["den"][1][index] = value
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(raw))
    # refused before the costly work: no system is built from the file (1e1000 loaded, then
    # T(1j) ran for > 20 s), and Fraction never parses an unchecked exponent
    # (Fraction("1e100000000") computes 10**100000000)
    from fracapprox.realize import _exact_files as exact_files

    def no_system(*_args, **_kw):
        raise AssertionError("a FracTF was built from a file that must be refused")

    def checked_fraction(value, *rest):
        if isinstance(value, str):  # short p/q or decimal text only (the file format's)
            assert re.fullmatch(r"\s*[+-]?(\d{1,20}(/\d{1,20})?|\d{0,20}\.\d{1,20})\s*",
                                value), value
        return Fraction(value, *rest)

    monkeypatch.setattr(exact_files, "FracTF", no_system)
    monkeypatch.setattr(exact_files, "Fraction", checked_fraction)
    with _refused(bad, "den[1]") as e:
        fa.load(bad)
    assert what in str(e.value)


def test_fractf_file_structure_is_checked(fractf_file, tmp_path):
    raw = json.loads(fractf_file.read_text())
    cases = [("num", None, "num"), ("num", [], "num"), ("den", [[1.0]], "den[0]"),
             ("den", [[1.0, "1/2"], [2.0, "2/4"]], "den[1]"),   # 1/2 written twice
             ("den", [[0.0, "0/1"]], "den")]                     # zero denominator
    for key, value, field in cases:
        edited = dict(raw)
        edited[key] = value
        bad = tmp_path / "bad.json"
        bad.write_text(json.dumps(edited))
        with _refused(bad, field):
            fa.load(bad)


def test_fractf_outside_the_file_limits_is_not_saved(tmp_path):
    T = fa.FracTF([1.0], {Fraction(1, 1000000007): 1.0, 0: 1.0})
    with pytest.raises(ValueError, match="denominator <= 10000"):
        fa.save(T, tmp_path / "t.json")
    assert not (tmp_path / "t.json").exists()


def test_largest_canceller_denominators_round_trip(tmp_path):
    # two zeros, v = 100 and 99: exponent denominators up to 9900 (<= MAX_CANCELLER_TERMS)
    C = fa.canceller([45.0, 20.0], [100, 99])
    assert max(e.denominator for e in C.exponents) == 9900
    back = fa.load(fa.save(C, tmp_path / "c.json"))
    assert back.num.as_dict() == C.num.as_dict() and back.den.as_dict() == C.den.as_dict()
