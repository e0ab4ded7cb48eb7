"""The warm pool: kept between calls of one size, never kept after a failure."""

from __future__ import annotations

import os
import signal
import time

import pytest

from afford.data.warm import close_warm_pool, warm_pool


@pytest.fixture(autouse=True)
def no_kept_pool():
    close_warm_pool()
    yield
    close_warm_pool()


def _pids(pool, workers: int = 2) -> set[int]:
    """The pids of the pool's ``workers`` workers. A worker boots in a fresh interpreter; on a
    loaded machine the first one may take every task of a call before the second is up, so
    calls repeat (a bounded number of times) until each worker has answered."""
    seen: set[int] = set()
    for _ in range(200):
        seen |= set(pool.map(_pid_after, range(2 * workers)))
        if len(seen) >= workers:
            break
    return seen


def _pid_after(_: int) -> int:
    time.sleep(0.05)  # both workers take tasks
    return os.getpid()


def test_the_same_workers_serve_the_next_call():
    with warm_pool(2) as first:
        pids = _pids(first)
    with warm_pool(2) as second:
        assert second is first
        assert _pids(second) <= pids and os.getpid() not in pids


def test_a_failure_stops_the_pool_and_the_next_call_starts_another():
    with pytest.raises(ZeroDivisionError), warm_pool(2) as failed:
        list(failed.map(_divide, [1, 0]))
    with warm_pool(2) as fresh:
        assert fresh is not failed
        assert list(fresh.map(_divide, [1, 2])) == [1.0, 0.5]
    with pytest.raises(RuntimeError, match="shutdown"):
        failed.submit(_divide, 1)  # the failed pool was shut down: it takes no more work


def _divide(x: int) -> float:
    return 1 / x


def test_a_call_of_another_size_replaces_the_kept_pool():
    with warm_pool(2) as two:
        pass
    with warm_pool(3) as three:
        assert three is not two
    with pytest.raises(RuntimeError):
        two.submit(_divide, 1)
    with warm_pool(3) as again:
        assert again is three


def test_a_nested_call_gets_its_own_pool():
    with warm_pool(2) as outer, warm_pool(2) as inner:
        assert inner is not outer
    # The first one back is kept (the inner), the other stopped.
    with warm_pool(2) as kept:
        assert kept is inner
    with pytest.raises(RuntimeError, match="shutdown"):
        outer.submit(_divide, 1)


def test_a_pool_needs_two_workers():
    with pytest.raises(ValueError, match="at least 2"), warm_pool(1):
        pass


def test_a_ctrl_c_to_the_process_group_leaves_the_kept_workers_alone():
    """A terminal's Ctrl-C reaches every process of its group: the driver answers it, and the
    kept pool's idle workers, started with SIGINT ignored, stay for the next call."""
    with warm_pool(2) as pool:
        pids = _pids(pool)
    for pid in pids:
        os.kill(pid, signal.SIGINT)
    time.sleep(0.5)
    with warm_pool(2) as again:
        assert again is pool and _pids(again) <= pids


def test_a_kept_pool_whose_worker_died_is_replaced():
    with warm_pool(2) as pool:
        pids = _pids(pool)
    os.kill(next(iter(pids)), signal.SIGKILL)
    time.sleep(0.5)
    with warm_pool(2) as fresh:
        assert fresh is not pool
        assert list(fresh.map(_divide, [1, 4])) == [1.0, 0.25]


def _thread_settings(_: int) -> tuple[str | None, int]:
    from threadpoolctl import threadpool_info

    blas = [pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"]
    return os.environ.get("NUMBA_NUM_THREADS"), max(blas, default=1)


def test_every_worker_computes_on_one_thread():
    """The pool limits each worker's threads as it starts, so that the tasks (a sweep's chunk,
    a memoised job) need not: two workers of two threads each would share two cores."""
    with warm_pool(2) as pool:
        assert set(pool.map(_thread_settings, range(4))) == {("1", 1)}
