"""SimConfig and RobotSpec: validated on construction, from Python as from a saved JSON dict."""

from __future__ import annotations

import dataclasses

import pytest

from afford.errors import InputError
from afford.sim.robot import RobotSpec
from afford.sim.settings import SimConfig
from afford.validation import from_dict, to_dict


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"timestep_s": -0.005}, "timestep_s: must be > 0"),
        ({"settle_s": float("inf")}, "settle_s: must be finite"),
        ({"max_drop_m": 0.0}, "max_drop_m: must be > 0"),
        ({"sleep": 1}, "sleep: must be true or false"),
        ({"drive_speed_m_s": "0.5"}, "drive_speed_m_s: must be a number"),
        ({"control_period_s": 0.021}, "control_period_s: must be a whole number of timesteps"),
        ({"bogus": 1.0}, "bogus: unknown field"),
    ],
)
def test_sim_config_refuses_bad_values(kwargs, message):
    with pytest.raises(InputError, match=message):
        SimConfig(**kwargs)


def test_sim_config_from_a_saved_dict_names_the_path():
    with pytest.raises(InputError, match=r"^sim\.timestep_s: must be > 0"):
        from_dict(SimConfig, {"timestep_s": -1}, where="sim")
    with pytest.raises(InputError, match=r"^sim\.control_period_s: must be a whole number"):
        from_dict(SimConfig, {"control_period_s": 0.013}, where="sim")


def test_sim_config_round_trips_and_keeps_its_defaults():
    config = SimConfig(timestep_s=0.002, control_period_s=0.02, sleep=False)
    assert from_dict(SimConfig, to_dict(config), where="sim") == config
    assert config.steps_per_control == 10
    default = SimConfig()
    assert (default.timestep_s, default.settle_s, default.drive_distance_m) == (0.005, 0.6, 0.7)
    assert isinstance(SimConfig(settle_s=1).settle_s, float)  # an int is a valid float
    assert dataclasses.replace(default, settle_s=0.3).settle_s == 0.3


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"track_m": -0.28}, "track_m: must be > 0"),
        ({"wheel_x_m": (0.1, 0.0)}, r"wheel_x_m"),
        ({"wheel_x_m": (0.1, float("nan"), -0.1)}, r"wheel_x_m\[1\]: must be finite"),
        ({"scanner_housing_size_m": (0.1, 0.0, 0.2)}, r"scanner_housing_size_m\[1\]: must be > 0"),
        ({"total_mass_kg": 5.0}, "total_mass_kg: must exceed the wheels' and the scanner's mass"),
        ({"ground_clearance_m": 0.2}, "ground_clearance_m: must be below the wheel diameter"),
        ({"scanner_height_m": 0.2}, "scanner_height_m: must be above the chassis top"),
    ],
)
def test_robot_spec_refuses_bad_values(kwargs, message):
    with pytest.raises(InputError, match=message):
        RobotSpec(**kwargs)


def test_robot_spec_from_a_saved_dict():
    robot = RobotSpec(wheel_x_m=(0.15, 0.0, -0.15))
    saved = to_dict(robot)
    assert saved["wheel_x_m"] == [0.15, 0.0, -0.15]
    assert from_dict(RobotSpec, saved, where="robot") == robot
    with pytest.raises(InputError, match=r"^robot\.total_mass_kg: must exceed"):
        from_dict(RobotSpec, {"total_mass_kg": 3.0}, where="robot")
    assert RobotSpec().chassis_mass_kg == pytest.approx(15.1)
