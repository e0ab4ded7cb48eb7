"""``ramps`` (Table 1) and ``gaps`` (Table 2) end to end at quick scale, their numbers checked
against the physics rerun here, and the pieces they are made of (scene placement, critical
values, tables)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from _report_numbers import missing_numbers

from afford.behaviours import BEHAVIOUR_NAMES
from afford.experiments.context import ExperimentContext
from afford.experiments.critical import (
    PAPER_READINGS,
    behaviour_maes,
    critical_value,
    reading_maes,
    relative_error,
    relative_errors,
)
from afford.experiments.gaps import GAP_CLEARANCE_M, critical_widths, gap_scene
from afford.experiments.paper import (
    ACCURACY,
    TABLE1_CRITICAL_SLOPES_DEG,
    TABLE2_CRITICAL_WIDTHS_M,
    table_mae,
)
from afford.experiments.ramps import RAMP_CLEARANCE_M, RAMP_LENGTH_M, critical_slopes, ramp_scene
from afford.experiments.runner import run_experiment
from afford.experiments.sweep_tables import front_reach_m, grid, table_markdown
from afford.sim.episode import run_episode
from afford.sim.robot import RobotSpec
from afford.sim.scene import Scene, footprint_corners

#: A body about 1.4 x wider than the default (the ``bodies`` experiment's kind of robot).
WIDE = RobotSpec(body_width_m=0.455, track_m=0.41)

#: Per experiment: the rows' key, the unit of their values, the scene builder.
KINDS = {
    "ramps": ("critical_slopes", "deg", lambda v, o: ramp_scene(slope_deg=v, orientation_deg=o)),
    "gaps": ("critical_widths", "m", lambda v, o: gap_scene(width_m=v, orientation_deg=o)),
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory, experiment_cache):
    """Both experiments once at quick scale, with the session's cache folder."""
    out = tmp_path_factory.mktemp("ramps-gaps")
    results = {
        name: run_experiment(name, scale="quick", seed=0, out=out, data_dir=experiment_cache)
        for name in KINDS
    }
    return out, results


def _outcome(scene: Scene, behaviour: int, robot: RobotSpec | None = None) -> bool:
    return bool(run_episode(scene, seed=0, robot=robot, behaviours=(behaviour,)).success[behaviour])


# -- the scenes ---------------------------------------------------------------------------------


@pytest.mark.parametrize("robot", [RobotSpec(), WIDE])
@pytest.mark.parametrize("orientation", [-45.0, -15.0, 0.0, 30.0])
def test_ramp_low_edge_is_the_clearance_beyond_the_body(robot, orientation):
    (ramp,) = ramp_scene(slope_deg=12.5, orientation_deg=orientation, robot=robot).objects
    assert ramp.yaw_deg == orientation and ramp.slope_deg == 12.5
    normal = np.array([math.cos(math.radians(orientation)), math.sin(math.radians(orientation))])
    # The ramp's nearest footprint point along its ascent is its low edge.
    near = min(float(np.dot(c, normal)) for c in footprint_corners(ramp))
    assert near == pytest.approx(front_reach_m(robot, orientation) + RAMP_CLEARANCE_M, abs=1e-9)
    # The low edge is centred on the line through the robot's centre.
    centre = np.asarray(ramp.center)
    assert float(np.dot(centre, normal)) == pytest.approx(near + RAMP_LENGTH_M / 2, abs=1e-9)
    assert abs(float(centre[0] * normal[1] - centre[1] * normal[0])) < 1e-9
    # The body's own corners all stay short of the low edge.
    length, width = robot.footprint_m
    body = [(sx * length / 2, sy * width / 2) for sx in (-1, 1) for sy in (-1, 1)]
    assert max(float(np.dot(c, normal)) for c in body) == pytest.approx(near - RAMP_CLEARANCE_M)


@pytest.mark.parametrize("robot", [RobotSpec(), WIDE])
@pytest.mark.parametrize("orientation", [-45.0, 0.0, 15.0])
def test_gap_near_edge_is_the_clearance_beyond_the_body(robot, orientation):
    (gap,) = gap_scene(width_m=0.17, orientation_deg=orientation, robot=robot).objects
    near, far = gap.offset_interval()
    assert near == pytest.approx(front_reach_m(robot, orientation) + GAP_CLEARANCE_M, abs=1e-9)
    assert far - near == pytest.approx(0.17)
    assert gap.yaw_deg == orientation


