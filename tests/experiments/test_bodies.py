"""``bodies`` (beyond the paper) end to end at quick scale, and its bodies on their own.

The experiment runs once (the session's shared cache, so the default body's datasets are the
other experiments'); the checks then put fresh hanging boxes at the reported drive-under heights
and apertures in the physics of two bodies, rebuild the cross-body table's numbers from the
per-body entries, and trace every number of the report back to ``results.json``.
"""

from __future__ import annotations

import json
import math

import matplotlib.image
import numpy as np
import pytest
from _report_numbers import missing_numbers

from afford.config import from_dict
from afford.experiments.bodies import (
    BODIES,
    SIZES,
    approach_angle_deg,
    body_checks,
    larger_wheels_body,
    sampler_params,
    taller_body,
    wider_body,
)
from afford.experiments.bodies_plot import QUANTITIES
from afford.experiments.hanging_grid import BOX_SIZE_M, GO_FORWARD, box_scene
from afford.experiments.runner import run_experiment
from afford.experiments.sweeps import simulate_scenes
from afford.sim.robot import RobotSpec

NAMES = list(SIZES["quick"].bodies)
HALF = BOX_SIZE_M / 2


@pytest.fixture(scope="module")
def run(tmp_path_factory, experiment_cache):
    out = tmp_path_factory.mktemp("bodies")
    results = run_experiment("bodies", scale="quick", seed=0, out=out, data_dir=experiment_cache)
    entries = {e["name"]: e for e in results["bodies"]}
    return out, results, entries


def _go_forward(robot, centres):
    """Go-forward's outcome in the physics of ``robot`` with one box at each of ``centres``."""
    scenes = [box_scene(c, name=f"bodies test box {k}") for k, c in enumerate(centres)]
    result = simulate_scenes(
        scenes, seed=0, label="bodies-test", behaviours=(GO_FORWARD,), robot=robot, scan=False
    )
    return result.success[:, GO_FORWARD].tolist()


# -- the bodies, without the experiment ----------------------------------------------------------
def test_bodies_are_what_they_claim():
    default, taller, wider, wheels = (BODIES[n] for n in ("default", "taller", "wider", "wheels"))
    assert default == RobotSpec()
    assert taller == taller_body() and wider == wider_body() and wheels == larger_wheels_body()
    assert taller.height_m == pytest.approx(1.5 * default.height_m, abs=1e-9)
    assert taller.ground_clearance_m == default.ground_clearance_m
    # The scanner stays inside its housing, at the same relative height.
    bottom = taller.ground_clearance_m + taller.body_height_m
    assert bottom < taller.scanner_height_m < taller.height_m
    default_bottom = default.ground_clearance_m + default.body_height_m
    share = (default.scanner_height_m - default_bottom) / default.scanner_housing_size_m[2]
    assert (taller.scanner_height_m - bottom) / taller.scanner_housing_size_m[2] == pytest.approx(
        share, abs=1e-3
    )
    assert wider.footprint_m[1] == pytest.approx(1.4 * default.footprint_m[1], abs=1e-9)
    assert wider.body_width_m - wider.track_m == pytest.approx(
        default.body_width_m - default.track_m
    )
    assert wheels.wheel_radius_m == pytest.approx(1.4 * default.wheel_radius_m, abs=1e-4)
    # Neighbouring tyres keep their gap; the push at the rim stays.
    gap = wheels.wheel_x_m[0] - wheels.wheel_x_m[1] - 2 * wheels.wheel_radius_m
    assert gap == pytest.approx(0.14 - 2 * default.wheel_radius_m, abs=1e-4) and gap > 0
    push = wheels.wheel_torque_limit_n_m / wheels.wheel_radius_m
    assert push == pytest.approx(default.wheel_torque_limit_n_m / default.wheel_radius_m, rel=1e-3)
    # Heavier bodies, each a valid RobotSpec (it validates on construction).
    for body in (taller, wider, wheels):
        assert body.total_mass_kg > default.total_mass_kg


