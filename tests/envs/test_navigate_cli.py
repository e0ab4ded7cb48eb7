"""``afford navigate`` through :func:`afford.cli.main` in-process: the run folder, the JSON
summary, refusing and replacing an earlier run, a hand-made room file, a baseline without a model,
and reproducible steps."""

from __future__ import annotations

import contextlib
import io
import json
import shutil

import numpy as np
import pytest

from afford.cli import main
from afford.io.pretrained import NAVIGATION_MIN_MARGIN, ROOMS_DATASET_IDS
from afford.io.scenes import load_scene, save_scene
from afford.sim.room import Room, Start
from afford.sim.scene import Box, Scene, Sphere

SUMMARY_KEYS = {
    "distance_m",
    "collisions",
    "collisions_per_100m",
    "move_failures",
    "move_failures_per_100m",
    "recovery_failures",
    "recovery_failures_per_100m",
    "goal_reached",
    "spl",
    "steps",
    "final_pose",
    "pushed_objects",
}
FILES = {"summary.json", "steps.jsonl", "trajectory.npy", "scene.json", "run.png"}
STEP_KEYS = {
    "step",
    "start_pose",
    "end_pose",
    "kind",
    "behaviour",
    "rotate_deg",
    "drive_m",
    "afforded",
    "margins",
    "considered",
    "success",
    "reason",
    "distance_m",
    "pushed",
}
# A small room: a ball ahead, a box on the left.
ROOM = Scene(
    objects=(
        Sphere(center=(0.0, 0.0), radius=0.12),
        Box(center=(0.3, 0.7), size=(0.4, 0.4, 0.5)),
    ),
    room=Room(size_m=(3.0, 2.0)),
    start=Start(x=-0.9, y=0.0, yaw_deg=10.0),
)


def navigate(capsys, *args):
    """Run ``afford navigate ARGS``; (exit code, stdout, stderr)."""
    capsys.readouterr()
    code = main(["navigate", *map(str, args)])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def cautious_args(model, out, *extra):
    return (
        "--model",
        model,
        "--room",
        "office",
        "--seed",
        1,
        "--controller",
        "cautious",
        "--steps",
        5,
        "--out",
        out,
        *extra,
    )