def test_zero_is_the_bare_floor_and_bad_values_are_refused():
    assert ramp_scene(slope_deg=0.0, orientation_deg=15.0).objects == ()
    assert gap_scene(width_m=0.0, orientation_deg=-30.0).objects == ()
    with pytest.raises(ValueError):
        ramp_scene(slope_deg=-1.0, orientation_deg=0.0)
    with pytest.raises(ValueError):
        gap_scene(width_m=-0.01, orientation_deg=0.0)
    # The wider body's obstacles lie farther out than the default body's.
    assert (
        gap_scene(width_m=0.1, orientation_deg=45.0, robot=WIDE).gaps()[0].offset_interval()[0]
        > gap_scene(width_m=0.1, orientation_deg=45.0).gaps()[0].offset_interval()[0]
    )


def test_grid_includes_both_ends_without_float_noise():
    widths = grid(0.0, 0.6, 0.03)
    assert len(widths) == 21 and widths[-1] == 0.6 and widths[7] == 0.21
    assert grid(0.0, 40.0, 0.5)[-1] == 40.0 and len(grid(0.0, 40.0, 0.5)) == 81
    with pytest.raises(ValueError):
        grid(0.0, 1.0, 0.0)


# -- critical values ----------------------------------------------------------------------------


def test_critical_value_edge_cases():
    values = [0.0, 1.0, 2.0, 3.0, 4.0]
    never = critical_value(values, [True] * 5)
    assert never == {"critical": None, "monotone": True, "recoveries": [], "last_afforded": 4.0}
    first = critical_value(values, [False, True, False, False, False])
    assert first["critical"] == 0.0 and first["recoveries"] == [1.0] and not first["monotone"]
    clean = critical_value(values, [True, True, False, False, False])
    assert clean["critical"] == 2.0 and clean["monotone"] and clean["last_afforded"] == 1.0
    back = critical_value(values, [True, False, True, False, True])
    assert back["critical"] == 1.0 and back["recoveries"] == [2.0, 4.0]
    assert back["last_afforded"] == 4.0
    always = critical_value(values, [False] * 5)
    assert always["critical"] == 0.0 and always["monotone"] and always["last_afforded"] is None
    assert critical_value([], [])["critical"] is None
    with pytest.raises(ValueError):
        critical_value([0.0, 2.0, 1.0], [True, True, True])
    with pytest.raises(ValueError):
        critical_value([0.0, 1.0], [True])


def test_table_marks_non_monotone_cells_and_unknown_values():
    rows = [
        {
            "orientation_deg": 0.0,
            "behaviour_index": b,
            "actual_m": 0.24 if b != 6 else None,
            "predicted_m": 0.3,
            "monotone": b != 2,
        }
        for b in range(7)
    ]
    text = table_markdown(rows, unit="m", scale=100.0, digits=0)
    line = text.splitlines()[2]
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[0] == "+0 deg"
    assert cells[1] == "30 / 24" and cells[3] == "30 / 24*" and cells[7] == "30 / -"
    assert all(name in text.splitlines()[0] for name in BEHAVIOUR_NAMES)


class _AlwaysAfforded:
    """A stand-in model that says every behaviour is afforded everywhere."""

    def predict(self, features):
        return np.ones((len(features), 7), dtype=int)


