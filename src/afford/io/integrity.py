"""Integrity of dataset arrays: checksummed chunks, and errors that name the damaged episodes.

Every array of a dataset written since afford 0.3.0 ends its codec chain with zarr v3's
``crc32c`` codec (:mod:`afford.data.store` writes it), so a flipped bit in a chunk file fails the
read. The readers here turn that failure, or any chunk that no longer decodes, into one
:class:`CorruptChunks` line naming the array and the episodes of the damaged chunks, and
:func:`verify_arrays` reads every chunk on its own to list them all. Arrays are chunked along
episodes (one chunk per block of episodes, whole along the other axes).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterable, Iterator, Sequence
from typing import Any

import numpy as np

from afford.errors import InputError

__all__ = [
    "CHECKSUM_CODEC",
    "CheckedArray",
    "CorruptChunks",
    "describe_episodes",
    "is_checksummed",
    "read_checked",
    "verify_arrays",
]

_WHERE = "dataset"

#: The codec that checksums every chunk (zarr v3's ``crc32c``, 4 bytes after the compressed
#: bytes). Datasets written since afford 0.3.0 carry it on every array; 0.2.0's carry none.
CHECKSUM_CODEC = "crc32c"


def describe_episodes(episodes: Sequence[int] | None, *, most: int = 8) -> str:
    """``episodes`` as short text: ``"episodes 2-3, 8"``; ``None`` is the whole dataset."""
    if episodes is None:
        return "every episode (an axis of names)"
    ranges: list[list[int]] = []
    for k in sorted(set(episodes)):
        if ranges and k == ranges[-1][1] + 1:
            ranges[-1][1] = k
        else:
            ranges.append([k, k])
    shown = [f"{a}" if a == b else f"{a}-{b}" for a, b in ranges[:most]]
    more = f", ... ({len(set(episodes))} episodes in all)" if len(ranges) > most else ""
    word = "episode" if len(set(episodes)) == 1 else "episodes"
    return f"{word} {', '.join(shown)}{more}"


class CorruptChunks(InputError):
    """Chunks of a dataset array that fail their checksum or cannot be decoded.

    Attributes
    ----------
    array : str
        The array's name.
    episodes : tuple of int or None
        The episodes those chunks hold (``None`` for the ``behaviour`` or ``effect`` names).
    """

    def __init__(self, where: str, array: str, episodes: Sequence[int] | None, why: str) -> None:
        self.array = array
        self.episodes = None if episodes is None else tuple(int(k) for k in episodes)
        super().__init__(
            _WHERE,
            where,
            f"is corrupt: array {array!r} cannot be read in {describe_episodes(episodes)}: "
            f"{why} (afford info --verify lists every damaged episode)",
        )


def _why(error: BaseException) -> str:
    if isinstance(error, ValueError) and "checksum" in str(error):
        return "a chunk fails its CRC32C checksum"
    return f"a chunk does not decode ({type(error).__name__}: {error})"


def _episode_blocks(array: Any, blocks: Sequence[int]) -> Iterator[tuple[range, Any]]:
    """``(episodes, error or None)`` for each chunk ``blocks`` along the first axis of ``array``."""
    n, size = array.shape[0], array.chunks[0]
    for b in blocks:
        episodes = range(b * size, min((b + 1) * size, n))
        try:
            array[episodes.start : episodes.stop]
        except Exception as error:  # noqa: BLE001 - any failure to decode a chunk is damage
            yield episodes, error
        else:
            yield episodes, None


def _touched(key: Any, n: int) -> range:
    """The episodes (first-axis indices) that indexing with ``key`` reads; all if unsure."""
    first = key[0] if isinstance(key, tuple) and key else key
    if isinstance(first, int | np.integer) and -n <= int(first) < n:
        k = int(first) % n
        return range(k, k + 1)
    if isinstance(first, slice):
        return range(*first.indices(n))
    return range(n)


def _settle_pending_reads(timeout_s: float = 10.0) -> None:
    """Wait for the chunk reads zarr still runs after one of them failed.

    zarr gathers a read's chunks as tasks on its event-loop thread; when one fails, the read
    raises at once and the others run on. A process that then exits (the CLI, after printing
    its one line) destroys them mid-way, and asyncio prints "Task was destroyed but it is
    pending!" and tracebacks after the error. Waiting here lets them finish first.
    """
    import asyncio

    from zarr.core.sync import sync

    async def settle() -> None:
        others = [t for t in asyncio.all_tasks() if t is not asyncio.current_task()]
        if others:
            await asyncio.wait(others, timeout=timeout_s)

    with contextlib.suppress(Exception):  # best effort: the error itself matters more
        sync(settle())


def read_checked(array: Any, key: Any, name: str, where: str, *, per_episode: bool = True) -> Any:
    """``array[key]``, a damaged chunk raising :class:`CorruptChunks` that names its episodes.

    On a failed read each chunk the read touched is read again on its own, so the message
    names exactly the damaged ones. ``per_episode`` False: an array without an episode axis
    (the ``behaviour`` and ``effect`` names).
    """
    try:
        return array[key]
    except Exception as error:  # noqa: BLE001 - a damaged chunk: say which
        _settle_pending_reads()
        if not per_episode:
            raise CorruptChunks(where, name, None, _why(error)) from None
        size = array.chunks[0]
        blocks = sorted({k // size for k in _touched(key, array.shape[0])})
        bad = [(episodes, e) for episodes, e in _episode_blocks(array, blocks) if e is not None]
        if not bad:  # the damage was not in a chunk (e.g. a bad index): not ours to explain
            raise
        episodes = [k for r, _ in bad for k in r]
        raise CorruptChunks(where, name, episodes, _why(bad[0][1])) from None


class CheckedArray:
    """A dataset's ``zarr.Array`` whose reads raise :class:`CorruptChunks` on a damaged chunk.

    Indexing reads from disk as the ``zarr.Array`` does; every other attribute (``shape``,
    ``dtype``, ``chunks``, ...) is the array's.
    """

    def __init__(self, array: Any, name: str, where: str) -> None:
        self.array = array
        self.name = name
        self.where = where

    def __getitem__(self, key: Any) -> Any:
        return read_checked(self.array, key, self.name, self.where)

    def __getattr__(self, attribute: str) -> Any:
        return getattr(self.array, attribute)

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        return np.asarray(self[...], dtype=dtype)

    def __repr__(self) -> str:
        return f"CheckedArray({self.array!r})"


def is_checksummed(array: Any) -> bool:
    """Whether the ``zarr.Array``'s codec chain ends with the CRC32C checksum."""
    return any(codec.to_dict()["name"] == CHECKSUM_CODEC for codec in array.compressors)


