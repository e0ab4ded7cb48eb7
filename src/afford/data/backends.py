"""Running blocks of episodes: in this process, on a local process pool, or as Ray tasks.

Every backend computes a block with :func:`compute_block` and writes it with
:func:`afford.data.store.write_block`, so the bytes written are the same whichever runs them.
The local pool's workers write their own blocks (one chunk per array per block, so no two
writers touch one file); Ray tasks return their packed block to the driver, which writes it,
so a Ray cluster needs no file system shared with the driver.

This module imports nothing heavy at the top: spawned workers import it first, and must be
able to limit their threads before NumPy's and Numba's thread pools start.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import queue as queue_module
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from multiprocessing.context import SpawnContext, SpawnProcess
from pathlib import Path
from typing import Any

from afford.data.records import EpisodeRecord, RunConfig

#: An episode function: ``(index, run) -> EpisodeRecord``; module-level, so that it pickles.
EpisodeFn = Callable[[int, RunConfig], EpisodeRecord]
#: Called with the number of episodes just finished (progress only).
OnEpisodes = Callable[[int], None]
#: Called with ``(block, outcomes)`` when a block has been written (its done marks included).
OnBlock = Callable[[int, Any], None]

_THREAD_VARIABLES = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "NUMBA_NUM_THREADS",
)


class EpisodeFailed(RuntimeError):
    """An episode raised: the message names the episode, its seed and the error."""


_LIMITED = False


def limit_threads() -> None:
    """One compute thread per worker process: the parallelism is the processes'.

    The environment variables reach libraries loaded later (Numba); OpenBLAS is loaded with
    NumPy before any of our code runs in a worker, so its pool is capped at run time with
    threadpoolctl. This matters: the scanner's (n, 3) @ (3, 3) ray rotation took ~120 ms
    instead of ~4 ms with two OpenBLAS threads per process on two busy cores.
    """
    global _LIMITED
    if _LIMITED:
        return
    for name in _THREAD_VARIABLES:
        os.environ.setdefault(name, "1")
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - scikit-learn depends on it
        pass
    else:
        threadpool_limits(limits=1)
    _LIMITED = True


@contextlib.contextmanager
def single_threaded() -> Iterator[None]:
    """Cap the native thread pools at one thread for the duration (this process only)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover
        yield
        return
    with threadpool_limits(limits=1):
        yield


def compute_block(
    run: RunConfig, block: int, episode_fn: EpisodeFn, on_episode: Callable[[], None] | None = None
) -> dict[str, Any]:
    """Run the episodes of ``block`` and pack them (:func:`afford.data.store.pack_block`)."""
    from afford.data.records import episode_seed
    from afford.data.store import pack_block

    records = []
    # An active round's episode function names its episodes itself (their seeds are chosen).
    label = getattr(episode_fn, "episode_label", None)
    for index in run.block_range(block):
        try:
            records.append(episode_fn(index, run))
        except Exception as error:
            name = (
                label(index, run)
                if label is not None
                else f"episode {index} (episode_seed {episode_seed(run.seed, index)})"
            )
            raise EpisodeFailed(f"{name} failed: {type(error).__name__}: {error}") from error
        if on_episode is not None:
            on_episode()
    return pack_block(run, block, records)


_GROUPS: dict[str, Any] = {}


def _group(path: str) -> Any:
    """The dataset's zarr group, opened for (durable) writing once per process."""
    from afford.data.store import open_for_writing

    if path not in _GROUPS:
        _GROUPS[path] = open_for_writing(path)
    return _GROUPS[path]


def write_packed(path: str, run: RunConfig, packed: dict[str, Any]) -> None:
    """Write a packed block into the dataset at ``path``, its done marks last."""
    from afford.data.store import write_block

    write_block(_group(path), run, packed)


# -- in this process --------------------------------------------------------------------------