def test_another_body_and_another_model(tmp_path):
    """The ``bodies`` experiment's call: a wider robot's scenes and physics, a separate model."""
    ctx = ExperimentContext(
        name="t",
        scale="quick",
        seed=0,
        folder=tmp_path,
        data_dir=tmp_path / "data",
        sizes={},
        workers=1,
    )
    rows = critical_slopes(
        ctx,
        model=_AlwaysAfforded(),
        robot=WIDE,
        orientations_deg=[0.0],
        slopes_deg=[0.0, 34.0],
        label="wide-ramp",
    )
    assert [r["behaviour"] for r in rows] == list(BEHAVIOUR_NAMES)
    assert all(r["predicted_deg"] is None and r["predicted_outcomes"] == "11" for r in rows)
    forward = rows[3]
    scene = ramp_scene(slope_deg=34.0, orientation_deg=0.0, robot=WIDE)
    # The sweep's outcome is the wider body's own, in the scene placed for it.
    assert forward["actual_outcomes"][1] == ("1" if _outcome(scene, 3, WIDE) else "0")
    if forward["actual_deg"] is not None:
        assert forward["scene"] == scene.to_dict()
    widths = critical_widths(
        ctx,
        model=_AlwaysAfforded(),
        robot=WIDE,
        orientations_deg=[0.0],
        widths_m=[0.0],
        label="wide-gap",
    )
    assert len(widths) == 7 and all(r["actual_m"] is None for r in widths)


# -- the experiments end to end -----------------------------------------------------------------


@pytest.mark.parametrize("name", list(KINDS))
def test_report_files_and_tables(runs, name):
    out, results = runs
    folder = out / name
    for file in ("report.md", "results.json", "accuracy.png", "critical.png"):
        assert (folder / file).is_file(), file
    text = (folder / "report.md").read_text(encoding="utf-8")
    assert "| orientation | " + " | ".join(BEHAVIOUR_NAMES) + " |" in text
    assert "| orientation | ↑ | ↗ | ↘ |" in text
    assert "Where the outcome is not monotone" in text
    stored = json.loads((folder / "results.json").read_text(encoding="utf-8"))
    assert stored["experiment"] == name and stored["scale"] == "quick"
    assert stored["figures"] == ["accuracy.png", "critical.png"]


@pytest.mark.parametrize("name", list(KINDS))
def test_rows_agree_with_their_outcomes_and_scenes(runs, name):
    results = runs[1][name]
    key, unit, build = KINDS[name]
    rows = results[key]
    sweep = results["sweep"]
    values = sweep["values"]
    orientations = sweep["orientations_deg"]
    assert len(rows) == len(orientations) * 7
    assert sweep["n_scenes"] == len(orientations) * len(values)
    assert sweep["n_trials"] == 7 * sweep["n_scenes"]
    assert values[0] == 0.0 and values == sorted(values)
    for row in rows:
        actual, predicted = row[f"actual_{unit}"], row[f"predicted_{unit}"]
        outcomes, guesses = row["actual_outcomes"], row["predicted_outcomes"]
        assert len(outcomes) == len(guesses) == len(values)
        # The critical values are the first "0" of each string; recoveries the "1"s after it.
        first = outcomes.find("0")
        assert actual == (None if first < 0 else values[first])
        assert predicted == (None if guesses.find("0") < 0 else values[guesses.find("0")])
        after = zip(values[first:], outcomes[first:], strict=True)
        expected = [] if first < 0 else [v for v, o in after if o == "1"]
        assert row["recoveries"] == expected and row["monotone"] == (not expected)
        if actual is None:
            assert row["scene"] is None and row["reason"] is None
        else:
            assert row["reason"] not in (None, "", "success")
            assert row["scene"] == build(actual, row["orientation_deg"]).to_dict()
    pairs = [(r[f"predicted_{unit}"], r[f"actual_{unit}"]) for r in rows]
    both = [abs(p - a) for p, a in pairs if p is not None and a is not None]
    assert results["counts"]["both_known"] == len(both)
    assert results[f"mae_{unit}"] == pytest.approx(np.mean(both))
    assert results["counts"]["non_monotone"] == len(results["non_monotone"])


def test_flat_floor_is_traversable_for_every_behaviour(runs):
    """At slope 0 / width 0 (the bare floor) every behaviour succeeds in the physics."""
    _out, results = runs
    for name, (key, _unit, _build) in KINDS.items():
        assert all(r["actual_outcomes"][0] == "1" for r in results[name][key])


