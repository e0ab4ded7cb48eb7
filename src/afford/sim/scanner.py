"""The simulated 3D laser range finder: MuJoCo ray casting with the geometry of afford.geometry."""

from __future__ import annotations

import dataclasses
import functools
import math

import mujoco
import numpy as np

from afford.geometry import ScannerSpec, angles_deg, downscale, unit_directions
from afford.sim import _raykernels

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
    per robot and scanner; each scan then casts only at the world (``StaticScene``, which has
    no robot) and takes the nearer of the two for these rays.
    """

    body_rays: np.ndarray  # indices of rays that hit the robot
    body_dist: np.ndarray  # their distances (m)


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
    dist, _ = _multi_ray(
        alone, origin, _rotate(directions, rotation), _ROBOT_GROUPS, spec.max_range_m
    )
    hit = dist >= 0
    view = _SelfView(body_rays=np.flatnonzero(hit), body_dist=dist[hit])
    _SELF_VIEWS[key] = view
    return view


def _rotate(directions: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """``directions @ rotation.T`` without BLAS: a (n, 3) @ (3, 3) product is memory-bound, and
    BLAS threads contending with another process made it 30 x slower (docs/benchmarks.md)."""
    return np.einsum("ij,kj->ik", directions, rotation)


class _EmptyScene:
    objects = ()


def _multi_ray(
    world,
    origin: np.ndarray,
    directions: np.ndarray,
    groups: np.ndarray | None,
    cutoff: float,
    *,
    bodyexclude: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """``mj_multiRay`` from ``origin`` over geom ``groups``, excluding ``bodyexclude`` (by
    default the scanner's own body)."""
    directions = np.ascontiguousarray(directions, dtype=np.float64)
    n_rays = directions.shape[0]
    dist = np.empty(n_rays)
    geom_ids = np.empty(n_rays, dtype=np.int32)
    if n_rays:
        exclude = world.scanner_body if bodyexclude is None else bodyexclude
        mujoco.mj_multiRay(
            world.model,
            world.data,
            origin,
            directions.reshape(-1),
            groups,
            True,
            exclude,
            geom_ids,
            dist,
            None,
            n_rays,
            cutoff,
        )
    dist[geom_ids < 0] = -1.0
    return dist, geom_ids


#: The geom group the closed-form boxes are moved to in a static copy, so that ``mj_multiRay``
#: leaves them out (:data:`_WITHOUT_CLOSED_FORM` is its group mask).
_CLOSED_FORM_GROUP = 5
_WITHOUT_CLOSED_FORM = np.array([1, 1, 1, 1, 1, 0], dtype=np.uint8)


class StaticScene:
    """The scene as it stands at the scan, for ray casting: a static copy without the robot.

    MuJoCo tests a ray against each body's bounding sphere before its geoms, so in the physics
    model every ray pays for the robot's seven bodies and each free object's body; here all
    geoms sit in the world body. Built by the same spec-building functions as the world
    (:meth:`World.static_copy`), so the geoms are the same.

    Parameters
    ----------
    world : afford.sim.world.World
    closed_form_boxes : bool
        Intersect every box object (walls, furniture parts, boxes; not the floor's boxes) in
        closed form (:func:`afford.sim._raykernels.box_ranges`, MuJoCo's own ``ray_box``
        arithmetic) instead of casting the rays that may meet them with ``mj_multiRay``. The
        ranges are the same; a room's walls, whose bounds take in nearly every ray, then cost
        a few milliseconds instead of tens. Off by default, so existing scans keep their exact
        path.

    A kept copy follows the world's free objects with :meth:`update` (no recompiling): the
    ranges are then exactly those of a freshly built copy (tests/sim/test_scanner.py).
    """

    def __init__(self, world, *, closed_form_boxes: bool = False) -> None:
        self.model = world.static_copy().compile()
        self.data = mujoco.MjData(self.model)
        mujoco.mj_kinematics(self.model, self.data)
        model, data = self.model, self.data
        names = [model.geom(g).name for g in range(model.ngeom)]
        # Floor tops ("floor", "floor<k>"), what lies under the floor ("gap<k>_bottom", only
        # reachable through a trench) and the objects, which are culled by bounding spheres.
        tops = [g for g, n in enumerate(names) if n.startswith("floor")]
        objects = [
            g for g, n in enumerate(names) if not (n.startswith("floor") or n.startswith("gap"))
        ]
        self.plane = False
        self.floor_top = 0.0
        self.rects = np.zeros((0, 6))
        self.usable_floor = bool(tops)
        if len(tops) == 1 and model.geom_type[tops[0]] == mujoco.mjtGeom.mjGEOM_PLANE:
            g = tops[0]
            flat = np.allclose(data.geom_xmat[g], np.eye(3).ravel(), atol=0.0)
            self.plane = flat and model.geom_size[g][0] <= 0 and model.geom_size[g][1] <= 0
            self.floor_top = float(data.geom_xpos[g][2])
            self.usable_floor = self.plane
        elif tops:
            rects, heights = [], []
            for g in tops:
                mat = data.geom_xmat[g].reshape(3, 3)
                if model.geom_type[g] != mujoco.mjtGeom.mjGEOM_BOX or mat[2, 2] != 1.0:
                    self.usable_floor = False
                    break
                size = model.geom_size[g]
                heights.append(data.geom_xpos[g][2] + size[2])
                # The box's x axis in the floor plane: cos and sin of its yaw.
                rects.append(
                    (
                        data.geom_xpos[g][0],
                        data.geom_xpos[g][1],
                        size[0],
                        size[1],
                        mat[0, 0],
                        mat[1, 0],
                    )
                )
            if self.usable_floor and np.ptp(heights) < 1e-9:
                self.floor_top = float(np.max(heights))
                self.rects = np.array(rects)
            else:
                self.usable_floor = False
        #: The object geoms in closed form (boxes), and those cast with ``mj_multiRay``.
        self.box_geoms = np.zeros(0, dtype=int)
        self.cast_groups = None
        if closed_form_boxes:
            box_type = mujoco.mjtGeom.mjGEOM_BOX
            self.box_geoms = np.array(
                [g for g in objects if model.geom_type[g] == box_type], dtype=int
            )
            objects = [g for g in objects if model.geom_type[g] != box_type]
            model.geom_group[self.box_geoms] = _CLOSED_FORM_GROUP
            self.cast_groups = _WITHOUT_CLOSED_FORM
        self._cast_geoms = np.array(objects, dtype=int)
        # The boxes' half-sizes (their geom frame): fixed, unlike their poses.
        self.box_size = np.ascontiguousarray(model.geom_size[self.box_geoms].reshape(-1, 3))
        # The frozen free objects: static geom and the world's body of the same name.
        self._world_model = world.model
        self._free = [
            (model.geom(name).id, world.model.body(name).id) for name in world.free_object_poses()
        ]
        self._root_opened = False
        self._bound()

    def _bound(self) -> None:
        """The bounds of the objects from the geoms' current world poses."""
        model, data = self.model, self.data
        # Bounds of each object geom: the box MuJoCo keeps for it (geom_aabb, in the geom
        # frame), so meshes are bounded as tightly as primitives, and the sphere around it.
        self.centres, self.box_axes, self.box_half = _bounds(model, data, self._cast_geoms)
        self.sphere_radii = np.sqrt(np.sum(self.box_half**2, axis=1))
        boxes = self.box_geoms
        self.box_centres, self.box_box_axes, self.box_box_half = _bounds(model, data, boxes)
        self.box_pos = np.ascontiguousarray(data.geom_xpos[boxes].reshape(-1, 3))
        self.box_mat = np.ascontiguousarray(data.geom_xmat[boxes].reshape(-1, 9))

    def update(self, world) -> None:
        """Move the frozen free objects to where they stand now in ``world`` (the world this
        copy was built from), in place: the same geom frames as a freshly compiled copy."""
        if world.model is not self._world_model:
            raise ValueError("a StaticScene follows only the world it was built from")
        model = self.model
        for geom, body in self._free:
            model.geom_pos[geom] = world.data.xpos[body]
            model.geom_quat[geom] = world.data.xquat[body]
            model.geom_sameframe[geom] = _same_frame(model.geom_pos[geom], model.geom_quat[geom])
        if not self._root_opened:
            # mj_multiRay first tests a ray against the bounding sphere of the world body's
            # geoms, computed when compiling; once objects move it may no longer hold them. A
            # sphere around everything only lets through rays that then miss every geom.
            root = model.body_bvhadr[0]
            if root >= 0:
                model.bvh_aabb[root] = (0.0, 0.0, 0.0, 1e10, 1e10, 1e10)
            self._root_opened = True
        mujoco.mj_kinematics(model, self.data)
        self._bound()


#: The compiler's tolerance (``kFrameEps``) within which a geom's frame counts as its body's.
_FRAME_EPS = 1e-6


def _same_frame(pos: np.ndarray, quat: np.ndarray) -> int:
    """The ``geom_sameframe`` the compiler gives a world-body geom at ``pos``, ``quat``.

    A frame within ``kFrameEps`` of the body's is taken as the body's: kinematics then copies
    the body's frame (a box tilted by 1e-7 rad stands upright). A kept copy must make the same
    choice as a fresh compile to cast the same ranges.
    """
    q = [float(v) for v in quat]
    unturned = all(abs(v) < _FRAME_EPS for v in q[1:]) and (
        abs(q[0] - 1) < _FRAME_EPS or abs(q[0] + 1) < _FRAME_EPS
    )
    if not unturned:
        return int(mujoco.mjtSameFrame.mjSAMEFRAME_NONE)
    if all(abs(float(v)) < _FRAME_EPS for v in pos):
        return int(mujoco.mjtSameFrame.mjSAMEFRAME_BODY)
    return int(mujoco.mjtSameFrame.mjSAMEFRAME_BODYROT)


def _bounds(model, data, geoms: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World-frame bounding boxes of ``geoms``: centres (k, 3), axes as columns (k, 3, 3) and
    half-sizes (k, 3), from MuJoCo's ``geom_aabb``."""
    geoms = np.asarray(geoms, dtype=int)
    aabb = model.geom_aabb[geoms].reshape(-1, 6)
    mats = data.geom_xmat[geoms].reshape(-1, 3, 3)
    centres = data.geom_xpos[geoms].reshape(-1, 3) + np.einsum("kij,kj->ki", mats, aabb[:, :3])
    return centres, np.ascontiguousarray(mats), np.ascontiguousarray(aabb[:, 3:])


@functools.lru_cache(maxsize=4)
def _grid(spec: ScannerSpec) -> tuple[np.ndarray, np.ndarray, float, float]:
    """sin and cos of each raw row's pitch, and alpha of column 0 and its step (rad)."""
    alpha_deg, beta_deg = angles_deg(spec, raw=True)
    beta = np.deg2rad(beta_deg)
    alpha = np.deg2rad(alpha_deg)
    step = (alpha[-1] - alpha[0]) / (alpha.size - 1) if alpha.size > 1 else -1.0
    return np.sin(beta), np.cos(beta), float(alpha[0]), float(step)


def _in_scanner_frame(
    centres: np.ndarray, axes: np.ndarray, origin: np.ndarray, rotation: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """World-frame bounds in the scanner frame: centres ``R^T (c - o)`` (k, 3) and axes
    ``R^T A`` (k, 3, 3), contiguous for the kernels."""
    local = np.einsum("ji,kj->ki", rotation, centres - origin)
    return local, np.ascontiguousarray(np.einsum("ji,kjl->kil", rotation, axes))


def culled_candidates(
    frozen: StaticScene, origin: np.ndarray, rotation: np.ndarray, spec: ScannerSpec
) -> np.ndarray:
    """Rays that could meet an object, (n_rays,) bool (see ``_raykernels.candidate_mask``)."""
    mask = np.zeros(spec.raw_shape, dtype=bool)
    sin_b, cos_b, alpha0, alpha_step = _grid(spec)
    centres, axes = _in_scanner_frame(frozen.centres, frozen.box_axes, origin, rotation)
    _raykernels.candidate_mask(
        sin_b,
        cos_b,
        alpha0,
        alpha_step,
        centres,
        frozen.sphere_radii,
        axes,
        frozen.box_half,
        mask,
    )
    return mask.reshape(-1)


def floor_ranges(
    frozen: StaticScene,
    origin: np.ndarray,
    rotation: np.ndarray,
    spec: ScannerSpec,
    mask: np.ndarray,
) -> np.ndarray:
    """Ranges of the rays not in ``mask``: the floor in closed form, or no return. Rays whose
    floor point is not certainly solid are added to ``mask`` (all of them when the floor is
    not flat)."""
    ranges = np.empty(mask.shape[0])
    # From below the floor's top (fallen into a trench) the closed form does not hold.
    if frozen.usable_floor and origin[2] > frozen.floor_top + 1e-3:
        _raykernels.floor_ranges(
            _raw_directions(spec),
            np.ascontiguousarray(rotation),
            origin,
            frozen.floor_top,
            frozen.plane,
            frozen.rects,
            spec.max_range_m,
            mask,
            ranges,
        )
    else:
        mask[:] = True
    return ranges


def cast_candidates(
    frozen: StaticScene,
    origin: np.ndarray,
    rotation: np.ndarray,
    spec: ScannerSpec,
    mask: np.ndarray,
    ranges: np.ndarray,
) -> None:
    """Cast the rays in ``mask`` with ``mj_multiRay`` in the static copy, into ``ranges`` (the
    closed-form boxes left out)."""
    cast = np.flatnonzero(mask)
    if cast.size:
        directions = _rotate(_raw_directions(spec)[cast], rotation)
        groups = frozen.cast_groups
        dist, _ = _multi_ray(frozen, origin, directions, groups, math.inf, bodyexclude=-1)
        ranges[cast] = np.where((dist >= 0) & (dist < spec.max_range_m), dist, spec.max_range_m)


def cast_boxes(
    frozen: StaticScene,
    origin: np.ndarray,
    rotation: np.ndarray,
    spec: ScannerSpec,
    ranges: np.ndarray,
) -> None:
    """Lower ``ranges`` where a closed-form box of ``frozen`` is nearer (none: nothing to do)."""
    if not frozen.box_geoms.size:
        return
    sin_b, cos_b, alpha0, alpha_step = _grid(spec)
    centres, axes = _in_scanner_frame(frozen.box_centres, frozen.box_box_axes, origin, rotation)
    _raykernels.box_ranges(
        sin_b,
        cos_b,
        alpha0,
        alpha_step,
        centres,
        axes,
        frozen.box_box_half,
        frozen.box_pos,
        frozen.box_mat,
        frozen.box_size,
        origin,
        _raw_directions(spec),
        np.ascontiguousarray(rotation),
        ranges,
    )


def cast_rays(
    world, spec: ScannerSpec, *, method: str = "culled", static: StaticScene | None = None
) -> np.ndarray:
    """Noise-free raw ranges of one full scan from the robot's current pose.

    Every ray sees what ``mj_multiRay`` from the scan origin sees, excluding only the
    scanner's own body: the robot's chassis and wheels stay visible in the bottom rows, as in
    the paper (their distances come from a one-off cast at the robot alone, see
    ``_SelfView``).

    Parameters
    ----------
    world : afford.sim.world.World
    spec : ScannerSpec
    method : {"culled", "plain"}
        ``"culled"`` (the default) casts with ``mj_multiRay`` only the rays that could meet an
        object (by its bounding sphere and box) in a static copy of the scene, and intersects
        the others with the flat floor in closed form (MuJoCo's plane formula). ``"plain"``
        casts every ray at the physics model. Both give the same ranges (to rounding, ~3e-15 m;
        tests/sim/test_scanner.py); the first is about 7 x faster (docs/benchmarks.md).
    static : StaticScene, optional
        The static copy to cast in (``"culled"`` only): one kept across the scans of a world
        (navigation) is brought up to date here (:meth:`StaticScene.update`) instead of a new
        copy being compiled, with the same ranges; its ``closed_form_boxes`` choice holds. By
        default a fresh copy without closed-form boxes, as ever.

    Returns
    -------
    ndarray, shape spec.raw_shape, float64
        Distance to the first hit (m); exactly ``spec.max_range_m`` where nothing is hit
        within the maximum range.
    """
    if method not in ("culled", "plain"):
        raise ValueError(f"method must be 'culled' or 'plain', got {method!r}")
    if static is not None and method != "culled":
        raise ValueError("a static copy is cast in only by the 'culled' method")
    origin, rotation = world.scan_frame()
    n_rays = spec.raw_shape[0] * spec.raw_shape[1]
    directions = _raw_directions(spec)
    if method == "plain":
        ranges = np.full(n_rays, spec.max_range_m)
        dist, _ = _multi_ray(world, origin, _rotate(directions, rotation), None, spec.max_range_m)
        hit = (dist >= 0) & (dist < spec.max_range_m)
        ranges[hit] = dist[hit]
        return ranges.reshape(spec.raw_shape)
    view = _self_view(world, spec)
    if static is None:
        frozen = StaticScene(world)
    else:
        static.update(world)
        frozen = static
    mask = culled_candidates(frozen, origin, rotation, spec)
    ranges = floor_ranges(frozen, origin, rotation, spec, mask)
    cast_candidates(frozen, origin, rotation, spec, mask, ranges)
    cast_boxes(frozen, origin, rotation, spec, ranges)
    # Rays that meet the robot's own body: the nearer of the body and the world.
    ranges[view.body_rays] = np.minimum(ranges[view.body_rays], view.body_dist)
    return ranges.reshape(spec.raw_shape)


def add_noise(raw_m: np.ndarray, spec: ScannerSpec, rng: np.random.Generator) -> np.ndarray:
    """Add seeded Gaussian range noise to the returns; no-return rays stay at the maximum range.

    One standard-normal draw (float32) per return, in C order, scaled by
    ``spec.noise_sigma_m``. A return is clipped into ``[0, c]``, ``c`` the largest float32
    below ``max_range_m``, so that neither the noise nor the float32 images ever turn a return
    into a no-return (or a negative range).
    """
    noisy = np.array(raw_m, dtype=np.float64, copy=True, order="C")
    max_range = float(spec.max_range_m)
    ceiling = float(np.nextafter(np.float32(max_range), np.float32(0.0)))
    if spec.noise_sigma_m > 0:
        n_returns = int(np.count_nonzero(noisy < max_range))
        noise = rng.standard_normal(n_returns, dtype=np.float32)
    else:
        noise = np.zeros(0, dtype=np.float32)
    _raykernels.add_noise_inplace(noisy, noise, float(spec.noise_sigma_m), max_range, ceiling)
    return noisy


def scan(
    world,
    spec: ScannerSpec | None = None,
    *,
    rng: np.random.Generator | None = None,
    seed: int | None = None,
    raw: bool = False,
) -> np.ndarray:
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