def test_sampler_params_follow_the_footprint():
    assert all(sampler_params(s, BODIES["default"]) is None for s in ("hanging", "ramp", "gap"))
    wider, taller = BODIES["wider"], BODIES["taller"]
    assert sampler_params("hanging", wider)["robot_half_width_m"] == pytest.approx(0.19 + 0.065)
    assert sampler_params("hanging", taller)["robot_height_m"] == pytest.approx(0.72)
    assert sampler_params("gap", wider) == {
        "robot_half_length_m": 0.215,
        "robot_half_width_m": 0.255,
    }
    lo, hi = sampler_params("ramp", BODIES["wheels"])["near_edge_x_range_m"]
    assert lo == pytest.approx(0.3 + (BODIES["wheels"].footprint_m[0] - 0.43) / 2)
    with pytest.raises(ValueError):
        sampler_params("clutter", wider)


def test_approach_angle_is_tangent_to_the_front_tyre():
    body = RobotSpec()
    t = math.radians(approach_angle_deg(body))
    corner = np.array([body.body_length_m / 2, body.ground_clearance_m])
    centre = np.array([max(body.wheel_x_m), body.wheel_radius_m])
    # The line through the chassis' front edge at the angle t: its distance to the axle is r.
    direction = np.array([math.cos(t), math.sin(t)])
    offset = centre - corner
    distance = abs(offset[0] * direction[1] - offset[1] * direction[0])
    assert distance == pytest.approx(body.wheel_radius_m, abs=1e-9)
    assert approach_angle_deg(BODIES["wheels"]) == 90.0  # its tyres reach beyond the chassis


def test_larger_wheels_body_drives_turns_and_sees_the_floor():
    """The paper-scale fourth body (not in the quick run) passes the same physics checks."""
    checks = body_checks(BODIES["wheels"])
    assert checks["drives_and_turns"] and checks["sees_floor_ahead"]
    assert [b["reason"] for b in checks["behaviours"]] == ["success"] * 7


# -- the experiment -----------------------------------------------------------------------------
def test_report_files_exist(run):
    out, results, _ = run
    folder = out / "bodies"
    assert (folder / "report.md").is_file() and (folder / "results.json").is_file()
    assert results["figures"] == ["bodies.png"]
    image = matplotlib.image.imread(folder / "bodies.png")
    assert image.shape[0] > 300 and image.shape[1] > 600


def test_every_body_has_its_robot_spec_and_checks(run):
    _, results, entries = run
    assert [e["name"] for e in results["bodies"]] == NAMES
    for name, e in entries.items():
        assert from_dict(RobotSpec, e["robot"]) == BODIES[name]
        assert e["checks"]["drives_and_turns"], name
        assert e["checks"]["sees_floor_ahead"], name
        assert set(e["accuracy"]) == {"hanging", "ramp", "gap"}
        for sampler, acc in e["accuracy"].items():
            assert 0.5 <= acc["mean"]["accuracy"] <= 1.0, (name, sampler)
        assert set(e["critical"]) == {key for key, *_ in QUANTITIES}
        sizes = SIZES["quick"]
        episodes = sizes.episodes_default if name == "default" else sizes.episodes_other
        assert e["episodes"] == episodes


def test_taller_body_drives_under_higher_and_wider_body_needs_wider_apertures(run):
    _, results, entries = run
    step = SIZES["quick"].step_m
    height = {n: entries[n]["critical"]["drive_under_height"]["actual"] for n in NAMES}
    aperture = {n: entries[n]["critical"]["aperture"]["actual"] for n in NAMES}
    assert height["taller"] > height["default"] + 2 * step
    assert height["wider"] == pytest.approx(height["default"], abs=step + 1e-9)
    assert aperture["wider"] > aperture["default"] + step
    assert aperture["taller"] == pytest.approx(aperture["default"], abs=2 * step + 1e-9)
    # Each body's drive-under height is its own height to a grid step.
    for n in NAMES:
        assert height[n] == pytest.approx(BODIES[n].height_m, abs=step + 1e-9)
    headline = {h["name"]: h["ours"] for h in results["headline"]}
    ratio = headline["taller / default: actual drive-under height"]
    assert ratio == pytest.approx(height["taller"] / height["default"])
    assert headline["default: drive-under height / body height"] == pytest.approx(
        height["default"] / BODIES["default"].height_m
    )