@pytest.mark.parametrize("name", list(KINDS))
def test_physics_rerun_at_the_critical_value(runs, name):
    """Rerun here: the reported critical scene fails, one step less succeeds, steeper or wider
    (on a monotone row) fails too."""
    results = runs[1][name]
    key, unit, build = KINDS[name]
    values = results["sweep"]["values"]
    step = values[1] - values[0]
    usable = [
        r
        for r in results[key]
        if r[f"actual_{unit}"] is not None
        and r["monotone"]
        and 0 < r[f"actual_{unit}"] <= values[-2]
    ]
    assert usable, "no monotone row with a known critical value inside the sweep"
    # The forward behaviour head-on if it qualifies, else the first usable row.
    row = next((r for r in usable if r["behaviour_index"] == 3 and r["orientation_deg"] == 0), None)
    row = row or usable[0]
    b, orientation, critical = row["behaviour_index"], row["orientation_deg"], row[f"actual_{unit}"]
    assert not _outcome(Scene.from_dict(row["scene"]), b)
    assert _outcome(build(round(critical - step, 9), orientation), b)
    assert not _outcome(build(round(critical + step, 9), orientation), b)


@pytest.mark.parametrize("name", list(KINDS))
def test_headline_and_paper_numbers(runs, name):
    results = runs[1][name]
    key, unit, _build = KINDS[name]
    table = TABLE1_CRITICAL_SLOPES_DEG if name == "ramps" else TABLE2_CRITICAL_WIDTHS_M
    paper_mae, paper_n = table_mae(table)
    assert results["paper_mae"] == pytest.approx(paper_mae)
    assert results["paper_mae_cells"] == paper_n
    assert paper_mae == pytest.approx(1.2 if name == "ramps" else 0.02, abs=1e-3)
    heads = {h["name"]: h for h in results["headline"]}
    accuracy = [r["accuracy"] for r in results["accuracy"]]
    assert len(accuracy) == 7 and all(0.0 <= a <= 1.0 for a in accuracy)
    assert heads["mean accuracy"]["ours"] == pytest.approx(np.mean(accuracy))
    assert heads["mean accuracy"]["paper"] == ACCURACY[name]
    scale = 1.0 if unit == "deg" else 100.0
    mae = heads[f"critical {'slope' if name == 'ramps' else 'width'} MAE"]
    assert mae["unit"] == ("deg" if name == "ramps" else "cm")
    assert mae["ours"] == pytest.approx(results[f"mae_{unit}"] * scale)
    assert mae["paper"] == pytest.approx(paper_mae * scale)
    forward = next(
        r for r in results[key] if r["behaviour_index"] == 3 and r["orientation_deg"] == 0
    )
    actual_head = next(h for h in results["headline"] if h["name"].startswith("actual critical"))
    value = forward[f"actual_{unit}"]
    assert actual_head["ours"] == (None if value is None else pytest.approx(value * scale))


def test_mae_per_behaviour_and_over_the_papers_three():
    # Two orientations: behaviour b errs by b + 1 at the first, is exact at the second; turn+60
    # never fails in the model at the first (left out), and turn-60 not at all in the physics.
    rows = []
    for orientation, exact in ((-15.0, False), (15.0, True)):
        for b in range(7):
            actual = None if b == 0 else 10.0
            predicted = 10.0 if exact else 10.0 + b + 1
            if b == 6 and not exact:
                predicted = None
            rows.append(
                {
                    "orientation_deg": orientation,
                    "behaviour_index": b,
                    "actual_deg": actual,
                    "predicted_deg": predicted,
                }
            )
    per = behaviour_maes(rows, "deg")
    assert list(per) == list(BEHAVIOUR_NAMES)
    assert per["turn-60"] == {"mae": None, "cells": 0}
    assert per["turn-40"] == {"mae": pytest.approx(1.0), "cells": 2}  # (2 + 0) / 2
    assert per["turn+0"] == {"mae": pytest.approx(2.0), "cells": 2}
    assert per["turn+60"] == {"mae": pytest.approx(0.0), "cells": 1}
    three = reading_maes(rows, "deg")
    assert list(three) == list(PAPER_READINGS)
    # turn-20, turn+0, turn+20: errors 3, 4, 5 and three zeros.
    assert three["turn-20, turn+0, turn+20"] == {"mae": pytest.approx(2.0), "cells": 6}
    # turn-60 has no cells; turn+0 errs 4 and 0; turn+60 only its exact cell.
    assert three["turn-60, turn+0, turn+60"] == {"mae": pytest.approx(4 / 3), "cells": 3}
    assert all(len(indices) == 3 and 3 in indices for indices in PAPER_READINGS.values())


