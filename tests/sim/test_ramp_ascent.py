"""The ``ramp-ascent`` sampler: ramps met on their ascent, near the body."""

from __future__ import annotations

import math

import numpy as np
import pytest

from afford.errors import InputError
from afford.sim import sample_scene
from afford.sim.samplers import RampAscentParams, resolve_params
from afford.sim.samplers.params import ROBOT_HALF_LENGTH_M, ROBOT_HALF_WIDTH_M
from afford.sim.scene import Ramp

SEEDS = range(200)


def placement(ramp: Ramp, half_length: float, half_width: float) -> tuple[float, float]:
    """(distance of the low edge beyond the body's farthest corner along the ascent, offset of
    the centre across the ascent's line through the origin), metres."""
    ascent = np.array([math.cos(math.radians(ramp.yaw_deg)), math.sin(math.radians(ramp.yaw_deg))])
    across = np.array([-ascent[1], ascent[0]])
    body = np.array([[sx * half_length, sy * half_width] for sx in (1, -1) for sy in (1, -1)])
    centre = np.asarray(ramp.center)
    low_edge = centre @ ascent - ramp.length / 2
    return float(low_edge - (body @ ascent).max()), float(centre @ across)


def test_ramps_lie_on_their_ascent_within_the_ranges():
    distances, offsets, widths = [], [], []
    for seed in SEEDS:
        scene = sample_scene("ramp-ascent", seed=seed)
        assert scene.sampler == "ramp-ascent"
        (ramp,) = scene.objects
        assert isinstance(ramp, Ramp)
        assert -45 <= ramp.yaw_deg <= 45 and 0 < ramp.slope_deg <= 40
        assert 0.4 <= ramp.width <= 2.0 and 0.4 <= ramp.length <= 1.5
        distance, offset = placement(ramp, ROBOT_HALF_LENGTH_M, ROBOT_HALF_WIDTH_M)
        assert -1e-9 <= distance <= 0.2 + 1e-9 and -0.3 - 1e-9 <= offset <= 0.3 + 1e-9
        distances.append(distance)
        offsets.append(offset)
        widths.append(ramp.width)
    # Spread over the ranges, not stuck at one end; wider than ramp's widest (1.5 m).
    assert min(distances) < 0.02 and max(distances) > 0.18
    assert min(offsets) < -0.25 and max(offsets) > 0.25
    assert min(widths) < 0.5 and max(widths) > 1.9


def test_same_ramps_as_the_paper_sampler_placed_otherwise():
    # The first four draws are ramp's: the same yaw, length and slope for a seed, and with
    # ramp's widths the same width.
    for seed in range(20):
        (paper,) = sample_scene("ramp", seed=seed).objects
        (mine,) = sample_scene("ramp-ascent", seed=seed).objects
        (narrow,) = sample_scene(
            "ramp-ascent", seed=seed, params={"width_range_m": (0.4, 1.5)}
        ).objects
        shape = ("yaw_deg", "length", "slope_deg")
        assert [getattr(mine, k) for k in shape] == [getattr(paper, k) for k in shape]
        assert narrow.width == paper.width
        assert mine.center != paper.center


def test_the_ranges_and_the_body_are_parameters():
    params = {
        "distance_range_m": (0.5, 0.5),
        "across_range_m": (0.0, 0.0),
        "yaw_range_deg": (30.0, 30.0),
        "robot_half_length_m": 0.4,
        "robot_half_width_m": 0.3,
    }
    (ramp,) = sample_scene("ramp-ascent", seed=3, params=params).objects
    assert ramp.yaw_deg == pytest.approx(30.0)
    distance, offset = placement(ramp, 0.4, 0.3)
    assert distance == pytest.approx(0.5) and offset == pytest.approx(0.0, abs=1e-12)
    assert resolve_params("ramp-ascent", params) == RampAscentParams(**params)


@pytest.mark.parametrize(
    ("field", "value", "words"),
    [
        ("distance_range_m", (0.3, 0.1), "low must not exceed high"),
        ("across_range_m", (0.2, -0.2), "low must not exceed high"),
        ("slope_range_deg", (0.0, 80.0), "the highest ramp drawn"),
    ],
)
def test_bad_parameters_name_the_field(field, value, words):
    with pytest.raises(InputError, match=words) as caught:
        resolve_params("ramp-ascent", {field: value, "length_range_m": (0.4, 1.5)})
    assert caught.value.field == f"params.{field}"
