"""Recovery that never repeats itself: the escapes, their order, and the controllers' use."""

from __future__ import annotations

import numpy as np
import pytest

from afford.control.decisions import Observation
from afford.control.policies import CONTROLLER_NAMES, make_controller
from afford.control.recovery import N_ESCAPES, choose_escape, escape_motions
from afford.errors import InputError

NOTHING = np.zeros(7, dtype=bool)


def test_the_escapes_turn_both_ways_shorter_then_back_off_and_creep_ahead():
    assert escape_motions(140.0, 0.25) == (
        (140.0, 0.0),
        (-140.0, 0.0),
        (100.0, 0.0),
        (-100.0, 0.0),
        (60.0, 0.0),
        (-60.0, 0.0),
        (0.0, -0.25),
        (0.0, 0.25),
    )
    # A right-hand recovery tries right first at every size.
    assert [r for r, _ in escape_motions(-90.0)[:4]] == [-90.0, 90.0, -100.0, 100.0]
    assert len(escape_motions(140.0)) == N_ESCAPES


def test_the_least_failed_escape_is_chosen_and_backing_off_comes_first_after_a_blocked_drive():
    none = np.zeros(N_ESCAPES, dtype=int)
    assert choose_escape(none, after_failed_drive=False) == 0
    backoff = N_ESCAPES - 2
    assert choose_escape(none, after_failed_drive=True) == backoff
    first_failed = none.copy()
    first_failed[0] = 1
    assert choose_escape(first_failed, after_failed_drive=False) == 1
    every = np.ones(N_ESCAPES, dtype=int)
    every[4] = 0
    assert choose_escape(every, after_failed_drive=True) == 4
    # All failed: the one that failed least, never the one that failed most.
    counts = np.array([3, 2, 2, 2, 2, 2, 2, 1])
    assert choose_escape(counts, after_failed_drive=False) == N_ESCAPES - 1
    # Among the equally failed, the clear ones first: a wall at the back blocks every turn
    # and the back-off, the creep ahead is clear.
    blocked = np.array([True] * 7 + [False])
    assert choose_escape(none, after_failed_drive=False, blocked=blocked) == N_ESCAPES - 1


@pytest.mark.parametrize("name", [n for n in CONTROLLER_NAMES if n != "random"])
def test_every_controller_recovers_with_the_escape_that_did_not_fail_here(name):
    controller = make_controller(name)
    image = np.zeros((360, 360), np.float32) + 0.3  # a wall right ahead: avoid sees no way
    failures = np.zeros(N_ESCAPES, dtype=int)
    failures[:2] = 1  # the 140 deg turn failed both ways
    seen = Observation(
        range_image=image,
        afforded=NOTHING,
        truly_afforded=NOTHING,
        escape_failures=failures,
    )
    decision = controller.decide(seen)
    assert decision.kind == "recovery"
    assert (decision.rotate_deg, decision.drive_m) == (100.0, 0.0)
    backing = controller.decide(
        Observation(
            range_image=image, afforded=NOTHING, truly_afforded=NOTHING, after_failed_drive=True
        )
    )
    assert (backing.rotate_deg, backing.drive_m) == (0.0, -controller.backoff_m)


@pytest.mark.parametrize("bad", [0.0, -0.1, 0.6, float("nan"), "0.2", True])
def test_a_bad_backoff_is_refused_naming_it(bad):
    with pytest.raises(InputError, match="backoff_m"):
        make_controller("aggressive", backoff_m=bad)


def test_bad_escape_counts_are_refused():
    with pytest.raises(InputError, match="escape_failures"):
        Observation(escape_failures=[0, 1])
    with pytest.raises(InputError, match="escape_failures"):
        Observation(escape_failures=[-1] * N_ESCAPES)