def run_serial(
    path: Path,
    run: RunConfig,
    blocks: Sequence[int],
    episode_fn: EpisodeFn,
    on_episodes: OnEpisodes,
    on_block: OnBlock,
    first: dict[int, EpisodeRecord] | None = None,
) -> None:
    """Run ``blocks`` one after the other in this process.

    ``first`` may hold already computed records (the probe episode) to reuse.
    """
    cached = dict(first or {})

    def episode(index: int, run_: RunConfig) -> EpisodeRecord:
        if index in cached:
            return cached.pop(index)
        return episode_fn(index, run_)

    # One thread, as in the pool's workers: BLAS threads fighting over two cores cost more
    # than they gain on the episode's small matrix products.
    with single_threaded():
        for block in blocks:
            packed = compute_block(run, block, episode, lambda: on_episodes(1))
            write_packed(str(path), run, packed)
            on_block(block, packed["outcomes"])


# -- a local process pool ---------------------------------------------------------------------

#: Seconds the driver waits, after a Ctrl-C or a failed episode, for the workers to finish the
#: episode each is in and leave; a worker still running then is terminated.
STOP_TIMEOUT_S = 30.0

_PROGRESS: Any = None
_STOP: Any = None


class WorkerStopped(Exception):
    """A pool worker left its block because the driver asked the pool to stop."""


def _init_worker(progress_queue: Any, stop: Any) -> None:
    global _PROGRESS, _STOP
    import signal

    # Ctrl-C is the driver's to handle: it stops the workers itself (see run_pool).
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    limit_threads()
    _PROGRESS = progress_queue
    _STOP = stop


def _check_stop() -> None:
    if _STOP is not None and _STOP.is_set():
        raise WorkerStopped("the driver stopped the pool")


def _pool_block(path: str, run: RunConfig, block: int, episode_fn: EpisodeFn) -> Any:
    _check_stop()
    left = len(run.block_range(block))

    def episode_done() -> None:
        nonlocal left
        left -= 1
        if _PROGRESS is not None:
            _PROGRESS.put(1)
        if left:  # a block computed whole is written even when a stop came: its work is done
            _check_stop()

    packed = compute_block(run, block, episode_fn, episode_done)
    write_packed(path, run, packed)
    return packed["outcomes"]


def _drain(progress_queue: Any, on_episodes: OnEpisodes) -> None:
    count = 0
    while True:
        try:
            count += progress_queue.get_nowait()
        except queue_module.Empty:
            break
    if count:
        on_episodes(count)


class QuietStartProcess(SpawnProcess):
    """A spawned process started with SIGINT ignored, so that it starts ignoring it.

    A terminal's Ctrl-C goes to the whole foreground process group, the pool's workers too.
    A spawned worker imports for a second or more before its initializer ignores SIGINT; a
    Ctrl-C then printed a ``KeyboardInterrupt`` traceback from the worker. An ignored signal is
    the one disposition that survives ``exec`` (a blocked one does not: the child's signal mask
    is reset), and Python leaves SIGINT ignored when it starts with it ignored. The driver's
    own handler is back as soon as the process has started (fork and exec, milliseconds); a
    Ctrl-C in those milliseconds is dropped, and the next one stops the run.
    """

    def start(self) -> None:
        import signal
        import threading

        if (
            threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is None
        ):
            # Only the main thread may set a handler, and one set outside Python (None) could
            # not be put back.
            super().start()
            return
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            super().start()
        finally:
            signal.signal(signal.SIGINT, previous)


class QuietStartContext(SpawnContext):
    """The spawn context of the local pool: its processes are :class:`QuietStartProcess`."""

    Process = QuietStartProcess


@dataclasses.dataclass(frozen=True)
class LocalPool:
    """A local process pool kept open across several calls of :func:`run_pool`.

    Active exploration runs one call per round; a pool started per round would pay every
    worker's ~1.5 s of imports each round.
    """

    executor: ProcessPoolExecutor
    progress_queue: Any
    stop: Any


