"""How many episodes active exploration could save: rules of choosing, replayed offline.

Issue 28's goal for the ``active`` experiment is that active exploration reach random
exploration's held-out accuracy at 5000 episodes in a third of them (1666). The committed runs
reach it at 3000-5000. This replays the choosing without the physics, to measure what the rule,
the pool and the round are worth: the candidates are the episodes of random runs already
explored (each a fresh draw of the sampler with its scan, features and seven outcomes, exactly
what an active run's candidate would be once tried), so a replayed round picks among them with
the model of the episodes kept so far and "tries" the chosen ones by reading their outcomes.

Each replay: round 0 is the first ``round`` episodes of the random run of ``--seed`` (as an
active run's first round is random); every later round fits the scorer on the episodes kept so
far (``afford.data.scoring.fit_round_model``: ReliefF every ``--reselect-every`` rounds, the
setup's features and C = 250), takes the next ``pool`` unused candidates in order, and keeps
``round`` of them, chosen by the rule, block by block as ``explore --strategy active`` does
(each block of 16 episodes keeps the most uncertain of its share of the pool; ``--global``
keeps the round's most uncertain of the whole pool instead). At each checkpoint the setup's
learner (``AffordanceModel``, the ``active`` experiment's) is fitted on the episodes kept and
scored on the experiment's held-out episodes (1000 fresh random ones).

Rules (``u_b = |margin_b| / median training |margin_b|`` per behaviour with two outcomes):

* ``min``: the smallest ``u_b`` (``explore --strategy active``'s rule);
* ``mean``: the mean of ``u_b`` over the behaviours (unsure in many behaviours at once: the
  held-out score is the mean over the seven);
* ``count``: the number of behaviours with ``u_b < 1`` (most first), ties by ``mean``;
* ``random``: pool order (a control: the replay of a random run).

``--learner hgb`` replays with the trees beside the active side of the ``ramps``, ``gaps`` and
``boundary`` experiments (``afford.experiments.sweep_active.active_trees``: ReliefF's 320 and the
mean of five) as both the scorer (``u_b`` from their log-odds, scaled by the median training
|log-odds|) and the learner scored (held out, or on the sweep with ``--critical``): whether a
robot that learns with the trees should also choose with them. ``--scorer svm`` keeps the
paper's learner choosing while the trees are scored (the control: the committed active runs
choose so).

Options: ``--pool`` (candidates per round, 512 by default: twice the round), ``--global``,
``--lag`` (score round r with the model of the rounds before r - lag: what relearning beside
the next round, instead of between rounds, would choose),
``--behaviours`` (score only these, e.g. ``3``, go-forward), ``--prior`` (also score the learner
with each behaviour's failures weighted so that the success share of the episodes kept reads as
the random first round's: importance weighting for the shift the choosing makes), ``--boxes``
(score, with ``--setup boundary`` and the ``boundary`` experiment's data folder as ``--data``,
go-forward on that run's boxes near the collision boundary, Figure 15's 320 features,
false-afforded costs 1 and 2, instead of on held-out episodes) and ``--critical CACHE`` (score,
with ``--setup ramp`` or ``gap``, the MAE of the critical values on the committed ``ramps`` or
``gaps`` sweep, read on ``diagnose_critical``'s cached noise draws in ``CACHE/scans``).

Candidates come from the random run of ``--seed`` after its first round, then from the random
runs in each ``--pool-data`` folder (other seeds' draws of the same sampler: the same
distribution, none of them the held-out episodes). Run, from the repository root, with the
``active`` experiment's data folders of paper-scale runs::

    nice python bench/diagnose_active.py --data runs/active/seed-0/data \\
        --pool-data runs/active/seed-1/data runs/active/seed-2/data \\
        --setup clutter --seed 0 --rules min mean count random --json runs/diagnose/active-0.json

Prints a Markdown table for docs/experiments.md ("What a better choosing could save").
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

SAMPLERS = {"clutter": "clutter", "ramp": "ramp", "gap": "gap", "boundary": "hanging"}
#: The learner's features per setup: the ``active`` experiment's paper-scale ``n_relevant``.
N_RELEVANT = {"clutter": 320, "ramp": 160, "gap": 160, "boundary": 160}
C = 250.0
BLOCK = 16
RULES = ("min", "mean", "count", "random")


def _one(folder: Path, pattern: str) -> Path:
    found = sorted(folder.glob(pattern))
    if len(found) != 1:
        sys.exit(f"--data: expected one {pattern} in {folder}, found {len(found)}")
    return found[0]


def _arrays(path: Path) -> tuple[np.ndarray, np.ndarray]:
    from afford.io.datasets import open_dataset

    data = open_dataset(path)
    if not bool(np.all(data.done)):
        sys.exit(f"--data: {path} has unfinished episodes")
    return np.asarray(data.features, dtype=np.float32), np.asarray(data.outcomes).astype(np.int8)


def scaled_margins(model: Any, features: np.ndarray) -> np.ndarray:
    """``u_b`` per candidate and behaviour, shape (n, n_behaviours); NaN where unscored. A
    round's SVMs (``RoundModel``) or the trees (:class:`TreesScorer`)."""
    if isinstance(model, TreesScorer):
        return model.scaled_margins(features)
    out = np.full((features.shape[0], len(model.behaviours)), np.nan)
    for b, (fitted, scale) in enumerate(zip(model.behaviours, model.margin_scale, strict=True)):
        if fitted is not None:
            out[:, b] = np.abs(fitted.margins(features)) / scale
    return out


