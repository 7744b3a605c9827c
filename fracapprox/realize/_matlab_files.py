"""State-space models from MATLAB-style ``.mat`` files (``A, B, C, D`` and optional ``dt``).

MATLAB's ``save model.mat A B C D`` (and ``Ts`` saved as ``dt``) writes only
the matrices; :func:`fracapprox.load` reads such a file as a
``control.StateSpace`` (continuous time without ``dt`` or with ``dt = 0``,
discrete with ``dt > 0``). Files written by :func:`fracapprox.save` carry a
``metadata`` entry and are read by :mod:`fracapprox.realize._files`.

The matrices must be real, numeric and finite (a complex ``A`` is refused, not cast
to its real part); ``dt`` is one number, 0 or a finite sample time > 0. A ``Ts``
without ``dt`` is refused (it would otherwise be read as continuous time): the
sample time is read from ``dt`` only, as :func:`fracapprox.save` writes it. Every
failure is a :class:`~fracapprox.FracApproxError` naming the file and the variable.
"""

from __future__ import annotations

from pathlib import Path

import control
import numpy as np
import scipy.io

from ..exceptions import FracApproxError
from ._file_checks import FileFields

__all__ = ["is_plain_mat", "read_mat", "read_matlab_ss"]


#: Variables that only :func:`fracapprox.save` writes: a file with any of them but no
#: ``metadata`` is a damaged fracapprox file (refused by the loader), not a MATLAB model.
FRACAPPROX_VARIABLES = frozenset({"kind", "poles", "residues", "direct", "band", "sos"})


def is_plain_mat(path: Path) -> bool:
    """True for a MATLAB-made ``.mat`` file: no ``metadata`` and none of fracapprox's variables."""
    if path.suffix.lower() != ".mat" or not path.is_file():
        return False
    try:
        names = {n for n, *_ in scipy.io.whosmat(path)}
    except Exception:  # noqa: BLE001 - any parse failure of an untrusted file
        return False  # unreadable: files.load reports it (read_mat)
    return "metadata" not in names and not names & FRACAPPROX_VARIABLES


def read_mat(path: Path) -> dict:
    """The variables of a ``.mat`` file, or a ``FracApproxError`` naming the file.

    scipy's reader raises many kinds of exception on a damaged file (``MatReadError`` for an
    empty, truncated or all-zero file, ``IndexError`` for a pickle renamed ``.mat``,
    ``ValueError``, ``OSError`` ...); each becomes one message saying what is expected.
    """
    try:
        return scipy.io.loadmat(path, squeeze_me=False)
    except MemoryError:
        raise
    except Exception as exc:  # noqa: BLE001 - any parse failure of an untrusted file
        raise FileFields(path).error(
            "(file)", f"not a readable .mat file ({type(exc).__name__}: {exc}); expected a "
                      f".mat file written by fracapprox.save or by MATLAB's save (v4 to "
                      f"v7.2; v7.3/HDF5 is not read)") from None


def read_matlab_ss(path: Path) -> control.StateSpace:
    """``control.StateSpace`` from the ``A, B, C, D`` (and optional ``dt``) of a ``.mat`` file."""
    m = read_mat(path)
    fields = FileFields(path)
    missing = [k for k in ("A", "B", "C", "D") if k not in m]
    if missing:
        raise FracApproxError(
            f"path: {str(path)!r} has no {', '.join(missing)}; a MATLAB-style model file needs "
            f"A, B, C and D (e.g. MATLAB: [A,B,C,D] = ssdata(sys); save f.mat A B C D)")
    # real, numeric, finite (FileFields.array: a complex, char, logical or cell array is
    # refused naming the variable, never cast)
    A, B, C, D = (np.atleast_2d(fields.array(k, m[k])) for k in "ABCD")
    if A.size == 0:
        n = 0
        A = np.zeros((0, 0))
        B = B.reshape(0, D.shape[1]) if B.size == 0 else B
        C = C.reshape(D.shape[0], 0) if C.size == 0 else C
    else:
        n = A.shape[0]
    if A.ndim != 2 or A.shape != (n, n) or B.shape[0] != n or C.shape[1] != n or \
            D.shape != (C.shape[0], B.shape[1]):
        raise FracApproxError(
            f"path: {str(path)!r}: inconsistent shapes A {A.shape}, B {B.shape}, C {C.shape}, "
            f"D {D.shape} (need A n x n, B n x m, C p x n, D p x m)")
    if "Ts" in m and "dt" not in m:
        raise fields.error("Ts", "a sample time named Ts, but no 'dt': fracapprox reads the "
                                 "sample time from 'dt' only (a file without it is continuous "
                                 "time). Expected 'dt' (MATLAB: dt = sys.Ts; save f.mat A B C "
                                 "D dt)")
    dt = fields.dt("dt", m["dt"]) if "dt" in m else 0.0
    return control.ss(A, B, C, D, dt if dt > 0 else 0)
