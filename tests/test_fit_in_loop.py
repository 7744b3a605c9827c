"""``fa.fit_in_loop``: the loop fits' one entry point, its frozen result and its progress.

References are independent of the fit's own record: the simulated closed loop of
``fa.compare`` (python-control) must stay below the certified bound the result carries,
and the deprecated ``approximate(..., loop=...)`` path must give the same model.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

import fracapprox as fa

T1 = np.linspace(0.0, 40.0, 4001)


@pytest.fixture(scope="module")
def ex1():
    G = fa.plants.example1()
    return G, fa.pid(0.1, kd=0.5), fa.partial_cancel(G, 20)[0]


def test_result_carries_the_model_and_its_certificate(ex1):
    G, C2, C1 = ex1
    fit = fa.fit_in_loop(C1, G, C2, 4, outputs=("y",), horizon=40.0, polish=False)
    assert isinstance(fit, fa.LoopFit)
    a = fit.approximation
    assert a.order == 4 and a.is_stable and a.is_minimum_phase
    assert fit.outputs == ("y",) and fit.horizon == 40.0 and fit.polish is None
    assert fit.bound_y == a.error.bound_y and fit.bound is a.error.bound
    c = fa.compare(G, C2, C1, a, T1, u_t_min=fit.u_t_min)
    assert c.max_abs_error["y"] <= fit.bound_y <= 4 * c.max_abs_error["y"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        fit.approximation = None  # type: ignore[misc]


def test_deprecated_approximate_loop_path_gives_the_same_fit(ex1):
    G, C2, C1 = ex1
    fit = fa.fit_in_loop(C1, G, C2, 4, outputs=("y",), horizon=40.0, polish=False)
    with pytest.warns(DeprecationWarning, match="fit_in_loop"):
        a = fa.approximate(C1, order=4, loop=(G, C2), outputs=("y",), horizon=40.0,
                           loop_polish=False)
    np.testing.assert_array_equal(np.sort_complex(a.poles),
                                  np.sort_complex(fit.approximation.poles))
    assert a.error.bound_y == fit.bound_y


def test_progress_reports_rounds_then_polish_steps(ex1, capsys):
    G, C2, C1 = ex1
    seen = []
    fit = fa.fit_in_loop(C1, G, C2, 4, outputs=("y",), horizon=40.0, polish_iterations=3,
                         progress=seen.append)
    stages = [p.stage for p in seen]
    assert stages and stages[0] == "frequency fit" and "polish" in stages
    assert stages.index("polish") > max(i for i, s in enumerate(stages) if s == "frequency fit")
    assert all(isinstance(p, fa.FitProgress) and p.done <= p.total for p in seen)
    steps = [p for p in seen if p.stage == "polish"]
    assert len(steps) == fit.polish["iterations"]
    assert steps[-1].value == pytest.approx(fit.polish["error"], rel=1e-12)
    fa.fit_in_loop(C1, G, C2, 3, outputs=("y",), horizon=40.0, polish=False, progress=True)
    assert "fit_in_loop: frequency fit 1/2, bound" in capsys.readouterr().err  # minimax, l1


def test_bad_arguments_name_themselves(ex1):
    G, C2, C1 = ex1
    with pytest.raises(TypeError, match="progress"):
        fa.fit_in_loop(C1, G, C2, 4, progress="yes")
    with pytest.raises(TypeError, match="C1"):
        fa.fit_in_loop(fa.approximate(C1, order=4, band=(1e-2, 1e3)), G, C2, 4)
    with pytest.raises(ValueError, match="widen"):
        fa.fit_in_loop(C1, G, C2, 4, widen=0.5)
    # the loop options without loop= are refused by approximate, naming fit_in_loop
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(ValueError, match="horizon.*fit_in_loop"):
            fa.approximate(C1, order=4, horizon=40.0)
