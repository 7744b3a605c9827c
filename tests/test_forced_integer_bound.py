"""forced_response's integer-order path (python-control): is its error estimate a bound?

Reference: the exact response to the same first-order-hold input from mpmath partial
fractions at 40 digits (:func:`mpref.foh_response`), independent of fracapprox and of
python-control. The estimate was the step model ``simulation_error * max|u|``, which a
lightly damped mode driven at resonance exceeded 5.2x (``z = 1e-4``, ``sin t`` on
``[0, 2e4]``); it now carries the state term of ``forced._simulation_error``.
"""

from __future__ import annotations

import numpy as np
import pytest
from mpref import foh_response

import fracapprox as fa

pytestmark = pytest.mark.numeric  # numerically sensitive: rerun under a second BLAS kernel

T = np.linspace(0.0, 60.0, 601)
SYSTEMS = {
    "z=0.01": ([1.0], [1.0, 0.02, 1.0]),
    "z=1e-3, w=3": ([9.0], [1.0, 0.006, 9.0]),
    "4th order": ([1.0, 0.5, 2.0], [1.0, 1.2, 5.3, 2.1, 4.0]),
}
INPUTS = {
    "sine": np.sin(3.0 * T),
    "ramp": T.copy(),
    "pulse": 5.0 * ((T >= 1) & (T < 2)),
}
IDX = [1, 50, 200, 600]


def _tf(num, den):
    return fa.FracTF({i: c for i, c in enumerate(num[::-1])},
                     {i: c for i, c in enumerate(den[::-1])})


@pytest.mark.parametrize("iname", list(INPUTS))
@pytest.mark.parametrize("sname", list(SYSTEMS))
def test_integer_forced_estimate_bounds_the_error(sname, iname):
    num, den = SYSTEMS[sname]
    u = INPUTS[iname]
    r = fa.forced_response(_tf(num, den), T, u)
    assert r.method == "python-control"
    ref = np.array(foh_response(num, den, T, u, IDX))
    assert np.all(r.error_estimate[IDX] >= np.abs(r.outputs[IDX] - ref))


def test_resonant_drive_is_bounded():
    # z = 1e-4 driven at its resonance for 2e4 s: true error 1.5e-9, the step model gave 2.8e-10
    t = np.linspace(0.0, 2e4, 4001)
    u = np.sin(t)
    num, den = [1.0], [1.0, 2e-4, 1.0]
    r = fa.forced_response(_tf(num, den), t, u)
    idx = [2000, 4000]
    ref = np.array(foh_response(num, den, t, u, idx))
    err = np.abs(r.outputs[idx] - ref)
    assert np.max(err) > 5e-10  # the case is a hard one (not a trivially small error)
    assert np.all(r.error_estimate[idx] >= err)
