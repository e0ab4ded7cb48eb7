"""A terminal's Ctrl-C on a two-worker exploration: one line on stderr, and --resume finishes it.

A terminal sends SIGINT to the whole foreground process group, the pool's workers included, so
these tests signal the group, not only the driver. Nothing but the interrupted line may reach
stderr: no traceback from a worker caught in its start-up, and no "resource_tracker: There
appear to be N leaked semaphore objects" (numcodecs' Blosc codec makes a named semaphore on a
worker's first write, which only a worker's normal exit unlinks).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import zarr
from _compare import assert_same_arrays, attrs
from _explore_fakes import CONFIGS, fake_episode

from afford.data import explore, open_dataset

RUN = {"sampler": "fake", "episodes": 30, "seed": 3, "block_size": 3, **CONFIGS}

# The driver as the command line runs it: the interrupted message on stderr, exit 130. SIGINT
# gets Python's handler, which a background job of a non-interactive shell would not have.
SCRIPT = f"""
import signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)
sys.path.insert(0, sys.argv[1])
from _explore_fakes import slow_episode
from afford.data import ExplorationInterrupted, explore
try:
    explore(out=sys.argv[2], workers=2, episode_fn=slow_episode, **{RUN!r})
except ExplorationInterrupted as stop:
    print(stop, file=sys.stderr)
    sys.exit(130)
"""


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    """The same 30 episodes, uninterrupted, in this process."""
    out = tmp_path_factory.mktemp("ref") / "ref.zarr"
    assert explore(out=out, workers=1, episode_fn=fake_episode, **RUN)["done"] == 30
    return out


def _workers(pid: int) -> list[int]:
    """The pool's worker processes among ``pid``'s children (not multiprocessing's tracker)."""
    found = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        try:
            children = (task / "children").read_text().split()
        except FileNotFoundError:  # the thread ended meanwhile
            continue
        for child in children:
            try:
                cmdline = Path(f"/proc/{child}/cmdline").read_bytes()
            except FileNotFoundError:
                continue
            if b"spawn_main" in cmdline and b"resource_tracker" not in cmdline:
                found.append(int(child))
    return found


def _sigint_disposition(pid: int) -> tuple[bool, bool]:
    """Whether process ``pid`` catches SIGINT, and whether it ignores it (False, False once
    the process is gone)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except FileNotFoundError:
        return False, False
    masks = dict(line.split(":\t", 1) for line in status.splitlines() if ":\t" in line)
    bit = 1 << (signal.SIGINT - 1)
    return bool(int(masks["SigCgt"], 16) & bit), bool(int(masks["SigIgn"], 16) & bit)


def _handles_sigint(pid: int) -> bool:
    """Whether process ``pid`` has SIGINT caught or ignored: Python in it has set it up."""
    return any(_sigint_disposition(pid))


def _catches_sigint(pid: int) -> bool:
    """Whether process ``pid`` has a handler for SIGINT (caught, not ignored)."""
    return _sigint_disposition(pid) == (True, False)


def _starting(pid: int) -> bool:
    """Both workers run Python, which has set SIGINT up, before either has run a block, and
    the driver catches SIGINT again.

    A worker caught here is importing, before its pool initializer: with SIGINT caught by
    Python's handler (as a worker started with it), a Ctrl-C now raised KeyboardInterrupt in
    the import and the worker printed its traceback. The driver ignores SIGINT for the moment
    it launches a worker (so that the worker starts with it ignored); a Ctrl-C in that moment
    is dropped (docs/dataset.md), which a loaded machine widens, so it is not pressed then.
    """
    workers = _workers(pid)
    return len(workers) == 2 and all(_handles_sigint(w) for w in workers) and _catches_sigint(pid)


def _done(out: Path) -> int:
    try:
        return int(np.asarray(zarr.open_group(str(out), mode="r")["done"][:]).sum())
    except (FileNotFoundError, KeyError, ValueError):
        return 0


def _ctrl_c_when(out: Path, ready) -> tuple[subprocess.CompletedProcess, list[int]]:
    """Start the driver, press Ctrl-C (SIGINT to its process group) once ``ready(pid)``."""
    child = subprocess.Popen(
        [sys.executable, "-c", SCRIPT, str(Path(__file__).parent), str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a terminal's foreground job
    )
    try:
        deadline = time.monotonic() + 120
        while child.poll() is None and not ready(child.pid) and time.monotonic() < deadline:
            time.sleep(0.005)
        assert child.poll() is None, "the run ended before it could be interrupted"
        workers = _workers(child.pid)
        os.killpg(child.pid, signal.SIGINT)
        stdout, stderr = child.communicate(timeout=60)
    finally:
        if child.poll() is None:
            os.killpg(child.pid, signal.SIGKILL)
            child.wait()
    return subprocess.CompletedProcess(child.args, child.returncode, stdout, stderr), workers


def _assert_one_line(done: subprocess.CompletedProcess, out: Path) -> None:
    expected = f"interrupted: finished blocks are saved in {out}; continue with --resume\n"
    assert done.returncode == 130, done.stderr
    assert done.stderr == expected  # nothing else: no traceback, no leaked semaphore


def _assert_resume_finishes(out: Path, reference: Path) -> None:
    summary = explore(out=out, resume=True, workers=2, episode_fn=fake_episode, **RUN)
    assert summary["done"] == 30 and summary["resumed"]
    assert_same_arrays(reference, out)
    assert attrs(reference) == attrs(out)


def test_ctrl_c_after_blocks_were_written(reference, tmp_path):
    out = tmp_path / "x.zarr"
    # Both workers have written a block (each has made its Blosc semaphore) and run on.
    done, workers = _ctrl_c_when(out, lambda pid: _done(out) >= 6)
    _assert_one_line(done, out)
    assert len(workers) == 2
    assert not any(Path(f"/proc/{pid}").exists() for pid in workers)
    assert 6 <= open_dataset(out).done.sum() < 30
    _assert_resume_finishes(out, reference)


def test_ctrl_c_while_the_workers_start(reference, tmp_path):
    out = tmp_path / "x.zarr"
    done, _ = _ctrl_c_when(out, _starting)
    assert _done(out) == 0  # interrupted before any block was written
    _assert_one_line(done, out)
    _assert_resume_finishes(out, reference)
