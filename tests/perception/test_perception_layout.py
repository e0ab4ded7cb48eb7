"""Feature layout: config checks, cell regions of the layers, names and metadata."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from afford.config import from_dict, to_dict
from afford.errors import InputError
from afford.perception import (
    FEATURE_VECTOR_LENGTH,
    FeatureConfig,
    bin_edges_deg,
    extract_features,
    feature_index,
    feature_info,
    feature_name,
    feature_table,
    feature_vector_length,
    grid_layout,
)

GRIDS = [(g, overlap) for g in (1, 2, 5, 10, 20) for overlap in (True, False)]


def test_the_3900_layout_places_a_known_corner_where_the_paper_says():
    """4 layers x 25 cells x 39 features: the bottom-right 36 x 36 pixels at 1 m, the rest at
    3 m, and each cell's distance statistics found at ((layer * 5 + row) * 5 + col) * 39."""
    image = np.full((360, 360), 3.0, dtype=np.float32)
    image[324:, 324:] = 1.0
    f = extract_features(image)
    assert f.size == FEATURE_VECTOR_LENGTH == feature_vector_length() == 3900
    # The cells r4c4 of the four layers hold the corner: L0 rows/cols 288..360 (a quarter of it
    # at 1 m: mean (1 + 3 * 3) / 4), L1 cols 324..360 and L2 rows 324..360 (half), L3 all.
    expected = {
        936: (1.0, 3.0, 2.5),  # (0 * 25 + 24) * 39
        1911: (1.0, 3.0, 2.0),  # (1 * 25 + 24) * 39
        2886: (1.0, 3.0, 2.0),  # (2 * 25 + 24) * 39
        3861: (1.0, 1.0, 1.0),  # (3 * 25 + 24) * 39
    }
    for start, stats in expected.items():
        assert tuple(f[start : start + 3]) == stats, start
    minima = f[np.arange(0, 3900, 39)]
    assert set(np.flatnonzero(minima == 1.0) * 39) == set(expected)
    assert np.all(np.delete(minima, [i // 39 for i in expected]) == 3.0)
    # Inside a block: distance min, max, mean, then 18 theta bins, then 18 phi bins, each
    # histogram summing to 1 in a cell with normals.
    theta, phi = f[936 + 3 : 936 + 21], f[936 + 21 : 936 + 39]
    assert theta.sum() == pytest.approx(1.0) and phi.sum() == pytest.approx(1.0)


def test_config_fields_and_defaults_are_0_2_0s():
    """Saved in 0.2.0 datasets and model files: names and defaults must not change."""
    fields = {f.name: f.default for f in dataclasses.fields(FeatureConfig)}
    assert fields == {
        "grid_size": 5,
        "overlap": True,
        "neighbour_px": 5,
        "n_bins": 18,
        "image_shape": (360, 360),
    }
    saved = {"grid_size": 5, "overlap": True, "neighbour_px": 5, "n_bins": 18}
    assert from_dict(FeatureConfig, {**saved, "image_shape": [360, 360]}) == FeatureConfig()
    config = FeatureConfig()
    assert (config.n_layers, config.n_cells, config.cell_features) == (4, 100, 39)


@pytest.mark.parametrize(("grid", "overlap"), GRIDS)
def test_other_grids_sizes_and_tables(grid, overlap):
    config = FeatureConfig(grid_size=grid, overlap=overlap)
    layers = 4 if overlap else 1
    assert feature_vector_length(config) == config.vector_length == layers * grid * grid * 39
    table = feature_table(config)
    assert table.size == config.vector_length
    assert np.array_equal(table["index"], np.arange(table.size))
    assert len(set(table["name"])) == table.size  # names are unique
    counts = {g: int((table["group"] == g).sum()) for g in ("distance", "theta", "phi")}
    assert counts == {
        "distance": layers * grid * grid * 3,
        "theta": layers * grid * grid * 18,
        "phi": layers * grid * grid * 18,
    }


def test_names_and_inverse_lookup():
    assert feature_name(0) == "L0 r0c0 distance min"
    assert feature_name(2) == "L0 r0c0 distance mean"
    assert feature_name(3) == "L0 r0c0 theta [-180,-160)"
    assert feature_name(21) == "L0 r0c0 phi [-180,-160)"
    assert feature_name(39) == "L0 r0c1 distance min"
    assert feature_name(3899) == "L3 r4c4 phi [160,180)"
    centre = feature_index(layer=0, row=2, col=2, group="distance", stat="min")
    assert feature_name(centre) == "L0 r2c2 distance min"
    table = feature_table()
    for i in (0, 5, 38, 1234, 2000, 3899):
        info = feature_info(i)
        kwargs = {"stat": info.stat} if info.group == "distance" else {"bin": info.bin}
        assert (
            feature_index(layer=info.layer, row=info.row, col=info.col, group=info.group, **kwargs)
            == i
        )
        assert info.name == feature_name(i) == table["name"][i]
        assert info.pixels == tuple(int(table[k][i]) for k in ("row0", "row1", "col0", "col1"))


def test_bin_ranges_in_degrees():
    edges = bin_edges_deg()
    assert edges[0] == -180 and edges[-1] == 180 and np.allclose(np.diff(edges), 20)
    info = feature_info(feature_index(layer=1, row=0, col=3, group="theta", bin=13))
    assert (info.lo_deg, info.hi_deg, info.bin) == (80.0, 100.0, 13)
    assert info.name == "L1 r0c3 theta [80,100)"
    assert np.isnan(feature_info(0).lo_deg)


def test_layers_are_half_cell_shifts_clipped_at_the_edge():
    table = feature_table()

    def region(layer, row, col):
        i = feature_index(layer=layer, row=row, col=col, group="distance", stat="min")
        return tuple(int(table[k][i]) for k in ("row0", "row1", "col0", "col1"))

    assert region(0, 0, 0) == (0, 72, 0, 72)
    assert region(0, 4, 4) == (288, 360, 288, 360)
    assert region(1, 0, 0) == (0, 72, 36, 108)  # shifted right by half a cell
    assert region(1, 0, 4) == (0, 72, 324, 360)  # runs past the edge: clipped, half as wide
    assert region(2, 0, 0) == (36, 108, 0, 72)  # shifted down
    assert region(2, 4, 1) == (324, 360, 72, 144)
    assert region(3, 1, 2) == (108, 180, 180, 252)  # both
    assert region(3, 4, 4) == (324, 360, 324, 360)


@pytest.mark.parametrize(("grid", "overlap"), GRIDS)
def test_cells_are_unions_of_fine_cells(grid, overlap):
    config = FeatureConfig(grid_size=grid, overlap=overlap)
    layout = grid_layout(config)
    covered = np.zeros((config.n_layers, 360, 360), dtype=int)
    for cell, (row0, row1, col0, col1) in enumerate(layout.cell_pixels):
        covered[cell // grid**2, row0:row1, col0:col1] += 1
        fr0, fr1, fc0, fc1 = layout.cell_fine[cell]
        assert (layout.fine_row_edges[fr0], layout.fine_row_edges[fr1]) == (row0, row1)
        assert (layout.fine_col_edges[fc0], layout.fine_col_edges[fc1]) == (col0, col1)
    assert np.all(covered[0] == 1)  # the unshifted grid tiles the image
    assert np.all(covered <= 1)  # no layer's cells overlap each other


def test_config_round_trips_through_json_dicts():
    config = FeatureConfig(grid_size=10, overlap=False, n_bins=12)
    assert to_dict(config)["image_shape"] == [360, 360]
    assert from_dict(FeatureConfig, to_dict(config)) == config
    assert hash(from_dict(FeatureConfig, to_dict(config))) == hash(config)  # a cache key


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"grid_size": 0}, "grid_size"),
        ({"grid_size": 2.5}, "grid_size"),
        ({"neighbour_px": 0}, "neighbour_px"),
        ({"neighbour_px": 400}, "neighbour_px"),
        ({"n_bins": 5}, "n_bins"),
        ({"n_bins": True}, "n_bins"),
        ({"overlap": "yes"}, "overlap"),
        ({"image_shape": (360,)}, "image_shape"),
        ({"image_shape": (360, 0)}, "image_shape"),
        ({"grid_size": 200}, "image_shape"),
        ({"grid_size": np.float64(5)}, "grid_size"),
        ({"colour": "red"}, "colour"),
    ],
)
def test_bad_configs_are_refused(kwargs, field):
    with pytest.raises(InputError, match=field):
        FeatureConfig(**kwargs)


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"n_bins": 4}, "feature_config.n_bins: must be >= 6 (got 4)"),
        ({"n_bins": 361}, "feature_config.n_bins: must be <= 360 (got 361)"),
        ({"grid_size": "5"}, "feature_config.grid_size: must be an integer (got '5')"),
        ({"overlap": 1}, "feature_config.overlap: must be true or false (got 1)"),
        ({"neighbour_px": 360}, "feature_config.neighbour_px: must be smaller than the image"),
        ({"grid_size": 181}, "feature_config.image_shape: must be at least 362 pixels per side"),
    ],
)
def test_bad_saved_configs_name_the_path(data, message):
    with pytest.raises(InputError) as error:
        from_dict(FeatureConfig, data, where="feature_config")
    assert str(error.value).startswith(message)


def test_bad_lookups_are_refused():
    with pytest.raises(InputError, match="feature index"):
        feature_name(3900)
    with pytest.raises(InputError, match="feature index"):
        feature_info(-1)
    with pytest.raises(InputError, match="group"):
        feature_index(layer=0, row=0, col=0, group="colour")
    with pytest.raises(InputError, match="layer"):
        feature_index(layer=4, row=0, col=0, group="distance", stat="min")
    with pytest.raises(InputError, match="bin"):
        feature_index(layer=0, row=0, col=0, group="phi", bin=18)
