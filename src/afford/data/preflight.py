"""What an exploration checks before any work, and what it clears that a failed start left.

:func:`afford.data.explore` calls these before it runs its first episode or creates anything,
so that a request it cannot finish is refused at once, with one line naming the flag, the value
and the limit (an :class:`~afford.errors.InputError`, exit 2 on the command line), instead of
failing after hours of work or leaving something that blocks a rerun:

- the limits of a run (:func:`check_run_limits`): episodes, seed, block size;
- the number of workers (:func:`plan_workers`);
- an output folder it can write (:func:`check_out_writable`);
- Ray installed, for ``--backend ray`` (:func:`check_backend_available`);
- the hidden folders that a creation or a deletion (``--overwrite``) killed midway left beside
  the dataset (:func:`creating_name`, :func:`deleting_name`, :func:`clear_leftovers`).

The limits and their reasons are stated in ``docs/dataset.md`` ("Limits").
"""

from __future__ import annotations

import numbers
import os
import re
import shutil
import socket
import uuid
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from afford._files import folder_refuses_writes
from afford._system import available_cores
from afford.errors import InputError

__all__ = [
    "MAX_BLOCK_IMAGE_BYTES",
    "MAX_BLOCK_SIZE",
    "MAX_EPISODES",
    "SEED_BOUND",
    "WORKERS_PER_CORE",
    "available_cores",
    "check_backend_available",
    "check_out_writable",
    "check_run_limits",
    "clear_leftovers",
    "creating_name",
    "deleting_name",
    "leftovers",
    "max_block_size",
    "max_workers",
    "owned_name",
    "plan_workers",
    "remove_stale",
    "remove_stale_creating",
    "remove_stale_deleting",
]

#: Episodes of one run, at most: 200 times the paper's 5000. Every array has one chunk file
#: per block (62,500 per array at the default block of 16), and every start and resume reads
#: the whole ``done`` array; the range images alone take ~175 GB on disk.
MAX_EPISODES = 1_000_000
#: Seeds are 64-bit: ``0 <= seed < 2**64`` (the episode seeds are uint64 too).
SEED_BOUND = 2**64
#: Episodes per block, at most. A block is one chunk of every array; its worker holds the
#: block's records and their stacked chunk in memory at once (the driver too, on Ray), so the
#: block is bounded in episodes and in bytes (:data:`MAX_BLOCK_IMAGE_BYTES`).
MAX_BLOCK_SIZE = 1024
#: The bytes of one block's range images, at most (float32, ``rows x cols`` each): 512 MiB,
#: 1035 episodes of the default 360 x 360 image, well below Blosc's 2 GiB buffer limit.
MAX_BLOCK_IMAGE_BYTES = 512 * 2**20
#: Local workers, at most, per core this process may run on. A worker is one single-threaded,
#: CPU-bound process of ~250 MB (MuJoCo, Numba's kernels, a block): beyond the cores, more only
#: share them and cost memory; up to 4 per core leaves room for cores the affinity mask hides.
WORKERS_PER_CORE = 4

#: The bytes of one range-image pixel (float32, ``afford.io.datasets.RANGE_IMAGE_DTYPE``).
_PIXEL_BYTES = 4


def _integer(field: str, value: Any, low: int, high: int, why: str = "") -> int:
    """``value`` if it is an integer in ``low..high``; else an InputError naming the limit."""
    # NumPy integers are integers too (numbers.Integral); bools and floats are not.
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InputError(field, value, f"must be an integer in {low}..{high}")
    value = int(value)
    if not low <= value <= high:
        raise InputError(field, value, f"must be an integer in {low}..{high}{why}")
    return value


def _image_bytes(scanner: Mapping[str, Any] | None) -> int | None:
    """The bytes of one processed range image of ``scanner`` (a ScannerSpec dict), if known."""
    if not isinstance(scanner, Mapping):
        return None
    try:
        rows = int(scanner["n_rows_raw"]) // int(scanner["downscale"])
        cols = int(scanner["n_cols_raw"]) // int(scanner["downscale"])
    except (KeyError, TypeError, ValueError, ZeroDivisionError):
        return None  # a custom episode function's own scanner config
    return rows * cols * _PIXEL_BYTES


