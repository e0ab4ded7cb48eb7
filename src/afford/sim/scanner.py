"""The simulated 3D laser range finder: MuJoCo ray casting with the geometry of afford.geometry."""

from __future__ import annotations

import dataclasses
import functools

import mujoco
import numpy as np

from afford.geometry import ScannerSpec, downscale, unit_directions

_WORLD_GROUPS = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint8)  # world geoms: group 0
_ROBOT_GROUPS = np.array([0, 1, 0, 0, 0, 0], dtype=np.uint8)  # robot geoms: group 1


@functools.lru_cache(maxsize=4)
def _raw_directions(spec: ScannerSpec) -> np.ndarray:
    """Unit directions of every raw ray in the scanner frame, (n_rays, 3) float64, cached."""
    return np.ascontiguousarray(unit_directions(spec, raw=True).reshape(-1, 3))


@dataclasses.dataclass(frozen=True)
class _SelfView:
    """Where the scanner's rays meet the robot's own body, in the scanner frame.

    The chassis and the wheels are rigid relative to the scanner (wheels are symmetric about
    their axles), so these distances do not depend on the robot's pose and are computed once
    per robot and scanner. Each scan then casts only the other rays at the world, and the
    robot's geoms (near the scanner, so seen under large angles) drop out of every ray test.
    """

    body_rays: np.ndarray  # indices of rays that hit the robot
    body_dist: np.ndarray  # their distances (m)
    world_rays: np.ndarray  # indices of the others
    world_dirs: np.ndarray  # (n, 3) scanner-frame directions of the others
    body_dirs: np.ndarray  # (m, 3) scanner-frame directions of the body rays


_SELF_VIEWS: dict = {}


def _self_view(world, spec: ScannerSpec) -> _SelfView:
    key = (world.robot, spec)
    view = _SELF_VIEWS.get(key)
    if view is not None:
        return view
    # A model of the robot alone, standing at the origin.
    from afford.sim.world import World

    alone = World(_EmptyScene(), robot=world.robot, sim=world.sim)
    origin, rotation = alone.scan_frame()
    directions = _raw_directions(spec)
    dist, _ = _multi_ray(alone, origin, _rotate(directions, rotation), _ROBOT_GROUPS,
                         spec.max_range_m)
    hit = dist >= 0
    body_rays = np.flatnonzero(hit)
    world_rays = np.flatnonzero(~hit)
    view = _SelfView(body_rays=body_rays, body_dist=dist[hit],
                     world_rays=world_rays,
                     world_dirs=np.ascontiguousarray(directions[world_rays]),
                     body_dirs=np.ascontiguousarray(directions[body_rays]))
    _SELF_VIEWS[key] = view
    return view


def _rotate(directions: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """``directions @ rotation.T`` without BLAS: a (n, 3) @ (3, 3) product is memory-bound, and
    BLAS threads contending with another process made it 30 x slower (docs/benchmarks.md)."""
    return np.einsum("ij,kj->ik", directions, rotation)


class _EmptyScene:
    objects = ()


def _multi_ray(world, origin: np.ndarray, directions: np.ndarray, groups: np.ndarray,
               cutoff: float) -> tuple[np.ndarray, np.ndarray]:
    """``mj_multiRay`` from ``origin``, excluding the scanner's own body, over geom ``groups``."""
    directions = np.ascontiguousarray(directions, dtype=np.float64)
    n_rays = directions.shape[0]
    dist = np.empty(n_rays)
    geom_ids = np.empty(n_rays, dtype=np.int32)
    if n_rays:
        mujoco.mj_multiRay(world.model, world.data, origin, directions.reshape(-1), groups, True,
                           world.scanner_body, geom_ids, dist, None, n_rays, cutoff)
    dist[geom_ids < 0] = -1.0
    return dist, geom_ids


def cast_rays(world, spec: ScannerSpec) -> np.ndarray:
    """Noise-free raw ranges of one full scan from the robot's current pose.

    Every ray is cast with ``mj_multiRay`` from the scan origin, excluding only the scanner's
    own body: the robot's chassis and wheels stay visible in the bottom rows, as in the paper
    (their distances come from a one-off cast at the robot alone, see ``_SelfView``; rays that
    meet the body are still cast at the world up to the body, so anything in between shows).

    Returns
    -------
    ndarray, shape spec.raw_shape, float64
        Distance to the first hit (m); exactly ``spec.max_range_m`` where nothing is hit
        within the maximum range.
    """
    view = _self_view(world, spec)
    origin, rotation = world.scan_frame()
    ranges = np.full(spec.raw_shape[0] * spec.raw_shape[1], spec.max_range_m)
    dist, _ = _multi_ray(world, origin, _rotate(view.world_dirs, rotation), _WORLD_GROUPS,
                         spec.max_range_m)
    hit = (dist >= 0) & (dist < spec.max_range_m)
    ranges[view.world_rays[hit]] = dist[hit]
    # Rays that meet the body: only something nearer than the body could change them.
    near = float(view.body_dist.max()) if view.body_dist.size else 0.0
    dist, _ = _multi_ray(world, origin, _rotate(view.body_dirs, rotation), _WORLD_GROUPS, near)
    closer = (dist >= 0) & (dist < view.body_dist)
    ranges[view.body_rays] = np.where(closer, dist, view.body_dist)
    return ranges.reshape(spec.raw_shape)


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
