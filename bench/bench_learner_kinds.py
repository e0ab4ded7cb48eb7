"""One navigation decision's prediction, ``svm`` model against ``hgb`` model, in one run.

Run: ``python bench/bench_learner_kinds.py [--episodes 600] [--repeats 50] [--json]``

One core (``OMP_NUM_THREADS=1``, numba one thread). Both kinds are fitted on the same
synthetic 3900-feature training set (``--episodes`` rows, each behaviour leaning on the
distance features of a different band of cells, as in ``bench_svm.py``): the paper's
``svm`` (n = 320, C = 250) and ``hgb`` (:class:`afford.learning.BoostingConfig`'s defaults:
at most 200 trees, learning rate 0.1, early stopping). Then, on a 360 x 360 range image, the
paths a navigation step's prediction can take, the two kinds interleaved call by call
(median and best of ``--repeats`` calls, milliseconds):

* ``predict_image``: the features the model reads (the union of its behaviours'), then the
  seven margins: what ``afford navigate`` runs;
* all 3900 features (``extract_features``), then ``decision_function`` on them;
* the seven predictions alone on a precomputed feature row.

The issue's goal: a whole decision (scan, features, seven predictions, choice) within 60 ms
on one core; ``bench_navigation_step.py`` times the scan and the choice.
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from afford import versions  # noqa: E402
from afford.geometry import ScannerSpec  # noqa: E402
from afford.learning import (  # noqa: E402
    AffordanceModel,
    BoostedAffordanceModel,
    BoostingConfig,
    LearningConfig,
)
from afford.perception import FeatureConfig, extract_features  # noqa: E402
from afford.validation import to_dict  # noqa: E402


def training_set(n: int, seed: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """(n, 3900) float32 features uniform in [0, 1) and (n, 7) 0/1 outcomes."""
    rng = np.random.default_rng(seed)
    X = rng.random((n, 3900)).astype(np.float32)
    Y = np.zeros((n, 7), np.int8)
    for b in range(7):
        columns = np.arange(b * 39, 3900, 39 * 7)[:20]
        score = X[:, columns].sum(axis=1) + rng.normal(0, 0.5, n)
        Y[:, b] = score > np.median(score)
    return X, Y


def fit_both(n: int) -> dict[str, tuple[object, float]]:
    """Both kinds on the same data, and the seconds each fit took."""
    X, Y = training_set(n)
    perception = {"feature_config": to_dict(FeatureConfig()), "scanner": to_dict(ScannerSpec())}
    out = {}
    for name, make in (
        ("svm", lambda: AffordanceModel(LearningConfig(n_iterations=300), **perception)),
        ("hgb", lambda: BoostedAffordanceModel(BoostingConfig(), n_threads=1, **perception)),
    ):
        start = time.perf_counter()
        model = make().fit(X, Y)
        out[name] = (model, time.perf_counter() - start)
    return out


def timings(models: dict[str, object], image: np.ndarray, repeats: int) -> dict[str, dict]:
    """Median and best milliseconds of each path of each model, interleaved call by call."""
    full = extract_features(image)[None, :]
    paths = {}
    for name, model in models.items():
        paths[f"{name}: predict_image ({model.union_features_.size} features + 7 predictions)"] = (
            lambda model=model: model.predict_image(image, return_margins=True)
        )
        paths[f"{name}: all 3900 features + 7 predictions"] = lambda model=model: (
            model.decision_function(extract_features(image)[None, :])
        )
        paths[f"{name}: the 7 predictions alone"] = lambda model=model: model.decision_function(
            full
        )
    for call in paths.values():
        call()  # first calls (numba's cache, NumPy's buffers) are not per decision
    times: dict[str, list[float]] = {label: [] for label in paths}
    for _ in range(repeats):
        for label, call in paths.items():
            start = time.perf_counter()
            call()
            times[label].append(time.perf_counter() - start)
    return {
        label: {"median_ms": 1e3 * float(np.median(t)), "best_ms": 1e3 * float(np.min(t))}
        for label, t in times.items()
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=600)
    parser.add_argument("--repeats", type=int, default=50)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    fitted = fit_both(args.episodes)
    models = {name: model for name, (model, _) in fitted.items()}
    rng = np.random.default_rng(1)
    image = np.linspace(0.8, 6.0, 360)[:, None] + 0.05 * rng.standard_normal((360, 360))
    image = image.astype(np.float32)
    # The kinds agree with themselves: the economy path is the full one, exactly.
    for model in models.values():
        margins = model.predict_image(image, return_margins=True)[1]
        assert np.array_equal(margins, model.decision_function(extract_features(image)[None])[0])
    report = {
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores",
        "versions": versions(),
        "episodes": args.episodes,
        "fit_s": {name: round(seconds, 2) for name, (_, seconds) in fitted.items()},
        "hgb_trees": models["hgb"].n_trees_.tolist(),
        "features_read": {name: int(m.union_features_.size) for name, m in models.items()},
        "timings": timings(models, image, args.repeats),
    }
    if args.json:
        print(json.dumps(report, indent=2))
        return
    print(f"Machine: {report['machine']}; one core; {args.episodes} training episodes")
    print(f"fit (s): {report['fit_s']}; hgb trees per behaviour: {report['hgb_trees']}")
    print()
    print("| path (one core) | median (ms) | best (ms) |\n|---|---:|---:|")
    for label, t in report["timings"].items():
        print(f"| {label} | {t['median_ms']:.2f} | {t['best_ms']:.2f} |")


if __name__ == "__main__":
    main()