def snapshot(folder):
    """Every file under ``folder`` with its bytes and modification time."""
    return {
        p.relative_to(folder).as_posix(): (p.read_bytes(), p.stat().st_mtime_ns)
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def lines_of(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def run_main(args):
    """``afford ARGS`` in-process with stdout and stderr captured by hand (for a module-scoped
    fixture, where capsys is not available): (exit code, stdout, stderr)."""
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main([str(a) for a in args])
    return code, stdout.getvalue(), stderr.getvalue()


@pytest.fixture(scope="module")
def first_run(quick_clutter_model, tmp_path_factory):
    """The cautious controller for 5 steps in office room 1 with pictures, twice: without and
    with --json, into two folders."""
    out = tmp_path_factory.mktemp("navigate") / "run"
    out_json = out.parent / "run-json"
    code, stdout, _ = run_main(["navigate", *cautious_args(quick_clutter_model, out, "--png")])
    code_json, stdout_json, _ = run_main(
        ["navigate", *cautious_args(quick_clutter_model, out_json, "--png", "--json")]
    )
    return {
        "code": code,
        "out": out,
        "stdout": stdout,
        "code_json": code_json,
        "out_json": out_json,
        "stdout_json": stdout_json,
        "model": quick_clutter_model,
    }


def test_a_run_exits_0_and_prints_its_summary_as_json(first_run):
    assert first_run["code"] == 0 and first_run["code_json"] == 0
    summary = json.loads(first_run["stdout_json"])
    assert SUMMARY_KEYS <= summary.keys()
    assert summary["steps"] == 5
    assert summary["distance_m"] > 0 and summary["collisions"] >= 0
    assert summary["collisions_per_100m"] == pytest.approx(
        100 * summary["collisions"] / summary["distance_m"]
    )
    assert summary["move_failures"] + summary["recovery_failures"] == summary["collisions"]
    assert summary["move_failures_per_100m"] == pytest.approx(
        100 * summary["move_failures"] / summary["distance_m"]
    )
    steps = [json.loads(line) for line in (first_run["out_json"] / "steps.jsonl").open()]
    assert summary["recovery_failures"] == sum(
        1 for r in steps if r["kind"] == "recovery" and not r["success"]
    )
    # No goal given: the goal's numbers are there, and null.
    assert summary["goal_reached"] is None and summary["spl"] is None
    assert len(summary["final_pose"]) == 6
    assert summary["config"]["controller"] == "cautious" and summary["config"]["seed"] == 1
    # What it printed is what it wrote.
    written = json.loads((first_run["out_json"] / "summary.json").read_text())
    assert written == summary
    # Without --json: words for people, not JSON.
    text = first_run["stdout"]
    assert text.startswith("cautious: 5 steps") and str(first_run["out"]) in text


def test_a_model_file_drives_with_its_own_predictions(first_run):
    summary = json.loads((first_run["out"] / "summary.json").read_text())
    assert summary["config"]["min_margin"] == 0.0


def test_the_run_folder_holds_the_steps_trajectory_room_and_pictures(first_run):
    out = first_run["out"]
    names = {p.name for p in out.iterdir() if not p.name.startswith(".")}
    steps = lines_of(out / "steps.jsonl")
    assert len(steps) == 5
    assert [s["step"] for s in steps] == list(range(5))
    for s in steps:
        assert STEP_KEYS <= s.keys()
        assert len(s["afforded"]) == 7 and len(s["margins"]) == 7
    # One step starts where the last ended.
    for a, b in zip(steps, steps[1:], strict=False):
        assert b["start_pose"] == a["end_pose"]
    # situations.png exactly when a step was marked (a failure, a push, a heading, a recovery).
    marked = any(
        (not s["success"]) or s["pushed"] or s["kind"] in ("heading", "recovery") for s in steps
    )
    assert names == FILES | ({"situations.png"} if marked else set())
    for picture in names - {"summary.json", "steps.jsonl", "trajectory.npy", "scene.json"}:
        assert (out / picture).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    trajectory = np.load(out / "trajectory.npy")
    assert trajectory.ndim == 2 and trajectory.shape[1] == 4 and len(trajectory) > 5
    assert set(np.unique(trajectory[:, 0]).astype(int)) == set(range(5))
    summary = json.loads((out / "summary.json").read_text())
    np.testing.assert_allclose(trajectory[-1, 1:3], summary["final_pose"][:2], atol=1e-9)
    assert summary["final_pose"] == steps[-1]["end_pose"]
    # The room as it was at the start: office room 1.
    scene = load_scene(out / "scene.json")
    assert scene.sampler == "office" and scene.room is not None


def test_the_same_command_again_exits_2_and_leaves_the_run_alone(first_run, capsys):
    out = first_run["out"]
    before = snapshot(out)
    code, stdout, stderr = navigate(capsys, *cautious_args(first_run["model"], out, "--png"))
    assert code == 2 and stdout == ""
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "--out" in lines[0] and "--overwrite" in lines[0]
    assert snapshot(out) == before
    assert not [p for p in out.parent.iterdir() if ".building" in p.name]


def test_overwrite_replaces_the_run_whole(first_run, tmp_path, capsys):
    out = tmp_path / "run"
    shutil.copytree(first_run["out"], out)
    args = ("--controller", "avoid", "--room", "office", "--seed", 2, "--steps", 3)
    code, *_ = navigate(capsys, *args, "--out", out, "--overwrite")
    assert code == 0
    names = {p.name for p in out.iterdir() if not p.name.startswith(".")}
    # No --png this time: the old pictures went with the old run.
    assert names == FILES - {"run.png"}
    assert len(lines_of(out / "steps.jsonl")) == 3
    summary = json.loads((out / "summary.json").read_text())
    assert summary["config"]["controller"] == "avoid" and summary["config"]["seed"] == 2


def test_a_hand_made_room_file(first_run, tmp_path, capsys):
    room = save_scene(ROOM, tmp_path / "room.json")
    out = tmp_path / "run"
    code, stdout, _ = navigate(
        capsys,
        *("--model", first_run["model"], "--scene", room, "--controller", "aggressive"),
        *("--steps", 3, "--out", out, "--json"),
    )
    assert code == 0
    summary = json.loads(stdout)
    assert summary["steps"] == len(lines_of(out / "steps.jsonl")) == 3
    assert summary["config"]["scene_file"] == str(room) and summary["config"]["room"] is None
    assert load_scene(out / "scene.json") == load_scene(room)
    first = lines_of(out / "steps.jsonl")[0]
    # It started where the room file says.
    assert first["start_pose"][:2] == pytest.approx([-0.9, 0.0], abs=0.02)
    assert first["start_pose"][5] == pytest.approx(10.0, abs=1.0)


def test_the_avoider_needs_no_model_and_the_same_seed_gives_the_same_steps(tmp_path, capsys):
    runs = []
    for name in ("a", "b"):
        out = tmp_path / name
        code, stdout, _ = navigate(
            capsys,
            *("--room", "office", "--seed", 3, "--controller", "avoid"),
            *("--steps", 4, "--out", out, "--json"),
        )
        assert code == 0
        summary = json.loads(stdout)
        assert summary["config"]["model"] is None and summary["steps"] == 4
        assert summary["wrong_predictions_acted_on"] is not None
        steps = (out / "steps.jsonl").read_bytes()
        # The avoider reads no predictions.
        assert all(s["afforded"] is None for s in lines_of(out / "steps.jsonl"))
        runs.append((steps, np.load(out / "trajectory.npy")))
    assert runs[0][0] == runs[1][0]
    assert np.array_equal(runs[0][1], runs[1][1])


def test_the_same_seed_gives_the_same_steps_with_a_model(first_run):
    # The fixture ran the same cautious command twice (with and without --json).
    assert (first_run["out"] / "steps.jsonl").read_bytes() == (
        first_run["out_json"] / "steps.jsonl"
    ).read_bytes()
    assert np.array_equal(
        np.load(first_run["out"] / "trajectory.npy"),
        np.load(first_run["out_json"] / "trajectory.npy"),
    )


def test_a_perceiving_controller_without_a_model_uses_the_rooms_model(tmp_path, capsys):
    out = tmp_path / "run"
    code, _, _ = navigate(
        capsys, "--room", "office", "--controller", "aggressive", "--steps", "2", "--out", out
    )
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["config"]["model"] == "rooms"
    assert summary["config"]["model_training"]["dataset_id"] == "+".join(ROOMS_DATASET_IDS)
    # It drives with its margin threshold; a model file of one's own with none.
    assert summary["config"]["min_margin"] == NAVIGATION_MIN_MARGIN["rooms"] == 1.5


def test_a_goal_run_reports_whether_and_how_well_it_got_there(tmp_path, capsys):
    room = tmp_path / "room.json"
    save_scene(ROOM, room)
    out = tmp_path / "goal"
    code, stdout, _ = navigate(
        capsys,
        "--controller",
        "avoid",
        "--scene",
        room,
        "--goal",
        "1.0,-0.6",
        "--steps",
        "6",
        "--out",
        out,
        "--json",
    )
    assert code == 0
    summary = json.loads(stdout)
    assert summary["goal"] == [1.0, -0.6] and summary["config"]["goal"] == [1.0, -0.6]
    assert isinstance(summary["goal_reached"], bool)
    assert summary["shortest_path_m"] > 0 and summary["path_length_m"] >= 0
    if summary["goal_reached"]:
        assert summary["steps_to_goal"] == summary["steps"] <= 6
        assert 0 < summary["spl"] <= 1
    else:
        assert summary["steps_to_goal"] is None and summary["spl"] == 0
    first = json.loads((out / "steps.jsonl").read_text().splitlines()[0])
    assert first["goal_distance_m"] > 0


@pytest.mark.parametrize("bad", ["nan", "30", "-inf", "x"])
def test_a_bad_margin_threshold_exits_2_naming_the_flag(bad, tmp_path, capsys):
    out = tmp_path / "run"
    code, _, err = navigate(
        capsys,
        "--controller",
        "avoid",
        "--room",
        "office",
        "--steps",
        1,
        "--min-margin",
        bad,
        "--out",
        out,
    )
    assert code == 2
    assert "--min-margin" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
