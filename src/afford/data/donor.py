"""An active run's first round copied from a random run of the same episodes.

The first round of an active run is random exploration (docs/exploration.md): its episode
``k`` is episode ``k`` of the random run with the same sampler, parameters, seed and configs,
to the bit. ``afford explore --strategy active --first-round-from RANDOM.zarr`` copies those
episodes from a random run already explored instead of running them again: the dataset
written is the one the run would have explored (the same arrays; tested), in less time.
:func:`check_donor` refuses a dataset whose episodes would differ, and :class:`CopiedEpisodes`
is the first round's episode function, reading the donor instead of running the physics.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from afford.data.records import EpisodeRecord, RunConfig, episode_seed
from afford.data.runs import identity_difference, version_difference
from afford.data.store import WRITE_ORDER, run_config_from_attrs
from afford.errors import InputError
from afford.io.datasets import open_group, read_array

__all__ = ["FLAG", "CopiedEpisodes", "check_donor", "first_missing"]

#: The option that names a donor (``afford explore``), and the keyword of ``explore``.
FLAG = "--first-round-from"


def check_donor(donor: str | os.PathLike, run: RunConfig, first_round: int) -> Path:
    """Refuse ``donor`` unless its episodes ``0..first_round - 1`` are those of ``run``'s.

    Parameters
    ----------
    donor : path
        A random run's dataset.
    run : RunConfig
        The active run.
    first_round : int
        Episodes in its first round.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    InputError
        Naming :data:`FLAG`: not an afford dataset, an active run, explored with another part
        of the run's identity (sampler, parameters, seed, robot, scanner, simulation or
        feature settings) or another afford or MuJoCo version, or with an episode of the
        first round not done.
    """
    path = Path(donor)
    try:
        group = open_group(path, mode="r")
    except InputError as error:
        raise InputError(FLAG, str(path), error.reason) from None
    attrs = dict(group.attrs)
    stored = run_config_from_attrs(attrs)
    if stored.exploration is not None:
        raise InputError(
            FLAG, str(path), "is an active run; the first round is a random run's episodes"
        )
    # Its length, block size and strategy may differ; every other part of the identity not.
    differs = identity_difference(run, stored, skip=("n_episodes", "exploration"))
    if differs is not None:
        raise InputError(FLAG, str(path), f"was explored with another {differs}")
    version = version_difference(attrs)
    if version is not None:
        raise InputError(
            FLAG, str(path), f"was explored with {version}; its episodes would not match"
        )
    missing = first_missing(read_array(group, "done", str(path)), first_round)
    if missing is not None:
        raise InputError(
            FLAG,
            str(path),
            f"does not hold the first round's {first_round} episodes (episode {missing} is not "
            "done)",
        )
    return path


def first_missing(done: np.ndarray, first_round: int) -> int | None:
    """The first of episodes ``0..first_round - 1`` that a dataset's ``done`` (N,) does not
    hold (past its end, or not done); None when it holds them all."""
    held = np.asarray(done[:first_round], dtype=bool)
    gaps = np.flatnonzero(~held)
    if gaps.size:
        return int(gaps[0])
    return None if held.size == first_round else int(held.size)


class CopiedEpisodes:
    """The first round's episode function: episode ``index`` read from the donor dataset.

    Reads the donor one of its blocks at a time (its chunks), and checks each episode's seed
    against the run's.

    Parameters
    ----------
    donor : path
        A dataset :func:`check_donor` accepted.
    """

    def __init__(self, donor: str | os.PathLike) -> None:
        self.donor = str(donor)
        self._group: Any = None
        self._block: tuple[int, dict[str, np.ndarray]] | None = None

    def __getstate__(self) -> dict[str, Any]:
        return {"donor": self.donor}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(**state)

    def __call__(self, index: int, run: RunConfig) -> EpisodeRecord:
        arrays, start = self._arrays(index)
        k = index - start
        seed = int(arrays["episode_seed"][k])
        if seed != episode_seed(run.seed, index) or not arrays["done"][k]:
            raise RuntimeError(f"{self.donor}: episode {index} is not the run's (seed {seed})")
        return EpisodeRecord(
            index=index,
            episode_seed=seed,
            range_image=arrays["range_images"][k],
            features=arrays["features"][k],
            outcomes=arrays["outcomes"][k],
            effects=arrays["effects"][k],
            scene_json=str(arrays["scenes"][k]),
        )

    def _arrays(self, index: int) -> tuple[dict[str, np.ndarray], int]:
        if self._group is None:
            self._group = open_group(self.donor, mode="r")
        group = self._group
        size = int(group.attrs["block_size"])
        start = index // size * size
        if self._block is None or self._block[0] != start:
            stop = start + size
            # What a block writes (store.WRITE_ORDER), read back.
            arrays = {name: np.asarray(group[name][start:stop]) for name in WRITE_ORDER}
            arrays["done"] = np.asarray(group["done"][start:stop]).astype(bool)
            self._block = (start, arrays)
        return self._block[1], start

    def episode_label(self, index: int, run: RunConfig) -> str:
        """How a failure names episode ``index``."""
        return f"episode {index} (copied from {self.donor})"
