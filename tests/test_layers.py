"""The package layout is the architecture: layers import downward only, no import circles,
modules split by concept, private modules underscore-prefixed (scipy's pattern), no
underscore name imported across layers, shared utilities at the bottom, and no module or
subpackage named like a public function.

Every import is read with ``ast``, function-level imports included (a lazy import
inside a function is still a dependency), in the spirit of import-linter's "layers"
contract.
"""

from __future__ import annotations

import ast
from pathlib import Path

import fracapprox as fa

PKG = Path(fa.__file__).parent
#: Bottom to top. A module may import from its own layer or any layer below it.
LAYERS = ["exceptions", "_version", "_shared", "exact", "responses", "approx", "realize", "loopfit",
          "validation", "tuning", "cli"]
#: Modules are split by concept, never to meet a line count (a 400-line limit split the
#: polish from its problem and kept trimming the loop weight): a module over this many lines
#: is flagged as a likely sign of two concepts in one file.
MAX_LINES = 800
#: Modules above every layer, with the package itself (which may import anything).
TOP = ("_compat", "__main__")


def _modules() -> dict[str, Path]:
    out = {}
    for path in PKG.rglob("*.py"):
        rel = path.relative_to(PKG).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(["fracapprox", *parts])] = path
    return out


def _import_target(node: ast.ImportFrom, package: str) -> str:
    """Absolute name of the module a ``from ... import`` statement in ``package`` reads."""
    if node.level:
        base = package.split(".")
        base = base[: len(base) - (node.level - 1)]
        return ".".join(base + ([node.module] if node.module else []))
    return node.module or ""


def _imports(name: str, path: Path) -> set[str]:
    """Absolute names of the fracapprox modules that ``name`` imports (anywhere in the file)."""
    is_pkg = path.name == "__init__.py"
    package = name if is_pkg else name.rsplit(".", 1)[0]
    mods = _modules()
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("fracapprox")}
        elif isinstance(node, ast.ImportFrom):
            target = _import_target(node, package)
            if not target.startswith("fracapprox"):
                continue
            for a in node.names:  # "from . import contours" imports a module
                sub = f"{target}.{a.name}"
                found.add(sub if sub in mods else target)
    return {m for m in found if m in mods}


def _layer(module: str) -> int | None:
    parts = module.split(".")
    if len(parts) < 2 or parts[1] in TOP:
        return None  # the package itself, python -m fracapprox and the 0.1.0 aliases: on top
    return LAYERS.index(parts[1])


def test_every_module_is_in_a_layer():
    for name in _modules():
        parts = name.split(".")
        if len(parts) > 1 and parts[1] not in TOP:
            assert parts[1] in LAYERS, f"{name} is in no layer of {LAYERS}"


def test_imports_go_down_the_layers_only():
    bad = []
    for name, path in _modules().items():
        me = _layer(name)
        if me is None:
            continue
        for dep in _imports(name, path):
            other = _layer(dep)
            if dep == "fracapprox" or (other is not None and other > me):
                bad.append(f"{name} imports {dep}")
    assert not bad, "upward imports:\n" + "\n".join(bad)


def test_no_import_circles():
    mods = _modules()
    graph = {n: _imports(n, p) - {n} for n, p in mods.items()}
    # a package's __init__ importing its own submodules is not a circle with them
    for n in graph:
        graph[n] = {d for d in graph[n] if not (mods[n].name == "__init__.py"
                                                and d.startswith(n + "."))}
    state: dict[str, int] = {}
    cycles = []

    def visit(n, stack):
        state[n] = 1
        stack.append(n)
        for d in graph.get(n, ()):
            if state.get(d) == 1:
                cycles.append(stack[stack.index(d):] + [d])
            elif d not in state:
                visit(d, stack)
        stack.pop()
        state[n] = 2

    for n in sorted(graph):
        if n not in state:
            visit(n, [])
    assert not cycles, "import circles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_no_module_is_two_concepts_long():
    big = {n: len(p.read_text().splitlines()) for n, p in _modules().items()}
    big = {n: k for n, k in big.items() if k > MAX_LINES}
    assert not big, f"modules over {MAX_LINES} lines: {big}"


#: Modules of the layer packages that are public as modules (``fa.plants.example1()``);
#: every other module there is private, so underscore-prefixed.
PUBLIC_MODULES = {"fracapprox.exact.plants"}