@contextlib.contextmanager
def local_pool(workers: int) -> Iterator[LocalPool]:
    """A pool of ``workers`` spawned processes, stopped cleanly on leaving.

    Processes are spawned, not forked: zarr keeps an event-loop thread, and forking a process
    with threads can deadlock. On a Ctrl-C or a failed episode the workers are asked to stop
    (:func:`_stop_pool`) rather than killed, so that each leaves through Python's own exit.
    """
    import multiprocessing

    context = QuietStartContext()
    progress_queue = context.Queue()
    stop = context.Event()
    # The pool's workers are the children this process starts from here on (see _stop_pool).
    children_before = set(multiprocessing.active_children())
    executor = ProcessPoolExecutor(
        max_workers=workers,
        mp_context=context,
        initializer=_init_worker,
        initargs=(progress_queue, stop),
    )
    try:
        yield LocalPool(executor=executor, progress_queue=progress_queue, stop=stop)
    except BaseException:
        # An episode failed, or Ctrl-C: stop now rather than finish the queued blocks.
        _stop_pool(executor, stop, set(multiprocessing.active_children()) - children_before)
        raise
    finally:
        executor.shutdown(wait=True, cancel_futures=True)
        progress_queue.close()


def run_pool(
    path: Path,
    run: RunConfig,
    blocks: Sequence[int],
    episode_fn: EpisodeFn,
    on_episodes: OnEpisodes,
    on_block: OnBlock,
    *,
    workers: int,
    pool: LocalPool | None = None,
) -> None:
    """Run ``blocks`` on ``workers`` spawned processes; each worker writes its own blocks.

    ``pool``: an open :func:`local_pool` to run them on (its own size); without, one is
    started for this call and stopped at its end.
    """
    if pool is None:
        with local_pool(workers) as own:
            _run_on_pool(own, path, run, blocks, episode_fn, on_episodes, on_block)
        return
    _run_on_pool(pool, path, run, blocks, episode_fn, on_episodes, on_block)


def _run_on_pool(
    pool: LocalPool,
    path: Path,
    run: RunConfig,
    blocks: Sequence[int],
    episode_fn: EpisodeFn,
    on_episodes: OnEpisodes,
    on_block: OnBlock,
) -> None:
    pending: dict[Future, int] = {
        pool.executor.submit(_pool_block, str(path), run, block, episode_fn): block
        for block in blocks
    }
    while pending:
        finished, _ = wait(pending, timeout=0.25, return_when=FIRST_COMPLETED)
        _drain(pool.progress_queue, on_episodes)
        for future in finished:
            block = pending.pop(future)
            on_block(block, future.result())
    # Progress sent after the last block's result came back.
    _drain(pool.progress_queue, on_episodes)


def _stop_pool(
    pool: ProcessPoolExecutor,
    stop: Any,
    processes: Iterable[Any],
    timeout_s: float = STOP_TIMEOUT_S,
) -> None:
    """Stop the pool's worker ``processes`` after the episode each is in; terminate laggards.

    ``shutdown(cancel_futures=True)`` drops the blocks not handed to a worker yet; the ``stop``
    event makes each worker leave its block after its current episode (a block computed whole
    is still written), and the pool then sends each its end-of-work sentinel, so that it exits
    as a finished pool's workers do. A worker *terminated* (SIGTERM) would run no exit
    handlers: numcodecs' Blosc codec makes a ``multiprocessing.Lock``, a named semaphore, on a
    worker's first write, and only a worker's normal exit unlinks it; killed, it was left to
    the resource tracker, which warned "There appear to be N leaked semaphore objects". Only a
    worker still running after ``timeout_s`` (or after a second Ctrl-C) is terminated.
    Stopping mid-block is safe either way: a block's done marks are written last.
    """
    processes = list(processes)
    stop.set()
    pool.shutdown(wait=False, cancel_futures=True)
    deadline = time.monotonic() + timeout_s
    try:
        for process in processes:
            process.join(timeout=max(0.0, deadline - time.monotonic()))
    finally:
        for process in processes:
            if process.is_alive():
                process.terminate()
        for process in processes:
            process.join(timeout=10)


# -- Ray --------------------------------------------------------------------------------------


def _ray_block(run: RunConfig, block: int, episode_fn: EpisodeFn) -> dict[str, Any]:
    limit_threads()
    return compute_block(run, block, episode_fn)


