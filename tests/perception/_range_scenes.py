"""Analytic range images (Figure 4's surfaces), ray-cast in NumPy from the scanner geometry."""

from __future__ import annotations

import numpy as np

from afford.geometry import ScannerSpec, unit_directions

SCANNER = ScannerSpec()


def _finish(ranges: np.ndarray, scanner: ScannerSpec, noise_m: float, seed: int) -> np.ndarray:
    """Clip to the range limit (no return reads max_range_m), add noise to returns only."""
    hit = np.isfinite(ranges) & (ranges < scanner.max_range_m)
    image = np.where(hit, ranges, scanner.max_range_m)
    if noise_m:
        noise = np.random.default_rng(seed).normal(0.0, noise_m, image.shape)
        image = np.where(hit, np.clip(image + noise, 0.01, scanner.max_range_m * 0.999), image)
    return image.astype(np.float32)


def wall(
    distance_m: float, scanner: ScannerSpec = SCANNER, *, noise_m: float = 0.0, seed: int = 0
) -> np.ndarray:
    """A vertical wall facing the scanner, the plane x = ``distance_m``."""
    direction = unit_directions(scanner)
    with np.errstate(divide="ignore"):
        ranges = np.where(direction[..., 0] > 0, distance_m / direction[..., 0], np.inf)
    return _finish(ranges, scanner, noise_m, seed)


def floor(
    height_m: float, scanner: ScannerSpec = SCANNER, *, noise_m: float = 0.0, seed: int = 0
) -> np.ndarray:
    """The bare floor ``height_m`` below the scanner, the plane y = -``height_m``."""
    direction = unit_directions(scanner)
    with np.errstate(divide="ignore"):
        ranges = np.where(direction[..., 1] < 0, height_m / -direction[..., 1], np.inf)
    return _finish(ranges, scanner, noise_m, seed)


def sphere(
    centre: tuple[float, float, float],
    radius_m: float,
    scanner: ScannerSpec = SCANNER,
    *,
    noise_m: float = 0.0,
    seed: int = 0,
) -> np.ndarray:
    """A sphere: nearest root of ``|t d - c|^2 = R^2`` along each ray."""
    direction = unit_directions(scanner)
    c = np.asarray(centre, dtype=np.float64)
    b = direction @ c
    disc = b * b - (c @ c - radius_m**2)
    with np.errstate(invalid="ignore"):
        t = b - np.sqrt(disc)
    ranges = np.where((disc >= 0) & (t > 0), t, np.inf)
    return _finish(ranges, scanner, noise_m, seed)


def plane(
    normal: tuple[float, float, float],
    point: tuple[float, float, float],
    scanner: ScannerSpec = SCANNER,
    *,
    noise_m: float = 0.0,
    seed: int = 0,
) -> np.ndarray:
    """The plane through ``point`` with unit ``normal`` (on the scanner's side): ``n . p = n . p0``.

    A ray ``t d`` hits it at ``t = (n . p0) / (n . d)`` where that is positive.
    """
    direction = unit_directions(scanner)
    n = np.asarray(normal, dtype=np.float64)
    n = n / np.linalg.norm(n)
    offset = float(n @ np.asarray(point, dtype=np.float64))
    assert offset < 0, "the scanner must be on the side the normal points to"
    along = direction @ n
    with np.errstate(divide="ignore", invalid="ignore"):
        ranges = np.where(along < 0, offset / along, np.inf)
    return _finish(ranges, scanner, noise_m, seed)


def combine(*images: np.ndarray) -> np.ndarray:
    """The nearest surface of several scenes (their union, as the scanner sees it)."""
    return np.minimum.reduce(images).astype(np.float32)


def cluttered(seed: int, scanner: ScannerSpec = SCANNER) -> np.ndarray:
    """A floor, a wall, a sphere, noise and holes: a realistic test image."""
    rng = np.random.default_rng(seed)
    image = combine(
        floor(0.48, scanner, noise_m=0.003, seed=seed),
        wall(rng.uniform(2.0, 6.0), scanner, noise_m=0.003, seed=seed + 1),
        sphere(
            (rng.uniform(1.0, 3.0), rng.uniform(-0.3, 0.3), rng.uniform(-1.0, 1.0)),
            rng.uniform(0.2, 0.6),
            scanner,
            noise_m=0.003,
            seed=seed + 2,
        ),
    )
    holes = rng.random(image.shape) < 0.02
    image[holes] = rng.choice([0.0, scanner.max_range_m], size=int(holes.sum()))
    return image