def test_relative_error_divides_each_cells_error_by_its_actual_value():
    rows = [
        {"behaviour_index": 3, "actual_deg": 10.0, "predicted_deg": 11.0},  # 10 %
        {"behaviour_index": 3, "actual_deg": 20.0, "predicted_deg": 14.0},  # 30 %
        {"behaviour_index": 0, "actual_deg": 40.0, "predicted_deg": 38.0},  # 5 %
        {"behaviour_index": 2, "actual_deg": None, "predicted_deg": 12.0},  # unknown: left out
        {"behaviour_index": 4, "actual_deg": 12.0, "predicted_deg": None},  # unknown: left out
    ]
    assert relative_error(rows, "deg") == (pytest.approx(0.15), 3)
    assert relative_error(rows, "deg", (3,)) == (pytest.approx(0.2), 2)
    assert relative_error(rows, "deg", (5, 6)) == (None, 0)
    every = relative_errors(rows, "deg")
    assert list(every) == ["all seven", *PAPER_READINGS]
    assert every["turn-20, turn+0, turn+20"] == {"error": pytest.approx(0.2), "cells": 2}
    assert every["turn-60, turn+0, turn+60"] == {"error": pytest.approx(0.15), "cells": 3}


@pytest.mark.parametrize("name", KINDS)
def test_relative_errors_in_results_are_the_rows(runs, name):
    from afford.experiments.sweep_active import merged_rows

    results = runs[1][name]
    key, unit, _build = KINDS[name]
    assert results["relative_error"] == relative_errors(results[key], unit)
    paper = relative_error(results["paper_table"]["rows"], unit)
    assert (
        results["paper_relative_error"]["error"],
        results["paper_relative_error"]["cells"],
    ) == paper
    # The paper's own tables agree to 8.8 % (ramps) and 8.7 % (gaps) of the critical value.
    assert paper[0] == pytest.approx(0.088 if name == "ramps" else 0.087, abs=5e-4)
    active = results["active"]
    assert active["relative_error"] == relative_errors(
        merged_rows(results[key], active, unit), unit
    )


@pytest.mark.parametrize("name", KINDS)
def test_three_behaviour_maes_in_results_and_headline(runs, name):
    results = runs[1][name]
    key, unit, _build = KINDS[name]
    scale = 1.0 if unit == "deg" else 100.0
    quantity = "slope" if name == "ramps" else "width"
    heads = {h["name"]: h for h in results["headline"]}
    for reading, indices in PAPER_READINGS.items():
        errors = [
            abs(r[f"predicted_{unit}"] - r[f"actual_{unit}"])
            for r in results[key]
            if r["behaviour_index"] in indices
            and r[f"predicted_{unit}"] is not None
            and r[f"actual_{unit}"] is not None
        ]
        stored = results[f"mae_{unit}_three_behaviours"][reading]
        assert stored["cells"] == len(errors)
        head = heads[f"critical {quantity} MAE, {reading}"]
        if errors:
            assert stored["mae"] == pytest.approx(np.mean(errors))
            assert head["ours"] == pytest.approx(np.mean(errors) * scale)
        else:
            assert stored["mae"] is None and head["ours"] is None
    assert set(results[f"mae_{unit}_by_behaviour"]) == set(BEHAVIOUR_NAMES)


@pytest.mark.parametrize("name", KINDS)
def test_every_reported_number_is_in_results(runs, name):
    out, _ = runs
    results = json.loads((out / name / "results.json").read_text())
    missing = missing_numbers((out / name / "report.md").read_text(), results)
    assert not missing, f"{name}: numbers in report.md not in results.json: {missing}"


