"""Independent fits on several processes: the behaviours' trees, the folds of a cross-validation.

The fits of one model are independent of each other (a behaviour's boosted trees, each averaged
member's, each fold's), so they can run on other processes without changing a bit of what they
return: :func:`run_jobs` gives the results in the order of the calls, whatever ``n_jobs``. It is
joblib's ``loky`` backend (processes, large arrays shared as memory maps), each worker held to
one OpenMP and BLAS thread so that ``n_jobs`` processes use ``n_jobs`` cores.

A fresh worker process gives its memory back to the system as soon as it is freed (glibc
serves a block over 128 KB with its own mmap, and unmaps it on free). A boosted tree allocates
and frees a histogram of ~1 MB per node, so a worker spent half of each fit in page faults: two
workers fitted no faster than this process alone (bench/bench_learning_jobs.py). Each worker
therefore keeps freed blocks of up to 32 MB for reuse (:func:`keep_freed_memory`), as a
long-lived process ends up doing by itself.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import numbers
import platform
from collections.abc import Callable, Sequence
from typing import Any

from afford._system import available_cores
from afford.errors import InputError

__all__ = ["check_n_jobs", "keep_freed_memory", "run_jobs"]

#: glibc's ``mallopt`` parameters (malloc.h) and the largest mmap threshold it takes (32 MB on
#: 64-bit): blocks up to it come from the heap, and the heap is trimmed only past twice it.
M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3
HEAP_BLOCK_BYTES = 32 * 1024 * 1024


def check_n_jobs(n_jobs: Any, name: str = "n_jobs") -> int:
    """The number of processes ``n_jobs`` asks for: None is 1, -1 every core this process may
    run on, otherwise a positive integer.

    Raises
    ------
    InputError
        Naming ``name`` (``n_jobs``, or the command's ``--workers``), for anything else.
    """
    if n_jobs is None:
        return 1
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, numbers.Integral):
        raise InputError(name, n_jobs, "must be a positive integer or -1 (every core)")
    if n_jobs == -1:
        return available_cores()
    if n_jobs < 1:
        raise InputError(name, n_jobs, "must be a positive integer or -1 (every core)")
    return int(n_jobs)


def run_jobs(function: Callable[..., Any], calls: Sequence[tuple], n_jobs: Any = None) -> list:
    """``[function(*args) for args in calls]``, on up to ``n_jobs`` processes.

    Parameters
    ----------
    function : callable
        A module-level function (it is pickled to the workers).
    calls : sequence of tuple
        The positional arguments of each call.
    n_jobs : int or None
        :func:`check_n_jobs`'s; 1 or a single call runs here, in this process.

    Returns
    -------
    list
        The results, in the order of ``calls``.
    """
    processes = min(check_n_jobs(n_jobs), len(calls))
    if processes <= 1:
        return [function(*args) for args in calls]
    from joblib import Parallel, delayed, parallel_config

    # One thread per worker: n_jobs processes on n_jobs cores, not n_jobs x the cores.
    with parallel_config(backend="loky", inner_max_num_threads=1):
        return list(
            Parallel(n_jobs=processes)(delayed(in_worker)(function, args) for args in calls)
        )


def in_worker(function: Callable[..., Any], args: tuple) -> Any:
    """``function(*args)`` in a worker, its memory kept for reuse (:func:`keep_freed_memory`)."""
    keep_freed_memory()
    return function(*args)


@functools.cache
def keep_freed_memory() -> bool:
    """Make glibc's malloc keep freed blocks of up to :data:`HEAP_BLOCK_BYTES` in this process
    for reuse instead of unmapping them (once per process; nothing elsewhere than glibc).

    Returns
    -------
    bool
        Whether both settings took.
    """
    if platform.system() != "Linux" or platform.libc_ver()[0] != "glibc":
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mmap = libc.mallopt(M_MMAP_THRESHOLD, HEAP_BLOCK_BYTES)
        trim = libc.mallopt(M_TRIM_THRESHOLD, 2 * HEAP_BLOCK_BYTES)
    except (OSError, AttributeError):
        return False
    return bool(mmap) and bool(trim)
