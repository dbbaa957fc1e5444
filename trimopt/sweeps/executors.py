"""Chunks of a sweep over any ``concurrent.futures.Executor``.

A sweep's grid is split into chunks of ``chunk_size`` points; each chunk is one call of a
picklable task (:class:`trimopt.sweeps.batch.ChunkTask`: the fused Function in CasADi's
own serialisation). Any executor works: none (in this process), a
``ProcessPoolExecutor`` (``--workers N``; processes, not threads, because Ipopt and
MUMPS are not thread-safe) or a Dask ``distributed`` client's executor
(``client.get_executor()``, ``--scheduler ADDRESS``), used unchanged.

At most ``max_pending`` chunks are in flight, so memory stays bounded by the chunk size
whatever the grid; results come back as they finish (the caller orders them by index).
Chunk boundaries do not depend on the executor, so every executor gives the same table.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterable, Iterator
from typing import TYPE_CHECKING

from trimopt.errors import InputError

if TYPE_CHECKING:
    import concurrent.futures as cf

# concurrent.futures and multiprocessing are imported where they are used: a sweep in
# this process (the batch engine's trims under an OCP or a schedule) needs neither, and
# they cost ~40 ms of every command's start-up (docs/ocp.md, "Compiled: measured")

__all__ = ["map_chunks", "open_executor"]


def map_chunks(task: Callable, items: Iterable, executor: cf.Executor | None = None, *,
               max_pending: int | None = None) -> Iterator:
    """Evaluate ``task(*args)`` for every ``(key, args)`` of ``items``, yielding as done.

    Parameters
    ----------
    task : callable
        Picklable callable (it is shipped to the workers).
    items : iterable of (key, tuple)
        Consumed lazily: only ``max_pending`` argument tuples exist at a time.
    executor : concurrent.futures.Executor, optional
        None evaluates in this process, in order.
    max_pending : int, optional
        Chunks in flight (default twice the executor's workers, or 8).

    Yields
    ------
    (key, result)
        In completion order.
    """
    if executor is None:
        for key, args in items:
            yield key, task(*args)
        return
    if max_pending is None:
        workers = getattr(executor, "_max_workers", None) or 4
        max_pending = 2 * int(workers)
    it = iter(items)
    pending: dict = {}
    exhausted = False
    while True:
        while not exhausted and len(pending) < max_pending:
            try:
                key, args = next(it)
            except StopIteration:
                exhausted = True
                break
            pending[executor.submit(task, *args)] = key
        if not pending:
            return
        import concurrent.futures as cf

        done, _ = cf.wait(list(pending), return_when=cf.FIRST_COMPLETED)
        for fut in done:
            key = pending.pop(fut)
            yield key, fut.result()


@contextlib.contextmanager
def open_executor(workers: int | None = None,
                  scheduler: str | None = None) -> Iterator[cf.Executor | None]:
    """An executor for ``--workers N`` or ``--scheduler ADDRESS`` (None for neither).

    Parameters
    ----------
    workers : int, optional
        Local worker processes (a ``ProcessPoolExecutor``, spawned).
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``); needs ``trimopt[dask]``.

    Yields
    ------
    concurrent.futures.Executor or None

    Raises
    ------
    InputError
        Both given, a worker count below 1, Dask missing or the scheduler unreachable.
    """
    if workers is not None and scheduler is not None:
        raise InputError("give --workers or --scheduler, not both")
    if scheduler is not None:
        try:
            from distributed import Client
        except ImportError:
            raise InputError("--scheduler needs Dask: pip install 'trimopt[dask]'") from None
        try:
            client = Client(scheduler, timeout=10, set_as_default=False)
        except OSError as exc:
            raise InputError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
        try:
            yield client.get_executor()
        finally:
            client.close()
        return
    if workers is None:
        yield None
        return
    if int(workers) < 1:
        raise InputError(f"--workers {workers}: give a positive number of processes")
    import concurrent.futures as cf
    import multiprocessing

    ctx = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(max_workers=int(workers), mp_context=ctx) as pool:
        yield pool
