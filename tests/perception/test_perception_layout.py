"""Feature layout: config checks, cell regions of the layers, names and metadata."""

from __future__ import annotations

import numpy as np
import pytest

from afford.config import from_dict, to_dict
from afford.errors import InputError
from afford.perception import (
    FeatureConfig,
    bin_edges_deg,
    feature_index,
    feature_info,
    feature_name,
    feature_table,
    grid_layout,
    n_features,
)

GRIDS = [(g, overlap) for g in (1, 2, 5, 10, 20) for overlap in (True, False)]


def test_paper_default_has_3900_features():
    config = FeatureConfig()
    paper = (config.grid_size, config.overlap, config.neighbour_px, config.n_bins)
    assert paper == (5, True, 5, 18)
    assert config.n_layers == 4 and config.cell_features == 39
    assert n_features() == n_features(config) == 3900 == 4 * 25 * 39


@pytest.mark.parametrize(("grid", "overlap"), GRIDS)
def test_other_grids_sizes_and_tables(grid, overlap):
    config = FeatureConfig(grid_size=grid, overlap=overlap)
    layers = 4 if overlap else 1
    assert n_features(config) == layers * grid * grid * 39
    table = feature_table(config)
    assert table.shape == (n_features(config),)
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
    assert from_dict(FeatureConfig, to_dict(config)) == config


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
        ({"grid_size": 200}, "image_shape"),
    ],
)
def test_bad_configs_are_refused(kwargs, field):
    with pytest.raises(InputError, match=field):
        FeatureConfig(**kwargs)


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
