"""An Approximation is immutable: built complete, copied with ``replace``, its record read-only.

Every producer (band fits, term-wise and closed-form Oustaloup, loop fits, files) is checked,
since each used to set ``error`` or ``info`` on the object after building it.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import fracapprox as fa


@pytest.fixture(scope="module")
def ex1():
    G = fa.plants.example1()
    return G, fa.pid(0.1, kd=0.5), fa.partial_cancel(G, 20)[0]


def _producers(ex1):
    G, C2, C1 = ex1
    yield "optimal", fa.approximate(C1, order=5, band=(1e-2, 1e2))
    yield "lsq", fa.approximate(C1, method="lsq", order=5, band=(1e-2, 1e2))
    yield "termwise", fa.approximate(C1, method="oustaloup", order=2, band=(1e-2, 1e2))
    yield "oustaloup", fa.oustaloup(0.5, (1e-2, 1e2), 3)
    yield "refined", fa.refined_oustaloup(0.5, (1e-2, 1e2), 3)
    yield "loop", fa.fit_in_loop(C1, G, C2, 4, polish=False).approximation


def test_every_producer_returns_a_frozen_approximation(ex1, tmp_path):
    for name, a in _producers(ex1):
        assert a.error is not None, name
        for attr, value in (("band", (1.0, 2.0)), ("method", "x"), ("error", None),
                            ("info", {}), ("poles", np.zeros(1))):
            with pytest.raises(AttributeError, match="immutable"):
                setattr(a, attr, value)
        with pytest.raises(TypeError):
            a.info["note"] = 1  # read-only mapping
        with pytest.raises(AttributeError, match="immutable"):
            del a.method
        # the record is saved as a JSON object, not as the text of a mapping proxy
        path = tmp_path / f"{name}.json"
        fa.save(a, path)
        saved = json.loads(path.read_text())["info"]
        assert isinstance(saved, dict) and set(saved) >= set(a.info) - {"target"}, name
        back = fa.load(path)
        with pytest.raises(TypeError):
            back.info["note"] = 1


def test_replace_copies_and_leaves_the_original(ex1):
    G, C2, C1 = ex1
    a = fa.approximate(C1, order=5, band=(1e-2, 1e2))
    w = np.logspace(-2, 2, 7)
    before = a(1j * w)
    b = a.replace(info={**a.info, "note": "rig 2"}, band=(1e-1, 1e1), method="mine")
    assert b.info["note"] == "rig 2" and "note" not in a.info
    assert b.band == (0.1, 10.0) and a.band == (0.01, 100.0)
    assert b.method == "mine" and a.method == "optimal"
    assert b.error is a.error
    # the same model: evaluation, poles, residues
    np.testing.assert_array_equal(b(1j * w), before)
    np.testing.assert_array_equal(b.poles, a.poles)
    np.testing.assert_array_equal(b.residues, a.residues)
    with pytest.raises(TypeError, match="poles"):
        a.replace(poles=a.poles)
