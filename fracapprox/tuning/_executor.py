"""Map a function over items, serially or through any ``concurrent.futures`` executor.

``sweep(fn, items, executor=None)`` is the one parallel primitive of
:func:`fracapprox.design` and :func:`fracapprox.robustness`. ``executor`` is
anything with the ``concurrent.futures.Executor`` interface (``submit``
returning futures with ``.result()``):

* ``concurrent.futures.ProcessPoolExecutor(max_workers=2)`` on one machine;
* a Dask cluster, through ``dask.distributed.Client.get_executor()``, which
  returns such an executor::

      from dask.distributed import Client, LocalCluster
      with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
          rows = fa.robustness(d, zero_errors=(-0.1, 0.1), executor=client.get_executor())

  (``pip install "dask[distributed]"``; Dask is optional, nothing here imports it.)

``fn`` and the items must be picklable for process- and cluster-based
executors (module-level functions, FracTF values are). Results come back in
the order of ``items``. ``progress`` reports each result as it arrives
(``True``: a bar on a terminal, plain lines in a log; a callable: called with
``{"desc", "done", "total"}``; see :mod:`fracapprox._shared.progress`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

from .._shared.progress import Reporter, check_progress

__all__ = ["sweep"]


def sweep(fn: Callable[[Any], Any], items: Iterable[Any], *, executor=None,
          progress: bool | Callable = False, desc: str = "sweep") -> list[Any]:
    """``[fn(x) for x in items]``, optionally in parallel through ``executor``.

    Parameters
    ----------
    fn : callable
        Function of one item (picklable when ``executor`` runs other processes).
    items : iterable
        Items to evaluate.
    executor : concurrent.futures.Executor, optional
        Anything with ``submit(fn, x) -> future``: ``ThreadPoolExecutor``,
        ``ProcessPoolExecutor``, or ``dask.distributed.Client.get_executor()``.
        ``None`` (default) evaluates serially in this process.
    progress : bool or callable
        ``True``: a tqdm bar on a terminal, plain lines otherwise; a callable:
        called with ``{"desc", "done", "total"}`` after each item.
    desc : str
        Label of the progress report.

    Returns
    -------
    list
        The results, in the order of ``items``. An exception raised by ``fn``
        propagates (the first one, in item order).
    """
    if not callable(fn):
        raise TypeError(f"fn must be callable, got {type(fn).__name__}")
    try:
        items = list(items)
    except TypeError:
        raise TypeError(f"items must be an iterable of inputs of fn, got "
                        f"{type(items).__name__}") from None
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise TypeError(
            "executor: expected a concurrent.futures.Executor (an object with submit()), e.g. "
            "ProcessPoolExecutor() or dask.distributed.Client(...).get_executor(); got "
            f"{type(executor).__name__}"
        )
    check_progress(progress)
    with Reporter(progress, len(items), desc) as bar:
        if executor is None:
            out = []
            for x in items:
                out.append(fn(x))
                bar.update(1)
            return out
        futures = [executor.submit(fn, x) for x in items]
        if progress:
            from concurrent.futures import as_completed

            try:
                for _ in as_completed(futures):
                    bar.update(1)
            except TypeError:  # futures of an executor foreign to concurrent.futures
                pass
        return [f.result() for f in futures]
