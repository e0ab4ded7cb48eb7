"""The episodes of one active round, as a worker runs them (:mod:`afford.data.active`).

:class:`RoundEpisodes` is the episode function of a round: a backend calls it for the episodes
of a block in order, as it calls :func:`afford.data.records.explore_episode`. At a block's first
episode it scans the block's share of the round's pool (each candidate sampled from its own
seed, settled and scanned exactly as an episode begins: :func:`afford.data.records.scan_scene`),
scores them with the round's model and keeps the most uncertain; each call then runs the
behaviours of one kept candidate in the world it was scanned in
(:func:`afford.data.records.finish_scanned`). What a block holds depends on the run's seed, the
block and the round's model only, never on the worker or the order the blocks run in.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from afford.data.active import (
    ActiveSettings,
    Stage,
    block_candidates,
    candidate_seed,
    n_rounds,
    read_round_model,
    relearn,
    round_blocks,
    write_round_model,
)
from afford.data.records import EpisodeRecord, RunConfig, ScannedScene

__all__ = ["RoundEpisodes", "choose", "stages"]


def choose(scores: np.ndarray, count: int) -> np.ndarray:
    """The ``count`` most uncertain candidates: indices into ``scores``, in pool order.

    Smallest score first; ties (every candidate ``inf`` when nothing is scored yet) go to the
    earlier candidate, so an unscored round keeps its first candidates: a random draw.

    Parameters
    ----------
    scores : ndarray, shape (n,), float64
        Uncertainty of each candidate (:meth:`afford.data.scoring.RoundModel.uncertainty`).
    count : int
        How many to keep, ``<= n``.

    Returns
    -------
    ndarray, shape (count,), int64
        Ascending.
    """
    order = np.argsort(np.asarray(scores, dtype=np.float64), kind="stable")
    return np.sort(order[:count]).astype(np.int64)


class RoundEpisodes:
    """The episode function of active round ``round_index``: ``(index, run) -> EpisodeRecord``.

    Pickles to workers without its cache (the scanned candidates of the block in hand).

    Parameters
    ----------
    round_index : int
        The round, >= 1.
    settings : ActiveSettings
    model : afford.data.scoring.RoundModel
        The round's model (stored in the dataset before the round runs).
    """

    def __init__(self, *, round_index: int, settings: ActiveSettings, model: Any) -> None:
        self.round_index = round_index
        self.settings = settings
        self.model = model
        self._block: int | None = None
        self._kept: dict[int, tuple[ScannedScene, int, float]] = {}

    def __getstate__(self) -> dict[str, Any]:
        return {"round_index": self.round_index, "settings": self.settings, "model": self.model}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(**state)

    def __call__(self, index: int, run: RunConfig) -> EpisodeRecord:
        from afford.data.records import finish_scanned

        block = index // run.block_size
        if block != self._block or index not in self._kept:
            self._scan_block(block, run)
        scanned, j, score = self._kept.pop(index)
        extras = {"active/candidate": j, "active/uncertainty": score}
        return finish_scanned(index, scanned, extras)

    def _scan_block(self, block: int, run: RunConfig) -> None:
        """Scan the block's candidates, keep the most uncertain, one per episode of the block."""
        from afford.data.records import scan_scene

        # A block left midway (a stop) leaves worlds behind: free them first.
        self._kept.clear()
        round_index, candidates = block_candidates(self.settings, run, block)
        if round_index != self.round_index:
            raise ValueError(f"block {block} is in round {round_index}, not {self.round_index}")
        scanned = [scan_scene(candidate_seed(run.seed, round_index, j), run) for j in candidates]
        scores = self.model.uncertainty(np.stack([s.features for s in scanned]))
        episodes = run.block_range(block)
        kept = choose(scores, len(episodes))
        # Only the kept candidates' worlds stay; the others go with this frame.
        self._kept = {
            index: (scanned[i], candidates[i], float(scores[i]))
            for index, i in zip(episodes, kept, strict=True)
        }
        self._block = block

    def episode_label(self, index: int, run: RunConfig) -> str:
        """How a failure names episode ``index``: its round, candidate and seed once known."""
        if index in self._kept:
            scanned, j, _ = self._kept[index]
            return (
                f"episode {index} (round {self.round_index}, candidate {j}, "
                f"episode_seed {scanned.seed})"
            )
        _, candidates = block_candidates(self.settings, run, index // run.block_size)
        return (
            f"episode {index} (round {self.round_index}, scanning candidates "
            f"{candidates.start}-{candidates.stop - 1} of its pool)"
        )


def stages(
    path: Path,
    run: RunConfig,
    settings: ActiveSettings,
    note: Callable[[str], None],
    first_round: Any = None,
) -> Iterator[Stage]:
    """The rounds of an active run, in order, each once the rounds before it are done.

    Round 0 runs :func:`afford.data.records.explore_episode` (or ``first_round``, the same
    episodes copied: :class:`afford.data.donor.CopiedEpisodes`); a later round first reads its
    model from the dataset or, if it is not there, learns it (:func:`relearn`) and stores it,
    then runs :class:`RoundEpisodes`. A round whose blocks are all done is
    skipped, so a resumed run picks up at the first unfinished block of its round.

    Parameters
    ----------
    path : path
        The dataset (the caller holds its writer lock).
    run : RunConfig
    settings : ActiveSettings
    note : callable
        ``note(message)``: progress while relearning.
    first_round : callable, optional
        Round 0's episode function in place of ``explore_episode``.
    """
    from afford.data import store
    from afford.data.records import explore_episode

    group = store.open_for_writing(path)
    total = n_rounds(settings, run.n_episodes)
    for r in range(total):
        done = store.block_done(group, run)
        todo = [b for b in round_blocks(settings, run, r) if not done[b]]
        if not todo:
            continue
        message = f"round {r + 1}/{total}"
        if r == 0:
            yield todo, explore_episode if first_round is None else first_round, message
            continue
        model = read_round_model(group, r, str(path))
        if model is None:
            note(f"relearning for round {r + 1}/{total}")
            model = relearn(group, run, settings, r)
            write_round_model(group, r, model)
        yield todo, RoundEpisodes(round_index=r, settings=settings, model=model), message