def verify_arrays(
    group: Any, episode_arrays: Iterable[str], name_arrays: Iterable[str]
) -> dict[str, Any]:
    """Read every chunk of the group's arrays on its own; report the damaged ones.

    Parameters
    ----------
    group : zarr.Group
    episode_arrays : names
        Arrays chunked along their first (episode) axis.
    name_arrays : names
        Small arrays without an episode axis (read whole).

    Returns
    -------
    dict
        ``checksummed`` (every array has the checksum codec), ``chunks_read``, ``corrupt``
        (array name -> sorted episodes of its damaged chunks, ``None`` for a name array),
        ``episodes`` (sorted episodes affected in any array).
    """
    episode_arrays, name_arrays = tuple(episode_arrays), tuple(name_arrays)
    corrupt: dict[str, list[int] | None] = {}
    chunks = 0
    for name in episode_arrays:
        array = group[name]
        blocks = range(-(-array.shape[0] // array.chunks[0]))
        for episodes, error in _episode_blocks(array, blocks):
            chunks += 1
            if error is not None:
                corrupt.setdefault(name, []).extend(episodes)  # type: ignore[union-attr]
    for name in name_arrays:
        chunks += 1
        try:
            group[name][:]
        except Exception:  # noqa: BLE001 - any failure to decode a chunk is damage
            corrupt[name] = None
    affected = sorted({k for episodes in corrupt.values() if episodes for k in episodes})
    return {
        "checksummed": all(is_checksummed(group[n]) for n in (*episode_arrays, *name_arrays)),
        "chunks_read": chunks,
        "corrupt": corrupt,
        "episodes": affected,
    }