def test_reported_heights_and_apertures_hold_in_fresh_physics(run):
    """Boxes just clear of the reported boundary: a box the default body drives under stops the
    taller one, and a box beside the default body's path stops the wider one."""
    _, _, entries = run
    c = {n: entries[n]["critical"] for n in NAMES}
    x = 0.6  # on the path, before the end of the 0.70 m drive
    over_default = c["default"]["drive_under_height"]["actual"] + 0.02 + HALF
    over_taller = c["taller"]["drive_under_height"]["actual"] + 0.02 + HALF
    assert _go_forward(None, [(x, 0.0, over_default)]) == [True]
    assert _go_forward(BODIES["taller"], [(x, 0.0, over_default), (x, 0.0, over_taller)]) == [
        False,
        True,
    ]
    mid = BODIES["default"].ground_clearance_m + BODIES["default"].body_height_m / 2
    beside_default = c["default"]["aperture"]["actual"] / 2 + 0.02 + HALF
    beside_wider = c["wider"]["aperture"]["actual"] / 2 + 0.02 + HALF
    assert _go_forward(None, [(x, beside_default, mid), (x, -beside_default, mid)]) == [True, True]
    assert _go_forward(BODIES["wider"], [(x, beside_default, mid), (x, beside_wider, mid)]) == [
        False,
        True,
    ]


def test_cross_body_table_is_complete_and_follows_from_the_entries(run):
    _, results, entries = run
    rows = results["cross_body"]
    keys = [key for key, *_ in QUANTITIES]
    pairs = [(a, b) for a in NAMES for b in NAMES if a != b]
    assert sorted((r["model_body"], r["scan_body"], r["quantity"]) for r in rows) == sorted(
        (a, b, k) for a, b in pairs for k in keys
    )
    for r in rows:
        own = entries[r["scan_body"]]["critical"][r["quantity"]]
        assert r["actual"] == own["actual"] and r["predicted_own"] == own["predicted"]
        model = entries[r["model_body"]]["critical"][r["quantity"]]
        assert r["actual_model_body"] == model["actual"]
        if r["predicted"] is not None and r["actual"] is not None:
            assert r["error"] == pytest.approx(r["predicted"] - r["actual"])
        if r["carried_over"] is not None:
            assert r["carried_over"] == pytest.approx(r["error"] / r["expected_error"])
        assert r["direction"] in {
            "as expected",
            "opposite",
            "none",
            "no body difference",
            "unknown",
        }
    # The taller body's actual drive-under height differs from the default's: a direction.
    row = next(
        r
        for r in rows
        if (r["model_body"], r["scan_body"], r["quantity"])
        == ("default", "taller", "drive_under_height")
    )
    assert row["expected_error"] < 0
    assert row["direction"] in {"as expected", "opposite", "none", "unknown"}
    accuracy = results["cross_body_accuracy"]
    assert sorted((r["model_body"], r["data_body"], r["sampler"]) for r in accuracy) == sorted(
        (a, b, s) for a, b in pairs for s in ("hanging", "ramp", "gap")
    )
    for r in accuracy:
        assert 0.0 <= r["false_afforded"] + r["false_blocked"] <= 1.0
        assert r["go_forward_accuracy"] == pytest.approx(
            1 - r["false_afforded"] - r["false_blocked"]
        )
        assert r["same_scanner_height"] == ("taller" not in (r["model_body"], r["data_body"]))


def test_a_cross_body_accuracy_recomputes(run, tmp_path, experiment_cache):
    """The default body's models read on the taller body's hanging exploration, again."""
    from afford.experiments.bodies import cross_accuracy
    from afford.experiments.context import ExperimentContext

    _, results, entries = run
    ctx = ExperimentContext(
        name="t", scale="quick", seed=0, folder=tmp_path, data_dir=experiment_cache, sizes={}
    )
    data = experiment_cache / "datasets"
    model = ctx.learned(data / entries["default"]["datasets"]["hanging"]).model
    again = cross_accuracy(model, data / entries["taller"]["datasets"]["hanging"])
    row = next(
        r
        for r in results["cross_body_accuracy"]
        if (r["model_body"], r["data_body"], r["sampler"]) == ("default", "taller", "hanging")
    )
    assert again["go_forward_accuracy"] == pytest.approx(row["go_forward_accuracy"])
    assert again["mean"]["accuracy"] == pytest.approx(row["mean"]["accuracy"])


def test_every_reported_number_is_in_results(run):
    out, _, _ = run
    results = json.loads((out / "bodies" / "results.json").read_text())
    missing = missing_numbers((out / "bodies" / "report.md").read_text(), results)
    assert not missing, f"numbers in report.md not in results.json: {missing}"
