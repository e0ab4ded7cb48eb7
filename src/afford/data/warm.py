"""A spawned process pool kept warm between calls, for tasks that are pure functions.

Each spawned worker pays ~1.5 s of imports (afford, MuJoCo, NumPy) before its first task. An
experiment runs a dozen sweeps and memoised maps one after another, most of them seconds of
work, and a pool started per call paid that start-up every time (``bench/bench_warm_pool.py``:
a sweep of 16 ramp scenes, three behaviours and a scan each, 2.55 s on a new pool of two, 0.77 s
on a kept one). The pool here is handed out by :func:`warm_pool` and kept, idle, for the next
call of the same size.

Only tasks whose result depends on their arguments alone may run on it (a sweep's chunk of
scenes with its noise seeds, a memoised computation): a worker that ran other tasks before
computes the same bytes. Exploration's pool (:func:`afford.data.backends.local_pool`) is not
this one: its workers write blocks and answer a Ctrl-C through a stop event of their own.

One pool is kept at a time (asking for another size stops the kept one), and none survives a
failure: on any exception, a Ctrl-C included, the pool is stopped and the next call starts a
fresh one. Its workers start with SIGINT ignored (:class:`afford.data.backends.QuietStartContext`,
as exploration's): a terminal's Ctrl-C reaches the whole process group, and an idle kept worker
would otherwise die of it during some other work and leave the pool broken for the next call;
the driver alone answers a Ctrl-C. A kept pool is checked alive before it is handed out (a
worker killed meanwhile: a fresh pool instead). At exit, :mod:`concurrent.futures` ends idle
workers as for any executor.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

__all__ = ["close_warm_pool", "warm_pool"]

#: The kept pool and its size; taken out while in use, so that two callers (threads, or a
#: call nested in another) never share one.
_KEPT: dict[int, ProcessPoolExecutor] = {}
_LOCK = threading.Lock()


def _alive(pool: ProcessPoolExecutor) -> bool:
    """Whether a kept pool still runs tasks (one round trip, about a millisecond)."""
    try:
        return pool.submit(int).result(timeout=60) == 0
    except (BrokenProcessPool, RuntimeError, TimeoutError):
        return False


@contextlib.contextmanager
def warm_pool(workers: int) -> Iterator[ProcessPoolExecutor]:
    """A pool of up to ``workers`` spawned processes, one compute thread each.

    Workers start as tasks arrive (a call with one task starts one), and stay for the next
    call. On leaving normally the pool is kept; on an exception it is stopped (queued tasks
    cancelled, running ones left to finish in the background) and the exception goes on.

    Parameters
    ----------
    workers : int
        At least 2 (one worker: run in this process instead).

    Yields
    ------
    concurrent.futures.ProcessPoolExecutor
    """
    if workers < 2:
        raise ValueError(f"workers must be at least 2 for a pool, got {workers}")
    with _LOCK:
        pool = _KEPT.pop(workers, None)
        others = list(_KEPT.values())
        _KEPT.clear()
    for other in others:
        other.shutdown(wait=False, cancel_futures=True)
    if pool is not None and not _alive(pool):
        pool.shutdown(wait=False, cancel_futures=True)
        pool = None
    if pool is None:
        from afford.data.backends import QuietStartContext, limit_threads

        # One compute thread per worker, set once as each starts: the parallelism is the
        # processes', so the tasks need not limit threads themselves.
        pool = ProcessPoolExecutor(
            max_workers=workers,
            mp_context=QuietStartContext(),
            initializer=limit_threads,
        )
    try:
        yield pool
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    with _LOCK:
        if not _KEPT:
            _KEPT[workers] = pool
            return
    pool.shutdown(wait=False)  # another call kept its pool meanwhile: one is enough


def close_warm_pool() -> None:
    """Stop the kept pool, if any, waiting for its workers to exit."""
    with _LOCK:
        pools = list(_KEPT.values())
        _KEPT.clear()
    for pool in pools:
        pool.shutdown(wait=True)
