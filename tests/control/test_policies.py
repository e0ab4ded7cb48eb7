"""The navigation controllers (Figure 10) on hand-made observations."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from afford.control import (
    CONTROLLER_NAMES,
    PRIORITY,
    RECOVERY_DEG,
    AggressiveController,
    AvoidController,
    CautiousController,
    Decision,
    Observation,
    OracleController,
    RandomController,
    make_controller,
)
from afford.control.policies import afforded_runs
from afford.errors import InputError
from afford.geometry import SCANNER_TO_ROBOT, ScannerSpec, unit_directions

SPEC = ScannerSpec()


def flags(*indices: int) -> np.ndarray:
    out = np.zeros(7, dtype=bool)
    out[list(indices)] = True
    return out


def predicted(*indices: int) -> Observation:
    return Observation(afforded=flags(*indices))


def wall_image(x_m: float) -> np.ndarray:
    """A processed image of the floor and an endless wall ``x_m`` ahead of the body centre
    (the robot's own body left out: it is not an obstacle either way)."""
    directions = unit_directions(SPEC) @ SCANNER_TO_ROBOT.T
    origin = np.array([0.14, 0.0, 0.40])
    with np.errstate(divide="ignore"):
        floor = np.where(directions[..., 2] < 0, -origin[2] / directions[..., 2], np.inf)
        wall = np.where(directions[..., 0] > 0, (x_m - origin[0]) / directions[..., 0], np.inf)
    ranges = np.minimum(floor, wall)
    return np.where(ranges < SPEC.max_range_m, ranges, SPEC.max_range_m).astype(np.float32)


def test_priority_is_forward_then_the_smallest_turns_left_first():
    assert PRIORITY == (3, 4, 2, 5, 1, 6, 0)
    aggressive = AggressiveController()
    assert aggressive.decide(predicted(*range(7))).behaviour == 3
    assert aggressive.decide(predicted(2, 4)).behaviour == 4
    assert aggressive.decide(predicted(1, 5)).behaviour == 5
    assert aggressive.decide(predicted(0, 1)).behaviour == 1
    decision = aggressive.decide(predicted(0))
    assert decision == Decision(
        rotate_deg=-60.0, drive_m=0.70, behaviour=0, kind="behaviour", considered=flags(0),
        group=(0,),
    )  # fmt: skip
    assert decision.considered == (True,) + (False,) * 6


def test_cautious_heads_for_the_middle_of_the_longest_run():
    cautious = CautiousController()
    ten = cautious.decide(predicted(3, 4))
    assert (ten.rotate_deg, ten.drive_m, ten.behaviour, ten.kind) == (10.0, 0.70, None, "heading")
    assert ten.group == (3, 4)
    zero = cautious.decide(predicted(2, 3, 4))
    assert (zero.rotate_deg, zero.behaviour, zero.kind, zero.group) == (
        0.0,
        3,
        "behaviour",
        (2, 3, 4),
    )
    assert cautious.decide(predicted(*range(7))).behaviour == 3
    assert cautious.decide(predicted(0, 1, 2, 3, 4, 5)).rotate_deg == -10.0
    # The longer run wins over the smaller turn.
    assert cautious.decide(predicted(0, 1, 2, 4, 5)).rotate_deg == -40.0


def test_cautious_refuses_lone_behaviours():
    cautious = CautiousController()
    for alone in (predicted(3), predicted(1, 3, 5), predicted(0, 6), predicted()):
        decision = cautious.decide(alone)
        assert decision.kind == "recovery" and decision.drive_m == 0.0
        assert decision.considered == tuple(alone.afforded.tolist())


def test_cautious_ties_go_to_the_smallest_turn_then_left():
    cautious = CautiousController()
    assert cautious.decide(predicted(0, 1, 5, 6)).rotate_deg == 50.0
    assert cautious.decide(predicted(1, 2, 4, 5)).rotate_deg == 30.0
    assert cautious.decide(predicted(0, 1, 3, 4)).rotate_deg == 10.0
    assert cautious.decide(predicted(0, 1, 2, 4, 5, 6)).rotate_deg == 40.0


def test_runs_of_afforded_behaviours():
    assert afforded_runs(flags(1, 3, 4, 5)) == [(1,), (3, 4, 5)]
    assert afforded_runs(flags()) == []
    assert afforded_runs(flags(*range(7))) == [tuple(range(7))]


def test_every_controller_recovers_the_same_way_when_nothing_is_afforded():
    nothing = Observation(
        afforded=flags(),
        truly_afforded=flags(),
        range_image=np.full(SPEC.image_shape, 0.5, dtype=np.float32),  # everything at 0.5 m
    )
    for name in ("aggressive", "cautious", "avoid", "oracle"):
        decision = make_controller(name).decide(nothing)
        assert (decision.rotate_deg, decision.drive_m, decision.behaviour, decision.kind) == (
            RECOVERY_DEG,
            0.0,
            None,
            "recovery",
        ), name
        assert decision.group == ()
        custom = make_controller(name, recovery_deg=-90.0).decide(nothing)
        assert custom.rotate_deg == -90.0 and custom.kind == "recovery"
    assert RECOVERY_DEG == 140.0


@pytest.mark.parametrize("bad", [0, 0.0, 200.0, float("nan"), True, "90"])
def test_bad_recovery_angles_are_refused(bad):
    with pytest.raises(InputError, match="recovery_deg"):
        make_controller("aggressive", recovery_deg=bad)


def test_random_is_uniform_and_reproducible_for_a_seed():
    def run(controller, n=300):
        return [controller.decide(Observation()).behaviour for _ in range(n)]

    first = run(RandomController(seed=7))
    assert first == run(make_controller("random", seed=7))
    assert first != run(RandomController(seed=8))
    assert set(first) == set(range(7))
    controller = RandomController(seed=7)
    run(controller, 5)
    controller.reset()  # back to the seed it was made with
    assert run(controller) == first
    controller.reset(3)
    assert run(controller) == run(RandomController(seed=3))
    assert all(RandomController().decide(Observation()).considered)
    with pytest.raises(InputError, match="seed"):
        RandomController(seed=-1)


def test_oracle_follows_what_truly_succeeds_not_the_predictions():
    oracle = OracleController()
    decision = oracle.decide(Observation(afforded=flags(*range(7)), truly_afforded=flags(0, 6)))
    assert decision.behaviour == 6
    assert decision.considered == tuple(flags(0, 6).tolist())
    assert oracle.decide(Observation(truly_afforded=flags(1, 6))).behaviour == 1  # -40 first


def test_avoid_turns_away_from_a_wall_by_the_aggressive_priority():
    avoid = AvoidController()
    # A wall 0.8 m ahead blocks -40..+40: the +60 deg turn is the first free one.
    decision = avoid.decide(Observation(range_image=wall_image(0.8), afforded=flags()))
    assert decision.considered == tuple(flags(0, 6).tolist())
    assert decision.behaviour == 6
    # 1.2 m away the wall blocks nothing: forward.
    assert avoid.decide(Observation(range_image=wall_image(1.2))).behaviour == 3


def test_avoid_reads_the_body_it_is_given():
    from afford.sim.robot import RobotSpec

    # A robot 1 m wide blocks on a wall beside its path that the default body clears.
    image = wall_image(0.8)
    wide = make_controller("avoid", body=RobotSpec(body_width_m=1.0, track_m=0.9))
    assert wide.decide(Observation(range_image=image)).considered == (False,) * 7


def test_needs_and_missing_fields():
    needs = {name: make_controller(name).needs for name in CONTROLLER_NAMES}
    assert needs == {
        "aggressive": {"prediction"},
        "cautious": {"prediction"},
        "avoid": {"image"},
        "random": set(),
        "oracle": {"physics"},
    }
    with pytest.raises(InputError, match="observation.afforded"):
        AggressiveController().decide(Observation(truly_afforded=flags(3)))
    with pytest.raises(InputError, match="observation.truly_afforded"):
        OracleController().decide(predicted(3))
    with pytest.raises(InputError, match="observation.range_image"):
        AvoidController().decide(predicted(3))


def test_observations_are_checked_and_read_only():
    observation = Observation(afforded=[1, 0, 0, 1, 0, 0, 0], margins=[0.5] * 7)
    assert observation.afforded.dtype == bool and observation.afforded.tolist()[3]
    with pytest.raises(ValueError):
        observation.afforded[0] = False
    for bad in ([True] * 6, [2] * 7, ["yes"] * 7):
        with pytest.raises(InputError, match="observation.afforded"):
            Observation(afforded=bad)
    with pytest.raises(InputError, match="observation.margins"):
        Observation(margins=[float("nan")] * 7)
    with pytest.raises(InputError, match="observation.range_image"):
        Observation(range_image=np.zeros(5))


def test_decisions_are_checked():
    with pytest.raises(InputError, match="decision.kind"):
        Decision(rotate_deg=0.0, drive_m=0.7, behaviour=3, kind="jump", considered=flags())
    with pytest.raises(InputError, match="decision.behaviour"):
        Decision(rotate_deg=10.0, drive_m=0.7, behaviour=None, kind="behaviour", considered=flags())
    with pytest.raises(InputError, match="decision.behaviour"):
        Decision(rotate_deg=0.0, drive_m=0.7, behaviour=9, kind="behaviour", considered=flags())


def test_make_controller_knows_the_five_and_refuses_others():
    assert CONTROLLER_NAMES == ("aggressive", "cautious", "avoid", "random", "oracle")
    for name in CONTROLLER_NAMES:
        assert make_controller(name).name == name
    with pytest.raises(InputError) as error:
        make_controller("greedy")
    assert error.value.field == "controller"
    assert str(error.value) == (
        "controller: must be one of aggressive, cautious, avoid, random, oracle (got 'greedy')"
    )


def test_the_controllers_import_no_simulator():
    code = (
        "import sys, afford.control.policies, afford.control; "
        "print('mujoco' in sys.modules, 'afford.sim' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.split()
    assert out == ["False", "False"]
