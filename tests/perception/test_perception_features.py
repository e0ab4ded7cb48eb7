"""Feature values: analytic surfaces (Figure 4), hand-computed distances, conventions, invalid
pixels, determinism, the plain NumPy oracle (reference_features.py), perceptual economy, 0.2.0's
stored features and bad input."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import reference_features as reference
import zarr
from _range_scenes import SCANNER, cluttered, combine, floor, plane, sphere, wall
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from afford.config import from_dict
from afford.errors import InputError
from afford.geometry import ScannerSpec, angles_deg, points, unit_directions, valid_mask
from afford.perception import (
    FeatureConfig,
    FeatureExtractor,
    direction_bins,
    extract_features,
    feature_index,
    feature_table,
    normal_angles,
)

V020_DATASET = Path(__file__).resolve().parents[1] / "fixtures" / "v020" / "clutter4.zarr"

MAX = np.float32(SCANNER.max_range_m)
THETA_90 = 13  # bin [80, 100)
PHI_MINUS_90 = 4  # bin [-100, -80)


def histograms(features, layer, row, col, config=None):
    config = config or FeatureConfig()
    start = feature_index(
        layer=layer, row=row, col=col, group="theta", bin=0, feature_config=config
    )
    n = config.n_bins
    return features[start : start + n], features[start + n : start + 2 * n]


def distances(features, layer, row, col, config=None):
    start = feature_index(
        layer=layer, row=row, col=col, group="distance", stat="min", feature_config=config
    )
    return features[start : start + 3]


def all_cells(config=None):
    config = config or FeatureConfig()
    g = config.grid_size
    return [
        (layer, row, col)
        for layer in range(config.n_layers)
        for row in range(g)
        for col in range(g)
    ]


@pytest.fixture(scope="module")
def clutter():
    return [cluttered(seed) for seed in range(3)]


# -- Figure 4: histograms concentrate or spread where the geometry says -----------------------


def test_wall_facing_the_scanner_is_one_bin_each():
    features = extract_features(wall(2.0, noise_m=0.001))
    seen = 0
    for cell in all_cells():
        theta, phi = histograms(features, *cell)
        if theta.sum() == 0:
            continue  # no return there (the wall is beyond range at grazing angles)
        seen += 1
        # Normal (-1, 0, 0): theta +90 (it faces the robot), phi -90.
        assert theta[THETA_90] >= 0.99 and phi[PHI_MINUS_90] >= 0.99, cell
        assert theta.sum() == pytest.approx(1.0) and phi.sum() == pytest.approx(1.0)
    assert seen >= 80


def test_floor_theta_is_near_zero_and_phi_spreads():
    features = extract_features(floor(0.48, noise_m=0.001))
    for layer, row, col in all_cells():
        theta, phi = histograms(features, layer, row, col)
        if theta.sum() == 0:
            continue
        # Normal ~(0, 1, 0): |theta| small, in [-20, 0) or [0, 20).
        assert theta[8] + theta[9] >= 0.95, (layer, row, col)
        assert theta[7:11].sum() >= 0.999
    # phi of a (noisy) horizontal surface is undefined, spread over many bins (Figure 4b).
    theta, phi = histograms(features, 0, 4, 2)
    assert np.count_nonzero(phi > 0.01) >= 12 and phi.max() < 0.3
    # The upper half of the image looks above the horizon: no floor, no normal.
    assert histograms(features, 0, 0, 2)[0].sum() == 0


def test_sphere_spreads_and_its_normals_point_where_they_should():
    config = FeatureConfig(grid_size=1, overlap=False)
    centre, radius = (1.5, 0.0, 0.0), 0.6
    image = sphere(centre, radius)
    theta, phi = histograms(extract_features(image, feature_config=config), 0, 0, 0, config)
    assert np.count_nonzero(theta > 0.02) >= 5 and np.count_nonzero(phi > 0.02) >= 5
    # Its visible half faces the robot: theta > 0 and phi in (-180, 0).
    assert theta[9:].sum() == pytest.approx(1.0) and phi[:9].sum() == pytest.approx(1.0)
    flat = histograms(extract_features(wall(1.5), feature_config=config), 0, 0, 0, config)
    assert flat[0].max() == 1.0 and flat[1].max() == 1.0  # a plane is one bin each

    # Per pixel: the computed angles are the analytic normal's, (q - c) / |q - c| at the
    # centroid q of the pixel and its two neighbours (the triangle the normal belongs to).
    theta_map, phi_map = normal_angles(image)
    p = points(image, SCANNER)
    q = p.copy()
    q[5:, 5:] = (p[5:, 5:] + p[:-5, 5:] + p[5:, :-5]) / 3
    normal = q - np.asarray(centre)
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    side = np.where(normal[..., 0] * p[..., 0] + normal[..., 2] * p[..., 2] > 0, -1.0, 1.0)
    theta_true = np.degrees(
        np.arctan2(side * np.hypot(normal[..., 0], normal[..., 2]), normal[..., 1])
    )
    phi_true = np.degrees(np.arctan2(normal[..., 0], normal[..., 2]))
    view = np.degrees(np.arccos(np.clip(-(normal * p).sum(-1) / np.linalg.norm(p, axis=-1), -1, 1)))
    inside = np.isfinite(theta_map) & (view < 45)  # away from the rim
    assert inside.sum() > 3000
    # phi is ill-conditioned where the normal is nearly vertical: compare it elsewhere.
    sideways = inside & (np.hypot(normal[..., 0], normal[..., 2]) > 0.3)
    for computed, true, where in ((theta_map, theta_true, inside), (phi_map, phi_true, sideways)):
        error = np.abs((computed[where] - true[where] + 180) % 360 - 180)
        assert np.median(error) < 1.0 and np.percentile(error, 99) < 2.0


@pytest.mark.parametrize(
    ("normal", "point", "theta_bin", "phi_bin"),
    [
        # An upward slope ahead, 30 deg: faces the robot and up: theta +30, phi -90.
        ((-math.sin(math.radians(30)), math.cos(math.radians(30)), 0.0), (0.0, -0.48, 0.0), 10, 4),
        # A slope falling away, 30 deg: faces away from the robot: theta -30, phi +90.
        ((math.sin(math.radians(30)), math.cos(math.radians(30)), 0.0), (0.0, -0.48, 0.0), 7, 13),
        # A wall on the robot's left (z < 0), turned 10 deg towards it: phi -10.
        ((-math.sin(math.radians(10)), 0.0, math.cos(math.radians(10))), (0.0, 0.0, -1.0), 13, 8),
        # The same on its right (z > 0): phi -170.
        ((-math.sin(math.radians(10)), 0.0, -math.cos(math.radians(10))), (0.0, 0.0, 1.0), 13, 0),
        # A ceiling: theta +-180, on the edge between bins 17 and 0 (rounding decides).
        ((0.0, -1.0, 0.0), (0.0, 1.0, 0.0), [0, 17], None),
    ],
)
def test_sign_conventions_on_tilted_planes(normal, point, theta_bin, phi_bin):
    features = extract_features(plane(normal, point))
    cells = 0
    for cell in all_cells():
        theta, phi = histograms(features, *cell)
        if theta.sum() < 0.5:
            continue
        cells += 1
        assert theta[theta_bin].sum() >= 0.99, (cell, theta)
        if phi_bin is not None:
            assert phi[phi_bin] >= 0.99, (cell, phi)
    assert cells >= 10


# -- distance features by hand ------------------------------------------------------------------


def test_distances_of_a_step_image_by_hand():
    image = np.full((360, 360), 2.0, dtype=np.float32)
    image[:, 180:] = 5.0
    image[:36, :72] = MAX  # no return: left out
    image[36:72, :36] = 1.0
    image[36:72, 36:72] = 3.0
    image[40, 40] = image[40, 10] = 0.0  # no data: left out (one 3 m, one 1 m)
    image[288:, 288:] = MAX  # a cell with no return at all
    f = extract_features(image)
    assert list(distances(f, 0, 0, 2)) == [2.0, 5.0, 3.5]  # half 2 m, half 5 m
    assert list(distances(f, 1, 0, 2)) == [5.0, 5.0, 5.0]  # shifted right: cols 180..252
    assert list(distances(f, 1, 0, 1)) == [2.0, 2.0, 2.0]  # cols 108..180
    assert list(distances(f, 1, 3, 4)) == [5.0, 5.0, 5.0]  # clipped cell, cols 324..360
    assert list(distances(f, 0, 0, 0)) == [1.0, 3.0, 2.0]
    # Empty cell: distances read max_range_m, histograms 0; never NaN.
    assert list(distances(f, 0, 4, 4)) == [MAX, MAX, MAX]
    assert histograms(f, 0, 4, 4)[0].sum() == 0 and histograms(f, 0, 4, 4)[1].sum() == 0
    assert list(distances(f, 3, 4, 4)) == [MAX, MAX, MAX]  # rows, cols 324..360
    assert np.isfinite(f).all()


def test_distances_of_a_wall_from_its_geometry():
    d = 2.0
    features = extract_features(wall(d))
    alpha, beta = np.radians(angles_deg(SCANNER)[0]), np.radians(angles_deg(SCANNER)[1])
    rows, cols = slice(144, 216), slice(144, 216)  # L0 r2c2, the image centre
    dir_x = np.sin(alpha[cols])[None, :] * np.cos(beta[rows])[:, None]
    low, high, mean = distances(features, 0, 2, 2)
    assert low == np.float32(d / dir_x.max())  # the ray nearest straight ahead
    assert high == np.float32(d / dir_x.min())  # a corner ray
    assert mean == pytest.approx(np.mean(d / dir_x), rel=1e-6)


# -- invalid pixels, determinism, dtype, reference ---------------------------------------------


def test_invalid_pixels_never_give_nan():
    rng = np.random.default_rng(5)
    image = cluttered(7)
    image[rng.random(image.shape) < 0.5] = MAX
    assert np.isfinite(extract_features(image)).all()
    lonely = np.full((360, 360), MAX)
    lonely[200, 200] = 1.0  # one return, no normal anywhere
    f = extract_features(lonely)
    assert np.isfinite(f).all()
    table = feature_table()
    assert np.all(f[table["group"] != "distance"] == 0)


def test_normals_need_both_neighbours():
    # Checkerboard of returns: a pixel's neighbours 5 away (odd) are never returns.
    image = np.where(np.indices((360, 360)).sum(0) % 2 == 0, 3.0, MAX).astype(np.float32)
    f = extract_features(image)
    table = feature_table()
    assert np.all(f[table["group"] != "distance"] == 0)
    assert np.all(f[table["group"] == "distance"] == 3.0)


def test_same_input_same_output_and_dtypes(clutter):
    image = clutter[0]
    first = extract_features(image)
    assert first.dtype == np.float32 and first.shape == (3900,)
    extract_features(clutter[1], select=np.arange(0, 3900, 7))  # other work in between
    assert np.array_equal(first, extract_features(image.copy()))
    assert np.array_equal(first, FeatureExtractor()(image))
    # float64 is accepted (rounded to float32 first); a strided view too.
    assert np.array_equal(first, extract_features(image.astype(np.float64)))
    wide = np.zeros((360, 720), dtype=np.float32)
    wide[:, ::2] = image
    assert np.array_equal(first, extract_features(wide[:, ::2]))


@pytest.mark.parametrize(
    "config",
    [
        FeatureConfig(),
        FeatureConfig(grid_size=1),
        FeatureConfig(grid_size=2, overlap=False),
        FeatureConfig(grid_size=10),
        FeatureConfig(grid_size=20, overlap=False),
        FeatureConfig(n_bins=12, neighbour_px=3),
        FeatureConfig(n_bins=9),
    ],
    ids=lambda c: f"g{c.grid_size}{'o' if c.overlap else ''}b{c.n_bins}n{c.neighbour_px}",
)
def test_fast_equals_the_plain_numpy_oracle(config, clutter):
    for image in clutter[:2]:
        fast = extract_features(image, feature_config=config)
        assert np.array_equal(fast, reference.features(image, config))


def test_fast_equals_the_oracle_on_noise_free_surfaces():
    # Normals here lie within rounding of the bin edges at 0 and 180 deg (floor, ceiling).
    images = [
        wall(2.0),
        floor(0.48),
        plane((0.0, -1.0, 0.0), (0.0, 1.0, 0.0)),
        sphere((1.5, 0, 0), 0.6),
    ]
    for config in (FeatureConfig(), FeatureConfig(n_bins=12), FeatureConfig(n_bins=36)):
        for image in images:
            fast = extract_features(image, feature_config=config)
            assert np.array_equal(fast, reference.features(image, config))


def test_other_scanner_geometry_matches_the_oracle():
    scanner = ScannerSpec(n_rows_raw=160, n_cols_raw=200, max_range_m=6.0)
    config = FeatureConfig(image_shape=scanner.image_shape)
    image = cluttered(3, scanner)
    fast = extract_features(image, feature_config=config, scanner=scanner)
    assert np.array_equal(fast, reference.features(image, config, scanner))
    assert np.isfinite(fast).all()


def test_features_stored_by_0_2_0_are_recomputed_bit_for_bit():
    """Simulated scans of a 0.2.0 dataset: the datasets hold features that must not change."""
    group = zarr.open_group(V020_DATASET, mode="r")
    config = from_dict(FeatureConfig, group.attrs["feature_config"], where="feature_config")
    scanner = from_dict(ScannerSpec, group.attrs["scanner"], where="scanner")
    images, stored = np.asarray(group["range_images"]), np.asarray(group["features"])
    for image, features in zip(images, stored, strict=True):
        fast = extract_features(image, feature_config=config, scanner=scanner)
        assert np.array_equal(fast, features)
    assert np.array_equal(reference.features(images[0], config, scanner), stored[0])


@pytest.mark.parametrize("n_bins", [6, 7, 8, 9, 12, 18, 36, 359, 360])
def test_direction_bins_follow_the_half_open_bins(n_bins):
    rng = np.random.default_rng(n_bins)
    u, v = rng.normal(size=3000), rng.normal(size=3000)
    assert np.array_equal(direction_bins(u, v, n_bins), reference.direction_bin(u, v, n_bins))
    # Just either side of every edge (1e-9 deg: far beyond rounding, far below a bin): a bin
    # edge misplaced in the fast path would show here.
    edges = -180.0 + np.arange(n_bins) * (360.0 / n_bins)
    for offset, expected in ((1e-9, np.arange(n_bins)), (-1e-9, np.arange(-1, n_bins - 1))):
        angle = np.radians(edges + offset)
        bins = direction_bins(np.cos(angle), np.sin(angle), n_bins)
        assert np.array_equal(bins, expected % n_bins), offset
    # Exact directions: on an edge at 0, +-90 or 180 deg a direction starts the bin above;
    # +180 (either sign of zero) is -180, bin 0; no direction (0, 0) counts where 0 deg does.
    zero_bin = int(np.searchsorted(np.append(edges, 180.0), 0.0, side="right")) - 1
    exact = [  # (u, v, bin); a list, since (1.0, -0.0) == (1.0, 0.0) as a dict key
        (1.0, 0.0, zero_bin),
        (1.0, -0.0, zero_bin),
        (-1.0, 0.0, 0),
        (-1.0, -0.0, 0),
        (0.0, 0.0, zero_bin),
        (-0.0, 0.0, zero_bin),
        (-0.0, -0.0, zero_bin),
        (1e-310, 0.0, zero_bin),
        (-1e-310, 0.0, 0),
    ]
    if n_bins % 4 == 0:  # edges at +-90 deg
        up, down = 3 * n_bins // 4, n_bins // 4
        exact += [(0.0, 1.0, up), (0.0, 1e-310, up), (0.0, -1.0, down), (-0.0, -1e-310, down)]
    u, v, expected = (np.array(column) for column in zip(*exact, strict=True))
    assert np.array_equal(direction_bins(u, v, n_bins), expected)
    assert np.array_equal(reference.direction_bin(u, v, n_bins), expected)


# -- perceptual economy ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def full_vectors(clutter):
    configs = {
        "paper": FeatureConfig(),
        "g2": FeatureConfig(grid_size=2, overlap=False),
        "g10": FeatureConfig(grid_size=10),
    }
    return {
        name: (config, clutter[2], extract_features(clutter[2], feature_config=config))
        for name, config in configs.items()
    }


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(data=st.data(), name=st.sampled_from(["paper", "g2", "g10"]))
def test_economy_path_equals_full_vector(full_vectors, data, name):
    config, image, full = full_vectors[name]
    n = config.vector_length
    select = np.array(data.draw(st.lists(st.integers(0, n - 1), max_size=400)), dtype=np.int64)
    part = extract_features(image, feature_config=config, select=select)
    assert part.dtype == np.float32 and part.shape == select.shape
    assert np.array_equal(part, full[select])  # bit for bit, any order, repeats allowed


def test_economy_does_only_the_needed_work(full_vectors):
    config, image, full = full_vectors["paper"]
    table = feature_table(config)
    distance_only = np.flatnonzero(table["group"] == "distance")
    extractor = FeatureExtractor(config, select=distance_only)
    assert extractor.fine_cells_visited == {"total": 100, "distance": 100, "normals": 0}
    assert np.array_equal(extractor(image), full[distance_only])
    one_bin = [feature_index(layer=3, row=2, col=2, group="phi", bin=4)]
    extractor = FeatureExtractor(config, select=one_bin)
    assert extractor.fine_cells_visited == {"total": 100, "distance": 0, "normals": 4}
    assert np.array_equal(extractor(image), full[one_bin])
    empty = FeatureExtractor(config, select=np.array([], dtype=int))
    assert empty(image).shape == (0,)
    assert np.array_equal(extract_features(image, select=[3899, 0, 0]), full[[3899, 0, 0]])


# -- bad input -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("image", "match"),
    [
        ([[1.0] * 360] * 360, "NumPy array"),
        (np.ones((360, 360), dtype=np.int32), "dtype"),
        (np.ones((360, 360), dtype=np.float16), "dtype"),
        (np.ones((100, 360), dtype=np.float32), "shape"),
        (np.ones((720, 720), dtype=np.float32), "raw scan"),
        (np.ones((360, 360, 1), dtype=np.float32), "shape"),
    ],
)
def test_bad_images_are_refused(image, match):
    with pytest.raises(InputError, match=match):
        extract_features(image)


@pytest.mark.parametrize(
    ("value", "match"),
    [(np.nan, "NaN"), (-1.0, "negative"), (np.inf, "infinite"), (-np.inf, "negative")],
)
def test_bad_ranges_are_named(value, match):
    image = cluttered(1)
    image[17, 23] = value
    with pytest.raises(InputError, match=match) as error:
        extract_features(image)
    assert "row 17, col 23" in str(error.value)


@pytest.mark.parametrize("value", [MAX, 0.0, 9.0])
def test_no_return_at_all_is_refused(value):
    with pytest.raises(InputError, match="no return"):
        extract_features(np.full((360, 360), value, dtype=np.float32))


def test_bad_setups_and_selections_are_refused():
    image = cluttered(2)
    with pytest.raises(InputError, match="image_shape"):
        extract_features(image, scanner=ScannerSpec(n_rows_raw=200, n_cols_raw=200))
    with pytest.raises(InputError, match="feature_config: must be a FeatureConfig"):
        extract_features(image, feature_config={"grid_size": 5})
    with pytest.raises(TypeError, match="config"):  # 0.2.0's name of feature_config is gone
        extract_features(image, config=FeatureConfig())
    for select, match in (
        ([3900], "0..3899"),
        ([-1], "0..3899"),
        ([1.5], "integer"),
        ([[1, 2]], "1-D"),
        ([True, False], "integer"),
    ):
        with pytest.raises(InputError, match=match):
            extract_features(image, select=select)


def test_the_oracle_agrees_with_geometry():
    image = cluttered(4)
    # Its own ray directions are the scanner's, to rounding.
    np.testing.assert_allclose(
        reference.ray_directions(SCANNER), unit_directions(SCANNER), rtol=0, atol=1e-15
    )
    p, normal, has = reference.normals(image, FeatureConfig(), SCANNER)
    np.testing.assert_allclose(p, points(image, SCANNER), rtol=0, atol=1e-14)
    assert not has[:5].any() and not has[:, :5].any()  # no neighbours there
    assert has.sum() > 50_000 and not (has & ~valid_mask(image, SCANNER)).any()
    assert (np.sum(normal * p, axis=-1)[has] <= 0).all()  # oriented towards the scanner
    assert np.array_equal(combine(image, wall(1.0)), np.minimum(image, wall(1.0)))