def ranks(rule: str, u: np.ndarray) -> np.ndarray:
    """Each candidate's rank under ``rule``, 0 the most uncertain (ties in pool order)."""
    if rule == "random" or np.all(np.isnan(u)):
        order = np.arange(u.shape[0])
    elif rule == "min":
        order = np.argsort(np.nanmin(u, axis=1), kind="stable")
    elif rule == "mean":
        order = np.argsort(np.nanmean(u, axis=1), kind="stable")
    else:
        count = np.sum(np.nan_to_num(u, nan=np.inf) < 1.0, axis=1)
        order = np.lexsort((np.nanmean(u, axis=1), -count))
    rank = np.empty(u.shape[0], dtype=np.int64)
    rank[order] = np.arange(u.shape[0])
    return rank


def choose(rule: str, u: np.ndarray, round_size: int, global_pick: bool) -> np.ndarray:
    """Pool indices kept this round: block by block (each block of BLOCK episodes its share
    of the pool, as ``afford.data.active.block_candidates`` shares a full round's), or the
    round's best of the whole pool; within a share, ``afford.data.selection.choose``."""
    from afford.data.selection import choose as keep

    if global_pick:
        return keep(ranks(rule, u), round_size)
    counts = [u.shape[0] * BLOCK // round_size] * (round_size // BLOCK)
    for i in range(u.shape[0] - sum(counts)):
        counts[i] += 1
    starts = np.cumsum([0, *counts[:-1]])
    shares = zip(starts, counts, strict=True)
    kept = [start + keep(ranks(rule, u[start : start + n]), BLOCK) for start, n in shares]
    return np.concatenate(kept)


class TreesScorer:
    """The trees' uncertainty, as :func:`scaled_margins` reads the paper's learner: ``u_b`` =
    |log-odds_b| / the median |log-odds_b| over the episodes they were fitted on; NaN for a
    behaviour whose training episodes have one outcome."""

    def __init__(self, X: np.ndarray, Y: np.ndarray) -> None:
        self.model = fitted_learner("hgb", X, Y, 0)
        self.two = np.array([len(np.unique(Y[:, b])) == 2 for b in range(Y.shape[1])])
        training = np.abs(np.asarray(self.model.decision_function(X)))
        self.scale = np.median(training, axis=0).clip(1e-9)

    def scaled_margins(self, features: np.ndarray) -> np.ndarray:
        u = np.abs(np.asarray(self.model.decision_function(features))) / self.scale
        u[:, ~self.two] = np.nan
        return u


def fitted_learner(learner: str, X: np.ndarray, Y: np.ndarray, n: int) -> Any:
    """The learner scored (and, for the trees, :class:`TreesScorer`'s model): the paper's (``n``
    features, C) or the active side's trees (``n`` unused)."""
    from afford.learning import AffordanceModel, BoostedAffordanceModel, LearningConfig

    if learner == "hgb":
        from afford.experiments.sweep_active import active_trees

        return BoostedAffordanceModel(active_trees(), n_threads=1).fit(X, Y.astype(np.int64))
    return AffordanceModel(LearningConfig(n_relevant=n, C=C)).fit(X, Y.astype(np.int64))


def score(
    X: np.ndarray,
    Y: np.ndarray,
    test: tuple[np.ndarray, np.ndarray],
    n: int,
    learner: str = "svm",
) -> float:
    from afford.learning.evaluation import evaluate_model

    model = fitted_learner(learner, X, Y, n)
    return float(evaluate_model(model, test[0], test[1])["mean"]["accuracy"])


def replay(
    rule: str,
    first: tuple[np.ndarray, np.ndarray],
    pool: tuple[np.ndarray, np.ndarray],
    evaluate: Any,
    *,
    n_relevant: int,
    behaviours: list[int] | None,
    round_size: int,
    pool_size: int,
    reselect_every: int,
    checkpoints: list[int],
    global_pick: bool,
    lag: int = 0,
    chooser: str = "svm",
) -> dict[str, Any]:
    """One replay (module docstring): ``evaluate(X, Y)`` of the episodes kept at each
    checkpoint it reaches; the scorer models ``behaviours`` only (all by default). With ``lag``
    k, round r is scored by the model of the rounds before r - k (so that relearning could run
    beside the k rounds in between). ``chooser="hgb"``: the trees score (:class:`TreesScorer`,
    refitted every round; ``reselect_every`` is the SVM's)."""
    from threadpoolctl import threadpool_limits

    from afford.data.scoring import fit_round_model
    from afford.learning import LearningConfig

    scorer = LearningConfig(n_relevant=n_relevant, C=C)
    scored = list(range(first[1].shape[1])) if behaviours is None else list(behaviours)
    X, Y = first[0][:round_size], first[1][:round_size]
    cursor, points, models, success_share = 0, {}, [], []
    while X.shape[0] < max(checkpoints) and cursor + pool_size <= pool[0].shape[0]:
        kept = None
        if models and chooser != "hgb":
            kept = [None if m is None else m.selected for m in models[-1].behaviours]
        # Round r = len(models) + 1 re-selects at r = 1, 1 + k, ... as explore does.
        reselect = len(models) % reselect_every == 0
        if chooser == "hgb":
            model = TreesScorer(X, Y[:, scored].astype(np.int64))
        else:
            with threadpool_limits(limits=1, user_api="blas"):
                model = fit_round_model(
                    X, Y[:, scored], config=scorer, reselect=reselect, kept=kept
                )
        models.append(model)
        candidates = slice(cursor, cursor + pool_size)
        if len(models) > lag:
            u = scaled_margins(models[-1 - lag], pool[0][candidates])
        else:  # with a lag, the first rounds have no model old enough: pool order
            u = np.full((pool_size, Y.shape[1]), np.nan)
        chosen = cursor + choose(rule, u, round_size, global_pick)
        cursor += pool_size
        X = np.concatenate([X, pool[0][chosen]])
        Y = np.concatenate([Y, pool[1][chosen]])
        success_share.append(float(pool[1][chosen].mean()))
        for n in checkpoints:
            if n not in points and X.shape[0] >= n:
                points[n] = evaluate(X[:n], Y[:n])
    return {
        "rule": rule,
        "accuracy": {str(n): points.get(n) for n in checkpoints},
        "candidates_used": cursor,
        "kept_success_share": success_share,
    }


def prior_corrected(
    X: np.ndarray, Y: np.ndarray, test: tuple[np.ndarray, np.ndarray], n: int, first: int
) -> float:
    """Mean held-out accuracy of the learner with each behaviour's failures weighted so that
    the training set's success share reads as the random first round's (its first ``first``
    episodes): cost ``((1 - p0) / (1 - p)) / (p0 / p)``, ``p0`` the first round's share, ``p``
    the whole set's (importance weighting for the shift active choosing makes;
    ``critical_common.prior_costs``)."""
    from critical_common import prior_costs

    from afford.learning import LearningConfig
    from afford.learning.pipeline import BehaviourClassifier

    correct = []
    for b, cost in enumerate(prior_costs(Y, first)):
        config = LearningConfig(n_relevant=n, C=C, false_afforded_cost=float(cost))
        classifier = BehaviourClassifier(config).fit(X, Y[:, b].astype(np.int64))
        correct.append(float(np.mean(classifier.predict(test[0]) == test[1][:, b])))
    return float(np.mean(correct))


def held_out_evaluator(
    test: tuple[np.ndarray, np.ndarray],
    n_relevant: int,
    prior_first: int | None = None,
    learner: str = "svm",
) -> Any:
    """The ``active`` experiment's score: mean held-out accuracy over the seven behaviours
    (and, with ``prior_first``, the same with the prior corrected, :func:`prior_corrected`)."""

    def evaluate(X: np.ndarray, Y: np.ndarray) -> dict[str, float]:
        scores = {"held_out": score(X, Y, test, n_relevant, learner)}
        if prior_first is not None:
            scores["prior corrected"] = prior_corrected(X, Y, test, n_relevant, prior_first)
        return scores

    return evaluate


def boxes_evaluator(data: Path, seed: int) -> Any:
    """The ``boundary`` experiment's score (Figure 15, 320 features): go-forward accuracy on
    the committed run's boxes near the collision boundary, with the false-afforded cost 1 (the
    paper's) and 2 (``diagnose_boundary``'s)."""
    from critical_common import context_for
    from diagnose_boundary import GO_FORWARD, boxes
    from diagnose_boundary import score as box_score

    from afford.experiments import boundary

    ctx = context_for(seed, data, name="boundary", sizes=boundary.SIZES["paper"].sizes())
    F, truth = boxes(ctx)

    def evaluate(X: np.ndarray, Y: np.ndarray) -> dict[str, float]:
        y = Y[:, GO_FORWARD].astype(np.int64)
        return {
            f"boxes, cost {cost:g}": box_score(
                X, y, F, truth, n_relevant=320, C=C, false_afforded_cost=cost
            )["accuracy"]
            for cost in (1.0, 2.0)
        }

    return evaluate


def critical_evaluator(setup: str, seed: int, cache: Path, learner: str = "svm") -> Any:
    """The ``ramps`` or ``gaps`` experiment's score: the MAE of the predicted critical values
    (deg or cm; all seven behaviours and the paper's three, turn-20 / turn+0 / turn+20) on the
    committed run's sweep, read on draw 0 (the committed sweep's noise) and as the mean over
    ``diagnose_critical``'s four noise draws (its cached scans, ``cache/scans``)."""
    from critical_common import (
        EXPERIMENTS,
        draws_mae,
        draws_mae_trees,
        load_results,
        sweep_scans,
    )

    from afford.experiments.sweep_active import active_trees

    name = "ramps" if setup == "ramp" else "gaps"
    spec, results = EXPERIMENTS[name], load_results(name, seed)
    if results is None:
        sys.exit(f"--critical: no committed {name} results of seed {seed}")
    F = sweep_scans(name, seed, results, 4, cache)
    values = np.asarray(results["sweep"]["values"], dtype=float)
    rows = results[spec["rows"]]

    def evaluate(X: np.ndarray, Y: np.ndarray) -> dict[str, float]:
        y = (Y == 1).astype(np.int64)
        if learner == "hgb":
            trees = active_trees()
            read = draws_mae_trees(rows, values, F, X, y, spec, trees.n_relevant, trees.n_models)
        else:
            read = draws_mae(rows, values, F, X, y, spec)
        return {
            "MAE, draw 0": read["draws"][0]["mae"],
            "three, draw 0": read["draws"][0]["inner3"],
            "MAE, 4 draws": read["mean_mae"],
            "three, 4 draws": read["mean_inner3"],
        }

    return evaluate


def _cell(name: str, value: float) -> str:
    """A score as printed: accuracies in %, critical-value errors in their own unit."""
    return f"{value:.2f}" if name.startswith(("MAE", "three")) else f"{100 * value:.2f} %"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", type=Path, required=True, help="the run's data folder")
    parser.add_argument("--pool-data", type=Path, nargs="*", default=[])
    parser.add_argument("--setup", choices=sorted(SAMPLERS), required=True)
    parser.add_argument("--seed", type=int, required=True)
    parser.add_argument("--rules", nargs="+", choices=RULES, default=list(RULES))
    parser.add_argument("--round", type=int, default=256)
    parser.add_argument("--pool", type=int, default=512)
    parser.add_argument("--reselect-every", type=int, default=4)
    parser.add_argument("--checkpoints", type=int, nargs="+", default=[1666])
    parser.add_argument("--global", dest="global_pick", action="store_true")
    parser.add_argument(
        "--lag", type=int, default=0, help="score with the model of this many rounds before"
    )
    parser.add_argument(
        "--behaviours", type=int, nargs="+", help="score only these behaviours (0-6)"
    )
    parser.add_argument(
        "--boxes",
        action="store_true",
        help="score on the boundary experiment's boxes (--data: its data folder)",
    )
    parser.add_argument(
        "--critical",
        type=Path,
        metavar="CACHE",
        help="score, with --setup ramp or gap, the critical values on the committed sweep"
        " (diagnose_critical's cache folder, with its scans)",
    )
    parser.add_argument(
        "--prior",
        action="store_true",
        help="also score with the success share corrected to the first round's",
    )
    parser.add_argument(
        "--learner",
        choices=("svm", "hgb"),
        default="svm",
        help="hgb: the active side's trees are the learner scored (and, by default, choose)",
    )
    parser.add_argument(
        "--scorer",
        choices=("svm", "hgb"),
        default=None,
        help="the model that chooses the candidates (default: the --learner)",
    )
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    if args.learner == "hgb" and (args.boxes or args.prior):
        sys.exit("--learner hgb: not with --boxes or --prior")
    if args.round % BLOCK or args.pool < args.round:
        sys.exit(f"--round must be a multiple of {BLOCK} and --pool at least the round")
    if args.boxes and args.setup != "boundary":
        sys.exit("--boxes: only with --setup boundary")

    sampler = SAMPLERS[args.setup]
    own = _arrays(_one(args.data / "datasets", f"{sampler}-5000-s{args.seed}-*.zarr"))
    sources = [(own[0][args.round :], own[1][args.round :])]
    for folder in args.pool_data:
        sources.append(_arrays(_one(folder / "datasets", f"{sampler}-5000-s*-*.zarr")))
    pool = (np.concatenate([s[0] for s in sources]), np.concatenate([s[1] for s in sources]))
    n_relevant = N_RELEVANT[args.setup]
    if args.critical is not None and args.setup not in ("ramp", "gap"):
        sys.exit("--critical: only with --setup ramp or gap")
    if args.boxes:
        evaluate = boxes_evaluator(args.data, args.seed)
    elif args.critical is not None:
        evaluate = critical_evaluator(args.setup, args.seed, args.critical, args.learner)
    else:
        test = _arrays(_one(args.data / "datasets", f"{sampler}-1000-s{300 + args.seed}-*.zarr"))
        prior = args.round if args.prior else None
        evaluate = held_out_evaluator(test, n_relevant, prior, args.learner)
    target = evaluate(*own)
    rows = []
    for rule in args.rules:
        start = time.perf_counter()
        row = replay(
            rule,
            own,
            pool,
            evaluate,
            n_relevant=n_relevant,
            behaviours=args.behaviours,
            round_size=args.round,
            pool_size=args.pool,
            reselect_every=args.reselect_every,
            checkpoints=sorted(args.checkpoints),
            global_pick=args.global_pick,
            lag=args.lag,
            chooser=args.scorer or args.learner,
        )
        row["wall_s"] = round(time.perf_counter() - start, 1)
        rows.append(row)
        print(json.dumps(row), file=sys.stderr, flush=True)
    result = {
        "setup": args.setup,
        "seed": args.seed,
        "round": args.round,
        "pool": args.pool,
        "global": args.global_pick,
        "lag": args.lag,
        "behaviours": args.behaviours,
        "learner": args.learner,
        "scorer": args.scorer or args.learner,
        "random_5000": target,
        "rows": rows,
    }
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=1) + "\n")
    scores = list(target)
    head = " | ".join(f"{name} at {n}" for n in sorted(args.checkpoints) for name in scores)
    print(f"| setup | seed | pool | rule | {head} | random at 5000 |")
    print("|---|---:|---:|---|" + "---:|" * (len(scores) * len(args.checkpoints) + 1))
    for row in rows:
        cells = " | ".join(
            "-" if point is None else _cell(name, point[name])
            for point in row["accuracy"].values()
            for name in scores
        )
        reference = " / ".join(_cell(name, v) for name, v in target.items())
        row_head = f"| {args.setup} | {args.seed} | {args.pool} | {row['rule']}"
        print(f"{row_head} | {cells} | {reference} |")


if __name__ == "__main__":
    main()
