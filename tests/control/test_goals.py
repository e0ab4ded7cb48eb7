"""Goal-directed choices: the afforded behaviour (or neighbours) nearest the goal's bearing."""

from __future__ import annotations

import numpy as np
import pytest

from afford.control.decisions import Observation
from afford.control.policies import PRIORITY, goal_priority, make_controller
from afford.errors import InputError


def seen(afforded, bearing, distance=3.0):
    return Observation(
        afforded=np.asarray(afforded, dtype=bool),
        truly_afforded=np.asarray(afforded, dtype=bool),
        goal_bearing_deg=bearing,
        goal_distance_m=distance,
    )


def test_the_goal_priority_is_nearest_the_bearing_and_the_plain_priority_without_goal():
    assert goal_priority(None) == PRIORITY
    assert goal_priority(0.0) == PRIORITY
    assert goal_priority(-45.0)[:3] == (1, 0, 2)
    assert goal_priority(170.0)[0] == 6
    assert goal_priority(-170.0)[0] == 0


@pytest.mark.parametrize("name", ["aggressive", "oracle"])
def test_aggressive_takes_the_afforded_behaviour_nearest_the_goal(name):
    controller = make_controller(name)
    assert controller.decide(seen([1, 1, 1, 1, 1, 1, 1], -40.0)).behaviour == 1
    assert controller.decide(seen([0, 0, 1, 1, 1, 1, 1], -60.0)).behaviour == 2
    assert controller.decide(seen([1, 1, 1, 1, 1, 1, 1], 120.0)).behaviour == 6


def test_cautious_heads_for_the_afforded_neighbours_nearest_the_goal():
    cautious = make_controller("cautious")
    # Without a goal the longest run's average; with a goal at -50 deg, the -50 heading of
    # behaviours 0 and 1 (both afforded: the cautious rule still holds).
    assert cautious.decide(Observation(afforded=np.ones(7, bool))).behaviour == 3
    decision = cautious.decide(seen([1, 1, 1, 1, 1, 1, 1], -50.0))
    assert decision.kind == "heading" and decision.rotate_deg == -50.0
    assert decision.group == (0, 1)
    # The run nearest the goal wins over a longer one pointing away.
    decision = cautious.decide(seen([1, 1, 0, 0, 1, 1, 1], -60.0))
    assert decision.group == (0, 1)
    # A lone afforded behaviour towards the goal is still refused.
    assert cautious.decide(seen([1, 0, 0, 0, 0, 0, 0], -60.0)).kind == "recovery"


def test_avoid_steers_to_the_goal_among_its_free_corridors():
    image = np.full((360, 360), 8.0, np.float32)  # nothing seen: every corridor free
    avoid = make_controller("avoid")
    decision = avoid.decide(
        Observation(range_image=image, goal_bearing_deg=25.0, goal_distance_m=2.0)
    )
    assert decision.behaviour == 4


@pytest.mark.parametrize(
    ("fields", "field"),
    [
        ({"goal_bearing_deg": 10.0}, "goal_bearing_deg"),
        ({"goal_bearing_deg": 200.0, "goal_distance_m": 1.0}, "goal_bearing_deg"),
        ({"goal_bearing_deg": 0.0, "goal_distance_m": -1.0}, "goal_distance_m"),
        ({"goal_bearing_deg": float("nan"), "goal_distance_m": 1.0}, "goal_bearing_deg"),
    ],
)
def test_bad_goal_observations_are_refused(fields, field):
    with pytest.raises(InputError, match=field):
        Observation(**fields)
