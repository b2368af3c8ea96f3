"""Running a sweep's velocities: serially, on a local process pool, or on a Dask cluster,
all through one generator of finished rows (in completion order).

On the way out, for whatever reason (the sweep finished, an error, or the
:class:`compare.interrupt.Interrupted` that SIGTERM and SIGINT raise), the local pool is
terminated and its workers joined, and the Dask futures still pending are cancelled, so
no worker outlives the sweep.
"""
from __future__ import annotations

import functools
import multiprocessing

from ..interrupt import ignore_in_worker


def rows(compute, case_ref: str, todo: list[float], workers: int = 2, scheduler=None):
    """Yield ``compute(case_ref, v)`` for every v in ``todo`` as each finishes."""
    if not todo:
        return
    if scheduler:
        yield from _dask(compute, case_ref, todo, scheduler)
    elif workers <= 1:
        for v in todo:
            yield compute(case_ref, v)
    else:
        yield from _pool(compute, case_ref, todo, workers)


def _pool(compute, case_ref, todo, workers):
    yield from pooled(functools.partial(compute, case_ref), todo, workers, ordered=False)


def pooled(fn, items, workers: int = 2, ordered: bool = True):
    """``fn(item)`` for every item on a local process pool (in order, or as each finishes),
    the workers terminated and joined on the way out whatever ends the iteration."""
    pool = multiprocessing.get_context("spawn").Pool(workers, initializer=ignore_in_worker)
    try:
        yield from (pool.imap if ordered else pool.imap_unordered)(fn, items)
        pool.close()
    finally:
        pool.terminate()  # a no-op after close() and a finished map; kills the workers otherwise
        pool.join()


def _dask(compute, case_ref, todo, scheduler):
    from dask.distributed import Client, as_completed

    own = not hasattr(scheduler, "submit")
    client = Client(scheduler) if own else scheduler
    futures = [client.submit(compute, case_ref, v, pure=False) for v in todo]
    try:
        for fut in as_completed(futures):
            yield fut.result()
    finally:
        client.cancel([f for f in futures if not f.done()])
        if own:
            client.close()
