"""Active exploration: spend the interactions where the model learned so far is unsure.

Beyond the paper, whose exploration is random (Algorithm 1). An active run of ``N`` episodes
goes in rounds of ``R`` (``--round``):

* round 0 is random: its episodes are those of a random run with the same seed;
* each later round ``r`` scores a pool of ``P`` candidate scenes (``--pool``) drawn from the
  sampler with seeds of ``(seed, r, j)`` alone (:func:`candidate_seed`), each settled and
  scanned as an episode begins, with the model learned from every episode of rounds ``< r``
  (:mod:`afford.data.scoring`), and runs the seven behaviours on the most uncertain.

The pool is shared out among the round's blocks (``--block-size`` episodes each), and each
block runs its own share: it scans its candidates, keeps its ``B`` most uncertain and runs
their behaviours in the very worlds they were scanned in (:mod:`afford.data.selection`). So a
chosen candidate's scan is its episode's scan, paid once, and a block is the same work unit as
in a random run: written whole, its ``done`` marks last, resumable. The labels come from the
physics alone: a chosen episode is an ordinary episode of its candidate seed.

This module holds the settings and their checks, the plan of rounds, blocks and candidates, the
arrays the dataset keeps of each round (their format is :mod:`afford.io.datasets`'), and
:func:`stages`, the driver's loop over the rounds (relearning between them). See
docs/exploration.md.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from afford.data.records import RunConfig
from afford.errors import InputError
from afford.io.datasets import ACTIVE_EPISODE_ARRAYS, ACTIVE_GROUP, ACTIVE_ROUND_ARRAYS

__all__ = [
    "ActiveSettings",
    "CANDIDATE_SEED_RULE",
    "DEFAULT_RESELECT_EVERY",
    "DEFAULT_ROUND",
    "STRATEGIES",
    "active_arrays",
    "block_candidates",
    "candidate_seed",
    "default_pool",
    "exploration_settings",
    "n_rounds",
    "read_round_model",
    "round_blocks",
    "write_round_model",
]

STRATEGIES = ("random", "active")
#: Episodes per round by default: 16 blocks of 16, about 20 rounds in the paper's 5000.
DEFAULT_ROUND = 256
#: ReliefF re-selects the features every this many rounds; the SVMs are refitted every round.
DEFAULT_RESELECT_EVERY = 4
#: The block size an active run takes by default: the largest divisor of the round up to this.
DEFAULT_BLOCK = 16
#: ``spawn_key`` tag of candidate seeds: above any episode index (at most 1,000,000), so that a
#: candidate's seed is never derived like an episode's.
CANDIDATE_TAG = 2**32
CANDIDATE_SEED_RULE = (
    "numpy.random.SeedSequence(seed, spawn_key=(2**32, round, j))"
    ".generate_state(1, numpy.uint64)[0]"
)
UNCERTAINTY_RULE = (
    "min over behaviours with two outcomes so far of |SVM margin| / median |margin| over the "
    "model's training episodes (inf: no such behaviour); smallest first, ties in pool order"
)


def default_pool(round_size: int) -> int:
    """``--pool``'s default: the round and half as much again (384 for rounds of 256).

    Each block then keeps the more uncertain two thirds of its candidates. Every candidate
    not kept costs a scan (~15-20 % of an episode), so the pool sets the cost. A pool of two
    rounds (the committed experiments' runs) chose no better in replay and cost more:
    docs/exploration.md has both measurements.
    """
    return int(round_size) + int(round_size) // 2


def candidate_seed(seed: int, round_index: int, j: int) -> int:
    """The seed of candidate ``j`` of round ``round_index``'s pool (:data:`CANDIDATE_SEED_RULE`).

    A chosen candidate's episode is sampled, scanned and run with it, as an episode of a random
    run is with :func:`afford.data.records.episode_seed`.

    Returns
    -------
    int
        A seed in ``[0, 2**64)``.
    """
    sequence = np.random.SeedSequence(seed, spawn_key=(CANDIDATE_TAG, round_index, j))
    return int(sequence.generate_state(1, np.uint64)[0])


@dataclasses.dataclass(frozen=True, kw_only=True)
class ActiveSettings:
    """An active run's settings (checked by :func:`exploration_settings`).

    Parameters
    ----------
    round_size : int
        ``R``: episodes per round (``--round``), a multiple of ``block_size``.
    pool : int
        ``P >= R``: candidates scanned per full round (``--pool``).
    reselect_every : int
        ReliefF re-selects the features at rounds 1, 1 + k, 1 + 2k, ... (``--reselect-every``).
    block_size : int
        Episodes per block: each block keeps the most uncertain of its share of the pool, so,
        unlike a random run's, an active run's data depend on it.
    scorer : LearningConfig
        The settings of the model each round scores with (the paper's by default).
    """

    round_size: int
    pool: int
    reselect_every: int
    block_size: int
    scorer: Any

    def to_attrs(self) -> dict[str, Any]:
        """The dataset's ``exploration`` attribute (part of its identity and ``dataset_id``)."""
        from afford.config import to_dict

        return {
            "strategy": "active",
            "round": self.round_size,
            "pool": self.pool,
            "reselect_every": self.reselect_every,
            "block_size": self.block_size,
            "scorer": to_dict(self.scorer),
            "candidate_seed_rule": CANDIDATE_SEED_RULE,
            "uncertainty": UNCERTAINTY_RULE,
        }

    @classmethod
    def from_attrs(cls, attrs: dict[str, Any]) -> ActiveSettings:
        """The settings an ``exploration`` attribute records."""
        from afford.config import from_dict
        from afford.learning.config import LearningConfig

        return cls(
            round_size=int(attrs["round"]),
            pool=int(attrs["pool"]),
            reselect_every=int(attrs["reselect_every"]),
            block_size=int(attrs["block_size"]),
            scorer=from_dict(LearningConfig, attrs["scorer"], where="exploration scorer"),
        )


def _count(flag: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise InputError(flag, value, "must be an integer >= 1")
    return int(value)


def exploration_settings(
    strategy: str,
    *,
    episodes: Any,
    block_size: int | None,
    round_size: int | None = None,
    pool: int | None = None,
    reselect_every: int | None = None,
    scorer: Any = None,
) -> ActiveSettings | None:
    """Check a strategy's options before any work; the active settings, or None for random.

    What can be known before a single episode is refused here (docs/exploration.md): an
    unknown strategy, an active option given to random, a round or pool under 1, a pool
    smaller than the round, fewer episodes than two rounds, a round that is not a whole
    number of blocks. What only the episodes tell (a first round whose outcomes are all of
    one class for every behaviour) is no error: such a round scores nothing and takes its
    candidates in pool order, a random draw, until some behaviour has both outcomes.

    Parameters
    ----------
    strategy : {"random", "active"}
    episodes : int
        The run's episodes (``--episodes``).
    block_size : int or None
        ``--block-size`` as given (None: the largest divisor of the round up to 16).
    round_size, pool, reselect_every : int, optional
        ``--round`` (default 256), ``--pool`` (default 1.5 x the round: ``default_pool``),
        ``--reselect-every``
        (default 4); only with ``strategy="active"``.
    scorer : LearningConfig, optional
        The scoring model's settings (the paper's by default); ``n_relevant`` must be set.

    Raises
    ------
    InputError
        Naming the flag and the value.
    """
    from afford.learning.config import LearningConfig

    if strategy not in STRATEGIES:
        raise InputError("--strategy", strategy, f"must be one of {', '.join(STRATEGIES)}")
    given = {"--round": round_size, "--pool": pool, "--reselect-every": reselect_every}
    if strategy == "random":
        for flag, value in given.items():
            if value is not None:
                raise InputError(flag, value, "applies to --strategy active only")
        if scorer is not None:
            raise InputError("scorer", scorer, "applies to --strategy active only")
        return None
    round_size = _count("--round", DEFAULT_ROUND if round_size is None else round_size)
    pool = _count("--pool", default_pool(round_size) if pool is None else pool)
    reselect_every = _count(
        "--reselect-every", DEFAULT_RESELECT_EVERY if reselect_every is None else reselect_every
    )
    if pool < round_size:
        raise InputError(
            "--pool",
            pool,
            f"must be at least --round ({round_size}): a round keeps its episodes from the pool",
        )
    if isinstance(episodes, int) and not isinstance(episodes, bool) and episodes < 2 * round_size:
        raise InputError(
            "--episodes",
            episodes,
            f"active exploration needs at least two rounds of --round {round_size} "
            f"({2 * round_size} episodes): a first, random one to learn from",
        )
    if block_size is None:
        block_size = math.gcd(round_size, DEFAULT_BLOCK)
    elif not isinstance(block_size, bool) and isinstance(block_size, int) and block_size >= 1:
        if round_size % block_size:
            raise InputError(
                "--round",
                round_size,
                f"must be a multiple of --block-size ({block_size}): a block never holds "
                "two rounds' episodes",
            )
    scorer = LearningConfig() if scorer is None else scorer
    if not isinstance(scorer, LearningConfig) or scorer.n_relevant is None:
        raise InputError("scorer", scorer, "must be a LearningConfig with n_relevant set")
    return ActiveSettings(
        round_size=round_size,
        pool=pool,
        reselect_every=reselect_every,
        block_size=block_size,
        scorer=scorer,
    )


# -- the plan: rounds, their blocks, each block's candidates ----------------------------------


def n_rounds(settings: ActiveSettings, n_episodes: int) -> int:
    """Rounds of a run of ``n_episodes`` (the last one may be shorter)."""
    return -(-n_episodes // settings.round_size)


def round_blocks(settings: ActiveSettings, run: RunConfig, round_index: int) -> range:
    """Block indices of round ``round_index`` (a round is a whole number of blocks)."""
    per_round = settings.round_size // run.block_size
    start = round_index * per_round
    return range(start, min(start + per_round, run.n_blocks))


def block_candidates(settings: ActiveSettings, run: RunConfig, block: int) -> tuple[int, range]:
    """The round of ``block`` and the candidates ``j`` of that round's pool it scans.

    A full round's pool of ``P`` is shared out among its blocks in proportion to their
    episodes (the first blocks take one more where ``P`` does not divide evenly); a shorter last
    round scans ``ceil(P x its episodes / R)``. Every block scans at least as many candidates as
    it has episodes.

    Returns
    -------
    round_index : int
    candidates : range
        Indices ``j`` into the round's pool, consecutive.
    """
    round_index = block * run.block_size // settings.round_size
    blocks = round_blocks(settings, run, round_index)
    lengths = [len(run.block_range(b)) for b in blocks]
    episodes = sum(lengths)
    pool = (
        settings.pool
        if episodes == settings.round_size
        else -(-settings.pool * episodes // settings.round_size)
    )
    counts = [pool * n // episodes for n in lengths]
    for i in range(pool - sum(counts)):
        counts[i] += 1
    position = block - blocks.start
    start = sum(counts[:position])
    return round_index, range(start, start + counts[position])


# -- the dataset's record of each round ------------------------------------------------------


def active_arrays(
    settings: ActiveSettings, run: RunConfig, n_behaviours: int, n_features: int
) -> dict[str, tuple[tuple[int, ...], Any, tuple[int, ...], Any, tuple[str, ...]]]:
    """The ``active/`` arrays of a new dataset: path -> shape, dtype, chunks, fill, dimensions.

    Per-episode arrays are chunked by the block (written with it, before its ``done``); each
    round's model is one chunk along ``round``, ``slot`` holding up to ``n_relevant``
    features.
    """
    rounds = n_rounds(settings, run.n_episodes)
    slots = min(int(settings.scorer.n_relevant), n_features)
    sizes = {"episode": run.n_episodes, "round": rounds, "behaviour": n_behaviours, "slot": slots}
    chunks = {"episode": run.block_size, "round": 1, "behaviour": n_behaviours, "slot": slots}
    specs = {}
    for name, (dims, fill, dtype) in {**ACTIVE_EPISODE_ARRAYS, **ACTIVE_ROUND_ARRAYS}.items():
        specs[f"{ACTIVE_GROUP}/{name}"] = (
            tuple(sizes[d] for d in dims),
            dtype,
            tuple(chunks[d] for d in dims),
            fill,
            dims,
        )
    return specs


def write_round_model(group: Any, round_index: int, model: Any) -> None:
    """Store round ``round_index``'s model (:class:`afford.data.scoring.RoundModel`), its
    ``fitted`` mark last (a kill in between leaves it unmarked, to be refitted on resume)."""
    arrays = {name: group[f"{ACTIVE_GROUP}/{name}"] for name in ACTIVE_ROUND_ARRAYS}
    n_behaviours, slots = arrays["selected"].shape[1:]
    selected = np.full((n_behaviours, slots), -1, np.int32)
    per_slot = {
        name: np.full((n_behaviours, slots), np.nan) for name in ("scale", "offset", "coef")
    }
    intercept = np.full(n_behaviours, np.nan)
    for b, fitted in enumerate(model.behaviours):
        if fitted is None:
            continue
        n = fitted.selected.size
        selected[b, :n] = fitted.selected
        per_slot["scale"][b, :n] = fitted.scale
        per_slot["offset"][b, :n] = fitted.offset
        per_slot["coef"][b, :n] = fitted.coef
        intercept[b] = fitted.intercept
    values = {
        "trained_on": np.array([model.trained_on], np.int64),
        "reselected": model.reselected[None].astype(bool),
        "selected": selected[None],
        **{name: value[None] for name, value in per_slot.items()},
        "intercept": intercept[None],
        "margin_scale": np.asarray(model.margin_scale, np.float64)[None],
    }
    where = slice(round_index, round_index + 1)
    for name, value in values.items():
        arrays[name][where] = value
    arrays["fitted"][where] = np.array([True])


def read_round_model(group: Any, round_index: int, where: str = "dataset") -> Any:
    """Round ``round_index``'s stored model (a :class:`afford.data.scoring.RoundModel`), or
    None if it was not stored (yet)."""
    from afford.data.scoring import RoundModel
    from afford.io.datasets import read_checked
    from afford.learning.pipeline import BehaviourModel

    def read(name: str) -> np.ndarray:
        key = f"{ACTIVE_GROUP}/{name}"
        return np.asarray(read_checked(group[key], round_index, key, where, per_episode=False))

    if not bool(read("fitted")):
        return None
    selected, scale = read("selected"), read("scale")
    offset, coef, intercept = read("offset"), read("coef"), read("intercept")
    scales = read("margin_scale")
    behaviours = []
    for b in range(selected.shape[0]):
        n = int((selected[b] >= 0).sum())
        if not np.isfinite(scales[b]) or n == 0:
            behaviours.append(None)
            continue
        behaviours.append(
            BehaviourModel(
                selected=selected[b, :n].astype(np.int64),
                scale=scale[b, :n],
                offset=offset[b, :n],
                coef=coef[b, :n],
                intercept=float(intercept[b]),
                relevance=np.zeros(0, np.float64),
            )
        )
    return RoundModel(
        behaviours=tuple(behaviours),
        margin_scale=scales.astype(np.float64),
        reselected=read("reselected").astype(bool),
        trained_on=int(read("trained_on")),
    )


# -- the driver's rounds -----------------------------------------------------------------------

#: One stage of a run: the blocks to run, their episode function, the progress message.
Stage = tuple[list[int], Any, str]


def relearn(group: Any, run: RunConfig, settings: ActiveSettings, round_index: int) -> Any:
    """Fit round ``round_index``'s model on every episode of the rounds before it.

    It reads them from the dataset (all done), so a resumed run fits on what an uninterrupted
    one did. ReliefF re-selects at rounds 1, 1 + k, ...; in between each behaviour keeps the
    previous round's features. The BLAS is held to one thread so that the training margins
    (the normalisers) do not depend on the machine's thread count.
    """
    from threadpoolctl import threadpool_limits

    from afford.data.scoring import fit_round_model
    from afford.io.datasets import read_checked

    where = str(group.store_path)
    n = round_index * settings.round_size
    done = np.asarray(read_checked(group["done"], slice(0, n), "done", where))
    if not done.all():
        raise RuntimeError(f"round {round_index} cannot be learned: earlier episodes not done")
    X = np.asarray(read_checked(group["features"], slice(0, n), "features", where))
    Y = np.asarray(read_checked(group["outcomes"], slice(0, n), "outcomes", where))
    previous = read_round_model(group, round_index - 1, where) if round_index > 1 else None
    kept = None
    if previous is not None:
        kept = [None if m is None else m.selected for m in previous.behaviours]
    reselect = (round_index - 1) % settings.reselect_every == 0
    with threadpool_limits(limits=1, user_api="blas"):
        return fit_round_model(X, Y, config=settings.scorer, reselect=reselect, kept=kept)


def widest_stage(settings: ActiveSettings, run: RunConfig, todo: list[int]) -> int:
    """The most blocks left in one round: how many workers the run can use at once."""
    per_round = settings.round_size // run.block_size
    counts: dict[int, int] = {}
    for block in todo:
        counts[block // per_round] = counts.get(block // per_round, 0) + 1
    return max(counts.values(), default=0)
