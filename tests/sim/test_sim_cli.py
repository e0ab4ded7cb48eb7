"""``afford simulate`` and ``afford scan`` end to end, and their refusals of bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from matplotlib.image import imread

from afford.cli import main
from afford.io.scenes import load_scene, save_scene
from afford.sim.plot import FAILURE_COLOUR, SUCCESS_COLOUR
from afford.sim.scene import Box, Scene


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "scene.json"
    save_scene(Scene(objects=(Box(center=(0.7, 0.0), size=(0.3, 0.4, 0.4)),)), path)
    return path


def test_simulate_json(scene_file, capsys):
    assert main(["simulate", str(scene_file), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert len(result["behaviours"]) == 7
    assert result["behaviours"][3]["success"] is False
    assert result["behaviours"][0]["success"] is True
    assert {"forward_m", "rotation_deg", "reason"} <= set(result["behaviours"][0])
    assert result["versions"]["mujoco"].startswith("4.0")


def test_simulate_png_and_no_silent_overwrite(scene_file, tmp_path, capsys):
    png = tmp_path / "sim.png"
    assert main(["simulate", str(scene_file), "--png", str(png)]) == 0
    # The seven paths are drawn in the outcomes' colours: some succeed (green), 3 fails (red).
    pixels = imread(png)[..., :3]
    for colour in (SUCCESS_COLOUR, FAILURE_COLOUR):
        assert (np.abs(pixels - to_rgb(colour)).max(axis=-1) < 0.02).sum() > 20, colour
    assert main(["simulate", str(scene_file), "--png", str(png)]) == 2
    assert "exists" in capsys.readouterr().err


def test_scan_writes_the_image_and_raw(scene_file, tmp_path, capsys):
    out = tmp_path / "range.npy"
    assert main(["scan", str(scene_file), "--out", str(out), "--png", str(tmp_path / "r.png")]) == 0
    image = np.load(out)
    assert image.shape == (360, 360) and image.dtype == np.float32
    raw = tmp_path / "raw.npy"
    assert main(["scan", str(scene_file), "--out", str(raw), "--raw", "--seed", "3"]) == 0
    assert np.load(raw).shape == (720, 720)
    # Same seed: the same image as the episode's (the noise is seeded identically).
    from afford.sim.episode import run_episode

    assert np.array_equal(run_episode(load_scene(scene_file), seed=0).range_image, image)


BAD_SCENES = {
    "not JSON": ("{objects: [", "error: SCENE: not JSON: "),
    "unknown kind": (
        '{"objects": [{"kind": "pyramid", "center": [1, 0]}]}',
        "error: SCENE objects[0]: unknown kind; expected one of box, sphere, cylinder, ramp, gap, ",
    ),
    "negative size": (
        '{"objects": [{"kind": "box", "center": [1, 0], "size": [0.2, -1, 0.2]}]}',
        "error: SCENE objects[0].size[1]: must be > 0.0 (got -1)",
    ),
    "NaN size": (
        '{"objects": [{"kind": "sphere", "center": [1, 0], "radius": NaN}]}',
        "error: SCENE objects[0].radius: must be finite (got nan)",
    ),
    "missing field": (
        '{"objects": [{"kind": "sphere", "center": [1, 0]}]}',
        "error: SCENE objects[0].radius: missing field",
    ),
    "overlapping gaps": (
        '{"objects": [{"kind": "gap", "center": [1, 0], "width": 0.3, "depth": 0.3},'
        ' {"kind": "gap", "center": [1.1, 0], "width": 0.3, "depth": 0.3}]}',
        "error: SCENE objects[1].center: gap overlaps the gap objects[0] (got [1.1, 0.0])",
    ),
}


@pytest.mark.parametrize(("content", "message"), BAD_SCENES.values(), ids=BAD_SCENES.keys())
@pytest.mark.parametrize("command", ["simulate", "scan"])
def test_bad_scene_files_exit_2_with_one_line(command, content, message, tmp_path, capsys):
    path = tmp_path / "bad.json"
    path.write_text(content)
    argv = [command, str(path)] + (["--out", str(tmp_path / "r.npy")] if command == "scan" else [])
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith(message)
    assert not (tmp_path / "r.npy").exists()


def test_missing_scene_file_exit_2(tmp_path, capsys):
    assert main(["simulate", str(tmp_path / "nope.json")]) == 2
    assert "nope.json" in capsys.readouterr().err
