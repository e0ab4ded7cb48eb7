"""What keeps the predicted critical slopes (ramps) and widths (gaps) off: measured.

Issue 28, deliverable 3. Each candidate cause gets a number, computed honestly: nothing is
tuned on the evaluation sweep; a threshold or setting is chosen on training data alone
(out-of-fold margins of the training episodes), and the sweep is only read.

Parts (``--parts``, default all):

``committed``
    From the committed paper-scale results (``reproduction/runs/seed-S/{ramps,gaps}/
    results.json``, their ``predicted_outcomes`` / ``actual_outcomes`` strings) alone, no model:
    the MAE as the sweep reads the model now (first failing value) beside a step-function fit
    (the threshold with the fewest disagreements) and the last afforded value; the MAE by
    behaviour group (the paper's Table 1 / 2 have three behaviours, ours seven); the signed bias;
    the MAE at coarser sweep steps (every 2nd / 4th value).
``training``
    The training distribution near the boundary: per behaviour, the success rate, the
    failures, and how many training episodes fall within +-2 deg / +-2 cm of the true critical
    value (the committed sweep's actual critical value at the episode's orientation,
    interpolated), and how many of those are placed near (reached by the 0.70 m drive).
``model``
    A model learned on the first ``--episodes`` episodes of the seed's paper dataset (the same
    sampler, seed and episodes as the first of the committed 5000: episode k depends on (seed,
    k) only), read on scans of the committed sweep's scenes (draw 0 has the committed sweep's
    range noise to the bit; draws 1.. fresh noise). Variants, each as the MAE over the cells
    with both values and the cells it has: the baseline (threshold 0, one scan, first failing
    value); averaging the margins of ``--scans`` scans; an isotonic (monotone) fit of the
    margin; a per-behaviour threshold chosen on the training episodes' out-of-fold margins (the
    best balanced accuracy; the predicted failure share matched to the actual); the SVM with
    balanced class weights; 40 / 320 / all ReliefF features; and the noise-equivalent
    resolution of the margin (its scan-to-scan spread over its slope along the sweep).
``active``
    Active exploration as the lever: the learner on an active run of ``--episodes`` (rounds of
    ``--round``, a pool of two rounds, the experiment's learner scoring) against the random run
    of the same size, each read on every noise draw of the sweep (the MAE per draw and its mean).
    ``--learner hgb``: boosted trees (``afford learn --learner hgb``) as that learner, read at
    log-odds 0 and at the training episodes' prior log-odds, and from the mean of the draws'
    margins (``mean_of_draws``: the scene scanned that many times); ``--trees-features N``: each
    behaviour's trees on its N most relevant features (the paper's learner's selection).
    ``--both``: also trained on the two runs together (twice the interactions).

Run (from the repository root; ``nice`` it on a shared machine)::

    nice python bench/diagnose_critical.py --seeds 0 --episodes 768 --scans 4 --round 128 \\
        --cache /tmp/afford-diagnose --json /tmp/afford-diagnose/diagnosis.json

The datasets and the sweep scans are cached under ``--cache`` (a 768-episode dataset explores
in ~8 min on one busy core, the scans of one sweep ~5-10 min); a second run only reads them.
Nothing under ``reproduction/`` is written. docs/experiments.md, "What keeps the critical values
off", has the numbers of a run and what they point to.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from critical_common import (  # noqa: E402
    EXPERIMENTS,
    INNER,
    context_for,
    datasets_for,
    first_failing,
    load_results,
    mae,
    prior_costs,
    read_draws,
    say,
    sweep_mae,
    sweep_scans,
    tree_models_argument,
    write_report,
)

# -- reading a sweep ---------------------------------------------------------------------------


def step_fit(values: np.ndarray, afforded: np.ndarray) -> float | None:
    """The threshold of the step function (afforded below, not from it on) that disagrees with
    ``afforded`` at the fewest values; the smallest such. None: never failing fits best."""
    a = np.asarray(afforded, dtype=bool)
    n = a.size
    # cost[t] = afforded at or after t + not afforded before t
    after = np.concatenate([np.cumsum(a[::-1])[::-1], [0]])
    before = np.concatenate([[0], np.cumsum(~a)])
    cost = after + before
    t = int(np.argmin(cost))
    return None if t == n else float(values[t])


def last_afforded_next(values: np.ndarray, afforded: np.ndarray) -> float | None:
    """The value after the last afforded one (None: the last value is afforded)."""
    ok = np.flatnonzero(afforded)
    if ok.size == 0:
        return float(values[0])
    i = int(ok[-1]) + 1
    return None if i >= values.size else float(values[i])


def isotonic_crossing(values: np.ndarray, margins: np.ndarray) -> float | None:
    """The first value where a non-increasing (isotonic) fit of the margins is <= 0."""
    from sklearn.isotonic import IsotonicRegression

    fit = IsotonicRegression(increasing=False).fit_transform(values, margins)
    return first_failing(values, fit > 0)


def _strings(row: dict[str, Any], key: str) -> np.ndarray:
    return np.array([c == "1" for c in row[key]], dtype=bool)


def part_committed(seeds: list[int]) -> dict[str, Any]:
    """Readings of the committed predicted outcomes, no model."""
    out: dict[str, Any] = {}
    for name, e in EXPERIMENTS.items():
        per_seed = {}
        for seed in seeds:
            r = load_results(name, seed)
            if r is None:
                continue
            values = np.asarray(r["sweep"]["values"], dtype=float)
            rows = r[e["rows"]]
            u, k = e["unit"], e["k"]
            actual = [row[f"actual_{u}"] for row in rows]
            res: dict[str, Any] = {"committed_mae": r[f"mae_{u}"] * k}
            for reading, f in (
                ("first", first_failing),
                ("step_fit", step_fit),
                ("last_afforded_next", last_afforded_next),
            ):
                pred = [f(values, _strings(row, "predicted_outcomes")) for row in rows]
                res[reading] = mae(list(zip(pred, actual, strict=True)), k)
            pred = [row[f"predicted_{u}"] for row in rows]
            for group, members in (("inner3", INNER), ("outer4", (0, 1, 5, 6)), ("forward", (3,))):
                pairs = [
                    (p, a)
                    for p, a, row in zip(pred, actual, rows, strict=True)
                    if row["behaviour_index"] in members
                ]
                res[f"group_{group}"] = mae(pairs, k)
            for every in (2, 4):
                sub = values[::every]
                pairs = []
                for row in rows:
                    pairs.append(
                        (
                            first_failing(sub, _strings(row, "predicted_outcomes")[::every]),
                            first_failing(sub, _strings(row, "actual_outcomes")[::every]),
                        )
                    )
                res[f"step_x{every}"] = mae(pairs, k)
            res["actual_non_monotone"] = sum(not row["monotone"] for row in rows)
            res["predicted_non_monotone"] = sum(not row["predicted_monotone"] for row in rows)
            # Actual read as a step fit too (gaps' physics recovers after a first failure).
            act_fit = [step_fit(values, _strings(row, "actual_outcomes")) for row in rows]
            res["both_step_fit"] = mae(
                [
                    (step_fit(values, _strings(row, "predicted_outcomes")), a)
                    for row, a in zip(rows, act_fit, strict=True)
                ],
                k,
            )
            # The physics' own ambiguity: how far its first failure lies from its last success
            # (non-monotone cells only differ), a floor under any prediction's error.
            gaps_ = [
                abs(last_afforded_next(values, _strings(row, "actual_outcomes")) - a) * k
                for row, a in zip(rows, actual, strict=True)
                if a is not None
                and last_afforded_next(values, _strings(row, "actual_outcomes")) is not None
            ]
            res["actual_first_to_last_mean"] = round(float(np.mean(gaps_)), 3) if gaps_ else None
            per_seed[seed] = res
        out[name] = per_seed
    return out


# -- the training distribution -----------------------------------------------------------------


def _critical_at(rows: list[dict[str, Any]], unit: str, behaviour: int, orientation: float):
    """The committed actual critical value of ``behaviour`` at ``orientation`` (deg),
    interpolated linearly between the swept orientations; None where a neighbour never fails."""
    mine = sorted(
        (r["orientation_deg"], r[f"actual_{unit}"])
        for r in rows
        if r["behaviour_index"] == behaviour
    )
    xs = np.array([o for o, _ in mine])
    o = float(np.clip(orientation, xs[0], xs[-1]))
    j = int(np.searchsorted(xs, o))
    if j < len(xs) and xs[j] == o:
        return mine[j][1]
    lo, hi = mine[j - 1], mine[j]
    if lo[1] is None or hi[1] is None:
        return None
    w = (o - lo[0]) / (hi[0] - lo[0])
    return lo[1] + w * (hi[1] - lo[1])


def _episode_geometry(scene: dict[str, Any], sampler: str) -> tuple[float, float, float]:
    """(swept quantity, orientation deg, distance of the near edge from the robot's front m)."""
    from afford.experiments.sweep_tables import front_reach_m
    from afford.sim.robot import RobotSpec

    robot = RobotSpec()
    (obj,) = scene["objects"]
    yaw = float(obj["yaw_deg"])
    cx, cy = obj["center"]
    c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    along = cx * c + cy * s  # the centre along the ascent / the trench's normal
    if sampler == "ramp":
        near = along - obj["length"] / 2
        return float(obj["slope_deg"]), yaw, near - front_reach_m(robot, yaw)
    near = abs(along) - obj["width"] / 2
    return float(obj["width"]), yaw, near - front_reach_m(robot, yaw)


def part_training(seed: int, datasets: dict[str, Path]) -> dict[str, Any]:
    """Per behaviour: success rate, failures, episodes within the band of the true critical
    value at their orientation, and those placed within reach (near edge <= 0.3 m beyond the
    robot's front; the sweep's is 0.10 m)."""
    from afford.behaviours import BEHAVIOUR_NAMES
    from afford.io.datasets import open_dataset

    out: dict[str, Any] = {}
    for name, e in EXPERIMENTS.items():
        r = load_results(name, seed)
        if r is None or name not in datasets:
            continue
        data = open_dataset(datasets[name])
        done = np.flatnonzero(data.done)
        outcomes = np.asarray(data.outcomes)[done] == 1
        geometry = np.array(
            [_episode_geometry(data.scene(int(i)).to_dict(), e["sampler"]) for i in done]
        )
        value, yaw, near = geometry.T
        rows = r[e["rows"]]
        per_b = []
        for b, bname in enumerate(BEHAVIOUR_NAMES):
            crit = np.array(
                [np.nan if (c := _critical_at(rows, e["unit"], b, o)) is None else c for o in yaw]
            )
            band = np.abs(value - crit) <= e["band"]
            reach = near <= 0.30
            per_b.append(
                {
                    "behaviour": bname,
                    "success_rate": round(float(outcomes[:, b].mean()), 4),
                    "failures": int((~outcomes[:, b]).sum()),
                    "in_band": int(band.sum()),
                    "in_band_near": int((band & reach).sum()),
                    "in_band_near_failures": int((band & reach & ~outcomes[:, b]).sum()),
                    "failures_near": int((reach & ~outcomes[:, b]).sum()),
                }
            )
        sweep_values = np.asarray(r["sweep"]["values"], dtype=float)
        actual = [row[f"actual_{e['unit']}"] for row in rows if row[f"actual_{e['unit']}"]]
        out[name] = {
            "episodes": int(done.size),
            "near_share": round(float((near <= 0.30).mean()), 4),
            "quantity_range": [round(float(value.min()), 4), round(float(value.max()), 4)],
            "sweep_range": [float(sweep_values[0]), float(sweep_values[-1])],
            "actual_critical_above_training_max": int(sum(a > value.max() for a in actual)),
            "behaviours": per_b,
        }
    return out


# -- the model on the sweep ---------------------------------------------------------------------


def _fit(X: np.ndarray, y: np.ndarray, **settings: Any) -> Any:
    from afford.learning.config import LearningConfig
    from afford.learning.pipeline import BehaviourClassifier

    config = LearningConfig(**{"n_relevant": 160, "C": 250.0, **settings})
    return BehaviourClassifier(config).fit(X, y)


def _oof_margins(X: np.ndarray, y: np.ndarray, folds: int = 5) -> np.ndarray:
    """Out-of-fold margins of the training episodes (stratified, seeded)."""
    from sklearn.model_selection import StratifiedKFold

    out = np.zeros(len(y))
    split = StratifiedKFold(folds, shuffle=True, random_state=0)
    for train, test in split.split(X, y):
        out[test] = _fit(X[train], y[train]).decision_function(X[test])
    return out


def thresholds_from_training(margins: np.ndarray, y: np.ndarray) -> dict[str, float]:
    """Thresholds on out-of-fold training margins: ``balanced`` (the best balanced accuracy,
    the midpoint of the best interval) and ``prevalence`` (as many predicted failures as
    failures)."""
    candidates = np.unique(np.concatenate([margins, [0.0]]))
    mids = np.concatenate([[candidates[0] - 1e-6], (candidates[1:] + candidates[:-1]) / 2])
    pos, neg = y == 1, y == 0
    best, at = -1.0, 0.0
    for t in mids:
        p = margins > t
        score = 0.5 * (p[pos].mean() + (~p[neg]).mean())
        if score > best + 1e-12:
            best, at = score, float(t)
    fails = int(neg.sum())
    order = np.sort(margins)
    prevalence = float((order[fails - 1] + order[fails]) / 2) if 0 < fails < len(y) else 0.0
    return {"balanced": at, "prevalence": prevalence}


def _committed(seed: int, datasets: dict[str, Path]):
    """(name, settings, committed results) of each experiment with both results and data."""
    for name, e in EXPERIMENTS.items():
        r = load_results(name, seed)
        if r is not None and name in datasets:
            yield name, e, r


def part_model(
    seed: int,
    datasets: dict[str, Path],
    scans: int,
    cache: Path,
    episodes: int,
    subsets: tuple[int, ...] = (),
) -> dict[str, Any]:
    """Every model-side variant on the sweep, per experiment."""
    from afford.io.datasets import open_dataset
    from afford.perception.layout import feature_table

    table = feature_table()
    out: dict[str, Any] = {}
    for name, e, r in _committed(seed, datasets):
        started = time.perf_counter()
        data = open_dataset(datasets[name])
        done = np.flatnonzero(data.done)[:episodes]
        X = np.asarray(data.features[done], dtype=np.float32)
        Y = (np.asarray(data.outcomes)[done] == 1).astype(np.int64)
        F = sweep_scans(name, seed, r, scans, cache)  # (n, scans, 3900)
        values = np.asarray(r["sweep"]["values"], dtype=float)
        rows = r[e["rows"]]
        n_scenes = F.shape[0]
        flat = F.reshape(-1, F.shape[-1])
        margins: dict[str, np.ndarray] = {}
        info: dict[str, Any] = {"behaviours": []}
        variants = ("paper", "balanced_weights", "n40", "n320", "all")
        for v in variants:
            margins[v] = np.zeros((n_scenes, scans, 7))
        thresholds = {"balanced": np.zeros(7), "prevalence": np.zeros(7)}
        for b in range(7):
            y = Y[:, b]
            n_fail = int((y == 0).sum())
            counts = {"failures": n_fail, "episodes": int(y.size)}
            if n_fail < 5:  # too few failures to cross-validate: the model as it is
                model = _fit(X, y)
                for v in variants:
                    margins[v][:, :, b] = model.decision_function(flat).reshape(n_scenes, scans)
                info["behaviours"].append({**counts, "note": "fewer than 5 failures"})
                continue
            model = _fit(X, y)
            margins["paper"][:, :, b] = model.decision_function(flat).reshape(n_scenes, scans)
            cost = float((y == 1).sum()) / n_fail
            weighted = _fit(X, y, false_afforded_cost=cost)
            margins["balanced_weights"][:, :, b] = weighted.decision_function(flat).reshape(
                n_scenes, scans
            )
            for v, n_rel in (("n40", 40), ("n320", 320), ("all", None)):
                settings = {"n_relevant": n_rel} if n_rel else {"n_relevant": 3900}
                m = _fit(X, y, **settings)
                margins[v][:, :, b] = m.decision_function(flat).reshape(n_scenes, scans)
            oof = _oof_margins(X, y)
            th = thresholds_from_training(oof, y)
            for key, t in th.items():
                thresholds[key][b] = t
            selected = model.model_.selected
            groups = table["group"][selected]
            info["behaviours"].append(
                {
                    **counts,
                    "oof_accuracy": round(float(((oof > 0) == (y == 1)).mean()), 4),
                    "thresholds": {k: round(t, 4) for k, t in th.items()},
                    "selected_groups": {
                        g: int((groups == g).sum()) for g in ("distance", "theta", "phi")
                    },
                    "selected_rows": np.bincount(table["row"][selected], minlength=5).tolist(),
                    "selected_cols": np.bincount(table["col"][selected], minlength=5).tolist(),
                }
            )
        paper = margins["paper"]
        res: dict[str, Any] = {"episodes": int(done.size), "scans": scans}
        res["baseline"] = sweep_mae(rows, values, paper[:, 0] > 0, e)
        res["draws"] = [sweep_mae(rows, values, paper[:, d] > 0, e) for d in range(scans)]
        res["mean_of_scans"] = sweep_mae(rows, values, paper.mean(axis=1) > 0, e)
        res["step_fit"] = sweep_mae(rows, values, paper[:, 0] > 0, e, reader=step_fit)
        res["isotonic"] = sweep_mae(rows, values, paper[:, 0], e, reader=isotonic_crossing)
        res["isotonic_mean_of_scans"] = sweep_mae(
            rows, values, paper.mean(axis=1), e, reader=isotonic_crossing
        )
        for key, t in thresholds.items():
            res[f"threshold_{key}"] = sweep_mae(rows, values, paper[:, 0] > t[None, :], e)
        for v in ("balanced_weights", "n40", "n320", "all"):
            res[v] = sweep_mae(rows, values, margins[v][:, 0] > 0, e)
        # Resolution: the margin's scan-to-scan spread over its slope along the sweep, at the
        # cells where the actual critical value is known (the values within 3 steps of it).
        noise = paper.std(axis=1, ddof=1)  # (n_scenes, 7)
        n = values.size
        orientations = sorted({row["orientation_deg"] for row in rows})
        resolution = []
        for row in rows:
            a = row[f"actual_{e['unit']}"]
            if a is None:
                continue
            i, b = orientations.index(row["orientation_deg"]), row["behaviour_index"]
            mean = paper[i * n : (i + 1) * n, :, b].mean(axis=1)
            j = int(np.searchsorted(values, a))
            lo, hi = max(0, j - 6), min(n, j + 6)
            slope = np.polyfit(values[lo:hi], mean[lo:hi], 1)[0]
            spread = float(noise[i * n + lo : i * n + hi, b].mean())
            if slope != 0:
                resolution.append(abs(spread / slope) * e["k"])
        res["noise_equivalent"] = {
            "median": round(float(np.median(resolution)), 3),
            "mean": round(float(np.mean(resolution)), 3),
            "cells": len(resolution),
        }
        # The learning curve of the baseline: the first m episodes only.
        curve = {}
        for m in subsets:
            if m >= done.size:
                continue
            pred = np.zeros((n_scenes, 7), dtype=bool)
            for b in range(7):
                pred[:, b] = _fit(X[:m], Y[:m, b]).decision_function(F[:, 0]) > 0
            curve[m] = sweep_mae(rows, values, pred, e)
        res["learning_curve"] = curve
        res["model"] = info
        res["wall_s"] = round(time.perf_counter() - started, 1)
        out[name] = res
        say(f"  {name} model part: {res['wall_s']} s")
    return out


def draws_mae(rows, values, F, X, Y, e, costs=None) -> dict[str, Any]:
    """The paper's learner fitted on (X, Y), read on every noise draw of the sweep: the MAE (and
    over the three inner behaviours) per draw and their mean, since one draw's MAE moves by
    about a degree with the noise alone. ``costs``: per behaviour, the failures' weight."""
    n_scenes, scans = F.shape[:2]
    margins = np.zeros((n_scenes, scans, 7))
    flat = F.reshape(-1, F.shape[-1])
    for b in range(7):
        settings = {} if costs is None else {"false_afforded_cost": float(costs[b])}
        model = _fit(X, Y[:, b], **settings)
        margins[:, :, b] = model.decision_function(flat).reshape(n_scenes, scans)
    return read_draws(rows, values, margins, e)


def draws_mae_trees(
    rows, values, F, X, Y, e, n_relevant: int | None = None, n_models: int = 1
) -> dict[str, Any]:
    """Boosted trees (``afford learn --learner hgb``: ``BoostingConfig``'s defaults, one thread)
    fitted on (X, Y), read on every noise draw of the sweep as :func:`draws_mae` reads the
    paper's learner: afforded where the log-odds are above 0, and (``prior_threshold``) above
    the log-odds of the behaviour's success share in the training episodes, the reading that
    leaves out the prior the trees' probabilities carry. ``n_relevant``: each behaviour's trees
    on its ReliefF n most relevant features (the paper's learner's selection at n) instead of
    all; ``n_models``: the mean of that many models stopped early on their own splits."""
    from afford.learning import BoostedAffordanceModel, BoostingConfig

    n_scenes, scans = F.shape[:2]
    flat = F.reshape(-1, F.shape[-1])
    # afford learn --learner hgb [--tree-features N] [--tree-models K]
    config = BoostingConfig(n_relevant=n_relevant, n_models=n_models)
    model = BoostedAffordanceModel(config, n_threads=1).fit(X, Y.astype(np.int8))
    margins = np.asarray(model.decision_function(flat)).reshape(n_scenes, scans, 7)
    n_trees = [int(n) for n in model.n_trees_]
    share = Y.mean(axis=0).clip(1e-3, 1 - 1e-3)
    prior = np.log(share / (1 - share))
    return {
        **read_draws(rows, values, margins, e),
        "prior_threshold": read_draws(rows, values, margins, e, threshold=prior),
        # The sweep read from the mean of every draw's margins (a robot scanning each scene
        # that many times): how much of the error is one scan's range noise.
        "mean_of_draws": read_draws(rows, values, margins.mean(axis=1, keepdims=True), e),
        "n_trees": n_trees,
        "n_relevant": n_relevant,
        "n_models": n_models,
    }


def part_active(
    seed: int,
    datasets: dict[str, Path],
    scans: int,
    cache: Path,
    episodes: int,
    round_size: int,
    learner: str = "svm",
    trees_features: int | None = None,
    both: bool = False,
    tree_models: int = 1,
) -> dict[str, Any]:
    """Active exploration as the lever: the paper's learner (``learner="svm"``) or boosted trees
    (``"hgb"``) on an active run of ``episodes`` (rounds of ``round_size``, a pool of two
    rounds, the experiment's learner as the scorer) against the random run of the same size,
    both read on every draw of the sweep."""
    from afford.io.datasets import open_dataset
    from afford.learning import LearningConfig

    ctx = context_for(seed, cache)
    out: dict[str, Any] = {}
    for name, e, r in _committed(seed, datasets):
        started = time.perf_counter()
        active = {
            "round_size": round_size,
            "pool": 2 * round_size,
            "reselect_every": 4,
            "scorer": LearningConfig(n_relevant=160, C=250.0),
        }
        paths = {
            "random": datasets[name],
            "active": ctx.dataset(e["sampler"], episodes, active=active),
        }
        explored = time.perf_counter() - started
        F = sweep_scans(name, seed, r, scans, cache)
        values = np.asarray(r["sweep"]["values"], dtype=float)
        rows = r[e["rows"]]
        res: dict[str, Any] = {"episodes": episodes, "round_size": round_size, "learner": learner}
        training = {}
        for strategy, path in paths.items():
            data = open_dataset(path)
            done = np.flatnonzero(data.done)[:episodes]
            training[strategy] = (
                np.asarray(data.features[done], dtype=np.float32),
                (np.asarray(data.outcomes)[done] == 1).astype(np.int64),
            )
        if both:  # the two runs' interactions together: is it the amount of data?
            training["random + active"] = tuple(
                np.concatenate([training["random"][k], training["active"][k]]) for k in (0, 1)
            )
        for strategy, (X, Y) in training.items():
            if learner == "hgb":
                read = draws_mae_trees(
                    rows, values, F, X, Y, e, n_relevant=trees_features, n_models=tree_models
                )
            else:
                read = draws_mae(rows, values, F, X, Y, e)
            res[strategy] = {
                **read,
                "success_rate": [round(float(s), 4) for s in Y.mean(axis=0)],
            }
            if strategy == "active" and learner == "svm":
                # The chosen rounds are enriched in failures; the first round is random, an
                # unbiased estimate of the success rate the robot can make itself. Weighting
                # each class by its random share over its active share undoes the shift.
                costs = prior_costs(Y, round_size)
                res["active_prior_corrected"] = {
                    **draws_mae(rows, values, F, X, Y, e, costs=costs),
                    "failure_weight": [round(float(c), 3) for c in costs],
                }
        res["explore_s"] = round(explored, 1)
        res["wall_s"] = round(time.perf_counter() - started, 1)
        out[name] = res
        say(f"  {name} active part: {res['wall_s']} s")
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", default="0", help="comma-separated, e.g. 0,1,2")
    parser.add_argument("--episodes", type=int, default=768)
    parser.add_argument("--scans", type=int, default=4)
    parser.add_argument("--cache", type=Path, default=Path("/tmp/afford-diagnose"))
    parser.add_argument("--parts", default="committed,training,scans,model,active")
    parser.add_argument("--subsets", default="192,384", help="learning-curve sizes")
    parser.add_argument("--round", type=int, default=128, help="active part: episodes per round")
    parser.add_argument(
        "--learner", choices=("svm", "hgb"), default="svm", help="active part: the sweep's model"
    )
    parser.add_argument(
        "--trees-features",
        type=int,
        default=None,
        help="with --learner hgb: the trees on ReliefF's N most relevant features per behaviour",
    )
    tree_models_argument(parser)
    parser.add_argument(
        "--both", action="store_true", help="active part: also train on both runs together"
    )
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    seeds = [int(s) for s in args.seeds.split(",")]
    parts = set(args.parts.split(","))
    report: dict[str, Any] = {"seeds": seeds, "episodes": args.episodes, "scans": args.scans}
    if "committed" in parts:
        report["committed"] = part_committed([0, 1, 2, 3])
    for seed in seeds:
        if not parts & {"training", "model", "scans", "active"}:
            break
        data = datasets_for(seed, args.episodes, args.cache)
        if "training" in parts:
            report.setdefault("training", {})[seed] = part_training(seed, data)
        if "scans" in parts:  # only the sweeps' scans, cached for the model part
            for name in EXPERIMENTS:
                r = load_results(name, seed)
                if r is not None:
                    sweep_scans(name, seed, r, args.scans, args.cache)
        if "model" in parts:
            report.setdefault("model", {})[seed] = part_model(
                seed,
                data,
                args.scans,
                args.cache,
                args.episodes,
                tuple(int(m) for m in args.subsets.split(",") if m),
            )
        if "active" in parts:
            report.setdefault("active", {})[seed] = part_active(
                seed,
                data,
                args.scans,
                args.cache,
                args.episodes,
                args.round,
                args.learner,
                args.trees_features,
                args.both,
                args.tree_models,
            )
    write_report(report, args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
