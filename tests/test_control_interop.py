"""python-control's own functions on every fracapprox response object (issue 24).

``control.time_response_plot``, ``control.combine_time_responses``, ``.ntraces``,
``.inputs``, trace labels and ``.to_pandas()`` on TimeResponse (step, impulse, forced,
inverse transform), ClosedLoopResponse and LoopResponse, with the values checked against
python-control's simulation of an integer-order PI loop.
"""

from __future__ import annotations

import warnings

import control as ct
import matplotlib
import numpy as np
import pytest

import fracapprox as fa

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

pd = pytest.importorskip("pandas")

T_GRID = np.linspace(0.0, 10.0, 401)
G = ct.tf([1.0], [1.0, 1.0])
C = ct.tf([2.0, 1.0], [1.0, 0.0])  # PI: 2 + 1/s


@pytest.fixture(scope="module")
def pi_loop():
    """fracapprox's loop and python-control's transfers of the same integer-order loop."""
    loop = fa.closed_loop(G, C)
    T = ct.feedback(G * C, 1)
    CS = ct.feedback(C, G)
    PS = ct.feedback(G, C)
    M = ct.tf([[T.num[0][0]], [CS.num[0][0]]], [[T.den[0][0]], [CS.den[0][0]]],
              inputs=["r"], outputs=["y", "u"])  # r -> (y, u), as ClosedLoopResponse
    return loop, T, CS, PS, M


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _responses(pi_loop):
    loop, T, *_ = pi_loop
    t = T_GRID
    return {
        "step": fa.step(T, t),
        "impulse": fa.impulse(T, t),
        "forced": fa.forced_response(T, t, np.sin(t)),
        "inverse transform": fa.response(fa.frac(T) * fa.FracTF(1.0, [1.0, 0.0]), t),
        "closed-loop step": loop.step(t),
        "loop response": loop.response(t, r=1.0, d=0.5, n=np.sin(3 * t) / 10),
    }


