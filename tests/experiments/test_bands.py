"""``afford.experiments.bands`` and the position measures it bands."""

from __future__ import annotations

import numpy as np
import pytest

from afford.experiments.bands import band_cell, band_name, error_bands
from afford.sim.samplers.draws import lateral_offset
from afford.sim.scene import Box, Sphere


def test_a_zero_width_band_holds_exactly_its_value_and_each_error_counts_once():
    offset = np.array([0.0, 0.0, 0.05, 0.1, 0.15, 0.3])
    actual = np.array([False, True, False, True, True, True])
    predicted = np.array([False, False, True, True, False, True])
    bands = ((0.0, 0.0), (0.0, 0.1), (0.1, 0.2), (0.2, float("inf")))
    across, near, edge, aside = error_bands(offset, predicted, actual, bands)
    assert (across["n"], across["errors"], across["false_not_afforded"]) == (2, 1, 1)
    assert (near["n"], near["errors"], near["false_afforded"]) == (1, 1, 1)
    assert (edge["n"], edge["errors"], edge["traversable_share"]) == (2, 1, 1.0)
    assert (aside["n"], aside["errors"], aside["to_m"]) == (1, 0, None)
    empty = error_bands(offset, predicted, actual, ((5.0, 6.0),))[0]
    assert (empty["n"], empty["traversable_share"]) == (0, None)


def test_lateral_offset_is_zero_across_the_path_and_the_nearest_edge_aside():
    assert lateral_offset(Box(center=(0.6, 0.05), size=(0.2, 0.2, 0.2))) == 0.0
    assert lateral_offset(Box(center=(0.6, 0.5), size=(0.2, 0.2, 0.2))) == pytest.approx(0.4)
    assert lateral_offset(Box(center=(0.6, -0.5), size=(0.2, 0.4, 0.2))) == pytest.approx(0.3)
    # A quarter turn swaps the box's extents.
    turned = Box(center=(0.6, 0.5), size=(0.4, 0.2, 0.2), yaw_deg=90.0)
    assert lateral_offset(turned) == pytest.approx(0.3)
    assert lateral_offset(Sphere(center=(0.6, -0.35), radius=0.1)) == pytest.approx(0.25)


def test_band_names_and_cells_read_as_the_reports_show_them():
    across, near, far = error_bands(
        np.array([0.0, 0.05, 0.5]),
        np.array([True, False, True]),
        np.array([False, False, True]),
        ((0.0, 0.0), (0.0, 0.1), (0.2, float("inf"))),
    )
    assert band_name(across) == "0 m"
    assert band_name(across, zero="across the path") == "across the path"
    assert (band_name(near), band_name(far)) == ("0-0.1 m", ">= 0.2 m")
    assert band_cell(across) == "1 (1 / 0) of 1, 0.0 %"
    one = np.ones(1, bool)
    assert band_cell(error_bands(np.zeros(1), one, one, ((1.0, 2.0),))[0]) == "0 (0 / 0) of 0, -"
