"""The simulated 3D laser range finder: MuJoCo ray casting with the geometry of afford.geometry."""

from __future__ import annotations

import functools

import mujoco
import numpy as np

from afford.geometry import ScannerSpec, downscale, unit_directions


@functools.lru_cache(maxsize=4)
def _raw_directions(spec: ScannerSpec) -> np.ndarray:
    """Unit directions of every raw ray in the scanner frame, (n_rays, 3) float64, cached."""
    return np.ascontiguousarray(unit_directions(spec, raw=True).reshape(-1, 3))


def cast_rays(world, spec: ScannerSpec) -> np.ndarray:
    """Noise-free raw ranges of one full scan from the robot's current pose.

    Every ray is cast with ``mj_multiRay`` from the scan origin, excluding only the scanner's
    own body: the robot's chassis stays visible in the bottom rows, as in the paper.

    Returns
    -------
    ndarray, shape spec.raw_shape, float64
        Distance to the first hit (m); exactly ``spec.max_range_m`` where nothing is hit
        within the maximum range.
    """
    origin, rotation = world.scan_frame()
    directions = _raw_directions(spec) @ rotation.T
    n_rays = directions.shape[0]
    dist = np.empty(n_rays)
    geom_ids = np.empty(n_rays, dtype=np.int32)
    mujoco.mj_multiRay(world.model, world.data, origin, directions.reshape(-1), None, True,
                       world.scanner_body, geom_ids, dist, None, n_rays, spec.max_range_m)
    no_return = (geom_ids < 0) | (dist < 0) | (dist >= spec.max_range_m)
    dist[no_return] = spec.max_range_m
    return dist.reshape(spec.raw_shape)


def add_noise(raw_m: np.ndarray, spec: ScannerSpec, rng: np.random.Generator) -> np.ndarray:
    """Add seeded Gaussian range noise to the returns; no-return rays stay at the maximum range.

    A noisy return is clipped into ``[0, max_range_m)`` so that noise never turns a return into
    a no-return (or a negative range).
    """
    noisy = np.array(raw_m, dtype=np.float64, copy=True)
    returns = noisy < spec.max_range_m
    if spec.noise_sigma_m > 0:
        noise = rng.normal(0.0, spec.noise_sigma_m, size=noisy.shape)
        noisy[returns] += noise[returns]
        ceiling = np.nextafter(spec.max_range_m, 0.0)
        noisy[returns] = np.clip(noisy[returns], 0.0, ceiling)
    return noisy


def scan(world, spec: ScannerSpec | None = None, *, rng: np.random.Generator | None = None,
         seed: int | None = None, raw: bool = False) -> np.ndarray:
    """One 3D scan from the robot's current pose.

    Parameters
    ----------
    world : afford.sim.world.World
    spec : ScannerSpec, optional
        Scanner geometry and noise (the paper's by default).
    rng, seed : optional
        Source of the range noise: a Generator, or a seed for one. Neither: seed 0.
    raw : bool
        Return the raw ``720 x 720`` scan instead of the ``360 x 360`` down-scaled image.

    Returns
    -------
    ndarray, float32, shape spec.image_shape (or spec.raw_shape if ``raw``)
        Ranges in metres; ``max_range_m`` marks no return.
    """
    spec = spec or ScannerSpec()
    if rng is None:
        rng = np.random.default_rng(0 if seed is None else seed)
    noisy = add_noise(cast_rays(world, spec), spec, rng)
    if raw:
        return noisy.astype(np.float32)
    return downscale(noisy, spec)
