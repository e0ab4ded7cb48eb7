"""Linear SVM per behaviour: libsvm against liblinear, and prediction latency, in one run.

Part 1, a behaviour-sized problem: 5000 x 320 min-max features (what ReliefF hands the SVM),
C = 250, labels from a planted linear rule with 13 % of them flipped (the paper's clutter data
are noisy); fit on 4000, held-out accuracy on 1000.

Part 2, ``AffordanceModel.predict_image`` against the full path (all 3900 features, then
``predict``) on a 360 x 360 range image, for a model with 320 features per behaviour.

    python bench/bench_svm.py              # both solvers (libsvm takes minutes)
    python bench/bench_svm.py --no-libsvm  # liblinear only
"""

from __future__ import annotations

import argparse
import os
import platform
import time
import warnings

import numpy as np


def behaviour_problem(n: int, d: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    X = rng.random((n, d))
    w = np.zeros(d)
    w[:40] = rng.normal(0.0, 1.0, 40)
    w[40:120] = rng.normal(0.0, 0.2, 80)  # weakly relevant, as most selected features are
    score = X @ w
    y = (score > np.median(score)).astype(np.int64)
    flip = rng.random(n) < 0.13
    y[flip] = 1 - y[flip]
    return X, y


def time_fit(make, X, y, Xt, yt):
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = make().fit(X, y)
    seconds = time.perf_counter() - start
    converged = not any("converge" in str(w.message).lower() for w in caught)
    return seconds, float(model.score(Xt, yt)), converged


def svm_table(args) -> None:
    from sklearn.svm import SVC, LinearSVC

    X, y = behaviour_problem(args.n, args.d)
    split = int(0.8 * args.n)
    data = (X[:split], y[:split], X[split:], y[split:])
    rows = [
        (
            "liblinear: LinearSVC(dual=False), squared hinge, primal",
            time_fit(lambda: LinearSVC(C=args.C, dual=False), *data),
        )
    ]
    rows.append(
        (
            "liblinear: LinearSVC(dual=True), hinge",
            time_fit(lambda: LinearSVC(C=args.C, loss="hinge", dual=True), *data),
        )
    )
    if not args.no_libsvm:
        rows.append(
            (
                "libsvm: SVC(kernel='linear')",
                time_fit(lambda: SVC(kernel="linear", C=args.C, cache_size=1000), *data),
            )
        )
    base = rows[-1][1][0] if not args.no_libsvm else None
    print(f"### SVM fit: {split} x {args.d} training, {args.n - split} held out, C = {args.C:g}")
    print()
    print("| solver | fit (s) | held-out accuracy | converged | vs libsvm |")
    print("|---|---:|---:|---|---:|")
    for name, (seconds, accuracy, converged) in rows:
        ratio = (
            "" if base is None else f"{base / seconds:.0f} x faster" if seconds < base else "1 x"
        )
        print(
            f"| {name} | {seconds:.2f} | {accuracy:.3f} | {'yes' if converged else 'no'} "
            f"| {ratio} |"
        )
    print()


def latency_table(args) -> None:
    from afford.geometry import ScannerSpec
    from afford.learning import AffordanceModel, LearningConfig
    from afford.perception import FeatureConfig, extract_features
    from afford.validation import to_dict

    rng = np.random.default_rng(1)
    X = rng.random((600, 3900)).astype(np.float32)
    Y = np.zeros((600, 7), np.int8)
    for b in range(7):
        # Each behaviour leans on the distance features of a different band of cells, so the
        # union of the seven selections is a realistic mix rather than all 3900.
        columns = np.arange(b * 39, 3900, 39 * 7)[:20]
        score = X[:, columns].sum(axis=1) + rng.normal(0, 0.5, 600)
        Y[:, b] = score > np.median(score)
    model = AffordanceModel(
        LearningConfig(n_relevant=320, C=250.0, n_iterations=300),
        feature_config=to_dict(FeatureConfig()),
        scanner=to_dict(ScannerSpec()),
    ).fit(X, Y)
    image = np.linspace(0.8, 6.0, 360)[:, None] + 0.05 * rng.standard_normal((360, 360))
    image = image.astype(np.float32)

    def full() -> np.ndarray:
        return model.predict(extract_features(image)[None, :])[0] == 1

    def economy() -> np.ndarray:
        return model.predict_image(image)

    assert np.array_equal(full(), economy())
    results = {}
    for name, call in (
        ("full: extract_features (3900) + predict", full),
        (f"economy: predict_image ({model.union_features_.size} features)", economy),
    ):
        call()
        times = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            call()
            times.append(time.perf_counter() - start)
        results[name] = (float(np.median(times)), float(np.min(times)))
    start = time.perf_counter()
    features = extract_features(image)[None, :]
    for _ in range(args.repeats):
        model.decision_function(features)
    svm_only = (time.perf_counter() - start) / args.repeats
    print("### Prediction from a 360 x 360 range image, seven behaviours, 320 features each")
    print()
    print("| path | median (ms) | best (ms) |")
    print("|---|---:|---:|")
    for name, (median, best) in results.items():
        print(f"| {name} | {1e3 * median:.2f} | {1e3 * best:.2f} |")
    print(f"| the seven SVMs alone (decision_function) | {1e3 * svm_only:.3f} | |")
    print()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=5000)
    parser.add_argument("--d", type=int, default=320)
    parser.add_argument("--C", type=float, default=250.0)
    parser.add_argument("--no-libsvm", action="store_true")
    parser.add_argument("--repeats", type=int, default=50)
    args = parser.parse_args()
    print(f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores")
    print()
    svm_table(args)
    latency_table(args)


if __name__ == "__main__":
    main()