def max_block_size(scanner: Mapping[str, Any] | None = None) -> int:
    """The largest block size allowed for range images of ``scanner`` (a ScannerSpec dict).

    ``min(MAX_BLOCK_SIZE, MAX_BLOCK_IMAGE_BYTES // image_bytes)``: 1024 for the default
    360 x 360 image, 258 for a 720 x 720 one; :data:`MAX_BLOCK_SIZE` where the image size is
    not known (a custom episode function).
    """
    image = _image_bytes(scanner)
    if not image:
        return MAX_BLOCK_SIZE
    return max(1, min(MAX_BLOCK_SIZE, MAX_BLOCK_IMAGE_BYTES // image))


def check_run_limits(
    *,
    episodes: Any,
    seed: Any,
    block_size: Any,
    scanner: Mapping[str, Any] | None = None,
    stored_at: str | None = None,
) -> None:
    """Refuse a run beyond the stated limits, before any work.

    Parameters
    ----------
    episodes, seed, block_size : int
        ``--episodes`` (1..:data:`MAX_EPISODES`), ``--seed`` (0..2**64 - 1), ``--block-size``
        (1..:func:`max_block_size`).
    scanner : dict, optional
        The run's ScannerSpec as a dict: its image size bounds the block's bytes.
    stored_at : str, optional
        The dataset being resumed, whose own block size ``block_size`` is: a block size over the
        limit there cannot be finished, and the message says to replace the dataset.

    Raises
    ------
    InputError
        One line naming the flag, the value and the limit.
    """
    _integer("--episodes", episodes, 1, MAX_EPISODES)
    _integer("--seed", seed, 0, SEED_BOUND - 1, " (seeds are 64-bit)")
    limit = max_block_size(scanner)
    why = (
        f" (a block is one chunk of every array, held in memory whole: at most {MAX_BLOCK_SIZE} "
        f"episodes and {MAX_BLOCK_IMAGE_BYTES // 2**20} MiB of range images)"
    )
    if stored_at is not None:
        why += f"; the dataset at {stored_at} is written in such blocks: replace it (--overwrite)"
    _integer("--block-size", block_size, 1, limit, why)


def max_workers(*, backend: str = "local", address: str | None = None, cores: int) -> int | None:
    """The most workers a run may ask for: :data:`WORKERS_PER_CORE` x ``cores`` on this machine.

    None (no cap here) for a Ray cluster given by ``address``: its own CPUs bound its tasks.
    """
    if backend == "ray" and address:
        return None
    return WORKERS_PER_CORE * max(1, cores)


def plan_workers(
    requested: Any,
    pending_blocks: int | None = None,
    *,
    backend: str = "local",
    address: str | None = None,
    cores: int | None = None,
) -> int:
    """The workers a run uses: ``requested`` (default: the cores), at most one per pending block.

    Parameters
    ----------
    requested : int or None
        ``--workers``; None for the cores this process may run on.
    pending_blocks : int, optional
        Blocks still to run; more workers than blocks would have nothing to do. None: not
        known yet (the check before any work).
    backend, address : str
        ``--backend`` and ``--ray-address`` (a Ray cluster has no cap here).
    cores : int, optional
        The cores to count with (default :func:`available_cores`).

    Returns
    -------
    int
        ``min(requested, pending_blocks)``, at least 1.

    Raises
    ------
    InputError
        ``requested`` is not an integer >= 1, or above :func:`max_workers`.
    """
    cores = available_cores() if cores is None else cores
    if requested is None:
        requested = cores
    limit = max_workers(backend=backend, address=address, cores=cores)
    if isinstance(requested, bool) or not isinstance(requested, int) or requested < 1:
        raise InputError("--workers", requested, "must be an integer >= 1")
    if limit is not None and requested > limit:
        raise InputError(
            "--workers",
            requested,
            f"must be at most {limit} ({WORKERS_PER_CORE} per core, {cores} cores here: "
            "each worker is one single-threaded process)",
        )
    if pending_blocks is None:
        return requested
    return max(1, min(requested, pending_blocks))


def _writable(folder: Path) -> bool:
    return os.access(folder, os.W_OK | os.X_OK)


def check_out_writable(path: Path, *, existing: bool, resume: bool) -> None:
    """Refuse an ``--out`` that the run could not write, before any work.

    A new or replaced dataset is built beside ``path`` and renamed into place, so its folder must
    be writable; a resumed one is written inside, so the dataset's own folders must be.

    Raises
    ------
    InputError
        The folder (or, on resume, the dataset) is not writable.
    """
    parent = path.parent if str(path.parent) else Path(".")
    if existing and resume:
        folders = [path]
        for array in sorted(path.iterdir()) if path.is_dir() else []:
            if array.is_dir():
                folders += [array, *([array / "c"] if (array / "c").is_dir() else [])]
        for folder in folders:
            if not _writable(folder):
                raise InputError("--out", str(path), f"cannot be written: {folder} is read-only")
    elif parent.is_dir():
        reason = folder_refuses_writes(parent)
        if reason is not None:
            raise InputError("--out", str(path), f"its folder {parent} is not writable ({reason})")


def check_backend_available(backend: str) -> None:
    """Refuse ``--backend ray`` where Ray cannot be imported, before anything is created.

    Raises
    ------
    InputError
        With the install hint.
    """
    if backend != "ray":
        return
    try:
        import ray  # noqa: F401 - only whether it imports
    except ImportError:
        raise InputError("--backend", "ray", "needs Ray: pip install 'afford[ray]'") from None


# -- the hidden folders of a creation and of a deletion ----------------------------------------

_CREATING = ".creating-"
_DELETING = ".deleting-"


def _host() -> str:
    """This machine's name, as it may stand in a file name."""
    return re.sub(r"[^A-Za-z0-9.]", "_", socket.gethostname()) or "host"


def owned_name(path: Path, kind: str) -> str:
    """A hidden name beside ``path`` that records its owner: ``.<name><kind><host>-<pid>-<random>``.

    ``kind`` says what the folder is for (``".creating-"``, ``".deleting-"``; a report being
    built, ``".building-"``), so that a later run can tell a folder left by a killed process
    (:func:`remove_stale`) from one its live owner is working in.
    """
    return f".{path.name}{kind}{_host()}-{os.getpid()}-{uuid.uuid4().hex[:8]}"


def remove_stale(path: Path, kind: str) -> list[Path]:
    """Delete the folders beside ``path`` named by :func:`owned_name` with ``kind`` whose owner
    was a process of this host that is gone; those of live processes, of other hosts and with
    no owner in the name (older afford versions) are left. Returns the folders deleted."""
    return [
        folder
        for folder, host, pid in _hidden_folders(path, kind)
        if _stale(host, pid) and _remove(folder)
    ]


def creating_name(path: Path) -> str:
    """The hidden name beside ``path`` that a new dataset is built under, before its rename.

    ``.<name>.creating-<host>-<pid>-<random>``: the host and process that own it, so that a later
    run can tell a folder left by a killed process (:func:`remove_stale_creating`) from one
    being built right now.
    """
    return owned_name(path, _CREATING)


def deleting_name(path: Path) -> str:
    """The hidden name beside ``path`` that a replaced dataset is renamed to, then deleted.

    ``.<name>.deleting-<host>-<pid>-<random>``, as :func:`creating_name`: a deletion killed
    midway (kill -9, a power cut) leaves it, and a later run clears it
    (:func:`remove_stale_deleting`) once its process is gone.
    """
    return owned_name(path, _DELETING)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    return True


def _hidden_folders(path: Path, kind: str) -> list[tuple[Path, str | None, int | None]]:
    """The folders beside ``path`` named ``.<name><kind>...``: (folder, host, pid).

    Host and pid are None for a name that does not hold them (older afford versions wrote
    ``.<name><kind><random>``). Links and files are never listed.
    """
    prefix = f".{path.name}{kind}"
    parent = path.parent if str(path.parent) else Path(".")
    try:
        entries = list(parent.iterdir())
    except OSError:
        return []
    found: list[tuple[Path, str | None, int | None]] = []
    for entry in entries:
        if not entry.name.startswith(prefix) or entry.is_symlink() or not entry.is_dir():
            continue
        parts = entry.name[len(prefix) :].rsplit("-", 2)
        if len(parts) == 3 and parts[1].isdigit() and re.fullmatch(r"[0-9a-f]{8}", parts[2]):
            found.append((entry, parts[0], int(parts[1])))
        else:
            found.append((entry, None, None))
    return found


def _stale(host: str | None, pid: int | None) -> bool:
    """Whether the owner named by ``host`` and ``pid`` is a process of this host that is gone."""
    return host == _host() and pid is not None and pid != os.getpid() and not _alive(pid)


def _store_files_only(folder: Path) -> bool:
    """Whether ``folder`` holds nothing but what an afford dataset (a zarr v3 store) holds.

    Folders, and regular files named ``zarr.json`` (metadata), all digits (chunks) or ending
    ``.partial`` (interrupted writes); no link, nothing else. A deletion killed midway leaves
    a part of a dataset, which passes; a folder with anything a user put there does not.
    """
    for root, folders, files in os.walk(folder):
        for name in folders:
            if os.path.islink(os.path.join(root, name)):
                return False
        for name in files:
            where = os.path.join(root, name)
            if os.path.islink(where) or not os.path.isfile(where):
                return False
            if not (name == "zarr.json" or name.isdigit() or name.endswith(".partial")):
                return False
    return True


def _remove(folder: Path) -> bool:
    shutil.rmtree(folder, ignore_errors=True)
    return not folder.exists()


def remove_stale_creating(path: Path) -> list[Path]:
    """Delete the folders beside ``path`` left by a creation whose process is gone.

    Only folders named by :func:`creating_name` for this host whose process no longer runs are
    deleted; those of live processes, of other hosts (a shared file system) and of older
    afford versions (``.<name>.creating-<random>``, whose owner is unknown) are left: none of
    them blocks a run, which builds under a name of its own (:func:`leftovers` names them).

    Returns
    -------
    list of Path
        The folders deleted.
    """
    return remove_stale(path, _CREATING)


def remove_stale_deleting(path: Path) -> list[Path]:
    """Delete the folders beside ``path`` left by a deletion (``--overwrite``) killed midway.

    Only folders named by :func:`deleting_name` for this host, whose process no longer runs and
    that hold nothing but a dataset's files (:func:`_store_files_only`) are deleted: afford
    renamed a verified afford dataset to that name, and its process died before the deletion
    ended. Those of live processes (a deletion under way) and of other hosts are left, and so
    are older afford versions' (``.<name>.deleting-<random>``, whose owner is unknown) and any
    holding other files: :func:`leftovers` names them, for the user to remove.

    Returns
    -------
    list of Path
        The folders deleted.
    """
    return [
        folder
        for folder, host, pid in _hidden_folders(path, _DELETING)
        if _stale(host, pid) and _store_files_only(folder) and _remove(folder)
    ]


def leftovers(path: Path) -> list[dict[str, str]]:
    """The hidden folders beside ``path`` that afford may have left but will not delete itself.

    Folders named as a creation's or a deletion's (:func:`creating_name`,
    :func:`deleting_name`) that :func:`remove_stale_creating` and :func:`remove_stale_deleting`
    leave because their owner cannot be known to be gone (an older afford's names, another
    host's) or because they hold files a dataset does not. A run under way (a live process of
    this host) is not listed.

    Returns
    -------
    list of dict
        ``{"path": ..., "why": ...}``, in name order: what to remove by hand, and why afford
        did not.
    """
    found = []
    for kind, what in ((_CREATING, "creation"), (_DELETING, "deletion")):
        for folder, host, pid in _hidden_folders(path, kind):
            if host is None:
                why = f"an interrupted {what} of an older afford, whose process is not recorded"
            elif host != _host():
                why = f"a {what} by afford process {pid} on host {host}"
            elif pid == os.getpid() or _alive(pid):
                continue  # under way
            elif kind == _DELETING and not _store_files_only(folder):
                why = f"an interrupted {what}, but it holds files that afford does not write"
            else:
                continue  # cleared by the remove_stale_* functions
            found.append({"path": str(folder), "why": why})
    return sorted(found, key=lambda item: item["path"])


def clear_leftovers(path: Path) -> list[dict[str, str]]:
    """Clear what killed creations and deletions left beside ``path``; list what remains.

    :func:`remove_stale_creating` and :func:`remove_stale_deleting`, then :func:`leftovers`.
    """
    remove_stale_creating(path)
    remove_stale_deleting(path)
    return leftovers(path)
