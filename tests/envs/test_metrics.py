"""The navigation metrics on hand-made records: each definition of docs/navigation.md."""

from __future__ import annotations

import numpy as np
import pytest

from afford.control.recovery import BACKOFF_M, N_ESCAPES
from afford.envs.metrics import PUSHED_M, area_covered_m2, summarise
from afford.envs.rollout import NavigationRun, StepRecord
from afford.envs.traverse import (
    HEADING_ACTIONS_DEG,
    RECOVERY_ACTION,
    action_motion,
    motion_action,
)


def record(step, *, kind="behaviour", success=True, distance=0.7, start=(0, 0), end=(0.7, 0)):
    path = np.column_stack([np.linspace(start[0], end[0], 8), np.linspace(start[1], end[1], 8)])
    return StepRecord(
        step=step,
        start_pose=(*start, 0.0, 0.0, 0.0, 0.0),
        end_pose=(*end, 0.0, 0.0, 0.0, 0.0),
        kind=kind,
        behaviour=3 if kind == "behaviour" else None,
        rotate_deg=0.0,
        drive_m=0.0 if kind == "recovery" else 0.7,
        afforded=(True,) * 7,
        margins=(1.0,) * 7,
        considered=(True,) * 7,
        truly_afforded=None,
        success=success,
        reason="success" if success else "blocked_drive",
        distance_m=distance,
        pushed=(),
        trajectory=np.column_stack([path, np.zeros(len(path))]),
    )


def test_area_of_a_straight_sweep_is_length_times_width():
    path = np.column_stack([np.linspace(0, 2, 400), np.zeros(400), np.zeros(400)])
    area = area_covered_m2([path], (0.4, 0.4))
    # (2 + 0.4) x 0.4 = 0.96 m^2, to the grid's cells at the edges.
    assert area == pytest.approx(0.96, abs=0.08)
    # Turning in place sweeps no more than the disc of the footprint's half-diagonal.
    spin = np.column_stack([np.zeros(360), np.zeros(360), np.arange(360.0)])
    assert area_covered_m2([spin], (0.4, 0.4)) <= np.pi * (0.2 * 2**0.5 + 0.05) ** 2
    assert area_covered_m2([], (0.4, 0.4)) == 0.0


def test_summary_counts_collisions_recoveries_wrong_acts_and_pushes():
    steps = (
        record(0),
        record(1, success=False, distance=0.1, start=(0.7, 0), end=(0.8, 0)),
        # A turn in place shifts the body by skid steering: not travel.
        record(2, kind="recovery", distance=0.2, start=(0.8, 0), end=(0.8, 0)),
        record(3, kind="recovery", success=False, distance=0.0, start=(0.8, 0), end=(0.8, 0)),
    )
    run = NavigationRun(
        scene=None,
        controller="aggressive",
        seed=0,
        steps=steps,
        terminated=False,
        initial_objects={"obj1_sphere": np.zeros(3), "obj2_sphere": np.zeros(3)},
        final_objects={
            "obj1_sphere": np.array([PUSHED_M + 0.01, 0, 0]),
            "obj2_sphere": np.array([PUSHED_M - 0.01, 0, 0]),
        },
    )
    summary = summarise(run, footprint_m=(0.43, 0.38))
    assert summary["steps"] == 4
    assert summary["distance_m"] == pytest.approx(0.8)
    assert summary["collisions"] == 2  # the failed drive and the failed recovery turn
    assert summary["collisions_per_100m"] == pytest.approx(250.0)
    assert summary["wrong_predictions_acted_on"] == 1  # the recovery acted on nothing
    assert summary["nothing_afforded_steps"] == 2
    assert summary["pushed_objects"] == 1 and summary["pushed"] == ["obj1_sphere"]
    assert summary["final_pose"][:2] == [0.8, 0]
    random = summarise(
        NavigationRun(None, "random", 0, steps, False, {}, {}), footprint_m=(0.43, 0.38)
    )
    assert random["wrong_predictions_acted_on"] is None
    empty = summarise(NavigationRun(None, "avoid", 0, (), False, {}, {}), footprint_m=(0.4, 0.4))
    assert empty["collisions_per_100m"] is None and empty["final_pose"] is None


def test_heading_actions_map_both_ways():
    assert HEADING_ACTIONS_DEG == (-50.0, -30.0, -10.0, 10.0, 30.0, 50.0)
    for action in range(RECOVERY_ACTION + N_ESCAPES):
        rotate, drive = action_motion(action, actions="headings", recovery_deg=140.0, drive_m=0.7)
        assert motion_action(rotate, drive, recovery_deg=140.0) == action
    # The last two escapes back off and creep ahead (not behaviour 3, which drives 0.70 m).
    assert action_motion(
        RECOVERY_ACTION + N_ESCAPES - 2, actions="headings", recovery_deg=140.0, drive_m=0.7
    ) == (0.0, -BACKOFF_M)
    assert motion_action(0.0, BACKOFF_M, recovery_deg=140.0) == RECOVERY_ACTION + N_ESCAPES - 1
    assert motion_action(0.0, 0.7, recovery_deg=140.0) == 3
    with pytest.raises(ValueError):
        action_motion(
            RECOVERY_ACTION + N_ESCAPES, actions="headings", recovery_deg=140.0, drive_m=0.7
        )
    assert action_motion(3, actions="behaviours", recovery_deg=140.0, drive_m=0.7) == (0.0, 0.7)
    with pytest.raises(ValueError):
        action_motion(7, actions="behaviours", recovery_deg=140.0, drive_m=0.7)
    with pytest.raises(ValueError):
        motion_action(5.0, 0.7, recovery_deg=140.0)