@contextlib.contextmanager
def ray_session(workers: int, address: str | None) -> Iterator[None]:
    """Ray, connected for the duration: to the cluster at ``address``, or a local instance
    with ``workers`` CPUs (started here and stopped on leaving). Already connected: as it is.
    """
    from afford.data.preflight import check_backend_available
    from afford.errors import InputError

    check_backend_available("ray")  # explore checked before creating anything; kept for callers
    import ray

    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    if ray.is_initialized():
        yield
        return
    import logging

    # No runtime_env for the thread limits (it costs ~2 s of start-up): each task sets
    # them before its first import of Numba (limit_threads).
    options: dict[str, Any] = {
        "log_to_driver": False,
        "include_dashboard": False,
        "logging_level": logging.WARNING,
    }
    if address:
        check_reachable(address)
        try:
            ray.init(address=address, **options)
        except (ConnectionError, ValueError, RuntimeError) as error:
            raise InputError("--ray-address", address, f"no Ray cluster there ({error})") from None
    else:
        ray.init(num_cpus=workers, **options)
    try:
        yield
    finally:
        ray.shutdown()


def run_ray(
    path: Path,
    run: RunConfig,
    blocks: Sequence[int],
    episode_fn: EpisodeFn,
    on_episodes: OnEpisodes,
    on_block: OnBlock,
    *,
    workers: int,
    address: str | None,
) -> None:
    """Run ``blocks`` as Ray tasks; the driver writes each block as it comes back.

    With ``address`` (``"auto"`` or ``"ray://host:port"`` or ``"host:port"``) the tasks go to that
    cluster, whose nodes need afford installed; without, a local Ray instance with ``workers``
    CPUs is started and stopped again (unless a :func:`ray_session` is open).
    """
    with ray_session(workers, address):
        import ray

        _run_on_ray(ray, path, run, blocks, episode_fn, on_episodes, on_block, workers=workers)


def _run_on_ray(
    ray: Any,
    path: Path,
    run: RunConfig,
    blocks: Sequence[int],
    episode_fn: EpisodeFn,
    on_episodes: OnEpisodes,
    on_block: OnBlock,
    *,
    workers: int,
) -> None:
    in_flight: dict[Any, int] = {}
    try:
        cpus = int(ray.cluster_resources().get("CPU", workers)) or 1
        remote = ray.remote(num_cpus=1, max_retries=0)(_ray_block)
        # A bounded window of tasks in flight keeps the driver's memory flat on long runs.
        window = 2 * cpus
        todo = iter(blocks)

        def submit(count: int) -> None:
            for block in _take(todo, count):
                in_flight[remote.remote(run, block, episode_fn)] = block

        submit(window)
        while in_flight:
            ready, _ = ray.wait(list(in_flight), num_returns=1)
            block = in_flight.pop(ready[0])
            try:
                packed = ray.get(ready[0])
            except ray.exceptions.RayTaskError as error:
                cause = error.as_instanceof_cause()
                raise (cause if isinstance(cause, EpisodeFailed) else error) from None
            write_packed(str(path), run, packed)
            on_episodes(len(run.block_range(block)))
            on_block(block, packed["outcomes"])
            submit(1)
    finally:
        for ref in in_flight:
            ray.cancel(ref, force=True)


def check_reachable(address: str) -> None:
    """Fail fast on a ``host:port`` where nothing listens (``ray.init`` retries for minutes)."""
    import socket

    from afford.errors import InputError

    if address == "auto" or "://" in address:
        return
    host, sep, port = address.rpartition(":")
    if not sep or not port.isdigit():
        raise InputError("--ray-address", address, "must be auto, host:port or ray://host:port")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=5).close()
    except OSError as error:
        raise InputError("--ray-address", address, f"no Ray cluster there ({error})") from None


def _take(iterator: Iterable[int], count: int) -> list[int]:
    out = []
    for item in iterator:
        out.append(item)
        if len(out) == count:
            break
    return out