def check_sweep_reading(results, side, key, unit):
    """A model's reading of the random side's sweep (``side``: the active SVM's or trees'):
    cell for cell the same cells, each predicted critical value the first value its own
    predictions refuse, its MAE that of its predictions against the physics."""
    from afford.experiments.sweep_active import merged_rows

    rows, values = results[key], results["sweep"]["values"]
    assert [(r["orientation_deg"], r["behaviour_index"]) for r in side["rows"]] == [
        (r["orientation_deg"], r["behaviour_index"]) for r in rows
    ]
    for mine in side["rows"]:
        refused = [v for v, c in zip(values, mine["predicted_outcomes"], strict=True) if c == "0"]
        assert mine[f"predicted_{unit}"] == (refused[0] if refused else None)
    errors = [
        abs(r[f"predicted_{unit}"] - r[f"actual_{unit}"])
        for r in merged_rows(rows, side, unit)
        if r[f"predicted_{unit}"] is not None and r[f"actual_{unit}"] is not None
    ]
    assert side[f"mae_{unit}"] == (pytest.approx(np.mean(errors)) if errors else None)


@pytest.mark.parametrize("name", KINDS)
def test_active_side_reads_the_same_sweep_with_its_own_models(runs, name, experiment_cache):
    from afford.io.datasets import open_dataset
    from afford.io.models import read_model

    out, results = runs
    results = results[name]
    key, unit, _build = KINDS[name]
    active = results["active"]
    assert active["settings"] == {"round_size": 150, "pool": 300, "reselect_every": 4}
    assert "-active-" in active["dataset"] and active["dataset"] != results["dataset"]
    check_sweep_reading(results, active, key, unit)
    # A real active run of the same size: its trials' success rates are the dataset's.
    data = open_dataset(experiment_cache / "datasets" / active["dataset"])
    assert int(np.sum(data.done)) == results["sizes"]["episodes"]
    assert data.exploration["strategy"] == "active"
    success = np.asarray(data.outcomes)[np.asarray(data.done)].mean(axis=0)
    assert active["success_rate"] == pytest.approx(success.tolist())
    quantity = "slope" if name == "ramps" else "width"
    heads = {h["name"]: h for h in results["headline"]}
    assert heads[f"critical {quantity} MAE, active exploration"]["ours"] == (
        None
        if active[f"mae_{unit}"] is None
        else pytest.approx(active[f"mae_{unit}"] * (1 if unit == "deg" else 100))
    )
    assert "## Active exploration, side by side" in (out / name / "report.md").read_text()
    # The active run is also learned by boosted trees, read on the same sweep.
    trees = active["trees"]
    assert trees["learner"]["kind"] == "hgb"
    # On ReliefF's 320 per behaviour, the mean of five models (the active side's trees).
    assert trees["learner"]["config"]["n_relevant"] == 320
    assert trees["learner"]["config"]["n_models"] == 5
    # Learned from the active run itself (the context's cached model file), as the SVM side is.
    stem = Path(active["dataset"]).stem
    (path,) = (experiment_cache / "models").glob(f"{stem}-hgb-*.npz")
    saved = read_model(path)
    assert saved.provenance["learner"] == trees["learner"]
    assert saved.provenance["training"]["n_samples"] == results["sizes"]["episodes"]
    check_sweep_reading(results, trees, key, unit)
    assert f"critical {quantity} MAE, active exploration, boosted trees" in heads
    report = (out / name / "report.md").read_text()
    assert "| MAE | random (the paper's setup) | active | active, trees |" in report


