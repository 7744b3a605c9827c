"""``fracapprox --version`` and ``--help`` load no numerical library (they answered in 4 s).

Checked by the modules a fresh interpreter has loaded, not by elapsed time: the console
script (``from fracapprox.cli import main``), ``python -m fracapprox`` and
``import fracapprox`` must not import numpy, scipy, python-control or cvxpy; the public
names are imported on first use and are the objects of their modules.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import fracapprox as fa

ROOT = Path(fa.__file__).resolve().parent.parent
HEAVY = ("numpy", "scipy", "control", "cvxpy", "matplotlib")

REPORT = f"import json, sys; print(json.dumps(sorted(m for m in {HEAVY} if m in sys.modules)))"


def _loaded(code: str) -> tuple[list, str]:
    """Heavy modules loaded after running ``code`` in a fresh interpreter, and its stdout."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-c", f"{code}\n{REPORT}"], capture_output=True,
                         text=True, env=env, cwd=ROOT, check=True).stdout.splitlines()
    return json.loads(out[-1]), "\n".join(out[:-1])


CONSOLE_SCRIPT = """
from fracapprox.cli import main
try:
    main({argv!r})
except SystemExit as exc:
    assert exc.code == 0, exc.code
"""

PYTHON_M = """
import runpy, sys
sys.argv = ["fracapprox", *{argv!r}]
try:
    runpy.run_module("fracapprox", run_name="__main__", alter_sys=True)
except SystemExit as exc:
    assert exc.code == 0, exc.code
"""


@pytest.mark.parametrize("how", [CONSOLE_SCRIPT, PYTHON_M], ids=["console-script", "python-m"])
@pytest.mark.parametrize("argv", [["--version"], ["--help"], ["compare", "--help"]])
def test_version_and_help_import_no_numerical_library(how, argv):
    heavy, out = _loaded(how.format(argv=argv))
    assert heavy == [], f"fracapprox {' '.join(argv)} imported {heavy}"
    if argv == ["--version"]:
        assert out.strip() == f"fracapprox {fa.__version__}"


def test_import_fracapprox_is_lazy_and_names_load_on_use():
    heavy, _ = _loaded("import fracapprox as fa; assert fa.__version__")
    assert heavy == []
    heavy, _ = _loaded("import fracapprox as fa; fa.FracTF")
    assert "numpy" in heavy


def test_every_public_name_is_its_modules_object():
    import importlib

    from fracapprox import _LAZY

    for mod, names in _LAZY:
        module = importlib.import_module(mod, "fracapprox")
        for name in names:
            expected = getattr(module, name, None) or importlib.import_module(
                f"{mod}.{name}", "fracapprox")
            assert getattr(fa, name) is expected, name
            assert name in fa.__all__ and name in dir(fa)
    assert fa.plants.example1 and fa.approx.Approximation is fa.Approximation
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        fa.nope  # noqa: B018
