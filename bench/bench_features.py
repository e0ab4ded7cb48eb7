"""Feature extraction speed: fast (numba) vs the plain NumPy oracle vs the economy path.

Run:  python bench/bench_features.py [--repeats 200]

All variants run side by side in one process on the same 360 x 360 image (an analytic scene: a
floor, a wall, a box-like slab and a sphere, 3 mm noise), one thread. Prints a Markdown table:
median and best time per image and the ratio to the full fast path. The economy selections:

* "10 % clustered": all 39 features of the 10 cells nearest the image centre (390 = 10 %),
  like the relevant features of the go-forward behaviour (Figure 8, Table 4); also 5 and 20
  cells. The cost follows the image area the cells cover (the fine cells visited): the four
  layers overlap, so 10 cells cover 18 of the 100 fine cells, which bounds the gain at 5.6 x;
* "10 % random": 390 indices drawn uniformly (they touch nearly every cell: no saving);
* "distance only": the 300 distance features (no normals at all).

The plain NumPy oracle is the tests' own (``tests/perception/reference_features.py``, imported
from there, not copied): it is written from the paper's definitions and shares no code with
``afford.perception``; the bench checks that it gives the same vector before timing it.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from afford.geometry import ScannerSpec, unit_directions  # noqa: E402
from afford.perception import FeatureExtractor, feature_table  # noqa: E402

# The oracle lives with the tests it serves.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "perception"))
import reference_features  # noqa: E402


def scene(scanner: ScannerSpec, seed: int = 0) -> np.ndarray:
    """Floor 0.48 m below, a wall 4 m ahead, a slab and a sphere; noise on returns."""
    d = unit_directions(scanner)
    with np.errstate(divide="ignore", invalid="ignore"):
        floor = np.where(d[..., 1] < 0, 0.48 / -d[..., 1], np.inf)
        wall = np.where(d[..., 0] > 0, 4.0 / d[..., 0], np.inf)
        slab = np.where((d[..., 0] > 0), 1.8 / d[..., 0], np.inf)  # a box front at 1.8 m
        hit = slab * d[..., 2]
        slab = np.where((hit > -0.9) & (hit < -0.2) & (slab * d[..., 1] < 0.0), slab, np.inf)
        c = np.array([2.2, -0.1, 0.8])
        b = d @ c
        disc = b * b - (c @ c - 0.35**2)
        ball = np.where(disc >= 0, b - np.sqrt(np.maximum(disc, 0)), np.inf)
    ranges = np.minimum.reduce([floor, wall, slab, ball])
    returns = ranges < scanner.max_range_m
    noise = np.random.default_rng(seed).normal(0.0, 0.003, ranges.shape)
    image = np.where(returns, ranges + noise, scanner.max_range_m)
    return image.astype(np.float32)


def central_cells_selection(n_cells: int = 10) -> np.ndarray:
    """All features of the ``n_cells`` cells (over all layers) nearest the image centre."""
    table = feature_table()
    cells = np.unique(table["cell"])
    first = np.searchsorted(table["cell"], cells)
    centre_r = (table["row0"][first] + table["row1"][first]) / 2
    centre_c = (table["col0"][first] + table["col1"][first]) / 2
    nearest = cells[np.argsort(np.hypot(centre_r - 180, centre_c - 180), kind="stable")[:n_cells]]
    return np.flatnonzero(np.isin(table["cell"], nearest))


def timed(fn, image: np.ndarray, repeats: int) -> tuple[float, float]:
    """(median, best) seconds per call after warm-up."""
    for _ in range(3):
        fn(image)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn(image)
        times.append(time.perf_counter() - start)
    return float(np.median(times)), float(np.min(times))


def machine() -> str:
    model = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as info:
            for line in info:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return f"{model}, {os.cpu_count()} cores, load average {load:.2f} at start"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200)
    args = parser.parse_args()
    scanner = ScannerSpec()
    image = scene(scanner)
    table = feature_table()
    rng = np.random.default_rng(0)
    selections = {
        "full (numba)": None,
        "economy: 10 % clustered (390: 10 central cells)": central_cells_selection(10),
        "economy: 5 % clustered (195: 5 central cells)": central_cells_selection(5),
        "economy: 20 % clustered (780: 20 central cells)": central_cells_selection(20),
        "economy: 10 % random (390)": np.sort(rng.choice(table.size, 390, replace=False)),
        "economy: distance only (300)": np.flatnonzero(table["group"] == "distance"),
    }
    full = FeatureExtractor(scanner=scanner)(image)
    rows = []
    for name, select in selections.items():
        extractor = FeatureExtractor(scanner=scanner, select=select)
        if select is not None:
            assert np.array_equal(extractor(image), full[select])
        median, best = timed(extractor, image, args.repeats)
        visited = extractor.fine_cells_visited
        rows.append((name, median, best, f"{visited['distance']} / {visited['normals']}"))
    oracle = reference_features.features(image)
    assert np.array_equal(oracle, full)
    median, best = timed(reference_features.features, image, max(5, args.repeats // 20))
    rows.insert(1, ("plain NumPy oracle (tests)", median, best, "all (whole image)"))

    base = rows[0][1]
    print(
        f"Machine: {machine()}; Python {platform.python_version()}, NumPy {np.__version__}, "
        f"one thread, {args.repeats} repeats.\n"
    )
    print("| variant | median ms | best ms | median vs full | fine cells: distance / normals |")
    print("|---|---:|---:|---:|---|")
    for name, median, best, visited in rows:
        print(
            f"| {name} | {1e3 * median:.2f} | {1e3 * best:.2f} | "
            f"{base / median:.2f} x | {visited} |"
        )


if __name__ == "__main__":
    main()
