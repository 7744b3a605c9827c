"""One progress argument: True (bar on a terminal, plain lines in a log), False, or a callable."""

import io

import numpy as np
import pytest

import fracapprox as fa
from fracapprox._shared.progress import Reporter


def _square(x):
    return x * x


def test_plain_lines_when_not_a_terminal():
    log = io.StringIO()  # not a tty: no tqdm bar, one full line per step
    with Reporter(True, 3, "job", stream=log) as rep:
        for k in range(3):
            rep.update(1, stage=f"step {k}")
    lines = log.getvalue().splitlines()
    assert lines == ["job: 1/3 (33%) step 0", "job: 2/3 (67%) step 1", "job: 3/3 (100%) step 2"]
    assert "\r" not in log.getvalue()


def test_sweep_callable_and_bad_progress():
    seen = []
    assert fa.sweep(_square, [1, 2, 3], progress=seen.append) == [1, 4, 9]
    assert [(d["done"], d["total"]) for d in seen] == [(1, 3), (2, 3), (3, 3)]
    with pytest.raises(TypeError, match="progress must be True, False or a callable"):
        fa.sweep(_square, [1], progress="yes")


def test_sweep_true_prints_plain_lines_in_a_log(capsys):
    fa.sweep(_square, [1, 2], progress=True)
    err = capsys.readouterr().err.splitlines()
    assert err == ["sweep: 1/2 (50%)", "sweep: 2/2 (100%)"]


def test_design_progress_covers_the_whole_run_with_a_fixed_total():
    seen = []
    G = fa.plants.example1()
    d = fa.design(G, v_values=(10, 20), maxfev=2, polish_maxfev=2, progress=seen.append)
    assert d is not None
    done = [x["done"] for x in seen]
    assert done == sorted(done) and seen[-1]["done"] == seen[-1]["total"]
    # the total is known from the start: it never jumps mid-run (it grew by the fine
    # stage's budget once the coarse search ended, 602 -> 665 at the defaults)
    assert {x["total"] for x in seen} == {seen[0]["total"]}
    assert seen[-1]["stage"] == "done"
    stages = [x["stage"] for x in seen]
    assert stages[0] == "start" and "polish" in stages and stages.count("screening v") == 2


def test_choose_order_progress_callable_gets_rows():
    G = fa.plants.example1()
    C1, _ = fa.partial_cancel(G, 20)
    rows = []
    t = np.linspace(0, 40, 801)
    r = fa.choose_order(G, fa.pid(0.1, kd=0.5), C1, t, 1e-2, orders=(4, 6), progress=rows.append)
    assert rows[0]["stage"] == "exact loop"
    assert [x["order"] for x in rows[1:]] == [row["order"] for row in r.table]


def test_reporter_finish_ends_the_bar_with_the_reason():
    log = io.StringIO()
    with Reporter(True, 5, "job", stream=log) as rep:
        rep.update(1, stage="a")
        rep.finish("b met the goal: c..e not needed")
    assert log.getvalue().splitlines()[-1] == "job: 5/5 (100%) b met the goal: c..e not needed"
