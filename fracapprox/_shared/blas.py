"""One BLAS thread for the small dense algebra of the fits.

The fits' matrices are a few hundred rows by a few dozen columns. OpenBLAS
threads a product of that size (``dgemm`` above ~2.6e5 flops, ``gemv`` above
~1e4 entries), and its worker threads then spin between calls; on a loaded
2-core machine each later small product waited for a time slice: 30 ms for a
772 x 13 matrix-vector product that takes 0.02 ms on one thread, so that a
50-iteration pole relocation cost seconds, not a tenth of one
(``docs/speed.md``). :func:`single_thread_blas` caps BLAS at one thread for
the duration of a fit (process-wide, restored afterwards) through
``threadpoolctl``; without that package it does nothing.
"""

from __future__ import annotations

from contextlib import nullcontext

__all__ = ["single_thread_blas"]


_CONTROLLER: list = []  # the threadpoolctl controller, found once (it scans loaded libraries)


def single_thread_blas():
    """Context manager: BLAS (OpenBLAS, MKL, BLIS) limited to one thread inside it."""
    if not _CONTROLLER:
        try:
            from threadpoolctl import ThreadpoolController
        except ImportError:  # pragma: no cover - threadpoolctl is a dependency
            return nullcontext()
        import scipy.linalg  # noqa: F401  (scipy's own OpenBLAS must be loaded to be found)

        _CONTROLLER.append(ThreadpoolController())
    return _CONTROLLER[0].limit(limits=1, user_api="blas")