def test_closed_loop_step_is_stored_as_control_step_response(pi_loop):
    loop, T, CS, _, M = pi_loop
    cl = loop.step(T_GRID)
    ref = ct.step_response(M, T_GRID, squeeze=True)
    assert cl.ntraces == ref.ntraces == 1
    assert cl.y.shape == ref.y.shape == (2, 1, T_GRID.size)
    assert cl.u.shape == ref.u.shape == (1, 1, T_GRID.size)
    assert cl.outputs.shape == ref.outputs.shape == (2, T_GRID.size)
    assert cl.output_labels == ref.output_labels == ["y", "u"]
    assert cl.input_labels == ref.input_labels == ["r"]
    assert cl.trace_labels == ref.trace_labels == ["From r"]
    assert cl.trace_types == ref.trace_types == ["step"]
    np.testing.assert_array_equal(cl.inputs, ref.inputs)  # the unit step r
    # the values: y = T r, u = CS r, against python-control's own simulation
    np.testing.assert_allclose(cl.outputs["y"], ct.step_response(T, T_GRID).outputs,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(cl.outputs["u"], ct.step_response(CS, T_GRID).outputs,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(cl.y, ref.y, rtol=0, atol=1e-12)
    t, y, u = cl  # fracapprox's unpacking: the 1-D signals
    np.testing.assert_array_equal(y, cl.outputs["y"])
    np.testing.assert_array_equal(u, cl.outputs["u"])


def test_time_response_step_and_forced_as_control(pi_loop):
    _, T, *_ = pi_loop
    r = fa.step(T, T_GRID)
    ref = ct.step_response(T, T_GRID)
    assert r.ntraces == ref.ntraces == 1 and r.y.shape == ref.y.shape
    assert r.u.shape == ref.u.shape and r.inputs is not None
    assert r.trace_types == ["step"] and r.outputs.shape == (T_GRID.size,)
    np.testing.assert_allclose(r.y, ref.y, rtol=0, atol=1e-12)
    u = np.sin(T_GRID)
    f = fa.forced_response(T, T_GRID, u)
    fref = ct.forced_response(T, T_GRID, u)
    assert f.ntraces == fref.ntraces == 0 and f.y.shape == fref.y.shape == (1, T_GRID.size)
    assert f.trace_types == fref.trace_types == ["forced"]
    np.testing.assert_array_equal(f.inputs, u)
    np.testing.assert_allclose(f.outputs, fref.outputs, rtol=0, atol=1e-12)


def test_loop_response_as_control_forced_response(pi_loop):
    loop, T, CS, PS, _ = pi_loop
    d = np.where(T_GRID >= 2.0, 1.0, 0.0)
    lr = loop.response(T_GRID, d=d)
    assert lr.ntraces == 0 and lr.y.shape == (3, T_GRID.size) and lr.u.shape == (3, T_GRID.size)
    assert lr.output_labels == ["y", "u", "e"] and lr.input_labels == ["r", "d", "n"]
    np.testing.assert_array_equal(lr.inputs["d"], d)
    np.testing.assert_array_equal(lr.inputs["r"], 0.0)
    # input disturbance: y = PS d, u = -T d
    np.testing.assert_allclose(lr.outputs["y"], ct.forced_response(PS, T_GRID, d).outputs,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(lr.outputs["u"], -ct.forced_response(T, T_GRID, d).outputs,
                               rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["step", "impulse", "forced", "inverse transform",
                                  "closed-loop step", "loop response"])
def test_time_response_plot_works_on_every_response(pi_loop, name):
    r = _responses(pi_loop)[name]
    cplt = ct.time_response_plot(r)
    assert cplt.lines.shape[0] >= r.noutputs
    drawn = [line for row in cplt.lines.flat for line in (row or [])]
    assert drawn, name
    cplt2 = r.plot()
    assert cplt2.lines.size == cplt.lines.size


@pytest.mark.parametrize("name", ["step", "impulse", "forced", "inverse transform",
                                  "closed-loop step", "loop response"])
def test_combine_two_of_every_response(pi_loop, name):
    r = _responses(pi_loop)[name]
    both = ct.combine_time_responses([r, r], trace_labels=["first", "second"])
    assert both.ntraces == 2 and both.noutputs == r.noutputs and both.ninputs == r.ninputs
    raw = r.y.reshape(r.noutputs, -1)
    for k in range(2):
        np.testing.assert_array_equal(both.y[:, k, :], raw)
        if r.ninputs:
            np.testing.assert_array_equal(both.u[:, k, :], r.u.reshape(r.ninputs, -1))
    cplt = ct.time_response_plot(both, overlay_traces=True)
    labels = [t.get_text() for ax in cplt.axes.flat if ax.get_legend() is not None
              for t in ax.get_legend().get_texts()]
    assert "first" in labels and "second" in labels and "None" not in labels


def test_combine_closed_loop_steps_keeps_y_u_and_r(pi_loop):
    loop, *_ = pi_loop
    cl = loop.step(T_GRID)
    cl2 = fa.closed_loop(G, 1.5 * C).step(T_GRID)
    both = ct.combine_time_responses([cl, cl2])
    assert both.ntraces == 2 and both.input_labels == ["r"]
    np.testing.assert_array_equal(both.y[0, 1], cl2.outputs["y"])  # y in the y slot
    np.testing.assert_array_equal(both.y[1, 1], cl2.outputs["u"])  # u is an output
    np.testing.assert_array_equal(both.u[0], 1.0)  # r, the unit step, kept
    assert both.trace_labels == ["From r", "From r"] or all(both.trace_labels)


def test_combine_with_control_step_response_of_the_same_loop(pi_loop):
    loop, T, _, _, M = pi_loop
    cl = loop.step(T_GRID)
    ref = ct.step_response(M, T_GRID)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # python-control's has states: dropped
        both = ct.combine_time_responses([cl, ref], trace_labels=["fracapprox", "control"])
    assert both.ntraces == 2
    np.testing.assert_allclose(both.y[:, 0], both.y[:, 1], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(both.u[:, 0], both.u[:, 1])
    r = fa.step(T, T_GRID)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        siso = ct.combine_time_responses([r, ct.step_response(T, T_GRID)])
    np.testing.assert_allclose(siso.y[0, 0], siso.y[0, 1], rtol=0, atol=1e-12)
    ct.time_response_plot(siso, overlay_traces=True)


@pytest.mark.parametrize("name, columns", [
    ("step", ["time", "trace", "u", "y"]),
    ("impulse", ["time", "trace", "u", "y"]),
    ("forced", ["time", "u", "y"]),
    ("inverse transform", ["time", "y"]),
    ("closed-loop step", ["time", "trace", "r", "y", "u"]),
    ("loop response", ["time", "r", "d", "n", "y", "u", "e"]),
])
def test_to_pandas_columns(pi_loop, name, columns):
    r = _responses(pi_loop)[name]
    df = r.to_pandas()
    assert list(df.columns) == columns
    assert len(df) == T_GRID.size
    for label in r.output_labels:
        np.testing.assert_array_equal(df[label].to_numpy(), np.asarray(r.outputs[label]).ravel())


def test_peak_effort_accepts_what_step_info_accepts(pi_loop):
    loop, T, CS, *_ = pi_loop
    info = fa.step_info(loop)  # a ClosedLoop
    peak, when = fa.peak_effort(loop)
    assert np.isfinite(peak) and 0 <= when <= 10 * info["SettlingTime"]
    # the same as the peak of U's step response on the same grid
    assert peak == pytest.approx(fa.peak_effort(CS)[0], rel=1e-2)
    cl = loop.step(T_GRID)
    assert fa.peak_effort(cl) == fa.peak_effort(T_GRID, cl.outputs["u"])
    lr = loop.response(T_GRID, r=1.0)
    assert fa.peak_effort(lr) == fa.peak_effort(T_GRID, lr.outputs["u"])
    with pytest.raises(TypeError, match="resp"):
        fa.peak_effort(object())