def _private_names_imported(name: str, path: Path) -> list[tuple[str, str]]:
    """``(module, name)`` for each underscore *name* (not module) ``name`` imports."""
    mods = _modules()
    is_pkg = path.name == "__init__.py"
    package = name if is_pkg else name.rsplit(".", 1)[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if not isinstance(node, ast.ImportFrom):
            continue
        target = _import_target(node, package)
        if not target.startswith("fracapprox"):
            continue
        for a in node.names:
            if (a.name.startswith("_") and not a.name.startswith("__")
                    and f"{target}.{a.name}" not in mods):
                out.append((target, a.name))
    return out


def test_private_modules_are_underscore_prefixed():
    bad = []
    for name in _modules():
        parts = name.split(".")
        if len(parts) == 3 and parts[1] in LAYERS and not parts[1].startswith("_"):
            if not parts[2].startswith("_") and name not in PUBLIC_MODULES:
                bad.append(name)
    assert not bad, ("modules that are not public must be underscore-prefixed (the package "
                     "namespace is the public one): " + ", ".join(sorted(bad)))


def test_no_underscore_name_crosses_a_layer():
    bad = []
    for name, path in _modules().items():
        me = _layer(name)
        for target, imported in _private_names_imported(name, path):
            if _layer(target) != me:
                bad.append(f"{name} imports {imported} from {target}")
    assert not bad, "private names imported from another layer:\n" + "\n".join(bad)


def test_the_checker_sees_a_private_name_from_another_layer(tmp_path):
    p = tmp_path / "_mod.py"
    p.write_text("from ..exact._cancellation import _check_zero, canceller\n"
                 "from ._grid import log_grid\nfrom . import _grid\n")
    found = _private_names_imported("fracapprox.approx._mod", p)
    assert found == [("fracapprox.exact._cancellation", "_check_zero")]


def test_argument_checks_live_in_one_place():
    # the shared checks are defined once, at the bottom (_shared/checks.py)
    from fracapprox._shared import checks

    shared = set(checks.__all__)
    again = [f"{name}: {node.name}" for name, path in _modules().items()
             if not name.startswith("fracapprox._shared")
             for node in ast.walk(ast.parse(path.read_text(encoding="utf-8")))
             if isinstance(node, ast.FunctionDef) and node.name in shared]
    assert not again, f"shared argument checks defined again: {again}"


def test_no_module_is_named_like_a_public_function():
    public = {n: getattr(fa, n) for n in fa.__all__}  # imported on first use: resolve them
    public_callables = {n for n, x in public.items() if not n.startswith("_")
                        and callable(x) and not isinstance(x, type)}
    clash = {n for n in _modules() if n.rsplit(".", 1)[-1] in public_callables}
    assert not clash, f"modules named like public functions: {clash}"


def test_the_checker_sees_an_upward_import(tmp_path):
    # the test can fail: a function-level upward import is found
    src = "def f():\n    from ..tuning._search import design\n"
    fake = PKG / "exact" / "_fracpoly.py"
    tree = ast.parse(src)
    node = next(n for n in ast.walk(tree) if isinstance(n, ast.ImportFrom))
    assert node.level == 2 and node.module == "tuning._search"
    p = tmp_path / "_fracpoly.py"
    p.write_text(src)
    deps = _imports("fracapprox.exact._fracpoly", p)
    assert "fracapprox.tuning._search" in deps
    assert _layer("fracapprox.tuning._search") > _layer("fracapprox.exact._fracpoly")
    assert fake.exists()


#: Every public name of release 0.1.0 (dir(fracapprox) then), functions, classes and modules.
NAMES_0_1_0 = [
    'AccuracyWarning',
    'Approximation',
    'ApproximationError',
    'ClosedLoop',
    'ClosedLoopResponse',
    'Comparison',
    'ControllerRealization',
    'Crossing',
    'DerivativeFilterWarning',
    'Design',
    'ExponentError',
    'FracApproxError',
    'FracPoly',
    'FracTF',
    'FrequencyResponse',
    'ImproperSystemError',
    'InfeasibleDesignWarning',
    'Margins',
    'NotIntegerOrderError',
    'OrderChoice',
    'ReducedModel',
    'RobustnessCase',
    'SamplingWarning',
    'Stability',
    'TimeResponse',
    'UnstableFitWarning',
    'UnstableSystemError',
    'UnsupportedZeroError',
    'ZeroDenominatorError',
    'approx',
    'approximate',
    'canceller',
    'choose',
    'choose_order',
    'closed_loop',
    'closedloop',
    'compare',
    'controllers',
    'design',
    'discrete',
    'discretize',
    'evaluate_design',
    'exceptions',
    'exponent',
    'export',
    'export_c',
    'feedback',
    'fopid',
    'frac',
    'fracpoly',
    'fractf',
    'improper',
    'impulse',
    'interconnect',
    'invlap',
    'is_stable',
    'load',
    'margins',
    'nmp_zeros',
    'objectives',
    'oustaloup',
    'paper_design',
    'partial_cancel',
    'peak_effort',
    'perturb_mode',
    'pid',
    'plants',
    'poles',
    'q_factor',
    'realize',
    'realize_controller',
    'reduce',
    'refined_oustaloup',
    'response',
    'robustness',
    's',
    'save',
    'series',
    'ss_from_pole_residue',
    'stability',
    'step',
    'step_info',
    'stepinfo',
    'sweep',
    'timeresp',
    'to_sos',
    'to_ss',
]


def test_every_0_1_0_name_still_works():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        missing = [n for n in NAMES_0_1_0 if getattr(fa, n, None) is None]
    assert not missing, f"0.1.0 names lost: {missing}"
    assert set(NAMES_0_1_0) <= set(dir(fa))


def test_old_module_names_are_aliases_of_the_new_modules():
    import pytest

    from fracapprox.responses import _contours as contours
    from fracapprox.responses import _pole_subtraction as pole_subtraction

    with pytest.warns(DeprecationWarning, match="responses._contours"):
        old = fa.invlap
    assert old.talbot is contours.talbot and old.principal_parts is pole_subtraction.principal_parts


def test_band_fits_do_not_import_responses():
    # approx/ is the band-fit core; the approximated loop (which simulates) is loopfit/
    bad = [(name, m) for name, path in _modules().items()
           if name.startswith("fracapprox.approx") for m in _imports(name, path)
           if m.startswith("fracapprox.responses") or m.startswith("fracapprox.loopfit")]
    assert bad == []


def test_layers_above_use_the_loop_layer_through_its_public_names():
    # validation/, tuning/ and cli/ import fracapprox.loopfit itself, never its modules
    bad = [(name, m) for name, path in _modules().items()
           if name.split(".")[1:2] in (["validation"], ["tuning"], ["cli"])
           for m in _imports(name, path) if m.startswith("fracapprox.loopfit.")]
    assert bad == []
