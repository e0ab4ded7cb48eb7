"""The failure memory: headings that failed from about here are not afforded any more."""

from __future__ import annotations

import numpy as np

from afford.control.memory import FailureMemory
from afford.control.policies import Observation, make_controller


def test_a_failed_heading_is_remembered_where_the_motion_stopped_and_forgotten_away():
    memory = FailureMemory()
    # Going straight along +x failed at (1, 0); the robot still faces +x there.
    memory.record(1.0, 0.0, 0.0, 0.7, False)
    assert memory.failed_here(1.0, 0.05, 0.0).tolist() == [0, 0, 0, 1, 0, 0, 0]
    # Turned 20 deg to the left, the same world heading is behaviour 2 (turn -20).
    assert memory.failed_here(1.0, 0.0, 20.0).tolist() == [0, 0, 1, 0, 0, 0, 0]
    memory.record(1.0, 0.0, 20.0, 0.7, False)
    assert memory.failed_here(1.0, 0.0, 0.0).tolist() == [0, 0, 0, 1, 1, 0, 0]
    # Successes and failed turns in place add nothing; moving away forgets.
    memory.record(1.0, 0.0, -60.0, 0.7, True)
    memory.record(1.0, 0.0, -40.0, 0.0, False)
    assert memory.failed_here(1.0, 0.0, 0.0).sum() == 2
    assert not memory.failed_here(1.0 + memory.radius_m + 0.01, 0.0, 0.0).any()
    assert memory.place is None and memory.headings_deg == []


def test_what_was_felt_overrides_the_perception_of_every_controller_but_random():
    afforded = np.ones(7, dtype=bool)
    failed = np.zeros(7, dtype=bool)
    failed[3] = True
    seen = Observation(afforded=afforded, truly_afforded=afforded, failed_here=failed)
    assert make_controller("aggressive").decide(seen).behaviour == 4
    assert make_controller("oracle").decide(seen).behaviour == 4
    cautious = make_controller("cautious").decide(seen)
    assert 3 not in cautious.group and len(cautious.group) == 3
    image = np.full((360, 360), 8.0, np.float32)
    assert (
        make_controller("avoid")
        .decide(Observation(range_image=image, failed_here=failed))
        .behaviour
        == 4
    )