def test_placed_side_learns_the_ascent_sampler_and_reads_the_same_sweep(runs, experiment_cache):
    from afford.io.datasets import open_dataset

    out, results = runs
    assert "placed" not in results["gaps"]  # only ramps has a placed sampler
    results = results["ramps"]
    key, unit, _build = KINDS["ramps"]
    placed = results["placed"]
    assert placed["sampler"] == "ramp-ascent"
    assert placed["dataset"].startswith("ramp-ascent-300-s0-")
    # A random run of the placed sampler, of the experiment's size and seed.
    data = open_dataset(experiment_cache / "datasets" / placed["dataset"])
    assert data.attrs["sampler"] == "ramp-ascent" and int(np.sum(data.done)) == 300
    assert data.exploration["strategy"] == "random"
    success = np.asarray(data.outcomes)[np.asarray(data.done)].mean(axis=0)
    assert placed["success_rate"] == pytest.approx(success.tolist())
    check_sweep_reading(results, placed, key, unit)
    check_sweep_reading(results, placed["trees"], key, unit)
    assert placed["trees"]["learner"]["config"]["n_relevant"] == 320
    # Both models scored on the paper's scenes, the random run's episodes, as they predict them.
    from afford.io.models import read_model

    random_run = open_dataset(experiment_cache / "datasets" / results["dataset"])
    done = np.asarray(random_run.done)
    truth = np.asarray(random_run.outcomes)[done] == 1
    stem = Path(placed["dataset"]).stem
    for side, pattern in ((placed, f"{stem}-n160-*.npz"), (placed["trees"], f"{stem}-hgb-*.npz")):
        scores = side["paper_scenes"]
        assert scores["dataset"] == results["dataset"] and scores["episodes"] == 300
        (path,) = (experiment_cache / "models").glob(pattern)
        model = read_model(path).model
        predicted = np.asarray(model.predict(np.asarray(random_run.features)[done])) == 1
        assert scores["accuracy"] == pytest.approx((predicted == truth).mean(axis=0).tolist())
        assert scores["mean_accuracy"] == pytest.approx(np.mean(scores["accuracy"]))
        assert all(0 <= b <= 1 for b in scores["balanced_accuracy"])
    heads = {h["name"]: h for h in results["headline"]}
    for label, side in (("", placed), (", boosted trees", placed["trees"])):
        head = heads[f"critical slope MAE, ramp-ascent training{label}"]
        assert head["ours"] == (None if side["mae_deg"] is None else pytest.approx(side["mae_deg"]))
    report = (out / "ramps" / "report.md").read_text()
    assert "## Training scenes on the sweep's bearing, side by side" in report
    assert (
        "| MAE | random (the paper's setup) | `ramp-ascent`, SVM | `ramp-ascent`, trees | "
        "`ramp-ascent` active, SVM | `ramp-ascent` active, trees |"
    ) in report


def test_placed_side_explores_the_ascent_sampler_actively_too(runs, experiment_cache):
    from afford.io.datasets import open_dataset
    from afford.io.models import read_model

    out, results = runs
    results = results["ramps"]
    key, unit, _build = KINDS["ramps"]
    placed, active = results["placed"], results["placed"]["active"]
    # An active run of the placed sampler with the active side's settings, not a random one.
    assert active["settings"] == results["active"]["settings"]
    assert active["dataset"].startswith("ramp-ascent-active-300-s0-")
    data = open_dataset(experiment_cache / "datasets" / active["dataset"])
    assert data.attrs["sampler"] == "ramp-ascent" and int(np.sum(data.done)) == 300
    assert data.exploration["strategy"] == "active"
    # Its first round is random: the random run's first episodes, scene for scene.
    random_run = open_dataset(experiment_cache / "datasets" / placed["dataset"])
    first = active["settings"]["round_size"]
    assert np.array_equal(
        np.asarray(data.episode_seed)[:first], np.asarray(random_run.episode_seed)[:first]
    )
    success = np.asarray(data.outcomes)[np.asarray(data.done)].mean(axis=0)
    assert active["success_rate"] == pytest.approx(success.tolist())
    check_sweep_reading(results, active, key, unit)
    check_sweep_reading(results, active["trees"], key, unit)
    # Both its models are the context's own, learned from the active run.
    stem = Path(active["dataset"]).stem
    for side, pattern in ((active, f"{stem}-n160-*.npz"), (active["trees"], f"{stem}-hgb-*.npz")):
        (path,) = (experiment_cache / "models").glob(pattern)
        assert read_model(path).provenance["training"]["n_samples"] == 300
        assert side["paper_scenes"]["dataset"] == results["dataset"]
    heads = {h["name"]: h for h in results["headline"]}
    names = [h["name"] for h in results["headline"]]
    for label, side in (("", active), (", boosted trees", active["trees"])):
        head = heads[f"critical slope MAE, ramp-ascent active training{label}"]
        assert head["ours"] == (None if side["mae_deg"] is None else pytest.approx(side["mae_deg"]))
    # After every earlier row, so that an index over old and new runs lines them up.
    assert names.index("critical slope MAE, ramp-ascent active training") > names.index(
        "critical slope MAE, ramp-ascent training, boosted trees, turn-20, turn+0, turn+20"
    )
    report = (out / "ramps" / "report.md").read_text()
    assert "Predicted (`ramp-ascent` active, trees) / actual critical slope" in report
    assert "of the active run is right in" in report
